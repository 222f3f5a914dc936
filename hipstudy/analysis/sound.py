"""The squeak as sound: a band-passed, normalised, looped 16-bit PCM WAV of a series."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np
from scipy import signal
from scipy.io import wavfile

from hipstudy.files import written_whole

FULL_SCALE_FRACTION = 0.9
"""Peak level of the written audio, as a fraction of 16-bit full scale (headroom)."""
CROSSFADE_S = 0.01
"""Crossfade between loop repetitions [s]; short enough not to smear the squeak."""
FILTER_ORDER = 4
"""Butterworth order (applied forward and backward: 8th-order magnitude, zero phase)."""


def _band_pass(x: np.ndarray, rate_hz: float, band_hz: tuple[float, float]) -> np.ndarray:
    """Zero-phase Butterworth band-pass; the upper edge is capped below Nyquist."""
    nyquist = 0.5 * rate_hz
    low, high = float(band_hz[0]), min(float(band_hz[1]), 0.95 * nyquist)
    if low <= 0 and high >= 0.95 * nyquist:
        return x
    if low <= 0:
        sos = signal.butter(FILTER_ORDER, high, btype="lowpass", fs=rate_hz, output="sos")
    elif low >= high:
        raise ValueError(
            f"band_hz must lie below the Nyquist frequency {nyquist} Hz, got {band_hz}."
        )
    else:
        sos = signal.butter(FILTER_ORDER, [low, high], btype="bandpass", fs=rate_hz, output="sos")
    padlen = min(3 * (2 * sos.shape[0] + 1), x.size - 1)
    return signal.sosfiltfilt(sos, x, padlen=padlen)


def _loop(x: np.ndarray, n_min: int, n_fade: int) -> np.ndarray:
    """Repeat ``x`` with linear crossfades of ``n_fade`` samples until ``n_min`` long.

    A linear crossfade is a convex combination, so the peak level never grows.
    """
    if x.size >= n_min:
        return x
    n_fade = min(n_fade, x.size // 4)
    if n_fade == 0:
        return np.tile(x, -(-n_min // x.size))
    ramp = np.linspace(0.0, 1.0, n_fade + 2)[1:-1]
    pieces = [x[:-n_fade]]
    length = x.size - n_fade
    tail = x[-n_fade:]
    while length + n_fade < n_min:
        pieces.append(tail * (1.0 - ramp) + x[:n_fade] * ramp)
        pieces.append(x[n_fade:-n_fade])
        length += x.size - n_fade
    pieces.append(tail)
    return np.concatenate(pieces)


def squeak_audio(
    values: np.ndarray,
    sample_rate_hz: float,
    band_hz: tuple[float, float] = (300.0, 10000.0),
    audio_rate_hz: int = 44100,
) -> np.ndarray:
    """A series as audio samples in its own units, not yet normalised.

    The series is band-passed (4th-order Butterworth, ``sosfiltfilt``, zero phase) and
    resampled to ``audio_rate_hz`` with ``scipy.signal.resample_poly`` (rational ratio
    with denominator <= 1000). Keeping the units lets several files share one scale
    (see :func:`write_audio`), so their loudness compares by ear.

    Parameters
    ----------
    values : numpy.ndarray
        Samples [unit], e.g. head acceleration [m/s^2], uniformly sampled.
    sample_rate_hz : float
        Sampling rate of ``values`` [Hz].
    band_hz : tuple of float
        Pass band [Hz]; the upper edge is capped at 0.95 x the Nyquist frequency.
    audio_rate_hz : int
        Audio sampling rate [Hz].

    Returns
    -------
    numpy.ndarray
        Audio samples [unit] at ``audio_rate_hz``.
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or x.size < 2:
        raise ValueError(f"values must be 1-D with at least 2 samples, got shape {x.shape}.")
    if not np.all(np.isfinite(x)):
        raise ValueError("values must be finite to be written as sound.")
    filtered = _band_pass(x - np.mean(x), float(sample_rate_hz), band_hz)
    ratio = Fraction(int(audio_rate_hz), 1) / Fraction(float(sample_rate_hz)).limit_denominator(
        1000
    )
    ratio = ratio.limit_denominator(1000)
    return signal.resample_poly(filtered, ratio.numerator, ratio.denominator)


def write_audio(audio: np.ndarray, audio_rate_hz: int, path: str | Path,
                full_scale: float | None = None, min_duration_s: float = 3.0) -> Path:
    """Write audio samples as a looped mono 16-bit PCM WAV.

    Parameters
    ----------
    audio : numpy.ndarray
        Samples [unit] (see :func:`squeak_audio`).
    audio_rate_hz : int
        Their rate [Hz].
    path : str or pathlib.Path
        Output file; parent folders are created. Written whole or not at all
        (:func:`hipstudy.files.written_whole`).
    full_scale : float, optional
        The value [unit] written at 0.9 of 16-bit full scale; files written with one
        ``full_scale`` compare by ear. Default: this file's own peak (loudest possible).
    min_duration_s : float
        The audio is looped with 10 ms linear crossfades to at least this long [s].

    Returns
    -------
    pathlib.Path
        The written file. A zero signal writes silence.
    """
    peak = float(np.max(np.abs(audio))) if full_scale is None else float(full_scale)
    if peak > 0.0:
        audio = np.clip(audio * (FULL_SCALE_FRACTION / peak), -1.0, 1.0)
    n_min = int(np.ceil(min_duration_s * audio_rate_hz))
    audio = _loop(audio, n_min, round(CROSSFADE_S * audio_rate_hz))
    pcm = np.round(audio * np.iinfo(np.int16).max).astype(np.int16)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with written_whole(path) as out:
        wavfile.write(out, int(audio_rate_hz), pcm)
    return path


def relative_level_db(peak: float, reference_peak: float) -> float:
    """Level of a signal with ``peak`` against ``reference_peak`` [dB] (-inf for silence)."""
    if peak <= 0.0 or reference_peak <= 0.0:
        return -np.inf
    return 20.0 * np.log10(peak / reference_peak)


def write_squeak_wav(
    values: np.ndarray,
    sample_rate_hz: float,
    path: str | Path,
    band_hz: tuple[float, float] = (300.0, 10000.0),
    audio_rate_hz: int = 44100,
    min_duration_s: float = 3.0,
    full_scale: float | None = None,
) -> Path:
    """Write a series as a listenable mono 16-bit PCM WAV file.

    :func:`squeak_audio` then :func:`write_audio`: band-passed, resampled, normalised to
    0.9 of full scale (its own peak, or ``full_scale`` [unit] shared by several files)
    and looped to at least ``min_duration_s`` (a 1 s gait cycle becomes 3 s of audio).

    Parameters
    ----------
    values, sample_rate_hz, band_hz, audio_rate_hz
        As :func:`squeak_audio`.
    path : str or pathlib.Path
        Output file; parent folders are created.
    min_duration_s : float
        Minimum duration of the audio [s].
    full_scale : float, optional
        See :func:`write_audio`.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    audio = squeak_audio(values, sample_rate_hz, band_hz, audio_rate_hz)
    return write_audio(audio, audio_rate_hz, path, full_scale, min_duration_s)
