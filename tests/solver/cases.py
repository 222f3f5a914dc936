"""Shared helpers of the solver tests: run one case, scale the step tolerances."""

from __future__ import annotations

from collections.abc import Sequence

import xarray as xr

import hipstudy
from hipstudy.config import Case, build_case, compose


def run_case(overrides: Sequence[str]) -> tuple[xr.Dataset, Case]:
    """Simulate the default config plus ``overrides`` (no analysis); also return its Case."""
    cfg = compose(list(overrides))
    ds = hipstudy.simulate(cfg, analyse=False)
    assert ds["status"].item() == "ok", ds["error"].item()
    return ds, build_case(cfg)


def tightened(factor: float) -> list[str]:
    """Overrides dividing the default rtol and both atols by ``factor``."""
    solver = compose().solver
    return [
        f"solver.rtol={solver.rtol / factor!r}",
        f"solver.atol_position_m={solver.atol_position_m / factor!r}",
        f"solver.atol_velocity_m_s={solver.atol_velocity_m_s / factor!r}",
    ]
