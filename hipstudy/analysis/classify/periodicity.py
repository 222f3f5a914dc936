"""Periodicity: recurrence of a series or of its stroboscopic section."""

from __future__ import annotations

import numpy as np
import scipy.fft
from scipy import interpolate

PERIOD_TOL = 0.03
MAX_PERIOD = 32
MIN_STROBE_POINTS = 16
SMOOTH_E1 = 0.25
DECORRELATED_E = 0.5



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


