"""Compose the default config plus Hydra overrides, turning Hydra's errors into one sentence."""

from __future__ import annotations

import copy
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


def config_dir() -> Path:
    """The Hydra config tree: ``$HIPSTUDY_CONF`` or ``conf/`` at the repository root."""
    env = os.environ.get("HIPSTUDY_CONF")
    path = Path(env) if env else Path(__file__).resolve().parents[2] / "conf"
    if not (path / f"{CONFIG_NAME}.yaml").is_file():
        raise ConfigError(
            f"HIPSTUDY_CONF={path}: no {CONFIG_NAME}.yaml there; point it at hipstudy's conf/."
        )
    return path


def _explain(exc: Exception, overrides: Sequence[str]) -> ConfigError:
    text = str(exc)
    missing = re.search(r"Could not find '([^/']+)/([^']+)'", text)
    if missing:
        group, option = missing.groups()
        options = re.findall(r"^\t(\S+)$", text, flags=re.MULTILINE)
        valid = ", ".join(options) if options else "see conf/" + group
        return ConfigError(f"{group}={option}: unknown option; valid options are {valid}.")
    unknown = re.search(r"Could not override '([^']+)'", text)
    if unknown:
        key = unknown.group(1)
        value = next((o.split("=", 1)[1] for o in overrides if o.startswith(key + "=")), "?")
        return ConfigError(f"{key}={value}: unknown config key; see README 'Configuration keys'.")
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
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(config_dir()), version_base=None):
            cfg = hydra_compose(CONFIG_NAME, overrides=overrides)
    except (MissingConfigException, ConfigCompositionException, OverrideParseException) as exc:
        raise _explain(exc, overrides) from None
    finally:
        GlobalHydra.instance().clear()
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
        self._groups = {p.name for p in config_dir().iterdir() if p.is_dir()}
        self._cache: dict[tuple[str, ...], DictConfig] = {}

    def _is_value(self, text: str) -> tuple[str, object] | None:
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
            value = self._is_value(text)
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
                raise ConfigError(f"{text}: unknown config key; see README 'Configuration keys'."
                                  ) from None
        if validated:
            validate(cfg)
        return cfg
