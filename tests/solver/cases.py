"""Shared helpers of the solver tests: run one case, scale the step tolerances, a
finite-difference monodromy (either model's stepper)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import xarray as xr

import hipstudy
from hipstudy.config import Case, build_case, compose
from hipstudy.solver.kernel import C_STARTED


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


def finite_difference_map(make_stepper: Callable, components: list[int], t_start_s: float,
                          t_end_s: float, perturbation: np.ndarray,
                          read: list[int] | None = None) -> np.ndarray:
    """The flow map's Jacobian from ``t_start_s`` to ``t_end_s`` [s] by finite differences:
    one run perturbed by ``perturbation[j]`` in state component ``components[j]`` per
    column, against an unperturbed run from the same state (``make_stepper()``: a fresh
    stepper of either model without output); rows: the state components ``read`` at the
    end (default: ``components``)."""
    read = components if read is None else read
    start = make_stepper()
    assert start.run_until(t_start_s, np.inf)

    def run(offset: np.ndarray) -> np.ndarray:
        stepper = make_stepper()
        stepper.state[:] = start.state
        stepper.counters[:] = start.counters
        stepper.state[components] += offset
        stepper.counters[C_STARTED] = 0  # the stored acceleration is stale
        assert stepper.run_until(t_end_s, np.inf)
        return stepper.state[read]

    reference = run(np.zeros(len(components)))
    unit = np.eye(len(components))
    return np.column_stack([(run(unit[j] * perturbation[j]) - reference) / perturbation[j]
                            for j in range(len(components))])
