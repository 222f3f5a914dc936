"""Response classification: periodic, quasi-periodic, chaotic, or unresolved, with evidence.

Evidence
--------
- **Periodicity** (tested first). With ``forcing_period`` and at least 16 forcing periods
  the series is sampled once per period (stroboscopic section); otherwise the series
  itself is used at integer lags. The normalised recurrence mismatch
  ``e(L) = rms(x[j+L] - x[j]) / (sqrt(2) std(x))`` is 0 for an exact period L and 1 for
  uncorrelated samples (``std`` is always that of the full series, so a constant section
  is not inflated by its own tiny spread). A period p is accepted when
  ``max(e(p), e(2p), e(3p)) < 0.03``: 0.03 is three times the mismatch that 1 % additive
  noise causes (0.01), and demanding it at three multiples rejects the near-recurrences
  of a quasi-periodic orbit, whose mismatch grows like k e(p) with the multiple k. Periods
  up to 32 section points / map iterates are searched (longer "periods" of a finite
  record are indistinguishable from quasi-periodicity). For a smooth (oversampled) series
  (``e(1) < 0.25``) lags start after the series has decorrelated (``e > 0.5``), go up to a
  quarter of the record, and the minimum between integer lags is refined by a parabola
  through ``e^2`` (exact for a smooth signal, whose ``e^2`` is quadratic near a return).
  Periodicity comes first because the 0-1 test misbehaves on constant or periodic
  stroboscopic series (its translation variables degenerate).
- **0-1 test for chaos** (Gottwald & Melbourne 2004, modified mean-square displacement of
  2009), see :func:`zero_one_test`, applied after the oversampling guard: while
  ``(max - min) / mean|dx| > 10`` every second sample is dropped, because oversampled
  chaos looks locally smooth and the test then calls it regular. ``K >= 0.8`` indicates
  chaos, ``K <= 0.2`` regular motion; in between the test is inconclusive. These are the
  usual margins around the ideal values 1 and 0: at N of a few thousand samples regular
  series give K below ~0.1 and chaotic ones above ~0.9. At least 1000 samples are needed
  after the guard.
- **Spectral lines** (Hann periodogram of the series): ``line_fraction``, the fraction of
  the (mean-removed) power within +-3 bins (the Hann main lobe plus leakage) of the 32
  strongest peaks. Quasi-periodic motion is a few incommensurate lines and their
  combinations, so regular-but-not-periodic motion must have ``line_fraction >= 0.9``
  to be called quasi-periodic. Conversely a chaotic verdict from the 0-1 test is refused
  when ``line_fraction >= 0.995``: a spectrum with 99.5 % of its power in 32 lines is
  not broadband, and a small amount of noise on a quasi-periodic series is known to raise
  K. Spectral entropy and line count are reported as evidence.
- **Largest Lyapunov exponent**, when given (e.g. from :func:`largest_lyapunov` on the
  model): ``lambda > threshold`` supports chaos, ``lambda <= threshold`` regular motion.
  The default threshold is ``0.02 / T_ref`` with ``T_ref`` the forcing period, or else
  the sampling interval after the oversampling guard: a finite-time estimate of a zero or
  negative exponent fluctuates by O(1 / record length), while chaos that matters
  separates twins by more than 2 % per reference time.

Decision rules (in order)
-------------------------
1. Non-finite or fewer than 256 samples: ``unresolved``.
2. Constant series: ``periodic`` (an equilibrium / fixed point).
3. Period found: ``periodic``, unless the Lyapunov exponent says chaos (``unresolved``).
4. Fewer than 1000 samples after the guard, or 0.2 < K < 0.8: ``unresolved``.
5. K >= 0.8: ``chaotic`` if the spectrum is not a pure line spectrum and the Lyapunov
   exponent (if given) is positive; otherwise ``unresolved``.
6. K <= 0.2: ``quasi-periodic`` if ``line_fraction >= 0.9`` and the Lyapunov exponent
   (if given) is not positive; otherwise ``unresolved``.

Limitations: the 0-1 test, like any data-only test, cannot tell measurement noise on an
equilibrium from chaos; a Lyapunov exponent from the model resolves that case. Without
``forcing_period`` a smooth quasi-periodic series whose second frequency carries only a few
per cent of the amplitude can recur within the 3 % tolerance after some cycles and is then
called periodic (forced van der Pol at w = sqrt 2 without its forcing period: a period of
12 forcing periods at mismatch 0.007); give the forcing period for forced systems, so that
the stroboscopic section decides.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
import scipy.fft
from numba import njit
from scipy import interpolate, signal

LABELS = ("periodic", "quasi-periodic", "chaotic", "unresolved")

MIN_SAMPLES = 256
MIN_ZERO_ONE_SAMPLES = 1000
MAX_ZERO_ONE_SAMPLES = 20_000
"""The 0-1 test uses at most the last 20 000 samples after the guard: K has converged by
then (Gottwald & Melbourne use N of 1e3 to 1e4) and it keeps 100 FFTs cheap."""
OVERSAMPLING_RATIO = 10.0
K_CHAOS = 0.8
K_REGULAR = 0.2
PERIOD_TOL = 0.03
MAX_PERIOD = 32
MIN_STROBE_POINTS = 16
SMOOTH_E1 = 0.25
DECORRELATED_E = 0.5
N_LINES = 32
LINE_HALF_WIDTH_BINS = 3
QUASI_PERIODIC_LINE_FRACTION = 0.9
PURE_LINE_FRACTION = 0.995
LYAPUNOV_RELATIVE_THRESHOLD = 0.02
CONSTANT_RTOL = 1e-12


@dataclass(frozen=True)
class Classification:
    """Response class of a scalar series and the evidence behind it.

    Attributes
    ----------
    label : str
        ``"periodic"``, ``"quasi-periodic"``, ``"chaotic"`` or ``"unresolved"``.
    reason : str
        One sentence saying which rule decided.
    n_samples : int
        Length of the classified series.
    dt : float
        Sampling interval [time unit of the series; 1 for maps].
    k_01 : float
        0-1 test K (NaN if not computed).
    n_halvings : int
        Halvings of the sampling done by the oversampling guard before the 0-1 test.
    n_samples_01 : int
        Samples the 0-1 test used.
    line_fraction : float
        Fraction of the power in the 32 strongest spectral lines.
    spectral_entropy : float
        Normalised Shannon entropy of the periodogram (0: one line, 1: white noise).
    n_lines : int
        Spectral peaks above 1e-4 of the total power (-40 dB).
    period : float
        Period found [time unit] (NaN if none).
    period_points : int
        Period in section points (stroboscopic) or samples (0 if none found).
    recurrence_mismatch : float
        Largest of e(p), e(2p), e(3p) at the period found, or the smallest candidate's
        value when none passed (NaN if not computed).
    stroboscopic : bool
        Whether periodicity was tested on the stroboscopic section.
    n_strobe_points : int
        Points of the stroboscopic section (0 without ``forcing_period``).
    strobe_distinct_points : int
        Distinct points of the section at the period tolerance (period_points if
        periodic, else the number of section points).
    strobe_spread : float
        Standard deviation of the section over that of the series (0 for a fixed point).
    lyapunov_exponent : float
        As given [1/time unit] (NaN if not given).
    lyapunov_threshold : float
        Threshold it was compared with [1/time unit].
    """

    label: str
    reason: str
    n_samples: int
    dt: float
    k_01: float = float("nan")
    n_halvings: int = 0
    n_samples_01: int = 0
    line_fraction: float = float("nan")
    spectral_entropy: float = float("nan")
    n_lines: int = 0
    period: float = float("nan")
    period_points: int = 0
    recurrence_mismatch: float = float("nan")
    stroboscopic: bool = False
    n_strobe_points: int = 0
    strobe_distinct_points: int = 0
    strobe_spread: float = float("nan")
    lyapunov_exponent: float = float("nan")
    lyapunov_threshold: float = float("nan")
    k_per_c: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False, compare=False)

    def as_dict(self) -> dict[str, object]:
        """Scalar evidence as a plain dict (without the per-c K values)."""
        out = asdict(self)
        out.pop("k_per_c")
        return out


# ---------------------------------------------------------------------------------------
# 0-1 test


def oversampling_guard(
    values: np.ndarray, max_ratio: float = OVERSAMPLING_RATIO
) -> tuple[np.ndarray, int]:
    """Halve the sampling while ``(max - min) / mean|dx| > max_ratio``.

    Returns
    -------
    values : numpy.ndarray
        Every ``2**n_halvings``-th sample.
    n_halvings : int
        Number of halvings done (stops at a constant series or below 4 samples).
    """
    x = np.asarray(values, dtype=float)
    n_halvings = 0
    while x.size >= 4:
        mean_step = float(np.mean(np.abs(np.diff(x))))
        if mean_step == 0.0 or (np.max(x) - np.min(x)) / mean_step <= max_ratio:
            break
        x = x[::2]
        n_halvings += 1
    return x, n_halvings


@njit(cache=True, nogil=True)
def translation_variables(phi: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Translation variables z_c(n) = sum_{j<=n} phi_j exp(i j c), shape (len(c), len(phi)).

    The real and imaginary parts are Gottwald & Melbourne's p_c(n) and q_c(n).
    """
    n_c, n = c.size, phi.size
    z = np.empty((n_c, n), dtype=np.complex128)
    for i in range(n_c):
        re = 0.0
        im = 0.0
        for j in range(n):
            angle = (j + 1) * c[i]
            re += phi[j] * np.cos(angle)
            im += phi[j] * np.sin(angle)
            z[i, j] = complex(re, im)
    return z


def mean_square_displacement(z: np.ndarray, n_cut: int) -> np.ndarray:
    """M(n) = mean_j |z[j+n] - z[j]|^2 for n = 1..n_cut, rows of z independently.

    Uses all N - n pairs at lag n; the sum of products is an autocorrelation evaluated by
    FFT (zero-padded, no wrap-around), so the cost is O(N log N) per row.
    """
    n = z.shape[-1]
    size = scipy.fft.next_fast_len(n + n_cut + 1)
    spectrum = scipy.fft.fft(z, n=size, axis=-1, workers=-1)
    autocorrelation = scipy.fft.ifft(np.abs(spectrum) ** 2, axis=-1, workers=-1)
    lags = np.arange(1, n_cut + 1)
    square = np.abs(z) ** 2
    cumulative = np.concatenate((np.zeros(z.shape[:-1] + (1,)), np.cumsum(square, -1)), -1)
    head = cumulative[..., n - lags]
    tail = cumulative[..., -1:] - cumulative[..., lags]
    total = head + tail - 2.0 * autocorrelation[..., lags].real
    return np.maximum(total, 0.0) / (n - lags)


def _zero_one_k(phi: np.ndarray, n_c: int, rng_seed: int) -> tuple[float, np.ndarray]:
    """Median K and per-c correlation coefficients of the modified 0-1 test."""
    phi = phi - np.mean(phi)
    n = phi.size
    n_cut = n // 10
    c = np.random.default_rng(rng_seed).uniform(np.pi / 5, 4 * np.pi / 5, n_c)
    lags = np.arange(1, n_cut + 1, dtype=float)
    lags_centred = lags - lags.mean()
    k_c = np.empty(n_c)
    chunk = max(1, int(4e6 // n))
    for start in range(0, n_c, chunk):
        sl = slice(start, start + chunk)
        msd = mean_square_displacement(translation_variables(phi, c[sl]), n_cut)
        centred = msd - msd.mean(axis=1, keepdims=True)
        norm = np.sqrt(np.sum(centred**2, axis=1) * np.sum(lags_centred**2))
        dot = centred @ lags_centred
        k_c[sl] = np.divide(dot, norm, out=np.zeros_like(dot), where=norm > 0)
    return float(np.median(k_c)), k_c


def zero_one_test(
    values: np.ndarray, n_c: int = 100, rng_seed: int = 0, guard: bool = True
) -> float:
    r"""The 0-1 test for chaos: K near 1 for chaotic, near 0 for regular dynamics.

    For random c in (π/5, 4π/5) the translation variables

    .. math::

        p_c(n) + i q_c(n) = \sum_{j=1}^{n} \phi_j e^{i j c}

    diffuse (mean-square displacement M_c(n) grows linearly in n) for chaotic data and
    stay bounded for regular data. K_c is the correlation coefficient of n and the
    modified mean-square displacement D_c(n) for n = 1..N/10; K is the median over c.
    D_c = M_c - V_osc with V_osc = (E φ)^2 (1 - cos nc) / (1 - cos c) (Gottwald &
    Melbourne 2009); here φ is centred first, which removes the oscillatory term from
    p_c, q_c exactly, so V_osc vanishes. M_c is computed with FFT sums, O(N log N) per
    c, and p_c, q_c by a numba kernel. A K_c of a constant D_c is taken as 0.

    Parameters
    ----------
    values : numpy.ndarray
        Observable φ_j, uniformly sampled.
    n_c : int
        Number of random frequencies c.
    rng_seed : int
        Seed of the c draw (K is deterministic for a given seed).
    guard : bool
        Apply :func:`oversampling_guard` first.

    Returns
    -------
    float
        K in [-1, 1].

    References
    ----------
    G. A. Gottwald, I. Melbourne, Proc. R. Soc. A 460 (2004) 603-611;
    SIAM J. Appl. Dyn. Syst. 8 (2009) 129-145.
    """
    x = np.asarray(values, dtype=float)
    if guard:
        x = oversampling_guard(x)[0]
    if x.size < 20:
        raise ValueError(f"the 0-1 test needs at least 20 samples, got {x.size}.")
    return _zero_one_k(x[-MAX_ZERO_ONE_SAMPLES:], n_c, rng_seed)[0]


# ---------------------------------------------------------------------------------------
# Lyapunov exponent


def largest_lyapunov(
    advance,
    state0: np.ndarray,
    duration_per_interval: float,
    n_intervals: int,
    d0: float = 1e-8,
    n_transient: int = 0,
    distance=None,
    direction: np.ndarray | None = None,
) -> float:
    r"""Largest Lyapunov exponent by the two-trajectory (Benettin) method.

    A reference trajectory and a twin displaced by ``d0`` are advanced together; after
    each interval the separation d is measured, ``ln(d / d0)`` accumulated, and the twin
    pulled back along the separation to distance ``d0``. The first ``n_transient``
    intervals only settle the trajectory onto the attractor and the separation onto the
    most unstable direction; they are not counted.

    .. math::

        \lambda_1 \approx \frac{1}{n \, \Delta t} \sum_{k=1}^{n} \ln\frac{d_k}{d_0}

    Parameters
    ----------
    advance : callable
        ``advance(state, duration) -> new state`` (numpy arrays); for a map with
        ``duration_per_interval = 1`` it applies the map once.
    state0 : numpy.ndarray
        Initial state.
    duration_per_interval : float
        Time between renormalisations [time unit]; short enough that d stays small.
    n_intervals : int
        Intervals averaged.
    d0 : float
        Separation after each renormalisation [state units].
    n_transient : int
        Intervals run before averaging.
    distance : callable, optional
        ``distance(a, b) -> float``, a norm of ``a - b`` (homogeneous of degree 1, e.g.
        over a subset of the components); default Euclidean over all components.
    direction : numpy.ndarray, optional
        Initial displacement direction (scaled to ``d0``); default equal components.
        Components that must not be perturbed (e.g. time carried in the state) get 0.

    Returns
    -------
    float
        Average exponential growth rate [1/time unit] (per iteration for maps);
        ``-inf`` if the twin merges with the reference to machine precision.
    """
    measure = distance if distance is not None else (lambda a, b: float(np.linalg.norm(a - b)))
    reference = np.asarray(state0, dtype=float).copy()
    step = np.ones_like(reference) if direction is None else np.asarray(direction, float)
    scale = measure(reference + step, reference)
    if not scale > 0:
        raise ValueError("direction must have a non-zero distance from the reference.")
    twin = reference + step * (d0 / scale)
    total_log = 0.0
    for k in range(n_transient + n_intervals):
        reference = np.asarray(advance(reference, duration_per_interval), dtype=float)
        twin = np.asarray(advance(twin, duration_per_interval), dtype=float)
        d = measure(twin, reference)
        if not np.isfinite(d):
            raise ValueError(
                "the twin trajectory diverged; shorten duration_per_interval or reduce d0."
            )
        if d == 0.0:
            return float("-inf")
        if k >= n_transient:
            total_log += np.log(d / d0)
        twin = reference + (twin - reference) * (d0 / d)
    return total_log / (n_intervals * duration_per_interval)


# ---------------------------------------------------------------------------------------
# Periodicity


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


def _refined_minimum(e: np.ndarray, lag: int) -> tuple[float, float]:
    """Parabola through e^2 at lag-1, lag, lag+1: (fractional lag, e at the minimum)."""
    if lag < 1 or lag + 1 >= e.size:
        return float(lag), float(e[lag])
    a, b, c = e[lag - 1] ** 2, e[lag] ** 2, e[lag + 1] ** 2
    curvature = a - 2.0 * b + c
    if curvature <= 0:
        return float(lag), float(e[lag])
    offset = float(np.clip(0.5 * (a - c) / curvature, -1.0, 1.0))
    value = b - 0.25 * (a - c) * offset
    return lag + offset, float(np.sqrt(max(value, 0.0)))


def _find_period(e: np.ndarray, smooth: bool, max_period: int) -> tuple[float, int, float]:
    """First period passing the tolerance at three multiples.

    Returns (period in samples, integer lag, mismatch), with (nan, 0, best mismatch) when
    no period passes.
    """
    best = float("inf")
    if smooth:
        above = np.flatnonzero(e >= DECORRELATED_E)
        if above.size == 0:
            return float("nan"), 0, float("nan")
        candidates = np.arange(int(above[0]), min(max_period, (e.size - 2) // 3) + 1)
    else:
        candidates = np.arange(1, min(max_period, (e.size - 1) // 3) + 1)
    for lag in candidates:
        if smooth:
            if not (e[lag] <= e[lag - 1] and e[lag] <= e[lag + 1]):
                continue
            period, mismatch = _refined_minimum(e, int(lag))
            for k in (2, 3):
                near = int(round(k * period))
                if near + 1 >= e.size:
                    mismatch = float("inf")
                    break
                mismatch = max(mismatch, _refined_minimum(e, near)[1])
        else:
            period = float(lag)
            mismatch = float(max(e[lag], e[2 * lag], e[3 * lag]))
        best = min(best, mismatch)
        if mismatch < PERIOD_TOL:
            return period, int(lag), mismatch
    return float("nan"), 0, best if np.isfinite(best) else float("nan")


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
# Spectrum


def spectral_lines(x: np.ndarray) -> tuple[float, float, int]:
    """(line_fraction, spectral_entropy, n_lines) of a Hann periodogram of ``x``."""
    x = np.asarray(x, dtype=float)
    x = x - x.mean()
    power = np.abs(scipy.fft.rfft(x * signal.get_window("hann", x.size))) ** 2
    power[0] = 0.0
    total = float(power.sum())
    if total == 0.0:
        return 1.0, 0.0, 0
    # Zero-padded so that lines at DC or Nyquist (a period-2 map) count as peaks.
    peaks = signal.find_peaks(np.concatenate(([0.0], power, [0.0])))[0] - 1
    strongest = peaks[np.argsort(power[peaks])[::-1][:N_LINES]]
    in_line = np.zeros(power.size, dtype=bool)
    for peak in strongest:
        in_line[max(0, peak - LINE_HALF_WIDTH_BINS) : peak + LINE_HALF_WIDTH_BINS + 1] = True
    p = power[power > 0] / total
    entropy = float(-np.sum(p * np.log(p)) / np.log(power.size - 1))
    n_lines = int(np.count_nonzero(power[peaks] >= 1e-4 * total))
    return float(power[in_line].sum() / total), entropy, n_lines


# ---------------------------------------------------------------------------------------
# Classification


def classify_series(
    values: np.ndarray,
    dt: float,
    forcing_period: float | None = None,
    lyapunov_exponent: float | None = None,
    lyapunov_threshold: float | None = None,
) -> Classification:
    """Classify a uniformly sampled scalar series; the module docstring gives the rules.

    Parameters
    ----------
    values : numpy.ndarray
        The observable after transients, uniformly sampled.
    dt : float
        Sampling interval [time unit]; 1 for maps.
    forcing_period : float, optional
        Period of the forcing [time unit] (e.g. the gait period), for the stroboscopic
        section.
    lyapunov_exponent : float, optional
        Largest Lyapunov exponent [1/time unit], e.g. from :func:`largest_lyapunov`.
    lyapunov_threshold : float, optional
        Exponent above which it supports chaos [1/time unit]; default ``0.02 / T_ref``.

    Returns
    -------
    Classification
        Label and evidence.
    """
    x = np.asarray(values, dtype=float)
    if not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt}.")
    n = x.size
    evidence: dict[str, object] = {"n_samples": n, "dt": float(dt)}
    if lyapunov_exponent is not None:
        evidence["lyapunov_exponent"] = float(lyapunov_exponent)
    if x.ndim != 1 or n < MIN_SAMPLES or not np.all(np.isfinite(x)):
        return Classification(
            "unresolved",
            f"needs a finite 1-D series of at least {MIN_SAMPLES} samples, got {n}.",
            **evidence,
        )
    scale = float(np.std(x))
    if scale <= CONSTANT_RTOL * max(float(np.max(np.abs(x))), np.finfo(float).tiny):
        return Classification(
            "periodic",
            "constant series: an equilibrium (fixed point).",
            **evidence,
            period_points=1,
            period=float(dt),
            recurrence_mismatch=0.0,
        )

    # 1. Periodicity, on the stroboscopic section when there are enough forcing periods.
    strobe = None
    if forcing_period is not None:
        section = stroboscopic_section(x, dt, float(forcing_period))
        evidence["n_strobe_points"] = int(section.size)
        evidence["strobe_spread"] = float(np.std(section) / scale)
        if section.size >= MIN_STROBE_POINTS:
            strobe = section
    if strobe is not None:
        e = recurrence_mismatch(strobe, 3 * MAX_PERIOD, scale)
        period_samples, lag, mismatch = _find_period(e, smooth=False, max_period=MAX_PERIOD)
        period_time = period_samples * float(forcing_period)
        evidence["stroboscopic"] = True
        evidence["strobe_distinct_points"] = lag if lag else int(strobe.size)
    else:
        e1 = recurrence_mismatch(x, 1, scale)[1]
        smooth = bool(e1 < SMOOTH_E1)
        max_period = n // 4 if smooth else MAX_PERIOD
        e = recurrence_mismatch(x, 3 * max_period + 2, scale)
        period_samples, lag, mismatch = _find_period(e, smooth=smooth, max_period=max_period)
        period_time = period_samples * float(dt)
    evidence["recurrence_mismatch"] = mismatch
    if lag:
        evidence["period"] = float(period_time)
        evidence["period_points"] = lag

    # 2. 0-1 test after the oversampling guard, and the spectral lines.
    guarded, n_halvings = oversampling_guard(x)
    guarded = guarded[-MAX_ZERO_ONE_SAMPLES:]
    evidence["n_halvings"] = n_halvings
    evidence["line_fraction"], evidence["spectral_entropy"], evidence["n_lines"] = spectral_lines(
        x[-MAX_ZERO_ONE_SAMPLES * 2**n_halvings :]
    )
    reference_time = (
        float(forcing_period) if forcing_period is not None else float(dt) * 2**n_halvings
    )
    threshold = (
        LYAPUNOV_RELATIVE_THRESHOLD / reference_time
        if lyapunov_threshold is None
        else float(lyapunov_threshold)
    )
    evidence["lyapunov_threshold"] = threshold
    lyapunov_chaotic = None if lyapunov_exponent is None else bool(lyapunov_exponent > threshold)

    if lag:
        if lyapunov_chaotic:
            return Classification(
                "unresolved",
                f"period {lag} found but the Lyapunov exponent {lyapunov_exponent:.3g} "
                f"exceeds {threshold:.3g}.",
                **evidence,
            )
        where = "stroboscopic section" if strobe is not None else "series"
        return Classification(
            "periodic",
            f"the {where} repeats with period {lag} (mismatch {mismatch:.2g} < {PERIOD_TOL}).",
            **evidence,
        )

    if guarded.size < MIN_ZERO_ONE_SAMPLES:
        return Classification(
            "unresolved",
            f"no period found and only {guarded.size} samples after {n_halvings} halvings "
            f"(the 0-1 test needs {MIN_ZERO_ONE_SAMPLES}).",
            **evidence,
        )
    k, k_per_c = _zero_one_k(guarded, 100, 0)
    evidence["k_01"] = k
    evidence["n_samples_01"] = int(guarded.size)
    evidence["k_per_c"] = k_per_c
    line_fraction = evidence["line_fraction"]

    if k >= K_CHAOS:
        if line_fraction >= PURE_LINE_FRACTION:
            reason = (
                f"0-1 test K = {k:.2f} says chaotic but {line_fraction:.4f} of the power is "
                f"in {N_LINES} spectral lines."
            )
            return Classification("unresolved", reason, **evidence)
        if lyapunov_chaotic is False:
            reason = (
                f"0-1 test K = {k:.2f} says chaotic but the Lyapunov exponent "
                f"{lyapunov_exponent:.3g} is not above {threshold:.3g}."
            )
            return Classification("unresolved", reason, **evidence)
        return Classification(
            "chaotic", f"no period, 0-1 test K = {k:.2f} >= {K_CHAOS}.", **evidence
        )
    if k <= K_REGULAR:
        if line_fraction < QUASI_PERIODIC_LINE_FRACTION:
            reason = (
                f"0-1 test K = {k:.2f} says regular but only {line_fraction:.2f} of the "
                f"power is in spectral lines."
            )
            return Classification("unresolved", reason, **evidence)
        if lyapunov_chaotic:
            reason = (
                f"0-1 test K = {k:.2f} says regular but the Lyapunov exponent "
                f"{lyapunov_exponent:.3g} exceeds {threshold:.3g}."
            )
            return Classification("unresolved", reason, **evidence)
        return Classification(
            "quasi-periodic",
            f"no period, 0-1 test K = {k:.2f} <= {K_REGULAR}, {line_fraction:.3f} of the power "
            f"in spectral lines.",
            **evidence,
        )
    return Classification(
        "unresolved",
        f"no period and the 0-1 test is inconclusive (K = {k:.2f}).",
        **evidence,
    )
