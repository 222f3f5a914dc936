"""Case identity: a stable hash of the canonical resolved physics config."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

NON_PHYSICS_KEYS = ("study", "cluster", "hydra")
"""Top-level keys that do not change a case's result (paths, execution)."""
NON_PHYSICS_SUBKEYS = (("solver", "wall_time_limit_s"), ("friction", "name"),
                       ("initial", "name"), ("material", "name"), ("contact", "name"))
"""Guards that decide whether a case finishes, not what it computes, and the names of
config-group options (a label for queries: ``friction=low`` and the same values typed out
are one case)."""
PLANAR_MODEL = {"name": "planar"}
"""The ``model`` group of a planar case: left out of its identity, so planar cases keep the
ids they had before the spatial model existed (a spatial case's ``model`` and its keys
count)."""
LATER_KEYS = ((("analysis", "squeak_floor_m_s2"), 0.0),)
"""Keys added after stores existed, with the value that computes what was computed before
them: at that value a key is left out of the identity, so those stores' cases keep their
ids (``analysis.squeak_floor_m_s2=0`` reports every prominent peak, as before the floor)."""
INPUT_FILE_KEYS = (("gait", "path"),)
"""Keys naming input files: their contents (SHA-256 of the bytes) are part of the identity,
so an edited file is a new case even when its path is the same."""


def file_digest(path: str | Path) -> str:
    """SHA-256 (hex) of a file's bytes; '' if it cannot be read (validation reports that)."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return ""


def normalise(value: object) -> object:
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int | float):
        return float(repr(float(value)))
    if isinstance(value, dict):
        return {str(k): normalise(v) for k, v in sorted(value.items())}
    if isinstance(value, list | tuple):
        return [normalise(v) for v in value]
    return str(value)


def canonical_physics(cfg: DictConfig) -> dict:
    """The resolved config without execution keys, every number as a float (25 == 25.0),
    plus the SHA-256 of every input file's contents (see :data:`INPUT_FILE_KEYS`)."""
    return canonical_container(OmegaConf.to_container(cfg, resolve=True))


def canonical_container(resolved: dict,
                        digest: Callable[[str], str] = file_digest) -> dict:
    """:func:`canonical_physics` of a resolved plain container (left unchanged).

    Parameters
    ----------
    resolved : dict
        ``OmegaConf.to_container(cfg, resolve=True)`` of a config.
    digest : callable
        SHA-256 (hex) of an input file by path; a planner passes a cached
        :func:`file_digest`.
    """
    data = {key: value for key, value in resolved.items() if key not in NON_PHYSICS_KEYS}
    for group, key in NON_PHYSICS_SUBKEYS:
        section = data.get(group)
        if isinstance(section, dict) and key in section:
            data[group] = {k: v for k, v in section.items() if k != key}
    if data.get("model") == PLANAR_MODEL:
        data.pop("model")
    for (group, key), former in LATER_KEYS:
        section = data.get(group)
        if isinstance(section, dict) and section.get(key, former) == former:
            data[group] = {k: v for k, v in section.items() if k != key}
    for group, key in INPUT_FILE_KEYS:
        section = data.get(group)
        if isinstance(section, dict) and isinstance(section.get(key), str):
            data[group] = {**section, f"{key}_sha256": digest(section[key])}
    return normalise(data)


def case_id(cfg: DictConfig) -> str:
    """16-hex-digit SHA-256 of :func:`canonical_physics` (stable across runs and hosts)."""
    return digest_of(canonical_physics(cfg))


def resolved_case_id(resolved: dict) -> str:
    """:func:`case_id` of a config's resolved plain container (what :func:`validate`
    returns)."""
    return digest_of(canonical_container(resolved))


def digest_of(canonical: dict) -> str:
    """16-hex-digit SHA-256 of a canonical physics config (:func:`canonical_container`)."""
    return text_digest(canonical_json(canonical))


def canonical_json(value: object) -> str:
    """The JSON text a case id hashes: keys sorted, no blanks."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def text_digest(text: str) -> str:
    """16 hex digits of the SHA-256 of ``text`` (UTF-8)."""
    return hashlib.sha256(text.encode()).hexdigest()[:16]
