"""Compose the default config plus Hydra overrides, turning Hydra's errors into one sentence.

Where the configs come from (Hydra's search path, first match wins):

1. the built-in tree: ``hipstudy/conf`` inside an installed wheel, ``conf/`` at the root of
   a clone (``$HIPSTUDY_CONF`` replaces it, for tests and experiments);
2. user config directories: ``hipstudy run --config-dir DIR`` and ``$HIPSTUDY_CONFIG_PATH``
   (directories separated by ``:``). A user directory holds further options of the config
   groups (``implant/delta_36mm.yaml``, ``gait/my_lab.yaml``) and studies
   (``studies/my_campaign.yaml``); an option may not reuse a built-in option's name.
"""

from __future__ import annotations

import contextlib
import copy
import difflib
import functools
import os
import re
from collections.abc import Sequence
from pathlib import Path

from hydra import compose as hydra_compose
from hydra import initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import OverrideType
from hydra.errors import ConfigCompositionException, MissingConfigException, OverrideParseException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigAttributeError, ConfigKeyError

from hipstudy.config.validate import validate
from hipstudy.errors import ConfigError

CONFIG_NAME = "config"
CONFIG_PATH_ENV = "HIPSTUDY_CONFIG_PATH"
"""User config directories, separated by ``os.pathsep``; ``--config-dir`` prepends to it."""
STUDIES = "studies"
"""The sub-directory of a config directory that holds study files (not a config group)."""
EXTENSION_POINTS: tuple[str, ...] = ()
"""Keys that ``+key=value`` may add. hipstudy has none: every key a case uses is in the
default config, so ``+`` would only add a key nothing reads (while changing the case id)."""


def _builtin_dir() -> Path:
    package = Path(__file__).resolve().parents[1]
    installed = package / "conf"          # a wheel carries conf/ as hipstudy/conf
    return installed if installed.is_dir() else package.parent / "conf"


def config_dir() -> Path:
    """The built-in Hydra config tree (``$HIPSTUDY_CONF`` replaces it)."""
    env = os.environ.get("HIPSTUDY_CONF")
    path = Path(env) if env else _builtin_dir()
    if not (path / f"{CONFIG_NAME}.yaml").is_file():
        where = f"HIPSTUDY_CONF={path}" if env else f"{path} (hipstudy's built-in configs)"
        raise ConfigError(f"{where}: no {CONFIG_NAME}.yaml there; point HIPSTUDY_CONF at "
                          "hipstudy's conf/ or reinstall hipstudy.")
    return path


def user_config_dirs() -> list[Path]:
    """The user config directories of ``$HIPSTUDY_CONFIG_PATH``, in order.

    Raises
    ------
    ConfigError
        One of them is not a directory.
    """
    dirs = []
    for item in os.environ.get(CONFIG_PATH_ENV, "").split(os.pathsep):
        if not item.strip():
            continue
        path = Path(item).expanduser().resolve()
        if not path.is_dir():
            raise ConfigError(f"--config-dir/{CONFIG_PATH_ENV} {item}: not a directory.")
        if path not in dirs:
            dirs.append(path)
    return dirs


def add_user_config_dir(path: str | Path) -> None:
    """Put ``path`` first among the user config directories (``--config-dir``).

    It goes into ``$HIPSTUDY_CONFIG_PATH``, so worker processes started later see it too.
    """
    path = Path(path).expanduser().resolve()
    if not path.is_dir():
        raise ConfigError(f"--config-dir {path}: not a directory.")
    rest = os.environ.get(CONFIG_PATH_ENV, "")
    os.environ[CONFIG_PATH_ENV] = os.pathsep.join([str(path), *([rest] if rest else [])])


def config_groups() -> dict[str, list[str]]:
    """Every config group and its options, built-in and from the user directories.

    Raises
    ------
    ConfigError
        A user option has the name of a built-in one (Hydra would silently ignore it).
    """
    builtin = config_dir()
    groups: dict[str, list[str]] = {}
    for folder in sorted(p for p in builtin.iterdir() if p.is_dir()):
        groups[folder.name] = sorted(f.stem for f in folder.glob("*.yaml"))
    for user in user_config_dirs():
        for folder in sorted(p for p in user.iterdir() if p.is_dir() and p.name != STUDIES):
            for option in sorted(f.stem for f in folder.glob("*.yaml")):
                if option in groups.get(folder.name, []) and \
                        (builtin / folder.name / f"{option}.yaml").is_file():
                    raise ConfigError(f"{folder / option}.yaml: {folder.name}={option} is a "
                                      "built-in option; give yours another name.")
                groups.setdefault(folder.name, [])
                if option not in groups[folder.name]:
                    groups[folder.name].append(option)
    return groups


def _searchpath_override() -> list[str]:
    dirs = user_config_dirs()
    if not dirs:
        return []
    config_groups()    # refuse user options that shadow built-in ones
    quoted = ",".join("'file://" + str(d).replace("\\", "\\\\").replace("'", "\\'") + "'"
                      for d in dirs)
    return [f"hydra.searchpath=[{quoted}]"]


@functools.cache
def _known_keys_of(root: str, users: tuple[str, ...]) -> tuple[str, ...]:
    cfg = _hydra_compose([])
    keys = []

    def walk(node: object, prefix: str) -> None:
        if OmegaConf.is_dict(node):
            for key in node:
                walk(node._get_node(key), f"{prefix}{key}.")   # noqa: SLF001 (no resolving)
        else:
            keys.append(prefix[:-1])

    walk(cfg, "")
    return tuple(keys)


def known_keys() -> tuple[str, ...]:
    """Every key of the default config (dotted, leaves only), in file order."""
    return _known_keys_of(str(config_dir()), tuple(str(d) for d in user_config_dirs()))


def suggest(key: str) -> str:
    """`` did you mean ...?`` with the closest known keys and groups, or ''."""
    candidates = list(known_keys()) + list(config_groups())
    scored = sorted(((difflib.SequenceMatcher(None, key, c).ratio(), c) for c in candidates),
                    reverse=True)
    # the best match, and a second one only when it is about as close
    close = [c for score, c in scored[:2] if score >= 0.6 and score >= scored[0][0] - 0.03]
    if not close:
        tail = key.rsplit(".", 1)[-1]
        close = [c for c in candidates if c.rsplit(".", 1)[-1] == tail][:2]
    return f" did you mean {' or '.join(close)}?" if close else ""


@functools.cache
def _spatial_keys_of(root: str) -> tuple[str, ...]:
    path = Path(root) / "model" / "spatial.yaml"
    if not path.is_file():
        return ()
    keys = []

    def walk(node: object, prefix: str) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                walk(value, f"{prefix}{key}.")
        else:
            keys.append(prefix[:-1])

    walk(OmegaConf.to_container(OmegaConf.load(path)), "")
    return tuple(keys)


def spatial_keys() -> tuple[str, ...]:
    """The keys ``model=spatial`` adds (``conf/model/spatial.yaml``), dotted."""
    return _spatial_keys_of(str(config_dir()))


def unknown_key_error(text: str, key: str) -> ConfigError:
    """The error of an override of a key the config does not have."""
    if key in spatial_keys():
        return ConfigError(f"{text}: a key of the spatial model; add model=spatial "
                           "(README 'Spatial model').")
    return ConfigError(f"{text}: unknown config key;{_hint(key)} keys: README "
                       "'Configuration keys', hipstudy run --help.")


def _hint(key: str) -> str:
    """`` did you mean X? All`` or `` all`` (the start of '... keys: ...')."""
    close = suggest(key)
    return f"{close} All" if close else " all"


def _explain(exc: Exception, overrides: Sequence[str]) -> ConfigError:
    text = str(exc)
    missing = re.search(r"Could not find '([^/']+)/([^']*)'", text)
    if missing:
        group, option = missing.groups()
        options = re.findall(r"^\t(\S+)$", text, flags=re.MULTILINE) or \
            sorted(config_groups().get(group, []))
        valid = ", ".join(options) if options else "see conf/" + group
        close = difflib.get_close_matches(option, options, n=1)
        hint = f" Did you mean {group}={close[0]}?" if close else ""
        what = "unknown option" if option else "no option given"
        return ConfigError(f"{group}={option}: {what}; valid options are {valid}.{hint}")
    unknown = re.search(r"Could not override '([^']+)'", text)
    if unknown:
        key = unknown.group(1)
        value = next((o.split("=", 1)[1] for o in overrides if o.startswith(key + "=")), "?")
        return unknown_key_error(f"{key}={value}", key)
    if "Ambiguous value" in text:
        first = text.splitlines()[0]
        return ConfigError(
            f"{first.rstrip('.')}: a sweep (a,b,c) needs -m/--multirun, a list needs [a,b]."
        )
    if isinstance(exc, OverrideParseException):
        bad = _unparsable(overrides)
        return ConfigError(
            f"{bad}: not a Hydra override ({text.splitlines()[0]}); write key=value, "
            "a sweep a,b,c needs -m/--multirun, a list needs [a,b]."
        )
    return ConfigError(text.splitlines()[0])


def _unparsable(overrides: Sequence[str]) -> str:
    """The first override Hydra's parser rejects (all of them if none alone fails)."""
    parser = OverridesParser.create()
    for override in overrides:
        try:
            parser.parse_overrides([override])
        except OverrideParseException:
            return override
    return " ".join(overrides)


def _refuse_additions(overrides: Sequence[str]) -> None:
    """``+key=value`` / ``++key=value`` of a key that is not an extension point: refused.

    ``++key=value`` of an existing key is a plain change and is kept.
    """
    parser = OverridesParser.create()
    for text in overrides:
        try:
            override = parser.parse_override(text)
        except OverrideParseException:
            continue    # Hydra's own error, explained by _explain
        if override.type not in (OverrideType.ADD, OverrideType.FORCE_ADD):
            continue
        key = override.key_or_group
        if key.startswith("hydra.") or any(key == p or key.startswith(p + ".")
                                           for p in EXTENSION_POINTS):
            continue
        exists = key in known_keys() or key in config_groups()
        if override.type == OverrideType.FORCE_ADD and exists:
            continue
        plain = text.lstrip("+")
        if exists:
            raise ConfigError(f"{text}: {key} is already in the config; write {plain}.")
        raise ConfigError(f"{text}: hipstudy reads no key {key}, so adding it would only change "
                          f"the case id; + adds no keys in hipstudy;{_hint(key)} keys: "
                          "hipstudy run --help.")


COMPOSE_CACHE_SIZE = 64
"""Compositions kept by :func:`hydra_compose_cached` (a few hundred kB each)."""
_COMPOSED: dict[tuple, DictConfig] = {}


def _yaml_signature(dirs: Sequence[Path]) -> tuple:
    """(path, mtime, size) of every YAML file below ``dirs``: an edited, added or removed
    config file changes it (a stat per file, ~1 ms for the built-in tree)."""
    found = []
    for root in dirs:
        for folder, _, names in os.walk(root):
            for name in names:
                if name.endswith((".yaml", ".yml")):
                    path = os.path.join(folder, name)
                    with contextlib.suppress(OSError):
                        stat = os.stat(path)
                        found.append((path, stat.st_mtime_ns, stat.st_size))
    return tuple(sorted(found))


def hydra_compose_cached(directory: Path, name: str, overrides: list[str],
                         watch: Sequence[Path]) -> DictConfig:
    """Hydra's composition of config ``name`` of ``directory`` with ``overrides``, cached.

    A composition costs Hydra ~0.1-0.5 s (its defaults list); a process that composes the
    same configs again (a notebook calling :func:`hipstudy.simulate`, a script looping over
    ``hipstudy.cli.main``) gets a copy of the cached one. The cache key holds the YAML
    files below ``watch`` with their modification times, so an edited config file is
    composed anew; errors are not cached.
    """
    key = (str(directory), name, tuple(overrides), _yaml_signature([directory, *watch]))
    if key not in _COMPOSED:
        GlobalHydra.instance().clear()
        try:
            with initialize_config_dir(config_dir=str(directory), version_base=None):
                cfg = hydra_compose(name, overrides=overrides)
        finally:
            GlobalHydra.instance().clear()
        if len(_COMPOSED) >= COMPOSE_CACHE_SIZE:
            _COMPOSED.pop(next(iter(_COMPOSED)))
        _COMPOSED[key] = cfg
    return copy.deepcopy(_COMPOSED[key])


def _hydra_compose(overrides: list[str]) -> DictConfig:
    return hydra_compose_cached(config_dir(), CONFIG_NAME,
                                overrides + _searchpath_override(), user_config_dirs())


def compose(overrides: Sequence[str] = (), validated: bool = True) -> DictConfig:
    """The default hipstudy config with Hydra ``overrides`` applied, validated.

    Parameters
    ----------
    overrides : sequence of str
        Hydra override strings, e.g. ``["implant.cup_radius_mm=20", "friction=low"]``.
    validated : bool
        Check every key against its valid range (see :func:`validate`).

    Returns
    -------
    omegaconf.DictConfig

    Raises
    ------
    ConfigError
        One sentence naming the key, the value and what would be valid.
    """
    overrides = list(overrides)
    _refuse_additions(overrides)
    try:
        cfg = _hydra_compose(overrides)
    except (MissingConfigException, ConfigCompositionException, OverrideParseException) as exc:
        raise _explain(exc, overrides) from None
    if validated:
        validate(cfg)
    return cfg


class Composer:
    """Compose many override lists fast: Hydra once per distinct set of group choices.

    Hydra's composition (defaults list, config groups) costs ~70 ms; a study of 1000 cases
    differs mostly in plain values (``implant.cup_radius_mm=20``). Those are applied to a
    cached composition with :func:`omegaconf.OmegaConf.update` — what Hydra itself does for
    a value override after composing — and only the other overrides (group choices,
    ``+``/``~``, packages) go to Hydra. ``Composer()(overrides)`` equals
    ``compose(overrides)`` (a test checks it).
    """

    def __init__(self) -> None:
        self._parser = OverridesParser.create()
        self._groups = set(config_groups())
        self._cache: dict[tuple[str, ...], DictConfig] = {}

    def value_override(self, text: str) -> tuple[str, object] | None:
        """(key, parsed value) of a plain value override such as
        ``implant.cup_radius_mm=20``; None for the others (group choices, ``+``/``~``,
        packages, sweeps, ``hydra.*``, or text Hydra cannot parse)."""
        try:
            override = self._parser.parse_override(text)
        except OverrideParseException:
            return None
        key = override.key_or_group
        if (override.type != OverrideType.CHANGE or override.package is not None
                or override.is_sweep_override() or key in self._groups or key.startswith("hydra")):
            return None
        return key, override.value()

    def __call__(self, overrides: Sequence[str] = (), validated: bool = True) -> DictConfig:
        """The config of ``overrides`` (see :func:`compose`)."""
        structural, values = [], []
        for text in overrides:
            value = self.value_override(text)
            if value is None:
                structural.append(text)
            else:
                values.append((text, *value))
        key = tuple(structural)
        if key not in self._cache:
            self._cache[key] = compose(structural, validated=False)
        cfg = copy.deepcopy(self._cache[key])
        for text, name, value in values:
            try:
                OmegaConf.update(cfg, name, value, merge=True)
            except (ConfigAttributeError, ConfigKeyError):
                raise unknown_key_error(text, name) from None
        if validated:
            validate(cfg)
        return cfg
