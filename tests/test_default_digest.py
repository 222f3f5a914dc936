"""Behaviour-unchanged check: the default case's Dataset, digested bit for bit.

A refactoring (issue #14: one output contract, one pipeline) must not change a single
bit of what the default case computes. The digest covers every variable's name, dims,
dtype and bytes except the wall-clock time; it was recorded before the refactoring.
A deliberate change of the numerics updates :data:`DIGEST` (and says why in the commit).
"""

from __future__ import annotations

import hashlib

import numpy as np
import xarray as xr

import hipstudy

DURATION_S = 0.05
"""The first 50 ms of the default case: the impact, the load rise and stick-slip."""
UNTIMED = ("wall_time",)
"""Variables that depend on the machine, not on the computation."""
DIGEST = "83a70700ca7c5a5168cd90aed7f074edecade0a33c04b3b9f6d1448de5eca2a5"
"""Since add5569 (``analysis.lyapunov_rtol`` 1e-4 -> 1e-5: the tangent vectors' step
control takes other steps)."""
DIGEST_BEFORE = ("analysis.lyapunov_rtol=1e-4",
                 "b550c80711fbb262be19b1d69fd3b86c6f992eb909a6dcb4d9ce0b13faa2fa62")
"""The default before that change, still bit for bit: nothing else moved."""


def dataset_digest(ds: xr.Dataset) -> str:
    """SHA-256 over every variable (sorted by name) but :data:`UNTIMED`: name, dims, dtype,
    bytes (strings as UTF-8)."""
    sha = hashlib.sha256()
    for name in sorted(map(str, ds.variables)):
        if name in UNTIMED:
            continue
        values = np.asarray(ds[name].values)
        sha.update(f"{name}{ds[name].dims}".encode())
        if values.dtype.kind in "OUS":
            sha.update("\0".join(map(str, values.reshape(-1))).encode())
        else:
            sha.update(values.dtype.str.encode())
            sha.update(np.ascontiguousarray(values).tobytes())
    return sha.hexdigest()


def test_default_case_is_bit_identical_to_the_recorded_digest() -> None:
    ds = hipstudy.simulate([f"solver.duration_s={DURATION_S}"])
    assert str(ds["status"].values) == "ok"
    assert dataset_digest(ds) == DIGEST


def test_the_former_default_is_bit_identical_to_its_digest() -> None:
    override, digest = DIGEST_BEFORE
    ds = hipstudy.simulate([f"solver.duration_s={DURATION_S}", override])
    assert dataset_digest(ds) == digest
