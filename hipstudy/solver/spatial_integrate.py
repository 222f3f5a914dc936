"""The Python driver of the spatial kernel: parameters, guards, counters, samples and the
tangent-linear Lyapunov exponents and Floquet multipliers (with the planar driver's
settings, statistics and monodromy bookkeeping)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from hipstudy.config.spatial_case import SpatialCase
from hipstudy.physics.gait import whole_cycles
from hipstudy.solver import spatial_kernel as sk
from hipstudy.solver.integrate import (
    FloquetRun,
    KernelStepper,
    LyapunovSettings,
    Monodromy,
    empty_section,
    run_fields,
    shared_parameters,
    start_lyapunov,
    tangent_results,
)
from hipstudy.solver.tableaux import RKF45, Tableau

FAILURE_REASONS = {
    sk.STATUS_MIN_STEP: "step size fell below min_step_s",
    sk.STATUS_NONFINITE: "the solution became non-finite",
    sk.STATUS_DIVERGED: "diverged: penetration exceeded max_penetration_m",
}


@dataclass
class SpatialIntegration(FloquetRun):
    """A sampled spatial trajectory and how it was obtained: the
    :class:`~hipstudy.solver.integrate.FloquetRun` fields (``samples`` columns
    :data:`hipstudy.solver.spatial_kernel.CHANNELS`; the Lyapunov exponents and the
    monodromy of the extended state (e, ė, δ̇⁻), 7 x 7, if asked), and

    Attributes
    ----------
    section_times_s : ndarray (n_section,)
        Times t = nT of the stroboscopic section [s], oldest first, NaN-padded at the end.
    section : ndarray (n_section, 6)
        (e, ė) at those times, from the integrator's state (steps land on t = nT).
    """

    section_times_s: np.ndarray = field(default_factory=lambda: np.empty(0))
    section: np.ndarray = field(default_factory=lambda: np.empty((0, 6)))
    monodromy: np.ndarray = field(
        default_factory=lambda: np.empty((0, sk.N_TANGENT, sk.N_TANGENT)))

    def channel(self, name: str) -> np.ndarray:
        """One output channel by name."""
        return self.samples[:, sk.CHANNELS.index(name)]


def kernel_parameters(case: SpatialCase, tableau: Tableau = RKF45) -> np.ndarray:
    """The spatial kernel's parameter vector for ``case`` integrated with ``tableau``
    (its controller exponent)."""
    p = shared_parameters(sk, case)
    p[sk.P_ERROR_EXPONENT] = tableau.error_exponent
    pole = case.pole
    p[sk.P_STIFFNESS_CAP] = case.stiffness_cap
    p[sk.P_STIFFNESS_RIM] = case.stiffness_rim
    p[sk.P_CUP_RADIUS] = case.cup_radius_m
    p[sk.P_FILLET_RADIUS] = case.fillet_radius_m
    p[sk.P_COS_OPEN] = np.cos(case.half_opening_rad)
    p[sk.P_SIN_OPEN] = np.sin(case.half_opening_rad)
    p[sk.P_BLEND_START] = case.half_opening_rad - case.rim_transition_rad
    p[sk.P_BLEND_WIDTH] = case.rim_transition_rad
    p[sk.P_POLE_X:sk.P_POLE_Z + 1] = pole
    p[sk.P_MAX_PENETRATION] = case.max_penetration_m
    p[sk.P_PERIOD] = case.gait.period_s
    p[sk.P_SEPARATION] = case.separation_m
    p[sk.P_SEPARATION_STIFFNESS] = case.separation_stiffness_n_m
    p[sk.P_SEPARATION_ON] = case.separation_on_phase
    p[sk.P_SEPARATION_OFF] = case.separation_off_phase
    p[sk.P_SEPARATION_RAMP] = case.separation_ramp_phase
    p[sk.P_BREAKPOINT_PERIOD] = case.gait.period_s if case.gait.periodic else 0.0
    return p


def breakpoints(case: SpatialCase) -> np.ndarray:
    """Times [s] the steps land on: the load knots and the separation window's ramp ends
    (one period of them if the gait repeats)."""
    times = list(case.gait.knots_s)
    if case.separation_ramp_phase > 0.0:
        if not case.gait.periodic:
            raise ValueError("separation_m > 0 needs a periodic gait profile; got "
                             f"gait {case.gait.name!r} with periodic=False.")
        on, off, ramp = (case.separation_on_phase, case.separation_off_phase,
                         case.separation_ramp_phase)
        times += [case.gait.period_s * ph for ph in (on, on + ramp, off - ramp, off)]
    return np.unique(np.asarray(times, dtype=float))


class SpatialStepper(KernelStepper):
    """A resumable spatial integration: ``run_until(t)`` advances it.

    ``n_tangent``: room for this many tangent vectors (:attr:`tangent`, width
    :data:`hipstudy.solver.spatial_kernel.N_TANGENT`); the leading ``n_active`` are
    integrated (0: the plain kernel).
    """

    failure_reasons = FAILURE_REASONS
    key_prefix = ""
    """Guard messages without the planar "solver." prefix, as this driver always had: a
    SpatialCase need not come from a config (spatial_case())."""

    def __init__(self, case: SpatialCase, n_samples: int, tableau: Tableau = RKF45,
                 n_tangent: int = 0):
        super().__init__(case, n_samples, tableau, n_tangent, sk.N_CHANNELS, sk.N_TANGENT)
        self.params = kernel_parameters(case, tableau)
        self.rotations = np.ascontiguousarray(case.rotations_rad, dtype=float)
        self.breakpoints = breakpoints(case)
        self.stages = np.zeros((tableau.stages, 6))
        self.work = np.zeros((4, 6))
        self.state = sk.new_state(case.initial_position_m, case.initial_velocity_m_s,
                                  first_step_s=min(sk.FIRST_STEP_S, case.max_step_s))
        self.tangent_work = np.zeros(sk.N_TANGENT)

    def _advance(self, t_end_s: float, budget: int, tangent: np.ndarray) -> int:
        return sk.advance(t_end_s, budget, self.params, *self.profile, self.rotations,
                          self.breakpoints, *self.tableau, self.stages, self.work,
                          self.state, self.counters, self.out, tangent,
                          self.tangent_stages, self.tangent_work, self.control, self.growth)


def integrate_spatial(case: SpatialCase, tableau: Tableau = RKF45,
                      section_cycles: int = 0,
                      lyapunov: LyapunovSettings | None = None) -> SpatialIntegration:
    """Integrate ``case`` over its duration and sample it at ``case.sample_rate_hz``.

    Parameters
    ----------
    case : SpatialCase
        The case.
    tableau : Tableau
        The embedded Runge-Kutta pair.
    section_cycles : int
        Keep the stroboscopic section (e, ė at t = nT, n ≥ 1) of the last this many gait
        cycles, NaN-padded to this length (none for a non-periodic gait), as the planar
        :func:`hipstudy.solver.integrate.integrate` does.
    lyapunov : LyapunovSettings, optional
        Also integrate the tangent-linear equations: the Lyapunov exponents with their
        confidence interval, with the planar driver's transient, batches and statistics
        (:func:`~hipstudy.solver.integrate.start_lyapunov`,
        :func:`~hipstudy.solver.integrate.lyapunov_statistics`), and the tangent maps of
        the last ``floquet_cycles`` gait cycles
        (:class:`~hipstudy.solver.integrate.Monodromy`: 7 unit vectors of (e, ė, δ̇⁻)
        through each kept cycle, the contact onsets' saltation included) for the Floquet
        multipliers.

    Returns
    -------
    SpatialIntegration
        Samples, counters, status, the optional section, exponents and tangent maps.
    """
    period = case.gait.period_s
    n_cycles = whole_cycles(case.duration_s, period) if case.gait.periodic else 0
    cycle_times = period * np.arange(1, n_cycles + 1)
    monodromy = Monodromy(lyapunov, cycle_times.size, sk.N_TANGENT)
    stepper = SpatialStepper(case, case.n_samples, tableau, n_tangent=monodromy.n_tangent)
    transient, edges = start_lyapunov(stepper, case, lyapunov, cycle_times)
    deadline = time.perf_counter() + case.wall_time_limit_s
    section_times, section = empty_section(section_cycles, 6)
    ok = True
    for n, t_stop in enumerate(np.append(cycle_times, case.duration_s)):
        monodromy.start_cycle(stepper, cycle_times.size - n)
        if not stepper.run_until(float(t_stop), deadline):
            ok = False
            break
        monodromy.end_cycle(stepper, cycle_times.size - n)
        slot = n - max(0, cycle_times.size - section_cycles)
        if n < cycle_times.size and slot >= 0:
            section[slot] = stepper.state[sk.S_E:sk.S_V + 3]
            section_times[slot] = stepper.state[sk.S_TIME]
    return SpatialIntegration(
        **run_fields(case, stepper, ok),
        **tangent_results(stepper, lyapunov, transient, edges, ok),
        section_times_s=section_times,
        section=section,
        **monodromy.fields(period),
    )
