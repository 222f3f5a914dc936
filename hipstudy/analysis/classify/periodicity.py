"""Periodicity: of a data series against its own noise floor, of a model's stroboscopic
section against the solver's precision.

Data series
-----------
A candidate period p (integer lag) is judged by the *residual after the period*: the
series minus its mean profile over p (the average of every p-th sample at each phase).
Its size alone cannot separate measurement noise from small-amplitude chaos (a 2 %
chaotic component leaves the same 2 % residual as 2 % noise), so its *structure* decides:
:func:`residual_predictability` predicts each residual sample from the successor of its
nearest neighbour in a delay embedding. White noise cannot be predicted that way (ratio 1),
chaos and any smooth deviation (a slow drift, a second frequency) can (ratio near 0).

Model sections
--------------
:func:`section_period` compares section points p cycles apart component by component
with an absolute tolerance derived from the solver's rtol/atol (:func:`section_tolerance`);
:func:`section_contraction` measures how fast a not yet periodic section converges.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft
from scipy import interpolate
from scipy.spatial import cKDTree

MAX_PERIOD = 32
"""Longest period searched, in section points / map iterates: longer "periods" of a finite
record are indistinguishable from quasi-periodicity."""
MIN_STROBE_POINTS = 16
"""Section points needed before a forced series is judged on its stroboscopic section
(two periods of every length up to 8 and room for the residual's noise test)."""
SMOOTH_E1 = 0.25
"""A series whose lag-1 mismatch e(1) is below 0.25 is smooth (oversampled): its integer
lags start after it has decorrelated and go up to a quarter of the record."""
DECORRELATED_E = 0.5
"""Mismatch above which a smooth series has moved away from itself (half way to the value
1 of uncorrelated samples)."""
MAX_SMOOTH_CANDIDATES = 8
"""Recurrence minima of a smooth series tested for a period before giving up: a period that
is a whole number of samples shows at its first minimum; later ones are near-returns."""
RESOLVED_RESIDUAL = 1e-4
"""Residual (rms over the series' std) below which a period is accepted without a noise
test: clean periodic suite series leave <= 1e-5 (RK4 error, cubic-spline sections), and
below 1e-4 a data series cannot say whether a deviation is dynamics or resolution."""
NOISY_RESIDUAL_MAX = 0.1
"""Largest noise-like residual (rms over std) still called periodic: at 10 % noise the
period is still evident; beyond it the data are too noisy to call."""
NOISE_LIKE_PREDICTABILITY = 0.7
"""A residual is noise when nearest-neighbour prediction leaves at least 0.7 of the error of
predicting an independent sample: white noise gives 1 +- 0.05 at a few hundred points, a
chaotic map below 0.1, a smooth residual below 0.05."""
EMBEDDING_DIMENSIONS = (1, 2, 3)
"""Delay embeddings tried for the prediction (the best counts): 1 for a 1-D map, 2 for
Hénon, 3 for the section of a forced oscillator observed through one coordinate."""
MAX_PREDICTION_POINTS = 4096
"""The prediction uses at most the last 4096 residual samples (the ratio is settled by then
and the k-d tree query stays below ~20 ms)."""
SECTION_WINDOW = 4
"""Section points (at least 2p) over which a period p must hold: the last four gait cycles
compare three pairs for period 1."""
MAX_SECTION_PERIOD = 8
"""Longest section period searched [gait cycles]."""
CONTRACTION_RATIOS = 3
"""Successive-difference ratios (at most) whose geometric mean is the contraction rate."""


@dataclass(frozen=True)
class SeriesPeriod:
    """Result of :func:`find_series_period`.

    ``period`` is in samples (NaN if none), ``residual`` the rms residual after the best
    candidate over the series' std, ``predictability`` the residual's nearest-neighbour
    prediction ratio (NaN if not needed), ``noise_like`` whether that ratio is above
    :data:`NOISE_LIKE_PREDICTABILITY`.
    """

    period: int
    residual: float
    predictability: float
    noise_like: bool


def recurrence_mismatch(x: np.ndarray, max_lag: int, scale: float) -> np.ndarray:
    """e(L) = rms(x[j+L] - x[j]) / (sqrt(2) scale) for L = 0..max_lag (FFT sums)."""
    x = np.asarray(x, dtype=float)
    x = x - x.mean()
    n = x.size
    max_lag = min(max_lag, n - 1)
    size = scipy.fft.next_fast_len(n + max_lag + 1, real=True)
    spectrum = scipy.fft.rfft(x, n=size)
    autocorrelation = scipy.fft.irfft(np.abs(spectrum) ** 2, n=size)[: max_lag + 1]
    lags = np.arange(max_lag + 1)
    cumulative = np.concatenate(([0.0], np.cumsum(x * x)))
    total = cumulative[n - lags] + (cumulative[-1] - cumulative[lags]) - 2.0 * autocorrelation
    mean_square = np.maximum(total, 0.0) / (n - lags)
    return np.sqrt(mean_square / 2.0) / scale


def period_residual(x: np.ndarray, period: int) -> np.ndarray:
    """The series minus its mean profile over ``period`` samples (whole periods only)."""
    n_periods = x.size // period
    block = np.asarray(x[-n_periods * period :], dtype=float).reshape(n_periods, period)
    return (block - block.mean(axis=0)).ravel()


def residual_predictability(residual: np.ndarray) -> float:
    r"""Nearest-neighbour prediction error of a residual over that of pure chance.

    For each delay vector :math:`(r_j, r_{j-1}, \ldots)` the nearest other vector
    :math:`k` is found and :math:`r_{j+1}` is predicted by :math:`r_{k+1}`. The ratio is
    :math:`\mathrm{rms}(r_{j+1} - r_{k+1}) / (\sqrt2\,\mathrm{rms}(r))`: 1 for independent
    samples (the error of two independent draws), near 0 for a deterministic residual.
    The smallest ratio over :data:`EMBEDDING_DIMENSIONS` is returned.
    """
    r = np.asarray(residual, dtype=float)[-MAX_PREDICTION_POINTS:]
    scale = float(np.sqrt(np.mean(r * r)))
    if r.size < 16 or scale == 0.0:
        return float("nan")
    best = float("inf")
    for m in EMBEDDING_DIMENSIONS:
        vectors = np.column_stack([r[m - 1 - i : r.size - 1 - i] for i in range(m)])
        successors = r[m:]
        _, neighbours = cKDTree(vectors).query(vectors, k=2)
        error = successors - successors[neighbours[:, 1]]
        best = min(best, float(np.sqrt(np.mean(error * error)) / (np.sqrt(2.0) * scale)))
    return best


def _judge(x: np.ndarray, period: int, scale: float) -> SeriesPeriod:
    residual = period_residual(x, period)
    size = float(np.sqrt(np.mean(residual * residual)) / scale)
    if size <= RESOLVED_RESIDUAL:
        return SeriesPeriod(period, size, float("nan"), True)
    if size > NOISY_RESIDUAL_MAX:
        return SeriesPeriod(0, size, float("nan"), False)
    predictability = residual_predictability(residual)
    noise_like = bool(predictability >= NOISE_LIKE_PREDICTABILITY)
    return SeriesPeriod(period if noise_like else 0, size, predictability, noise_like)


def find_series_period(x: np.ndarray, scale: float, smooth: bool) -> SeriesPeriod:
    """Smallest integer period whose residual is resolved or noise-like.

    Parameters
    ----------
    x : numpy.ndarray
        Series or stroboscopic section.
    scale : float
        Standard deviation of the full series (the section's own spread may be tiny).
    smooth : bool
        Oversampled series: candidates are the recurrence minima after decorrelation, up
        to a quarter of the record; otherwise every lag up to :data:`MAX_PERIOD`.

    Returns
    -------
    SeriesPeriod
        ``period`` 0 when none passed; the evidence is that of the candidate with the
        smallest residual.
    """
    if smooth:
        e = recurrence_mismatch(x, x.size // 4 + 1, scale)
        above = np.flatnonzero(e >= DECORRELATED_E)
        start = int(above[0]) if above.size else e.size
        interior = np.arange(max(start, 1), e.size - 1)
        minima = interior[(e[interior] <= e[interior - 1]) & (e[interior] <= e[interior + 1])]
        candidates = minima[e[minima] <= NOISY_RESIDUAL_MAX][:MAX_SMOOTH_CANDIDATES]
    else:
        candidates = np.arange(1, min(MAX_PERIOD, x.size // 3) + 1)
    best = SeriesPeriod(0, float("nan"), float("nan"), False)
    for lag in candidates:
        judged = _judge(x, int(lag), scale)
        if judged.period:
            return judged
        if not judged.residual >= best.residual:
            best = judged
    return best


def stroboscopic_section(x: np.ndarray, dt: float, forcing_period: float) -> np.ndarray:
    """The series once per forcing period from its first sample.

    Exact samples when the period is an integer number of samples, otherwise a cubic
    spline of the series evaluated at k * forcing_period.
    """
    per = forcing_period / dt
    n_points = int(np.floor((x.size - 1) / per + 1e-9)) + 1
    if abs(per - round(per)) < 1e-6 * per:
        return x[:: int(round(per))][:n_points]
    spline = interpolate.CubicSpline(np.arange(x.size) * dt, x)
    return spline(np.arange(n_points) * forcing_period)


# ---------------------------------------------------------------------------------------
# Model sections


def section_tolerance(
    section: np.ndarray,
    rtol: float,
    atol_position_m: float,
    atol_velocity_m_s: float,
    factor: float = 1.0,
) -> np.ndarray:
    r"""Per-component absolute tolerance of a stroboscopic section [state units].

    .. math::

        \mathrm{tol}_i = f\,(\mathrm{atol}_i + \mathrm{rtol}\,\max_n |s_{n,i}|)

    The state is (x, y, vx, vy, ...): the first half positions [m], the second half
    velocities [m/s] (an odd extra component, e.g. a stored pre-impact rate, counts as a
    velocity). ``factor`` = 1: on a contracting orbit integrated without tangent vectors
    the numerical stroboscopic map is itself a contraction, and its points repeat to
    round-off (default case: 2.2e-17 m, 2.9e-13 m/s) against 5e-11 m and ~1e-8 m/s at the
    default tolerances. With the tangent vectors in the step control each cycle takes
    other steps, and a settled section scatters by up to ~10 of these tolerances; the
    model rules read that scatter as noise only on a stable orbit
    (:data:`~hipstudy.analysis.classify.rules.SECTION_NOISE_TOLERANCES`).

    Parameters
    ----------
    section : numpy.ndarray
        Shape (n_points, n_state).
    rtol : float
        Solver relative tolerance [-].
    atol_position_m, atol_velocity_m_s : float
        Solver absolute tolerances of positions [m] and velocities [m/s].
    factor : float
        Multiple of the local tolerance allowed between section points.

    Returns
    -------
    numpy.ndarray
        Shape (n_state,).
    """
    s = np.atleast_2d(np.asarray(section, dtype=float))
    if s.size == 0:
        raise ValueError("section is empty; a tolerance needs at least one section point.")
    if not (rtol >= 0 and atol_position_m > 0 and atol_velocity_m_s > 0 and factor > 0):
        raise ValueError(
            f"rtol must be >= 0 and atol_position_m, atol_velocity_m_s, factor > 0; got "
            f"{rtol}, {atol_position_m}, {atol_velocity_m_s}, {factor}."
        )
    n_state = s.shape[1]
    n_position = n_state // 2
    atol = np.where(np.arange(n_state) < n_position, atol_position_m, atol_velocity_m_s)
    return factor * (atol + rtol * np.max(np.abs(s), axis=0))


def section_period(
    section: np.ndarray, tolerance: np.ndarray, max_period: int = MAX_SECTION_PERIOD
) -> int:
    """Smallest p <= max_period with |s_{n+p} - s_n| <= tolerance for every component and
    every pair in the last max(2p, :data:`SECTION_WINDOW`) points; 0 if none.

    Needs at least 2p points for a period p (every phase compared once).
    """
    s = np.atleast_2d(np.asarray(section, dtype=float))
    tol = np.asarray(tolerance, dtype=float)
    n = s.shape[0]
    for p in range(1, max_period + 1):
        if n < 2 * p:
            break
        window = s[-min(n, max(2 * p, SECTION_WINDOW)) :]
        if np.all(np.abs(window[p:] - window[:-p]) <= tol):
            return p
    return 0


def section_scatter(section: np.ndarray, tolerance: np.ndarray) -> float:
    """Largest |s_{n+1,i} - s_{n,i}| / tol_i over every component and every pair of the last
    :data:`SECTION_WINDOW` points [tolerances]: how far the section is from repeating with
    period 1; NaN with fewer than 2 points."""
    s = np.atleast_2d(np.asarray(section, dtype=float))
    if s.shape[0] < 2:
        return float("nan")
    window = s[-SECTION_WINDOW:]
    return float(np.max(np.abs(np.diff(window, axis=0)) / np.asarray(tolerance, float)))


def section_contraction(section: np.ndarray, tolerance: np.ndarray) -> tuple[float, float]:
    """(contraction per cycle, last successive difference in tolerance units).

    Differences d_n = max_i |s_{n+1,i} - s_{n,i}| / tol_i; the contraction is the geometric
    mean of the last :data:`CONTRACTION_RATIOS` ratios d_{n+1} / d_n, NaN with fewer than
    three points or if any of those ratios is not below 1 (no geometric convergence).
    """
    s = np.atleast_2d(np.asarray(section, dtype=float))
    if s.shape[0] < 3:
        return float("nan"), float("nan")
    d = np.max(np.abs(np.diff(s, axis=0)) / np.asarray(tolerance, dtype=float), axis=1)
    last = float(d[-1])
    if np.any(d[-CONTRACTION_RATIOS - 1 :] == 0.0):
        return float("nan"), last
    ratios = d[1:][-CONTRACTION_RATIOS:] / d[:-1][-CONTRACTION_RATIOS:]
    if not np.all(ratios < 1.0):
        return float("nan"), last
    return float(np.exp(np.mean(np.log(ratios)))), last
