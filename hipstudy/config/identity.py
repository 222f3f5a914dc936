"""Case identity: a stable hash of the canonical resolved physics config."""

from __future__ import annotations

import hashlib
import json

from omegaconf import DictConfig, OmegaConf

NON_PHYSICS_KEYS = ("study", "cluster", "hydra")
"""Top-level keys that do not change a case's result (paths, execution)."""
NON_PHYSICS_SUBKEYS = (("solver", "wall_time_limit_s"),)
"""Guards that decide whether a case finishes, not what it computes."""


def _normalise(value: object) -> object:
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int | float):
        return float(repr(float(value)))
    if isinstance(value, dict):
        return {str(k): _normalise(v) for k, v in sorted(value.items())}
    if isinstance(value, list | tuple):
        return [_normalise(v) for v in value]
    return str(value)


def canonical_physics(cfg: DictConfig) -> dict:
    """The resolved config without execution keys, every number as a float (25 == 25.0)."""
    data = OmegaConf.to_container(cfg, resolve=True)
    for key in NON_PHYSICS_KEYS:
        data.pop(key, None)
    for group, key in NON_PHYSICS_SUBKEYS:
        data.get(group, {}).pop(key, None)
    return _normalise(data)


def case_id(cfg: DictConfig) -> str:
    """16-hex-digit SHA-256 of :func:`canonical_physics` (stable across runs and hosts)."""
    text = json.dumps(canonical_physics(cfg), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
