"""The per-case analysis wired into simulate(): peak merging and the result variables."""

import numpy as np
import pytest
from scipy import signal

import hipstudy
from hipstudy.analysis.case import merge_peaks
from hipstudy.analysis.classify.rules import DEFAULT_VERDICT_CYCLES
from hipstudy.analysis.spectrum import SqueakSpectrum


def _spectrum(freqs, amps):
    return SqueakSpectrum(np.empty(0), np.empty(0), np.array(freqs, float),
                          np.array(amps, float), freqs[0])


def test_merge_peaks_keeps_strongest_distinct_peaks():
    # 1000 Hz in both components (0.5 % apart, inside the 1 % rule) counts once, with the
    # larger amplitude; NaN padding is ignored and the output is NaN-padded to n_peaks.
    x = _spectrum([1000.0, 3000.0, np.nan], [5.0, 1.0, np.nan])
    y = _spectrum([1005.0, 2000.0, np.nan], [7.0, 2.0, np.nan])
    freqs, amps = merge_peaks([x, y], 4)
    np.testing.assert_array_equal(freqs[:3], [1005.0, 2000.0, 3000.0])
    np.testing.assert_array_equal(amps[:3], [7.0, 2.0, 1.0])
    assert np.isnan(freqs[3]) and np.isnan(amps[3])


@pytest.fixture(scope="module")
def short_case():
    return hipstudy.simulate(["solver.duration_s=0.1", "analysis.n_peaks=4"])


def test_simulate_adds_analysis_with_units(short_case):
    ds = short_case
    assert ds.sizes["peak"] == 4
    # SI units of each quantity (tests/test_variables.py checks every attr against the table).
    units = {"max_penetration": "m", "peak_normal_force": "N", "dominant_frequency": "Hz",
             "peak_frequency": "Hz", "lyapunov_exponent": "1/s", "contact_fraction": "1"}
    assert {name: ds[name].attrs.get("units") for name in units} == units
    # The head is pushed into the dome by >= 300 N from t = 0: in contact ~always.
    assert ds["contact_fraction"].item() > 0.99
    assert ds["stick_fraction"].item() + ds["slip_fraction"].item() == pytest.approx(1.0)
    # Stick is defined as in contact and |v_t| below the regularisation velocity (1 mm/s).
    vt = np.abs(ds["sliding_velocity"].values)
    assert np.all(vt[ds["stick"].values] < 1e-3)
    # 0.1 s of a 1 s gait cycle: no section point after the first cycle, so model rule 2
    # ("transient: the first gait cycle"); λ₁'s interval includes 0 here (measured 28.5 ±
    # 71 1/s), so no decay rate says how long to run and the default 8 cycles are asked.
    assert ds["response_class"].item() == "unresolved"
    assert ds["classification_reason"].item().startswith("transient: the first gait cycle")
    assert ds["cycles_needed"].item() == DEFAULT_VERDICT_CYCLES == 8
    # The dominant frequency is the first merged peak: within one bin (10 Hz: 0.1 s at
    # 50 kHz in one segment) of the strongest bin in the 300-10 000 Hz band of scipy's
    # Hann periodogram of ax and ay (measured 1586.3 Hz against the 1590 Hz bin); the
    # refinement between bins moves it by less than a bin.
    assert ds["dominant_frequency"].item() == ds["peak_frequency"].values[0]
    strongest = []
    for name in ("ax", "ay"):
        x = ds[name].values
        freqs, psd = signal.welch(x - x.mean(), fs=50_000.0, window="hann", nperseg=5000)
        band = (freqs >= 300.0) & (freqs <= 10_000.0)
        strongest.append((psd[band].max(), freqs[band][np.argmax(psd[band])]))
    assert ds["dominant_frequency"].item() == pytest.approx(max(strongest)[1], abs=10.0)


def test_lyapunov_and_section_variables():
    # The frictionless head at rest under a constant 3000 N load (tests/solver/
    # test_lyapunov.py checks all four exponents against the Jacobian's eigenvalues): its
    # tangential pendulum mode is undamped, so λ₁ = 0 up to the finite-time bound
    # ln(2.4) / 24 ms ~ 36 1/s (measured +28.06 1/s); the radial pair decays at
    # -17 142 1/s (measured -17 002 and -17 194).
    ds = hipstudy.simulate(["gait=constant", "friction=none", "solver.duration_s=0.03",
                            "analysis.lyapunov_exponents=4", "analysis.lyapunov_interval_s=1e-4",
                            "analysis.lyapunov_transient_fraction=0.2"])
    assert abs(ds["lyapunov_exponent"].item()) < 36.0
    assert ds["lyapunov_exponent"].item() == ds["lyapunov_spectrum"].values[0]
    radial = np.sort(ds["lyapunov_spectrum"].values)[:2]
    np.testing.assert_allclose(radial, -17142.0, rtol=0.02)
    # The true λ₁ is 0: its confidence interval must contain it (measured 28.06 ± 171 1/s).
    assert abs(ds["lyapunov_exponent"].item()) <= ds["lyapunov_ci_halfwidth"].item()
    units = {"lyapunov_exponent": "1/s", "lyapunov_ci_halfwidth": "1/s",
             "lyapunov_spectrum": "1/s", "floquet_exponent": "1/s", "section_x": "m",
             "section_vy": "m/s", "section_time": "s"}
    assert {name: ds[name].attrs.get("units") for name in units} == units
    # A constant load has no period: no stroboscopic section and no Floquet multiplier,
    # but the per-case dims keep the sizes the config fixes (the store needs them).
    assert ds.sizes["cycle"] == 20 and ds.sizes["period"] == 1 and ds.sizes["exponent"] == 4
    assert np.all(np.isnan(ds["section_x"].values)) and np.isnan(ds["floquet_multiplier"].item())


def test_frictionless_walking_has_no_squeak_above_the_floor():
    # Without friction nothing drives the head along the cup: what the spectrum shows in
    # the band is numerical noise whose lines move with the step sequence (a 0.2 s case:
    # 8.6 kHz at 7.5e-5 m/s^2 RMS with the tangent equations). Prominence alone calls it a
    # squeak; the default floor (1e-3 m/s^2 RMS, 13x the loudest line) does not.
    unfloored = hipstudy.simulate(["friction=none", "solver.duration_s=0.2",
                                   "analysis.squeak_floor_m_s2=0"])
    amplitudes = unfloored["peak_amplitude"].values
    assert np.isfinite(unfloored["dominant_frequency"].item())
    assert np.nanmax(amplitudes) < 1e-3
    ds = hipstudy.simulate(["friction=none", "solver.duration_s=0.2"])
    assert np.isnan(ds["dominant_frequency"].item())
    assert np.isnan(ds["squeak_amplitude"].item())
    assert np.all(np.isnan(ds["peak_frequency"].values))
    assert np.isnan(ds["dominant_frequency_y"].item())
    # The floor only removes peaks: the rest of the analysis is the same case's.
    assert ds["max_penetration"].item() == unfloored["max_penetration"].item()
