"""Study definitions: named grids in ``studies/*.yaml``, composed by Hydra.

A study file is a Hydra primary config in a studies directory, so it may extend another
study through ``defaults``. ``--study NAME`` looks in ``studies/`` of each user config
directory (``--config-dir``, ``$HIPSTUDY_CONFIG_PATH``), then in the built-in ``studies/``
(beside ``conf/``; ``$HIPSTUDY_STUDIES`` replaces it); ``--study PATH.yaml`` reads a file::

    description: Cup radius x friction over the first 0.2 s of the walking cycle.
    overrides:                 # fixed Hydra overrides, every case
      - solver.duration_s=0.2
    grid:                      # key: Hydra sweep (a,b / range(...) / group choices)
      implant.cup_radius_mm: 25,16
      friction: dry,low
    zip:                       # optional: dimension name -> swept keys that go together
      position: [initial.x_mm, initial.y_mm]

Command-line overrides (and ``-m`` sweeps) are appended to the file's: fixed overrides
after the file's, sweeps as further axes.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from hipstudy.config import config_dir
from hipstudy.config.compose import STUDIES, hydra_compose_cached, user_config_dirs
from hipstudy.errors import ConfigError

STUDY_KEYS = ("description", "overrides", "grid", "zip")
DEFAULT_STUDY = "default"


@dataclass(frozen=True)
class StudyDefinition:
    """A named study: description, fixed overrides, sweeps and zipped groups."""

    name: str
    description: str = ""
    overrides: tuple[str, ...] = ()
    sweeps: tuple[tuple[str, str], ...] = ()
    zips: dict = field(default_factory=dict)
    source: str = ""
    """How messages name the study file (empty for the built-in default without a file);
    not part of the study's data (:meth:`to_dict`)."""

    def to_dict(self) -> dict:
        """Plain-data form (stored in the study's provenance)."""
        return {"name": self.name, "description": self.description,
                "overrides": list(self.overrides), "grid": dict(self.sweeps),
                "zip": {k: list(v) for k, v in self.zips.items()}}


def studies_dir() -> Path:
    """The built-in studies directory: ``$HIPSTUDY_STUDIES`` or ``studies/`` beside ``conf/``."""
    env = os.environ.get("HIPSTUDY_STUDIES")
    return Path(env) if env else config_dir().parent / STUDIES


def studies_dirs() -> list[Path]:
    """Where ``--study NAME`` looks, first match wins: each user config directory's
    ``studies/``, then :func:`studies_dir`."""
    users = [d / STUDIES for d in user_config_dirs() if (d / STUDIES).is_dir()]
    return [*users, studies_dir()]


def _study_files() -> dict[str, Path]:
    files: dict[str, Path] = {}
    for folder in studies_dirs():
        if folder.is_dir():
            for path in sorted(folder.glob("*.yaml")):
                files.setdefault(path.stem, path)
    return files


def available_studies() -> list[str]:
    """Names of the study files in :func:`studies_dirs`."""
    return sorted(_study_files())


def is_study_path(name: str) -> bool:
    """True if ``--study`` names a file (``studies/demo.yaml``, ``./mine.yaml``)."""
    return name.endswith((".yaml", ".yml")) or os.sep in name or "/" in name


def _find(name: str) -> Path:
    if is_study_path(name):
        path = Path(name).expanduser()
        if not path.is_file():
            raise ConfigError(f"--study {name}: no such study file.")
        return path.resolve()
    files = _study_files()
    if name not in files:
        where = ", ".join(str(d) for d in studies_dirs())
        raise ConfigError(f"--study {name}: unknown study; studies in {where}: "
                          f"{', '.join(sorted(files)) or 'none'}.")
    return files[name].resolve()


def _shown(path: Path) -> str:
    """How messages name a study file: ``studies/NAME.yaml`` in the built-in studies dir,
    else its path (a user config directory's ``studies/`` is one of several)."""
    builtin = studies_dir()
    in_builtin = builtin.is_dir() and path.parent == builtin.resolve()
    return f"studies/{path.stem}.yaml" if in_builtin else str(path)


def _compose_file(path: Path, label: str) -> DictConfig:
    """Compose one study file; its ``defaults`` may name studies of every studies dir."""
    others = [d.resolve() for d in studies_dirs() if d.is_dir() and d.resolve() != path.parent]
    searchpath = ",".join("'file://" + str(d).replace("'", "\\'") + "'" for d in others)
    overrides = [f"hydra.searchpath=[{searchpath}]"] if others else []
    try:
        return hydra_compose_cached(path.parent, path.stem, overrides, others)
    except HydraException as exc:
        raise ConfigError(f"--study {label}: {str(exc).splitlines()[0]}") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = (exc.problem or exc.context or "malformed YAML").rstrip(".")
        tab = "; indent with spaces, not tabs" if "\t" in path.read_text(errors="replace") \
            else ""
        raise ConfigError(f"{_shown(path)}: not valid YAML{where} ({problem}){tab}; a "
                          "study is a mapping of description, overrides, grid and zip.") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{_shown(path)}: not valid YAML ({str(exc).splitlines()[0]}); "
                          "a study is a mapping of description, overrides, grid and zip.") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{_shown(path)}: not UTF-8 text (byte at offset {exc.start}); "
                          "save it as UTF-8.") from None


def _sweep_text(label: str, key: str, value: object) -> str:
    if isinstance(value, list | tuple) or OmegaConf.is_list(value):
        raise ConfigError(f"{label} grid.{key}: write the sweep in Hydra syntax, "
                          f"e.g. {key}: 1,2,3 (a YAML list is ambiguous).")
    if value is None or isinstance(value, dict) or OmegaConf.is_dict(value):
        raise ConfigError(f"{label} grid.{key}={value}: give a Hydra sweep, "
                          "e.g. 25,20 or range(0,4).")
    return str(value).lower() if isinstance(value, bool) else str(value)


def load_study(name: str) -> StudyDefinition:
    """Read the study ``name`` (see :func:`studies_dirs`) or the study file at path ``name``.

    Raises
    ------
    ConfigError
        Unknown study, unknown top-level key, or a malformed ``grid``/``zip``/``overrides``.
    """
    path = _find(name)
    label = _shown(path)
    cfg = _compose_file(path, name)
    name = path.stem
    try:
        data = OmegaConf.to_container(cfg, resolve=True)
    except OmegaConfBaseException as exc:
        raise ConfigError(f"{label} {exc.full_key}: its interpolation cannot be "
                          f"resolved ({str(exc).splitlines()[0]}).") from None
    unknown = sorted(set(data) - set(STUDY_KEYS))
    if unknown:
        raise ConfigError(f"{label} {unknown[0]}: unknown key; a study has "
                          f"{', '.join(STUDY_KEYS)}.")
    overrides = data.get("overrides") or []
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise ConfigError(f"{label} overrides={overrides}: give a list of "
                          "override strings, e.g. [solver.duration_s=0.2].")
    grid = data.get("grid") or {}
    if not isinstance(grid, dict):
        raise ConfigError(f"{label} grid={grid}: give a mapping key: sweep.")
    sweeps = tuple((str(k), _sweep_text(label, k, v)) for k, v in grid.items())
    zips = data.get("zip") or {}
    if not isinstance(zips, dict) or not all(isinstance(v, list) for v in zips.values()):
        raise ConfigError(f"{label} zip={zips}: give a mapping name: [key, key].")
    return StudyDefinition(name, str(data.get("description") or ""), tuple(overrides), sweeps,
                           {str(k): [str(x) for x in v] for k, v in zips.items()}, label)


def default_study() -> StudyDefinition:
    """The study of a plain ``hipstudy run``: ``default.yaml`` if present, else no grid."""
    if DEFAULT_STUDY in available_studies():
        return load_study(DEFAULT_STUDY)
    return StudyDefinition(DEFAULT_STUDY, "one case of the default configuration")
