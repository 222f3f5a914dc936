"""The Python driver around the kernel: guards, counters and the sampled trajectory."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from hipstudy.config.case import Case
from hipstudy.solver import kernel as k
from hipstudy.solver.tableaux import RKF45, Tableau

STEP_BUDGET = 20_000
"""Step attempts per kernel call between guard checks (~10 ms of work; a call costs ~µs)."""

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
    lyapunov_exponent_per_s : float
        Largest Lyapunov exponent [1/s] by the two-trajectory method (NaN if not asked).
    lyapunov_intervals : int
        Renormalisation intervals averaged into it.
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
    lyapunov_exponent_per_s: float = np.nan
    lyapunov_intervals: int = 0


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
                spent = int(self.counters[k.C_ACCEPTED] + self.counters[k.C_REJECTED])
                budget = min(STEP_BUDGET, self.case.max_steps - spent)
                status = k.advance(t_end_s, budget, self.params, *self.profile,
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


@dataclass(frozen=True)
class LyapunovSettings:
    """Two-trajectory (Benettin) estimate of the largest Lyapunov exponent.

    Attributes
    ----------
    interval_s : float
        Renormalisation interval [s].
    perturbation_m : float
        Initial separation of the twin's head centre [m] (split equally over x and y).
    transient_fraction : float
        Leading fraction of the duration whose growth is not averaged (the twin's
        separation first aligns with the most expanding direction).
    """

    interval_s: float
    perturbation_m: float
    transient_fraction: float = 0.1


LYAPUNOV_VELOCITY_SCALE_HZ = 1000.0
"""Velocities enter the separation in units of clearance x 2π x this frequency [Hz], so a
1 kHz vibration weighs its displacement and velocity alike (λ does not depend on it)."""


def _separation(ref: np.ndarray, twin: np.ndarray, clearance_m: float) -> float:
    v_scale = clearance_m * 2.0 * np.pi * LYAPUNOV_VELOCITY_SCALE_HZ
    dq = (twin[[k.S_X, k.S_Y]] - ref[[k.S_X, k.S_Y]]) / clearance_m
    dv = (twin[[k.S_VX, k.S_VY]] - ref[[k.S_VX, k.S_VY]]) / v_scale
    return float(np.sqrt(np.sum(dq * dq) + np.sum(dv * dv)))


def _lyapunov_run(stepper: Stepper, case: Case, settings: LyapunovSettings,
                  tableau: Tableau, deadline: float) -> tuple[bool, float, int]:
    """Advance ``stepper`` to the end in lockstep with a perturbed twin; return λ [1/s]."""
    twin = Stepper(case, 0, tableau)
    offset = settings.perturbation_m / np.sqrt(2.0)
    twin.state[k.S_X] += offset
    twin.state[k.S_Y] -= offset if twin.state[k.S_Y] > 0 else -offset
    d0 = _separation(stepper.state, twin.state, case.clearance_m)
    transient_end = settings.transient_fraction * case.duration_s
    growth, counted, twin_ok, t, interval = 0.0, 0, True, 0.0, 0
    while t < case.duration_s:
        interval += 1
        t = min(interval * settings.interval_s, case.duration_s)
        if not stepper.run_until(t, deadline):
            return False, np.nan, 0
        twin_ok = twin_ok and twin.run_until(t, deadline)
        if not twin_ok:
            continue
        d = _separation(stepper.state, twin.state, case.clearance_m)
        full = interval * settings.interval_s <= case.duration_s * (1.0 + 1e-12)
        if d > 0.0 and t > transient_end and full:
            growth += np.log(d / d0)
            counted += 1
        scale = d0 / d if d > 0.0 else 1.0
        for i in (k.S_X, k.S_Y, k.S_VX, k.S_VY):
            twin.state[i] = stepper.state[i] + (twin.state[i] - stepper.state[i]) * scale
        if d == 0.0:
            twin.state[k.S_X] += offset
        twin.counters[k.C_STARTED] = 0  # the stored first stage is stale after the shift
    wall = twin.wall_time_s
    stepper.wall_time_s += wall
    exponent = growth / (counted * settings.interval_s) if twin_ok and counted else np.nan
    return True, exponent, counted


def integrate(case: Case, tableau: Tableau = RKF45,
              lyapunov: LyapunovSettings | None = None) -> Integration:
    """Integrate ``case`` over its duration and sample it at ``case.sample_rate_hz``.

    With ``lyapunov`` settings a perturbed twin runs in lockstep (no output) and the
    largest Lyapunov exponent [1/s] is estimated by the two-trajectory method,
    renormalising the twin's separation every ``interval_s``; this costs about one more
    simulation without output.
    """
    n_samples = case.n_samples
    stepper = Stepper(case, n_samples, tableau)
    deadline = time.perf_counter() + case.wall_time_limit_s
    exponent, intervals = np.nan, 0
    if lyapunov is None:
        ok = stepper.run_until(case.duration_s, deadline)
    else:
        ok, exponent, intervals = _lyapunov_run(stepper, case, lyapunov, tableau, deadline)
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
        lyapunov_exponent_per_s=exponent,
        lyapunov_intervals=intervals,
    )
