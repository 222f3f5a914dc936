"""Squeak spectra: resampling onto a uniform grid, Welch/FFT spectra, peak picking, spectrogram.

The squeak is read from the head acceleration [m/s^2]; the functions here take any
scalar series (unit written ``unit`` below) and know nothing about the hip model.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import ceil

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy import fft as sp_fft
from scipy import interpolate, signal

DEFAULT_BAND_HZ = (300.0, 10000.0)
DEFAULT_SEGMENT_S = 0.1
"""Welch segment length [s]: 10 Hz resolution, ~19 averages over one 1 s gait cycle."""
DEFAULT_SPECTROGRAM_SEGMENT_S = 0.02
"""Spectrogram segment [s]: 50 Hz resolution, 2 % of a 1 s gait cycle per column."""
UNIFORM_RTOL = 1e-6
"""Sample times whose steps differ by less than this (relative) are taken as uniform."""
MAX_OVERSAMPLING = 32
"""Cap of the oversampling factor used before the anti-alias decimation."""
DYNAMIC_RANGE = 1e-12
"""PSD bins below this fraction of the maximum (-120 dB) are treated as numerical floor."""
SILENCE_RTOL = 1e-12
"""A signal whose detrended RMS is below this fraction of its peak is treated as silent."""


@dataclass(frozen=True)
class SqueakSpectrum:
    """Spectrum of a scalar series and its strongest peaks in the audible band.

    Attributes
    ----------
    frequencies_hz : numpy.ndarray
        Frequencies of the spectrum [Hz].
    psd : numpy.ndarray
        One-sided power spectral density [unit^2/Hz] (Hann window).
    peak_frequencies_hz : numpy.ndarray
        ``n_peaks`` peak frequencies [Hz], refined between bins, sorted by amplitude
        (descending), NaN-padded.
    peak_amplitudes : numpy.ndarray
        RMS amplitude [unit] of the tone at each peak (same order, NaN-padded): the square
        root of the power spectrum (``psd`` times the window's equivalent noise bandwidth)
        at the refined peak, so a tone ``A sin(2 pi f t)`` reads ``A / sqrt(2)``.
    dominant_frequency_hz : float
        Frequency of the strongest peak [Hz]; NaN if no peak was found.
    enbw_hz : float
        Equivalent noise bandwidth of the segment's window [Hz]: a tone of RMS amplitude
        ``A`` centred on a bin reads ``A**2 / enbw_hz`` in ``psd``.
    """

    frequencies_hz: np.ndarray
    psd: np.ndarray
    peak_frequencies_hz: np.ndarray
    peak_amplitudes: np.ndarray
    dominant_frequency_hz: float
    enbw_hz: float = float("nan")


def resample_uniform(
    values: np.ndarray, times_s: np.ndarray, sample_rate_hz: float
) -> tuple[np.ndarray, np.ndarray]:
    """Resample a series given at (possibly non-uniform) times onto a uniform grid.

    A C2 cubic spline (not-a-knot) through the samples is evaluated on a uniform grid
    ``up`` times finer than ``sample_rate_hz``, where ``up`` is the ratio of the native
    (median) sampling rate to the target rate (1 when the target is not coarser, at most
    32); the fine series is then decimated by ``up`` with ``scipy.signal.resample_poly``,
    whose FIR low-pass removes content above the target Nyquist frequency instead of
    aliasing it. A spline is fourth-order accurate for smooth data, unlike linear
    interpolation, whose kinks leak broadband power into the spectrum.

    Parameters
    ----------
    values : numpy.ndarray
        Samples [unit], shape (n,).
    times_s : numpy.ndarray
        Strictly increasing sample times [s], shape (n,).
    sample_rate_hz : float
        Rate of the uniform output grid [Hz].

    Returns
    -------
    times : numpy.ndarray
        Uniform times [s] from ``times_s[0]``, spacing ``1 / sample_rate_hz``, not past
        ``times_s[-1]``.
    resampled : numpy.ndarray
        Values on ``times`` [unit].
    """
    values = np.asarray(values, dtype=float)
    times_s = np.asarray(times_s, dtype=float)
    if values.shape != times_s.shape or values.ndim != 1 or values.size < 4:
        raise ValueError(
            f"values and times_s must be 1-D of equal length >= 4, got shapes "
            f"{values.shape} and {times_s.shape}."
        )
    steps = np.diff(times_s)
    if not np.all(steps > 0):
        raise ValueError("times_s must be strictly increasing.")
    if not sample_rate_hz > 0:
        raise ValueError(f"sample_rate_hz must be > 0, got {sample_rate_hz}.")
    native_rate_hz = 1.0 / float(np.median(steps))
    up = int(min(MAX_OVERSAMPLING, max(1, ceil(native_rate_hz / sample_rate_hz - 1e-9))))
    duration_s = times_s[-1] - times_s[0]
    n_out = int(np.floor(duration_s * sample_rate_hz * (1.0 + 1e-12))) + 1
    spline = interpolate.CubicSpline(times_s, values)
    if up == 1:
        times = times_s[0] + np.arange(n_out) / sample_rate_hz
        return times, spline(times)
    fine_times = times_s[0] + np.arange(n_out * up) / (sample_rate_hz * up)
    fine = spline(np.minimum(fine_times, times_s[-1]))
    coarse = signal.resample_poly(fine, 1, up, padtype="line")[:n_out]
    times = times_s[0] + np.arange(coarse.size) / sample_rate_hz
    return times, coarse


def _uniform_series(
    values: np.ndarray, sample_rate_hz: float | None, times_s: np.ndarray | None
) -> tuple[np.ndarray, float]:
    """Return samples on a uniform grid and their rate [Hz], resampling when needed."""
    values = np.asarray(values, dtype=float)
    if times_s is None:
        if sample_rate_hz is None:
            raise ValueError("Give sample_rate_hz or times_s.")
        return values, float(sample_rate_hz)
    times_s = np.asarray(times_s, dtype=float)
    steps = np.diff(times_s)
    rate_hz = float(sample_rate_hz) if sample_rate_hz is not None else 1.0 / float(np.median(steps))
    uniform = np.all(np.abs(steps * rate_hz - 1.0) < UNIFORM_RTOL) if steps.size else True
    if uniform:
        return values, rate_hz
    return resample_uniform(values, times_s, rate_hz)[1], rate_hz


def _segment_samples(segment_s: float | None, default_s: float, rate_hz: float, n: int) -> int:
    """Number of samples per spectral segment, capped by the series length."""
    seconds = default_s if segment_s is None else float(segment_s)
    if not seconds > 0:
        raise ValueError(f"segment_s must be > 0, got {segment_s}.")
    return int(max(8, min(n, round(seconds * rate_hz))))


def _is_silent(values: np.ndarray) -> bool:
    """True when the series has no fluctuation to speak of (zero or constant)."""
    peak = float(np.max(np.abs(values))) if values.size else 0.0
    return peak == 0.0 or float(np.std(values)) <= SILENCE_RTOL * peak


def welch_psd(
    x: np.ndarray, rate_hz: float, window: np.ndarray, noverlap: int
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD [unit^2/Hz] of a uniformly sampled series, all segments at once.

    The estimate of ``scipy.signal.welch(x, rate_hz, window, len(window), noverlap,
    detrend="constant", scaling="density")`` (``tests/analysis/test_spectrum.py`` checks it
    to 1e-12 of the peak): each segment's mean removed, windowed, its periodogram averaged.
    The segments are strided views of ``x`` transformed by one ``rfft`` along their axis;
    scipy's ``ShortTimeFFT``, behind ``welch``, transforms and detrends them one at a time,
    which took 2.6 times as long on a one-cycle case (1.9 ms against 0.73 ms for 50 001
    samples in 5 000-sample segments).

    Parameters
    ----------
    x : numpy.ndarray
        Samples [unit], shape (n,), ``n >= len(window)``.
    rate_hz : float
        Sampling rate [Hz].
    window : numpy.ndarray
        The segment's window; its length is the segment length.
    noverlap : int
        Samples shared by consecutive segments, ``0 <= noverlap < len(window)``.

    Returns
    -------
    frequencies_hz, psd : numpy.ndarray
        ``rfftfreq`` of the segment [Hz] and the PSD at them [unit^2/Hz].
    """
    nperseg = window.size
    segments = sliding_window_view(x, nperseg)[:: nperseg - noverlap]
    detrended = segments - segments.mean(axis=-1, keepdims=True)
    spectra = sp_fft.rfft(detrended * window, axis=-1)
    psd = (spectra.real**2 + spectra.imag**2).mean(axis=0) / (rate_hz * np.sum(window**2))
    # One-sided: every bin but DC (and Nyquist for an even length) holds both signs.
    psd[1 : psd.size - (nperseg % 2 == 0)] *= 2.0
    return sp_fft.rfftfreq(nperseg, 1.0 / rate_hz), psd


def _enbw_hz(window: np.ndarray, rate_hz: float) -> float:
    """Equivalent noise bandwidth [Hz] of a window: power spectrum = PSD x this."""
    return float(rate_hz * np.sum(window**2) / np.sum(window) ** 2)


def _refine_hann_peaks(
    freqs: np.ndarray, psd: np.ndarray, bins: np.ndarray, window: np.ndarray, rate_hz: float
) -> tuple[np.ndarray, np.ndarray]:
    """Tone frequency [Hz] and RMS amplitude [unit] at PSD peak bins, refined between bins.

    For a stationary tone ``delta`` bins from bin ``k`` under a Hann window the magnitude
    response is ``|W(nu)| ~ sinc(nu) / (1 - nu^2)``, so the larger neighbour's magnitude
    ratio ``r = |X[k+-1]| / |X[k]| = (1 + delta) / (2 - delta)`` gives
    ``delta = (2 r - 1) / (1 + r)`` exactly, and the peak bin's power divided by
    ``(sinc(delta) / (1 - delta^2))^2`` undoes the scalloping loss. Welch averaging
    keeps these ratios (each segment sees the same tone).
    """
    magnitude = np.sqrt(psd)
    centre = magnitude[bins]
    left, right = magnitude[bins - 1], magnitude[bins + 1]
    side = np.where(right >= left, 1.0, -1.0)
    ratio = np.maximum(left, right) / np.where(centre > 0, centre, 1.0)
    delta = side * np.clip((2.0 * ratio - 1.0) / (1.0 + ratio), 0.0, 0.5)
    df = freqs[1] - freqs[0]
    enbw_hz = _enbw_hz(window, rate_hz)
    scalloping = np.sinc(delta) / (1.0 - delta**2)
    amplitude = centre * np.sqrt(enbw_hz) / scalloping
    return freqs[bins] + delta * df, amplitude


def squeak_spectrum(
    values: np.ndarray,
    sample_rate_hz: float | None = None,
    times_s: np.ndarray | None = None,
    band_hz: tuple[float, float] = DEFAULT_BAND_HZ,
    n_peaks: int = 5,
    prominence_db: float = 10.0,
    method: str = "welch",
    segment_s: float | None = None,
    min_amplitude: float = 0.0,
) -> SqueakSpectrum:
    """Spectrum of a series and its ``n_peaks`` most prominent peaks inside ``band_hz``.

    The series is detrended (mean removed) and windowed with a Hann window. ``"welch"``
    averages periodograms of ``segment_s`` long segments with 50 % overlap (default
    0.1 s, i.e. 10 Hz resolution); ``"fft"`` is one periodogram of the whole series (finest
    resolution, but each bin of a noise floor fluctuates by a chi^2(2) factor, so use it for
    clean signals). Peaks are local maxima of ``10 log10(psd)`` inside the band with a
    prominence of at least ``prominence_db`` [dB] (``scipy.signal.find_peaks``). Each
    peak's frequency and amplitude are refined between bins from the peak bin and its
    larger neighbour with the Hann window's exact main-lobe shape (the closed-form
    counterpart of a parabola on the log-PSD, without its bias). Peaks whose RMS amplitude
    is below ``min_amplitude`` are not reported: prominence is relative, so without a
    floor a line of micrometres per second squared stands out of a quiet spectrum as well
    as a squeak does out of a loud one.

    Parameters
    ----------
    values : numpy.ndarray
        Samples [unit], e.g. head acceleration [m/s^2].
    sample_rate_hz : float, optional
        Sampling rate [Hz]; with ``times_s`` it is the rate to resample to.
    times_s : numpy.ndarray, optional
        Sample times [s]; non-uniform times are resampled with :func:`resample_uniform`
        at ``sample_rate_hz`` (default: the median native rate).
    band_hz : tuple of float
        Band [Hz] in which peaks are picked (default audible squeak band 300-10 000 Hz).
    n_peaks : int
        Number of peaks reported (NaN-padded).
    prominence_db : float
        Minimum prominence of a peak [dB].
    method : {"welch", "fft"}
        Spectral estimator.
    segment_s : float, optional
        Welch segment length [s]; ignored by ``"fft"``.
    min_amplitude : float
        Smallest RMS amplitude [unit] of a reported peak (default 0: every prominent peak).

    Returns
    -------
    SqueakSpectrum
        Spectrum, peaks and dominant frequency. A zero or constant signal has no peaks
        and a NaN dominant frequency, nor has one whose peaks are all below
        ``min_amplitude``.

    Examples
    --------
    >>> t = np.arange(50000) / 50000.0
    >>> s = squeak_spectrum(np.sin(2 * np.pi * 1234.5 * t), sample_rate_hz=50000.0)
    >>> bool(abs(s.dominant_frequency_hz - 1234.5) < 1.0)
    True
    """
    if not min_amplitude >= 0.0:
        raise ValueError(f"min_amplitude must be >= 0, got {min_amplitude}.")
    x, rate_hz = _uniform_series(values, sample_rate_hz, times_s)
    if x.ndim != 1 or x.size < 8:
        raise ValueError(f"values must be 1-D with at least 8 samples, got shape {x.shape}.")
    if method == "welch":
        nperseg = _segment_samples(segment_s, DEFAULT_SEGMENT_S, rate_hz, x.size)
    elif method == "fft":
        nperseg = x.size
    else:
        raise ValueError(f"method must be 'welch' or 'fft', got {method!r}.")
    window = signal.get_window("hann", nperseg)
    freqs, psd = welch_psd(x, rate_hz, window, noverlap=nperseg // 2)
    peak_f = np.full(n_peaks, np.nan)
    peak_a = np.full(n_peaks, np.nan)
    enbw_hz = _enbw_hz(window, rate_hz)
    if _is_silent(x):
        return SqueakSpectrum(freqs, psd, peak_f, peak_a, float("nan"), enbw_hz)

    # Bins more than 120 dB below the strongest are rounding noise, not spectral structure:
    # clipping them flat gives their wiggles no prominence.
    floor = np.max(psd) * DYNAMIC_RANGE
    db = 10.0 * np.log10(np.maximum(psd, floor))
    in_band = np.flatnonzero((freqs >= band_hz[0]) & (freqs <= band_hz[1]))
    if in_band.size < 3:
        return SqueakSpectrum(freqs, psd, peak_f, peak_a, float("nan"), enbw_hz)
    lo, hi = in_band[0], in_band[-1] + 1
    found, _ = signal.find_peaks(db[lo:hi], prominence=prominence_db)
    found = found + lo
    found = found[(found > 0) & (found < freqs.size - 1)]
    refined_f, amplitude = _refine_hann_peaks(freqs, psd, found, window, rate_hz)
    loud = amplitude >= min_amplitude
    refined_f, amplitude = refined_f[loud], amplitude[loud]
    order = np.argsort(-amplitude, kind="stable")[:n_peaks]
    peak_f[: order.size] = refined_f[order]
    peak_a[: order.size] = amplitude[order]
    dominant = float(peak_f[0]) if order.size else float("nan")
    return SqueakSpectrum(freqs, psd, peak_f, peak_a, dominant, enbw_hz)


def squeak_spectrogram(
    values: np.ndarray,
    sample_rate_hz: float,
    band_hz: tuple[float, float] = DEFAULT_BAND_HZ,
    segment_s: float = DEFAULT_SPECTROGRAM_SEGMENT_S,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Spectrogram (Hann, 50 % overlap) of a uniformly sampled series, cut to ``band_hz``.

    Divide the returned times by the gait period to read it over the gait phase.

    Parameters
    ----------
    values : numpy.ndarray
        Samples [unit].
    sample_rate_hz : float
        Sampling rate [Hz].
    band_hz : tuple of float
        Frequency band kept [Hz].
    segment_s : float
        Segment length [s] (default 0.02 s: 50 Hz resolution).

    Returns
    -------
    times_s : numpy.ndarray
        Segment centres [s] from the first sample, shape (n_t,).
    frequencies_hz : numpy.ndarray
        Frequencies inside the band [Hz], shape (n_f,).
    power : numpy.ndarray
        Power spectral density [unit^2/Hz], shape (n_f, n_t).
    """
    x = np.asarray(values, dtype=float)
    nperseg = _segment_samples(segment_s, DEFAULT_SPECTROGRAM_SEGMENT_S, sample_rate_hz, x.size)
    freqs, times, power = signal.spectrogram(
        x,
        fs=sample_rate_hz,
        window="hann",
        nperseg=nperseg,
        noverlap=nperseg // 2,
        detrend="constant",
        scaling="density",
        mode="psd",
    )
    keep = (freqs >= band_hz[0]) & (freqs <= band_hz[1])
    return times, freqs[keep], power[keep]
