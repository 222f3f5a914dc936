"""Squeak spectrum, resampling and spectrogram on synthetic signals with known tones."""

import numpy as np
import pytest
from scipy import signal

from hipstudy.analysis.spectrum import (
    resample_uniform,
    squeak_spectrogram,
    squeak_spectrum,
    welch_psd,
)

RATE_HZ = 50_000.0
TONES_HZ = (1234.5, 5678.9)
AMPLITUDES = (1.0, 0.5)


def _tones(times_s, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    x = sum(a * np.sin(2 * np.pi * f * times_s) for f, a in zip(TONES_HZ, AMPLITUDES, strict=True))
    return x + noise * rng.standard_normal(times_s.size)


def test_tones_in_noise_found_within_one_bin_and_half_a_percent():
    t = np.arange(int(RATE_HZ)) / RATE_HZ
    spec = squeak_spectrum(_tones(t, noise=0.2), sample_rate_hz=RATE_HZ)
    bin_hz = spec.frequencies_hz[1] - spec.frequencies_hz[0]
    found = np.sort(spec.peak_frequencies_hz[np.isfinite(spec.peak_frequencies_hz)])
    # Exactly the two tones: the 0.2 noise floor is ~40 dB below them and Welch averaging of
    # 19 segments keeps its fluctuations far below the 10 dB prominence threshold.
    assert found.size == 2
    for f_found, f_true in zip(found, TONES_HZ, strict=True):
        # Issue acceptance: within one bin, and after the log-parabola refinement within 0.5 %.
        assert abs(f_found - f_true) < bin_hz
        assert abs(f_found - f_true) < 0.005 * f_true
    # Sorted by amplitude: the 1.0 tone first.
    assert spec.dominant_frequency_hz == pytest.approx(TONES_HZ[0], rel=0.005)
    # RMS amplitude A/sqrt(2); the Hann-lobe correction undoes the scalloping loss (up to
    # 15 % uncorrected); 1 % leaves room for the noise in the three bins it reads.
    amplitudes = spec.peak_amplitudes[:2]
    assert amplitudes == pytest.approx(np.array(AMPLITUDES) / np.sqrt(2), rel=0.01)
    assert np.all(np.isnan(spec.peak_frequencies_hz[2:]))


@pytest.mark.parametrize(("n", "nperseg"), [(50_001, 5_000), (50_001, 5_001), (1_000, 1_000),
                                             (999, 999), (30, 8), (12_345, 17)])
def test_welch_psd_is_scipys_estimate(n, nperseg):
    # The vectorised Welch is scipy.signal.welch (constant detrend, density, one-sided):
    # same frequencies exactly and PSD to 1e-12 of its peak, the rounding of two
    # summation orders over <= 10^5 products (measured <= 3e-15). Even and odd segment
    # lengths (the Nyquist bin), one segment and many, a mean and a tone on the noise.
    rng = np.random.default_rng(n + nperseg)
    x = 3.0 + np.sin(0.3 * np.arange(n)) + rng.standard_normal(n)
    window = signal.get_window("hann", nperseg)
    expected_f, expected = signal.welch(x, fs=RATE_HZ, window=window, nperseg=nperseg,
                                        noverlap=nperseg // 2, detrend="constant",
                                        scaling="density")
    freqs, psd = welch_psd(x, RATE_HZ, window, noverlap=nperseg // 2)
    np.testing.assert_array_equal(freqs, expected_f)
    np.testing.assert_allclose(psd, expected, rtol=0, atol=1e-12 * expected.max())


def test_refinement_beats_bin_resolution():
    t = np.arange(int(RATE_HZ)) / RATE_HZ
    spec = squeak_spectrum(_tones(t), sample_rate_hz=RATE_HZ)
    bin_hz = spec.frequencies_hz[1] - spec.frequencies_hz[0]
    # Off-bin tones (1234.5 Hz is 0.45 bins from a 10 Hz bin centre): the Hann-lobe formula
    # is exact for a lone tone, so only the other tone's sidelobes (-31 dB and falling, 440
    # bins away) bias it; 0.01 bins is two orders of magnitude better than the raw bin.
    assert spec.dominant_frequency_hz == pytest.approx(TONES_HZ[0], abs=0.01 * bin_hz)
    assert spec.peak_amplitudes[0] == pytest.approx(AMPLITUDES[0] / np.sqrt(2), rel=1e-3)


def test_single_window_fft_method_on_clean_tones():
    t = np.arange(20_000) / RATE_HZ
    spec = squeak_spectrum(_tones(t), sample_rate_hz=RATE_HZ, method="fft")
    found = np.sort(spec.peak_frequencies_hz[:2])
    # One 0.4 s Hann window: 2.5 Hz bins; refinement within 0.5 % as for Welch.
    assert found == pytest.approx(np.array(TONES_HZ), rel=0.005)


@pytest.mark.parametrize("seed", range(5))
def test_white_noise_has_no_peak_above_the_prominence_threshold(seed):
    noise = np.random.default_rng(seed).standard_normal(int(RATE_HZ))
    spec = squeak_spectrum(noise, sample_rate_hz=RATE_HZ)
    # Averaged over 19 half-overlapping segments, the log-PSD of white noise fluctuates by
    # ~1-2 dB per bin, so a 10 dB prominence never triggers.
    assert np.all(np.isnan(spec.peak_frequencies_hz))
    assert np.isnan(spec.dominant_frequency_hz)


def test_peaks_are_picked_only_inside_the_band():
    t = np.arange(int(RATE_HZ)) / RATE_HZ
    x = np.sin(2 * np.pi * 100.0 * t) + 0.1 * np.sin(2 * np.pi * 3000.0 * t)
    spec = squeak_spectrum(x, sample_rate_hz=RATE_HZ, band_hz=(300.0, 10_000.0))
    # The strong 100 Hz tone is below the audible band; only the 3 kHz line is a squeak peak.
    assert spec.dominant_frequency_hz == pytest.approx(3000.0, rel=1e-3)
    assert np.count_nonzero(np.isfinite(spec.peak_frequencies_hz)) == 1


@pytest.mark.parametrize("constant", [0.0, 3.7])
def test_zero_and_constant_signals_have_no_peaks(constant):
    spec = squeak_spectrum(np.full(10_000, constant), sample_rate_hz=RATE_HZ)
    # No fluctuation, no squeak: NaN peaks and dominant frequency, no divide warnings
    # (pytest turns warnings into errors).
    assert np.all(np.isnan(spec.peak_frequencies_hz))
    assert np.all(np.isnan(spec.peak_amplitudes))
    assert np.isnan(spec.dominant_frequency_hz)


def _jittered_times(rate_hz, duration_s, seed=1):
    rng = np.random.default_rng(seed)
    n = int(rate_hz * duration_s)
    return (np.arange(n) + rng.uniform(-0.3, 0.3, n)) / rate_hz


@pytest.mark.parametrize("native_rate_hz", [RATE_HZ, 4 * RATE_HZ])
def test_non_uniform_times_give_the_same_peaks(native_rate_hz):
    uniform_t = np.arange(int(RATE_HZ)) / RATE_HZ
    reference = squeak_spectrum(_tones(uniform_t), sample_rate_hz=RATE_HZ)
    t = _jittered_times(native_rate_hz, 1.0)
    spec = squeak_spectrum(_tones(t), times_s=t, sample_rate_hz=RATE_HZ)
    # The spline is 4th-order accurate (relative error < 1e-3 at 5.7 kHz sampled at
    # 50 kHz), so the peaks match the uniform ones to a hundredth of a 10 Hz bin and the
    # amplitudes to 0.5 %.
    assert spec.peak_frequencies_hz[:2] == pytest.approx(reference.peak_frequencies_hz[:2], abs=0.1)
    assert spec.peak_amplitudes[:2] == pytest.approx(reference.peak_amplitudes[:2], rel=0.005)


def test_resample_uniform_is_accurate_and_antialiased():
    t = _jittered_times(4 * RATE_HZ, 0.2)
    interior = slice(200, -200)
    tone = np.sin(2 * np.pi * 1000.0 * t)
    times, resampled = resample_uniform(tone, t, RATE_HZ)
    assert np.allclose(np.diff(times), 1.0 / RATE_HZ)
    error = resampled[interior] - np.sin(2 * np.pi * 1000.0 * times[interior])
    # 200 samples per period: spline plus FIR pass-band ripple stay below 1e-3.
    assert np.max(np.abs(error)) < 1e-3
    # Add a 30 kHz tone, which the 50 kHz target grid cannot represent (it would alias to
    # 20 kHz at full amplitude): resample_poly's low-pass removes it; the residual, < 1 %,
    # is the spline's error on that tone (6.7 native samples per period) leaking in band.
    _, resampled = resample_uniform(tone + np.sin(2 * np.pi * 30_000.0 * t), t, RATE_HZ)
    error = resampled[interior] - np.sin(2 * np.pi * 1000.0 * times[interior])
    assert np.max(np.abs(error)) < 0.01


def test_spectrogram_tracks_a_frequency_change():
    t = np.arange(int(RATE_HZ)) / RATE_HZ
    x = np.where(t < 0.5, np.sin(2 * np.pi * 2000.0 * t), np.sin(2 * np.pi * 4000.0 * t))
    times, freqs, power = squeak_spectrogram(x, RATE_HZ)
    assert power.shape == (freqs.size, times.size)
    assert freqs.min() >= 300.0 and freqs.max() <= 10_000.0
    dominant = freqs[np.argmax(power, axis=0)]
    # 0.02 s segments: 50 Hz bins, so the column maxima sit on the tones to one bin.
    assert np.all(np.abs(dominant[times < 0.45] - 2000.0) <= 50.0)
    assert np.all(np.abs(dominant[times > 0.55] - 4000.0) <= 50.0)


def test_peaks_below_min_amplitude_are_not_reported_and_enbw_scales_a_tone():
    t = np.arange(int(RATE_HZ)) / RATE_HZ
    quiet = 1e-4 * np.sqrt(2) * np.sin(2 * np.pi * 3000.0 * t)  # 1e-4 RMS: below a 1e-3 floor
    loud = np.sqrt(2) * np.sin(2 * np.pi * 1234.5 * t)  # 1 RMS
    # Prominence alone keeps a tone of any level out of a silent background: the quiet tone
    # is a squeak peak until the floor is set, then the spectrum has none.
    alone = squeak_spectrum(quiet, sample_rate_hz=RATE_HZ)
    assert alone.dominant_frequency_hz == pytest.approx(3000.0, rel=1e-3)
    floored = squeak_spectrum(quiet, sample_rate_hz=RATE_HZ, min_amplitude=1e-3)
    assert np.isnan(floored.dominant_frequency_hz)
    assert np.all(np.isnan(floored.peak_frequencies_hz))
    # A floor between the two tones drops only the quiet one (the loud one stays first).
    both = squeak_spectrum(loud + quiet, sample_rate_hz=RATE_HZ, min_amplitude=1e-3)
    found = both.peak_frequencies_hz[np.isfinite(both.peak_frequencies_hz)]
    assert found == pytest.approx([1234.5], rel=1e-3)
    # enbw_hz: a tone of RMS A centred on a bin peaks at A^2 / enbw in the PSD. 3000 Hz is
    # bin 300 of the 10 Hz Welch grid; Hann's ENBW is 1.5 bins (15 Hz), to rounding.
    assert alone.enbw_hz == pytest.approx(15.0, rel=1e-3)
    assert np.max(alone.psd) == pytest.approx(1e-8 / alone.enbw_hz, rel=1e-6)
