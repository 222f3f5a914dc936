"""The Python driver around the kernel: guards, counters and the sampled trajectory."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from hipstudy.config.case import Case
from hipstudy.solver import kernel as k
from hipstudy.solver.tableaux import RKF45, Tableau

STEP_BUDGET = 200_000
"""Step attempts per kernel call between wall-clock checks (~0.1 s of work)."""

FAILURE_REASONS = {
    k.STATUS_MIN_STEP: "step size fell below solver.min_step_s",
    k.STATUS_NONFINITE: "the solution became non-finite",
    k.STATUS_DIVERGED: "diverged: penetration exceeded the radial clearance",
}


@dataclass
class Integration:
    """A sampled trajectory and how it was obtained.

    Attributes
    ----------
    times_s : ndarray (n,)
        Uniform output times [s].
    samples : ndarray (n, len(kernel.CHANNELS))
        Output channels (see :data:`hipstudy.solver.kernel.CHANNELS`), NaN past a failure.
    accepted_steps, rejected_steps, rhs_evaluations, n_impacts : int
        Counters.
    wall_time_s : float
        Wall-clock time of the integration [s].
    status : str
        ``ok`` or ``failed``.
    error : str
        Why it failed ('' when ok).
    state : ndarray
        Final integrator state (resumable).
    """

    times_s: np.ndarray
    samples: np.ndarray
    accepted_steps: int
    rejected_steps: int
    rhs_evaluations: int
    n_impacts: int
    wall_time_s: float
    status: str
    error: str
    state: np.ndarray


def kernel_parameters(case: Case) -> np.ndarray:
    """The kernel's parameter vector for ``case``."""
    p = np.zeros(k.N_PARAMS)
    p[k.P_STIFFNESS] = case.stiffness
    p[k.P_MASS] = case.head_mass_kg
    p[k.P_HEAD_RADIUS] = case.head_radius_m
    p[k.P_CLEARANCE] = case.clearance_m
    p[k.P_RESTITUTION] = case.restitution
    p[k.P_IMPACT_FLOOR] = case.impact_velocity_floor_m_s
    p[k.P_ONSET_TOL] = case.onset_tolerance_m
    p[k.P_FRICTION_LAW] = case.friction_law
    p[k.P_MU_STATIC] = case.friction_static
    p[k.P_MU_DYNAMIC] = case.friction_dynamic
    p[k.P_STRIBECK_V] = case.stribeck_velocity_m_s
    p[k.P_REGULARIZATION_V] = case.regularization_velocity_m_s
    p[k.P_GRAVITY] = case.gravity_m_s2
    p[k.P_RTOL] = case.rtol
    p[k.P_ATOL_POS] = case.atol_position_m
    p[k.P_ATOL_VEL] = case.atol_velocity_m_s
    p[k.P_MAX_STEP] = case.max_step_s
    p[k.P_MIN_STEP] = case.min_step_s
    p[k.P_SAMPLE_DT] = 1.0 / case.sample_rate_hz
    return p


class Stepper:
    """A resumable integration of one case: ``run_until(t)`` advances it.

    Parameters
    ----------
    case : Case
        The case.
    n_samples : int
        Rows of the uniform output grid to fill (0: no output, e.g. a Lyapunov twin).
    tableau : Tableau
        The embedded Runge-Kutta pair.
    """

    def __init__(self, case: Case, n_samples: int, tableau: Tableau = RKF45):
        self.case = case
        self.params = kernel_parameters(case)
        self.profile = case.gait.kernel_arrays()
        self.tableau = (tableau.a, tableau.b, tableau.b - tableau.b_embedded, tableau.c)
        self.stages = np.zeros((tableau.stages, 4))
        self.state = k.new_state(*case.initial_state, first_step_s=min(1e-7, case.max_step_s))
        self.counters = np.zeros(k.N_COUNTERS, dtype=np.int64)
        self.out = np.full((n_samples, k.N_CHANNELS), np.nan)
        self.error = ""
        self.wall_time_s = 0.0

    def run_until(self, t_end_s: float, deadline: float) -> bool:
        """Advance to ``t_end_s`` [s]; False (with ``self.error``) if a guard stopped it."""
        start = time.perf_counter()
        try:
            while True:
                status = k.advance(t_end_s, STEP_BUDGET, self.params, *self.profile,
                                   *self.tableau, self.stages, self.state, self.counters,
                                   self.out)
                if status == k.STATUS_DONE:
                    return True
                if status != k.STATUS_BUDGET:
                    self.error = f"{FAILURE_REASONS[status]} at t = {self.state[k.S_TIME]:.6g} s"
                    return False
                steps = self.counters[k.C_ACCEPTED] + self.counters[k.C_REJECTED]
                if steps >= self.case.max_steps:
                    self.error = (f"solver.max_steps={self.case.max_steps} reached at "
                                  f"t = {self.state[k.S_TIME]:.6g} s")
                    return False
                if time.perf_counter() > deadline:
                    self.error = (f"solver.wall_time_limit_s={self.case.wall_time_limit_s:g} "
                                  f"reached at t = {self.state[k.S_TIME]:.6g} s")
                    return False
        finally:
            self.wall_time_s += time.perf_counter() - start


def integrate(case: Case, tableau: Tableau = RKF45) -> Integration:
    """Integrate ``case`` over its duration and sample it at ``case.sample_rate_hz``."""
    n_samples = int(np.floor(case.duration_s * case.sample_rate_hz + 1e-9)) + 1
    stepper = Stepper(case, n_samples, tableau)
    ok = stepper.run_until(case.duration_s, time.perf_counter() + case.wall_time_limit_s)
    c = stepper.counters
    return Integration(
        times_s=np.arange(n_samples) / case.sample_rate_hz,
        samples=stepper.out,
        accepted_steps=int(c[k.C_ACCEPTED]),
        rejected_steps=int(c[k.C_REJECTED]),
        rhs_evaluations=int(c[k.C_RHS]),
        n_impacts=int(c[k.C_IMPACTS]),
        wall_time_s=stepper.wall_time_s,
        status="ok" if ok else "failed",
        error=stepper.error,
        state=stepper.state.copy(),
    )
