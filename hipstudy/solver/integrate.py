"""The Python driver around the kernel: guards, counters, the sampled trajectory, the
stroboscopic section and the tangent-linear (Lyapunov, Floquet) results."""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np
from scipy import stats

from hipstudy.config.case import Case, CaseSettings
from hipstudy.physics.gait import whole_cycles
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
class Run:
    """What both models' integrations report: the samples, counters and outcome.

    Attributes
    ----------
    times_s : ndarray (n,)
        Uniform output times [s].
    samples : ndarray (n, n_channels)
        The kernel's output channels, NaN past a failure.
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


def run_fields(case: CaseSettings, stepper: KernelStepper, ok: bool
               ) -> dict[str, object]:
    """The :class:`Run` fields of a finished ``stepper`` of ``case`` (either model: both
    kernels use the counter indices of :mod:`hipstudy.solver.kernel`)."""
    c = stepper.counters
    return dict(
        times_s=np.arange(case.n_samples) / case.sample_rate_hz,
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


def run_guarded(advance: Callable[[int], int], counters: np.ndarray, state: np.ndarray,
                case: CaseSettings, deadline: float, failure_reasons: dict[int, str],
                key_prefix: str = "solver.") -> str:
    """Call ``advance(step_budget)`` (a kernel's ``advance`` on its arrays) until it is done
    or a guard stops it: a kernel failure (``failure_reasons``), ``case.max_steps`` step
    attempts, or the wall clock past ``deadline`` (numba cannot read a clock, so the
    kernel runs :data:`STEP_BUDGET` attempts a call). Returns '' or why it stopped (the
    guards named ``key_prefix`` + field)."""
    while True:
        status = advance(min(STEP_BUDGET, case.max_steps - int(counters[k.C_ACCEPTED]
                                                              + counters[k.C_REJECTED])))
        if status == k.STATUS_DONE:
            return ""
        t_now = state[k.S_TIME]
        if status != k.STATUS_BUDGET:
            return f"{failure_reasons[status]} at t = {t_now:.6g} s"
        if counters[k.C_ACCEPTED] + counters[k.C_REJECTED] >= case.max_steps:
            return f"{key_prefix}max_steps={case.max_steps} reached at t = {t_now:.6g} s"
        if time.perf_counter() > deadline:
            return (f"{key_prefix}wall_time_limit_s={case.wall_time_limit_s:g} "
                    f"reached at t = {t_now:.6g} s")


@dataclass
class TangentRun(Run):
    """A :class:`Run` of either model with the tangent-linear Lyapunov results
    (:func:`tangent_results`).

    Attributes
    ----------
    lyapunov_exponent_per_s : float
        Largest Lyapunov exponent λ₁ [1/s] from the tangent-linear equations (Benettin),
        averaged over the renormalisation intervals after the transient (NaN if not asked).
    lyapunov_ci_halfwidth_per_s : float
        Half-width of its 95 % confidence interval [1/s] by batch means (Student t); NaN
        with fewer than 2 batches.
    lyapunov_exponents_per_s : ndarray (n_exponents,)
        The leading exponents λ₁ ≥ λ₂ ≥ ... [1/s] (QR renormalisation).
    lyapunov_intervals : int
        Renormalisation intervals averaged into them.
    lyapunov_batches : int
        Batches behind the confidence interval.
    renormalisation_times_s : ndarray (n_renormalisations,)
        When the tangent vectors were renormalised [s].
    log_stretch : ndarray (n_renormalisations, n_exponents)
        Log of each vector's stretch over the interval ending then [-].
    """

    lyapunov_exponent_per_s: float = np.nan
    lyapunov_ci_halfwidth_per_s: float = np.nan
    lyapunov_exponents_per_s: np.ndarray = field(default_factory=lambda: np.empty(0))
    lyapunov_intervals: int = 0
    lyapunov_batches: int = 0
    renormalisation_times_s: np.ndarray = field(default_factory=lambda: np.empty(0))
    log_stretch: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))


@dataclass
class FloquetRun(TangentRun):
    """A :class:`TangentRun` of either model with the tangent maps of its last gait cycles
    (:class:`Monodromy`) and the Floquet multipliers they give.

    Attributes
    ----------
    monodromy : ndarray (n_cycles, N, N)
        Tangent map of the extended state (d positions, d velocities, δ̇⁻; N = 2d + 1)
        over each of the last gait cycles, oldest first (columns: images of the unit
        perturbations).
    monodromy_onsets : ndarray (n_cycles,) of int
        Contact onsets during each of those cycles.
    gait_period_s : float
        The gait period T [s] (NaN without one).
    """

    monodromy: np.ndarray = field(default_factory=lambda: np.empty((0, 5, 5)))
    monodromy_onsets: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=int))
    gait_period_s: float = np.nan

    def floquet_multiplier(self, period_cycles: int = 1) -> float:
        """|μ_max| of the stroboscopic map over the last ``period_cycles`` gait cycles.

        The monodromy matrix is the product of the last ``period_cycles`` per-cycle tangent
        maps. δ̇⁻ is a state of that map only if a contact episode starts in it; without an
        onset δ̇⁻ is a constant of the motion, its column gives the trivial multiplier 1, and
        the (positions, velocities) block is used. NaN if fewer cycles were kept.
        """
        if period_cycles < 1 or period_cycles > self.monodromy.shape[0]:
            return np.nan
        width = self.monodromy.shape[1]
        product = np.eye(width)
        for m in self.monodromy[-period_cycles:]:
            product = m @ product
        if not np.all(np.isfinite(product)):
            return np.nan
        if self.monodromy_onsets[-period_cycles:].sum() == 0:
            product = product[:width - 1, :width - 1]
        return float(np.max(np.abs(np.linalg.eigvals(product))))

    def floquet_exponent_per_s(self, period_cycles: int = 1) -> float:
        """λ₁ = ln|μ_max| / (p T) [1/s] of :meth:`floquet_multiplier`."""
        mu = self.floquet_multiplier(period_cycles)
        return float(np.log(mu) / (period_cycles * self.gait_period_s)) if mu > 0 else np.nan


@dataclass
class Integration(FloquetRun):
    """A sampled planar trajectory and how it was obtained: the :class:`FloquetRun` fields
    (``samples`` columns :data:`hipstudy.solver.kernel.CHANNELS`; ``monodromy`` of the
    extended state (x, y, vx, vy, δ̇⁻)), and

    Attributes
    ----------
    section_times_s : ndarray (n_section,)
        Times t = nT of the stroboscopic section [s], oldest first, NaN-padded at the end.
    section : ndarray (n_section, 4)
        The state (x [m], y [m], vx [m/s], vy [m/s]) at those times, NaN-padded.
    """

    section_times_s: np.ndarray = field(default_factory=lambda: np.empty(0))
    section: np.ndarray = field(default_factory=lambda: np.empty((0, 4)))


SHARED_PARAMETERS = (
    ("P_MASS", "head_mass_kg"),
    ("P_HEAD_RADIUS", "head_radius_m"),
    ("P_CLEARANCE", "clearance_m"),
    ("P_RESTITUTION", "restitution"),
    ("P_IMPACT_FLOOR", "impact_velocity_floor_m_s"),
    ("P_ONSET_TOL", "onset_tolerance_m"),
    ("P_FRICTION_LAW", "friction_law"),
    ("P_MU_STATIC", "friction_static"),
    ("P_MU_DYNAMIC", "friction_dynamic"),
    ("P_STRIBECK_V", "stribeck_velocity_m_s"),
    ("P_REGULARIZATION_V", "regularization_velocity_m_s"),
    ("P_GRAVITY", "gravity_m_s2"),
    ("P_RTOL", "rtol"),
    ("P_ATOL_POS", "atol_position_m"),
    ("P_ATOL_VEL", "atol_velocity_m_s"),
    ("P_MAX_STEP", "max_step_s"),
    ("P_MIN_STEP", "min_step_s"),
)
"""The entries both kernels' parameter vectors hold: (index name in the kernel module, the
case's attribute it is copied from)."""


def shared_parameters(kernel: ModuleType, case: CaseSettings) -> np.ndarray:
    """A parameter vector of ``kernel`` (either kernel module) with the entries both
    models share (:data:`SHARED_PARAMETERS` and the sample interval [s]) set from ``case``
    and the others 0."""
    p = np.zeros(kernel.N_PARAMS)
    for index, attribute in SHARED_PARAMETERS:
        p[getattr(kernel, index)] = getattr(case, attribute)
    p[kernel.P_SAMPLE_DT] = 1.0 / case.sample_rate_hz
    return p


def kernel_parameters(case: Case, tableau: Tableau = RKF45) -> np.ndarray:
    """The kernel's parameter vector for ``case`` integrated with ``tableau``."""
    p = shared_parameters(k, case)
    p[k.P_STIFFNESS] = case.stiffness
    p[k.P_ERROR_EXPONENT] = tableau.error_exponent
    return p


class KernelStepper(ABC):
    """What the planar and the spatial stepper share: the case, its load profile and
    tableau arrays, the counters, the output rows, the tangent arrays and the guarded
    ``run_until``; a subclass adds its kernel's arrays and calls its kernel (``_advance``).

    The tangent arrays: room for ``n_tangent`` vectors of ``tangent_width`` components
    (d positions, d velocities, δ̇⁻), none active yet (``n_active``), their stage
    derivatives, the renormalisation control (no renormalisation due) and an empty growth
    log.
    """

    failure_reasons: dict[int, str] = FAILURE_REASONS
    """Why a kernel status other than done or budget stopped the run."""
    key_prefix = "solver."
    """Prefix of the config keys the guard messages name."""

    def __init__(self, case: CaseSettings, n_samples: int, tableau: Tableau, n_tangent: int,
                 n_channels: int, tangent_width: int):
        self.case = case
        self.profile = case.gait.kernel_arrays()
        self.tableau = (tableau.a, tableau.b, tableau.b - tableau.b_embedded, tableau.c)
        self.counters = np.zeros(k.N_COUNTERS, dtype=np.int64)
        self.out = np.full((n_samples, n_channels), np.nan)
        self.tangent = np.zeros((n_tangent, tangent_width))
        self.n_active = 0
        self.tangent_stages = np.zeros((tableau.stages, n_tangent, tangent_width - 1))
        self.control = np.zeros(k.N_TANGENT_CONTROL)
        self.control[k.T_NEXT_RENORM] = np.inf
        self.growth = np.zeros((0, 1))
        self.error = ""
        self.wall_time_s = 0.0

    @abstractmethod
    def _advance(self, t_end_s: float, budget: int, tangent: np.ndarray) -> int:
        """One call of the kernel's ``advance`` to ``t_end_s`` [s] with at most ``budget``
        step attempts and the active ``tangent`` rows; returns its status."""

    def run_until(self, t_end_s: float, deadline: float) -> bool:
        """Advance to ``t_end_s`` [s]; False (with ``self.error``) if a guard stopped it."""
        start = time.perf_counter()
        tangent = self.tangent[:self.n_active]
        try:
            self.error = run_guarded(
                lambda budget: self._advance(t_end_s, budget, tangent), self.counters,
                self.state, self.case, deadline, self.failure_reasons, self.key_prefix)
        finally:
            self.wall_time_s += time.perf_counter() - start
        return not self.error


class Stepper(KernelStepper):
    """A resumable integration of one case: ``run_until(t)`` advances it.

    Parameters
    ----------
    case : Case
        The case.
    n_samples : int
        Rows of the uniform output grid to fill (0: no output, e.g. a perturbed copy).
    tableau : Tableau
        The embedded Runge-Kutta pair.
    n_tangent : int
        Room for this many tangent vectors (:attr:`tangent`); ``n_active`` of them, the
        leading rows, are integrated (0: the plain kernel).
    """

    def __init__(self, case: Case, n_samples: int, tableau: Tableau = RKF45,
                 n_tangent: int = 0):
        super().__init__(case, n_samples, tableau, n_tangent, k.N_CHANNELS, k.N_TANGENT)
        self.params = kernel_parameters(case, tableau)
        self.stages = np.zeros((tableau.stages, 4))
        self.state = k.new_state(*case.initial_state,
                                 first_step_s=min(k.FIRST_STEP_S, case.max_step_s))
        self.jacobian = np.zeros((tableau.stages, k.N_JACOBIAN))

    def _advance(self, t_end_s: float, budget: int, tangent: np.ndarray) -> int:
        return k.advance(t_end_s, budget, self.params, *self.profile, *self.tableau,
                         self.stages, self.state, self.counters, self.out, tangent,
                         self.tangent_stages, self.jacobian, self.control, self.growth)


@dataclass(frozen=True)
class LyapunovSettings:
    """Tangent-linear Lyapunov exponents and Floquet multipliers of a case.

    Attributes
    ----------
    interval_s : float
        Renormalisation interval [s] (at the first accepted step at or after each multiple).
    exponents : int
        How many exponents (1 ... 4) to follow (QR renormalisation for more than one).
    transient_fraction : float
        Leading fraction of the duration not averaged, when the gait has no period or
        fewer than 2 cycles are simulated; otherwise the first gait cycle is the transient.
    batches : int
        Batches of the confidence interval: equal time spans after the transient, or, for
        several gait cycles, groups of whole cycles (as many as give at least this many
        batches of equal length, each at least one cycle; batches of whole cycles are
        alike, because the local growth rate follows the gait phase).
    floquet_cycles : int
        Keep the tangent maps of the last this many gait cycles (0: none), enough for
        period-p multipliers up to p = ``floquet_cycles``.
    rtol : float, optional
        Relative local-error tolerance of the tangent vectors in the step-size control
        (default: the solver's ``rtol``).
    """

    interval_s: float
    exponents: int = 1
    transient_fraction: float = 0.1
    batches: int = 10
    floquet_cycles: int = 1
    rtol: float | None = None


LYAPUNOV_VELOCITY_SCALE_HZ = 1000.0
"""The tangent norm measures positions in units of the clearance c and velocities in
c x 2π x this frequency [Hz], so a 1 kHz vibration weighs its displacement and velocity
alike (the exponents do not depend on it; only finite-time fluctuations do)."""


def _cycle_stops(case: Case) -> tuple[float, np.ndarray]:
    """The gait period [s] and the whole-cycle times t = nT in (0, end].

    A profile that does not change in time (``constant``) has no period: NaN and none.
    """
    gait = case.gait
    steady = np.all(gait.values == gait.values[:, :1]) and gait.omega_sine_rad_s == 0.0
    if not gait.periodic or steady:
        return np.nan, np.empty(0)
    period = case.gait.period_s
    n = whole_cycles(case.duration_s, period)
    return period, period * np.arange(1, n + 1)


def _start_tangent(stepper: KernelStepper, case: CaseSettings,
                   settings: LyapunovSettings, rows: int, transient_s: float) -> None:
    """Start the Lyapunov vectors of ``stepper`` (either model): ``settings.exponents``
    unit vectors in the tangent norm, a growth log of ``rows`` rows, renormalisation every
    ``settings.interval_s`` and the δ̇⁻ memory forgotten at ``transient_s`` [s]."""
    n = settings.exponents
    d = stepper.tangent.shape[1] // 2
    scale_q = case.clearance_m
    scale_v = case.clearance_m * 2.0 * np.pi * LYAPUNOV_VELOCITY_SCALE_HZ
    scales = np.repeat([scale_q, scale_v], d)
    if n == 1:
        # A generic direction: all of (q, v), unit norm (the last velocity reversed).
        signs = np.ones(2 * d)
        signs[-1] = -1.0
        stepper.tangent[0, :2 * d] = signs * scales / np.sqrt(2 * d)
    else:
        stepper.tangent[:n, :2 * d] = np.diag(scales)[:n]
    stepper.n_active = n
    stepper.growth = np.full((rows, 1 + n), np.nan)
    stepper.control[:] = (settings.interval_s, settings.interval_s, 0.0, n, scale_q, scale_v,
                          transient_s, settings.rtol or case.rtol)


def lyapunov_statistics(times_s: np.ndarray, log_growth: np.ndarray, transient_s: float,
                        batch_edges_s: np.ndarray) -> tuple[np.ndarray, float, int, int]:
    """Exponents and the batch-means confidence half-width of λ₁ from the growth log.

    Parameters
    ----------
    times_s : ndarray (n,)
        Renormalisation times [s] (interval k runs from ``times_s[k-1]``, or 0, to
        ``times_s[k]``).
    log_growth : ndarray (n, n_exponents)
        Log stretch of each vector over each interval.
    transient_s : float
        Intervals ending at or before this time [s] are not averaged.
    batch_edges_s : ndarray (n_batches + 1,)
        Batch boundaries [s]; an interval belongs to the batch its end time falls in.

    Returns
    -------
    exponents_per_s : ndarray (n_exponents,)
        Σ log stretch / Σ interval length over the intervals after the transient [1/s].
    ci_halfwidth_per_s : float
        t_{0.975, b-1} · s_b / √b over the b batch means of λ₁ [1/s] (NaN if b < 2).
    intervals, batches : int
        Intervals and batches used.
    """
    starts = np.concatenate([[0.0], times_s[:-1]])
    lengths = times_s - starts
    used = (times_s > transient_s * (1.0 + 1e-12)) & np.all(np.isfinite(log_growth), axis=1)
    if not used.any():
        return np.full(log_growth.shape[1], np.nan), np.nan, 0, 0
    exponents = log_growth[used].sum(axis=0) / lengths[used].sum()
    batch = np.searchsorted(batch_edges_s, times_s[used] * (1.0 - 1e-12)) - 1
    means = []
    for b in range(batch_edges_s.size - 1):
        mine = batch == b
        if mine.any():
            means.append(log_growth[used][mine, 0].sum() / lengths[used][mine].sum())
    nb = len(means)
    half = np.nan
    if nb >= 2:
        half = float(stats.t.ppf(0.975, nb - 1) * np.std(means, ddof=1) / np.sqrt(nb))
    return exponents, half, int(used.sum()), nb


def _batch_edges(case: CaseSettings, settings: LyapunovSettings, cycle_times: np.ndarray
                 ) -> tuple[float, np.ndarray]:
    """Transient end [s] and batch boundaries [s] (see :class:`LyapunovSettings`)."""
    if cycle_times.size >= 3:
        remaining = cycle_times.size - 1
        per_batch = max(1, remaining // settings.batches)
        n_batches = remaining // per_batch
        first = cycle_times.size - n_batches * per_batch
        edges = np.concatenate([[0.0], cycle_times])[first::per_batch]
        return float(edges[0]), edges
    transient = settings.transient_fraction * case.duration_s
    return transient, np.linspace(transient, case.duration_s, settings.batches + 1)


def start_lyapunov(stepper: KernelStepper, case: CaseSettings,
                   lyapunov: LyapunovSettings | None, cycle_times_s: np.ndarray
                   ) -> tuple[float, np.ndarray]:
    """Start the Lyapunov vectors of ``stepper`` (either model; nothing if ``lyapunov`` is
    None) for a run of ``case`` whose whole gait cycles end at ``cycle_times_s`` [s].

    Returns
    -------
    transient_s : float
        End of the transient [s] (NaN without ``lyapunov``).
    edges_s : ndarray
        Batch boundaries [s] (see :class:`LyapunovSettings`), for :func:`tangent_results`.
    """
    if not lyapunov:
        return np.nan, np.empty(0)
    rows = int(np.ceil(case.duration_s / lyapunov.interval_s)) + 2
    transient, edges = _batch_edges(case, lyapunov, cycle_times_s)
    _start_tangent(stepper, case, lyapunov, rows, transient)
    return transient, edges


def tangent_results(stepper: KernelStepper, lyapunov: LyapunovSettings | None,
                    transient_s: float, edges_s: np.ndarray, ok: bool) -> dict[str, object]:
    """The :class:`TangentRun` fields of a finished ``stepper`` (either model) whose
    Lyapunov vectors were started by :func:`start_tangent` (none if ``lyapunov`` is None):
    :func:`lyapunov_statistics` of its growth log with the transient ``transient_s`` and
    the batch edges ``edges_s`` [s] of :func:`start_lyapunov`; NaN exponents if not ``ok``."""
    if not lyapunov:
        return {}
    rows = int(stepper.control[k.T_ROW])
    exponents, half, intervals, batches = lyapunov_statistics(
        stepper.growth[:rows, 0], stepper.growth[:rows, 1:], transient_s, edges_s)
    if not ok:
        exponents, half = np.full(lyapunov.exponents, np.nan), np.nan
    return dict(
        lyapunov_exponent_per_s=float(exponents[0]) if exponents.size else np.nan,
        lyapunov_ci_halfwidth_per_s=half,
        lyapunov_exponents_per_s=exponents,
        lyapunov_intervals=intervals,
        lyapunov_batches=batches,
        renormalisation_times_s=stepper.growth[:rows, 0].copy(),
        log_stretch=stepper.growth[:rows, 1:].copy(),
    )


def empty_section(n_cycles: int, n_state: int) -> tuple[np.ndarray, np.ndarray]:
    """A stroboscopic section's times [s] and states of ``n_cycles`` rows and ``n_state``
    components, all NaN until the driver fills them (both drivers)."""
    return np.full(n_cycles, np.nan), np.full((n_cycles, n_state), np.nan)


class Monodromy:
    """The tangent maps of the last gait cycles of a run of either model (Floquet).

    At the start of each of the last ``cycles`` whole gait cycles a block of unit tangent
    vectors, one per component of the extended state (d positions, d velocities, δ̇⁻),
    is set after the Lyapunov vectors and integrated with them on the reference's steps
    (onset saltation included, not renormalised); at the cycle's end their images are that
    cycle's tangent map. A driver calls :meth:`start_cycle` and :meth:`end_cycle` around
    each stretch of its cycle loop.

    Parameters
    ----------
    lyapunov : LyapunovSettings or None
        The run's settings (``floquet_cycles`` maps after ``exponents`` vectors); None:
        no maps.
    n_cycles : int
        Whole gait cycles the run simulates.
    width : int
        Components of a tangent vector (the kernel's ``N_TANGENT``).
    """

    def __init__(self, lyapunov: LyapunovSettings | None, n_cycles: int, width: int):
        self.cycles = min(lyapunov.floquet_cycles, n_cycles) if lyapunov else 0
        first = lyapunov.exponents if lyapunov else 0
        self.block = slice(first, first + (width if self.cycles else 0))
        self.maps = np.full((self.cycles, width, width), np.nan)
        self.onsets = np.zeros(self.cycles, dtype=int)
        self._impacts_before = 0

    @property
    def n_tangent(self) -> int:
        """Tangent vectors the stepper needs room for: the Lyapunov ones and this block."""
        return self.block.stop

    def start_cycle(self, stepper: KernelStepper, cycles_left: int) -> None:
        """Before the stretch that leaves ``cycles_left`` whole cycles to the last one's end
        (0: the stretch after it): start the block at the identity if it is a kept cycle."""
        if 0 < cycles_left <= self.cycles:
            stepper.tangent[self.block] = np.eye(self.maps.shape[1])
            stepper.n_active = self.block.stop
            self._impacts_before = int(stepper.counters[k.C_IMPACTS])

    def end_cycle(self, stepper: KernelStepper, cycles_left: int) -> None:
        """After that stretch: keep the block's images and the cycle's contact onsets."""
        if 0 < cycles_left <= self.cycles:
            slot = self.cycles - cycles_left
            self.maps[slot] = stepper.tangent[self.block].T
            self.onsets[slot] = int(stepper.counters[k.C_IMPACTS]) - self._impacts_before

    def fields(self, period_s: float) -> dict[str, object]:
        """The :class:`FloquetRun` fields, with the gait period ``period_s`` [s]."""
        return dict(monodromy=self.maps, monodromy_onsets=self.onsets, gait_period_s=period_s)


def integrate(case: Case, tableau: Tableau = RKF45,
              lyapunov: LyapunovSettings | None = None,
              section_cycles: int = 0) -> Integration:
    """Integrate ``case`` over its duration and sample it at ``case.sample_rate_hz``.

    Parameters
    ----------
    case : Case
        The case.
    tableau : Tableau
        The embedded Runge-Kutta pair.
    lyapunov : LyapunovSettings, optional
        Also integrate the tangent-linear equations on the same steps: Lyapunov exponents
        with a confidence interval and, with a periodic gait, the tangent maps of the last
        gait cycles (Floquet multipliers). The tangent vectors' error counts in the step
        control (``lyapunov.rtol``), so the trajectory takes other steps and differs
        within the solver's tolerance (default case, 5 cycles: 908,752 accepted steps with
        ``lyapunov.rtol`` = 1e-4, 890,033 without the tangent vectors).
    section_cycles : int
        Keep the stroboscopic section (x, y, vx, vy at t = nT) of the last this many gait
        cycles, NaN-padded to this length (no section without a gait period).

    Returns
    -------
    Integration
        Samples, counters, status and the optional section, exponents and tangent maps.
    """
    n_samples = case.n_samples
    period, cycle_times = _cycle_stops(case)
    monodromy = Monodromy(lyapunov, cycle_times.size, k.N_TANGENT)
    stepper = Stepper(case, n_samples, tableau, n_tangent=monodromy.n_tangent)
    transient, edges = start_lyapunov(stepper, case, lyapunov, cycle_times)
    deadline = time.perf_counter() + case.wall_time_limit_s
    section_times, section = empty_section(section_cycles, 4)
    ok = True
    for n, t_stop in enumerate(np.append(cycle_times, case.duration_s)):
        cycles_left = cycle_times.size - n  # cycles from here to the last whole cycle
        monodromy.start_cycle(stepper, cycles_left)
        if not stepper.run_until(float(t_stop), deadline):
            ok = False
            break
        monodromy.end_cycle(stepper, cycles_left)
        slot = n - max(0, cycle_times.size - section_cycles)
        if n < cycle_times.size and slot >= 0:
            section[slot] = stepper.state[[k.S_X, k.S_Y, k.S_VX, k.S_VY]]
            section_times[slot] = stepper.state[k.S_TIME]
    return Integration(
        **run_fields(case, stepper, ok),
        **tangent_results(stepper, lyapunov, transient, edges, ok),
        section_times_s=section_times,
        section=section,
        **monodromy.fields(period),
    )
