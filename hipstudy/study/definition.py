"""Study definitions: named grids in ``studies/*.yaml``, composed by Hydra.

A study file is a Hydra primary config in the studies directory (``$HIPSTUDY_STUDIES`` or
``studies/`` beside ``conf/``), so it may extend another study through ``defaults``::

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
from hydra import compose as hydra_compose
from hydra import initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from hipstudy.config import config_dir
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

    def to_dict(self) -> dict:
        """Plain-data form (stored in the study's provenance)."""
        return {"name": self.name, "description": self.description,
                "overrides": list(self.overrides), "grid": dict(self.sweeps),
                "zip": {k: list(v) for k, v in self.zips.items()}}


def studies_dir() -> Path:
    """The studies directory: ``$HIPSTUDY_STUDIES`` or ``studies/`` beside ``conf/``."""
    env = os.environ.get("HIPSTUDY_STUDIES")
    return Path(env) if env else config_dir().parent / "studies"


def available_studies() -> list[str]:
    """Names of the study files in :func:`studies_dir`."""
    folder = studies_dir()
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []


def _compose_file(name: str) -> DictConfig:
    folder = studies_dir()
    if name not in available_studies():
        known = ", ".join(available_studies()) or "none"
        raise ConfigError(f"--study {name}: unknown study; studies in {folder}: {known}.")
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(folder.resolve()), version_base=None):
            return hydra_compose(name)
    except HydraException as exc:
        raise ConfigError(f"--study {name}: {str(exc).splitlines()[0]}") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = (exc.problem or exc.context or "malformed YAML").rstrip(".")
        tab = "; indent with spaces, not tabs" if "\t" in (folder / f"{name}.yaml").read_text(
            errors="replace") else ""
        raise ConfigError(f"studies/{name}.yaml: not valid YAML{where} ({problem}){tab}; a "
                          "study is a mapping of description, overrides, grid and zip.") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"studies/{name}.yaml: not valid YAML ({str(exc).splitlines()[0]}); "
                          "a study is a mapping of description, overrides, grid and zip.") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"studies/{name}.yaml: not UTF-8 text (byte at offset {exc.start}); "
                          "save it as UTF-8.") from None
    finally:
        GlobalHydra.instance().clear()


def _sweep_text(name: str, key: str, value: object) -> str:
    if isinstance(value, list | tuple) or OmegaConf.is_list(value):
        raise ConfigError(f"studies/{name}.yaml grid.{key}: write the sweep in Hydra syntax, "
                          f"e.g. {key}: 1,2,3 (a YAML list is ambiguous).")
    if value is None or isinstance(value, dict) or OmegaConf.is_dict(value):
        raise ConfigError(f"studies/{name}.yaml grid.{key}={value}: give a Hydra sweep, "
                          "e.g. 25,20 or range(0,4).")
    return str(value).lower() if isinstance(value, bool) else str(value)


def load_study(name: str) -> StudyDefinition:
    """Read the study ``name`` from the studies directory.

    Raises
    ------
    ConfigError
        Unknown study, unknown top-level key, or a malformed ``grid``/``zip``/``overrides``.
    """
    cfg = _compose_file(name)
    try:
        data = OmegaConf.to_container(cfg, resolve=True)
    except OmegaConfBaseException as exc:
        raise ConfigError(f"studies/{name}.yaml {exc.full_key}: its interpolation cannot be "
                          f"resolved ({str(exc).splitlines()[0]}).") from None
    unknown = sorted(set(data) - set(STUDY_KEYS))
    if unknown:
        raise ConfigError(f"studies/{name}.yaml {unknown[0]}: unknown key; a study has "
                          f"{', '.join(STUDY_KEYS)}.")
    overrides = data.get("overrides") or []
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise ConfigError(f"studies/{name}.yaml overrides={overrides}: give a list of "
                          "override strings, e.g. [solver.duration_s=0.2].")
    grid = data.get("grid") or {}
    if not isinstance(grid, dict):
        raise ConfigError(f"studies/{name}.yaml grid={grid}: give a mapping key: sweep.")
    sweeps = tuple((str(k), _sweep_text(name, k, v)) for k, v in grid.items())
    zips = data.get("zip") or {}
    if not isinstance(zips, dict) or not all(isinstance(v, list) for v in zips.values()):
        raise ConfigError(f"studies/{name}.yaml zip={zips}: give a mapping name: [key, key].")
    return StudyDefinition(name, str(data.get("description") or ""), tuple(overrides), sweeps,
                           {str(k): [str(x) for x in v] for k, v in zips.items()})


def default_study() -> StudyDefinition:
    """The study of a plain ``hipstudy run``: ``default.yaml`` if present, else no grid."""
    if DEFAULT_STUDY in available_studies():
        return load_study(DEFAULT_STUDY)
    return StudyDefinition(DEFAULT_STUDY, "one case of the default configuration")
