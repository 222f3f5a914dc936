"""Spectral lines vs broadband floor of a series."""

from __future__ import annotations

import numpy as np
import scipy.fft
from scipy import signal

N_LINES = 32
LINE_HALF_WIDTH_BINS = 3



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


