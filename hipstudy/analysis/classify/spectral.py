"""Spectral evidence: lines vs broadband floor, and the harmonic-family test.

A periodic signal of an autonomous system sampled at a rate not commensurate with its
period recurs at no integer lag, but every line of its spectrum is a harmonic k f0 of one
fundamental, folded into [0, Nyquist] by the sampling: at normalised frequency
nu = f dt the lines sit at |k nu0 - round(k nu0)|. :func:`harmonic_family` tests that.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft
from scipy import signal

from hipstudy.analysis.classify.periodicity import (
    NOISE_LIKE_PREDICTABILITY,
    residual_predictability,
)

N_LINES = 32
"""Strongest peaks whose power counts as "in lines" for ``line_fraction``."""
LINE_HALF_WIDTH_BINS = 3
"""Bins either side of a Hann peak counted with it (main lobe plus leakage)."""
FAMILY_WINDOW = "blackmanharris"
"""Window of the harmonic-family periodogram: 4-term Blackman-Harris, sidelobes at -92 dB,
so no sidelobe of a strong line passes :data:`LINE_FLOOR` as a line of its own."""
FAMILY_MAIN_LOBE_BINS = 4
"""Half-width of the Blackman-Harris main lobe [bins]."""
LINE_FLOOR = 1e-8
"""A peak is a line only above 1e-8 (-80 dB) of the strongest: 12 dB above the window's
sidelobes and far above the rounding of clean series."""
NOISE_SIGNIFICANCE = 100.0
"""... and above 100 times the median bin: a periodogram bin of white noise exceeds its
median by that factor with probability exp(-69), so noise never makes a line."""
MAX_HARMONIC = 50
"""Highest harmonic number matched (folded harmonics included)."""
MAX_SUBHARMONIC = 3
"""The fundamental is tried as the strongest line divided by 1, 2, 3."""
HARMONIC_TOL_BINS = 0.5
"""A line matches a harmonic when within half a bin of it (peaks are located to ~0.05 bin
by the log-parabolic fit; half a bin still separates lines two bins apart)."""
MAX_BROADBAND_FRACTION = 0.01
"""Largest fraction of the power outside the harmonics' main lobes for a periodic verdict:
1 % additive noise leaves 1e-4, a quasi-periodic second frequency or chaos far more."""
RESOLVED_BROADBAND = 1e-6
"""Broadband fraction accepted without a noise test: clean suite limit cycles leave
<= 1.4e-7 (window leakage, harmonics below the line floor); 1e-6 is an rms residual of
1e-3 of the signal, below which a data series cannot tell dynamics from resolution."""
WINDOW_CORE = 0.5
"""The broadband residual is un-windowed only where the window exceeds half its peak."""


@dataclass(frozen=True)
class HarmonicFamily:
    """Result of :func:`harmonic_family`.

    ``fundamental`` in cycles per sample (NaN when no family explains the lines),
    ``n_lines`` significant lines, ``n_matched`` of them harmonics of the best candidate,
    ``harmonic`` the highest harmonic number matched, ``broadband_fraction`` the power
    outside the harmonics' main lobes, ``predictability`` the nearest-neighbour prediction
    ratio of that broadband residual (NaN when not needed): a white residual is noise, a
    predictable one small-amplitude dynamics (e.g. chaos) that the lines do not explain.
    """

    fundamental: float
    n_lines: int
    n_matched: int
    harmonic: int
    broadband_fraction: float
    predictability: float = float("nan")

    @property
    def periodic(self) -> bool:
        """All lines harmonics, and the broadband rest resolved or noise-like."""
        return bool(
            np.isfinite(self.fundamental)
            and self.n_matched == self.n_lines
            and self.broadband_fraction <= MAX_BROADBAND_FRACTION
            and (
                self.broadband_fraction <= RESOLVED_BROADBAND
                or self.predictability >= NOISE_LIKE_PREDICTABILITY
            )
        )


def _fold(nu: np.ndarray) -> np.ndarray:
    return np.abs(nu - np.round(nu))


def _match(lines: np.ndarray, fundamental: float, n: int) -> tuple[float, int, int]:
    """Match lines (strongest first, the first being harmonic ``k0``) to folded harmonics,
    refitting the fundamental by least squares after each match.

    Returns (fundamental, lines matched, highest harmonic).
    """
    harmonics = np.arange(1, MAX_HARMONIC + 1)
    numerator, denominator, matched, top = 0.0, 0.0, 0, 0
    for nu in lines:
        aliases = harmonics * fundamental
        distance = np.abs(_fold(aliases) - nu)
        k = int(np.argmin(distance))
        if distance[k] > HARMONIC_TOL_BINS / n:
            continue
        fold_index = np.round(aliases[k])
        sign = 1.0 if aliases[k] >= fold_index else -1.0
        numerator += harmonics[k] * (fold_index + sign * nu)
        denominator += harmonics[k] ** 2
        fundamental = numerator / denominator
        matched += 1
        top = max(top, int(harmonics[k]))
    return fundamental, matched, top


def harmonic_family(x: np.ndarray) -> HarmonicFamily:
    """Whether all spectral lines of ``x`` are (folded) harmonics of one fundamental.

    Lines are the periodogram peaks (Blackman-Harris window) above :data:`LINE_FLOOR` of
    the strongest and :data:`NOISE_SIGNIFICANCE` times the median bin, located by a
    parabola through the log power. The fundamental is tried as the strongest line over
    j = 1..:data:`MAX_SUBHARMONIC`; lines are matched strongest first and the fundamental
    refitted on every match.
    """
    x = np.asarray(x, dtype=float)
    x = x - x.mean()
    n = x.size
    window = signal.get_window(FAMILY_WINDOW, n)
    transform = scipy.fft.rfft(x * window)
    power = np.abs(transform) ** 2
    power[0] = 0.0
    total = float(power.sum())
    if total == 0.0 or n < 16:
        return HarmonicFamily(float("nan"), 0, 0, 0, float("nan"))
    # The window's DC main lobe (bins <= 4) is leakage of the mean, not a line; a
    # fundamental that low would give fewer than 4 periods in the record anyway.
    peaks = signal.find_peaks(power)[0]
    peaks = peaks[peaks > FAMILY_MAIN_LOBE_BINS]
    threshold = max(LINE_FLOOR * float(power.max()), NOISE_SIGNIFICANCE * float(np.median(power)))
    peaks = peaks[power[peaks] >= threshold]
    peaks = peaks[np.argsort(power[peaks])[::-1]]
    if peaks.size == 0:
        return HarmonicFamily(float("nan"), 0, 0, 0, float("nan"))
    log_a, log_b, log_c = (np.log(np.maximum(power[peaks + i], 1e-300)) for i in (-1, 0, 1))
    curvature = log_a - 2.0 * log_b + log_c
    peaked = curvature < 0
    offset = np.where(peaked, 0.5 * (log_a - log_c) / np.where(peaked, curvature, -1.0), 0.0)
    lines = (peaks + np.clip(offset, -0.5, 0.5)) / n
    best = (float("nan"), 0, 0)
    for j in range(1, MAX_SUBHARMONIC + 1):
        candidate = _match(lines, lines[0] / j, n)
        if candidate[1] > best[1]:
            best = candidate
        if candidate[1] == lines.size:
            break
    fundamental, matched, top = best
    in_family = np.zeros(power.size, dtype=bool)
    if np.isfinite(fundamental):
        centres = np.round(_fold(np.arange(1, MAX_HARMONIC + 1) * fundamental) * n).astype(int)
        half = FAMILY_MAIN_LOBE_BINS
        for centre in centres:
            in_family[max(0, centre - half) : centre + half + 1] = True
    broadband = float(power[~in_family].sum() / total)
    predictability = float("nan")
    if RESOLVED_BROADBAND < broadband <= MAX_BROADBAND_FRACTION:
        residual = scipy.fft.irfft(np.where(in_family, 0.0, transform), n)
        core = window >= WINDOW_CORE * window.max()
        predictability = residual_predictability(residual[core] / window[core])
    return HarmonicFamily(fundamental, int(lines.size), matched, top, broadband, predictability)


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


