"""Analysis of one simulated hip case: the scalars and per-peak results added to its Dataset.

This is the only analysis module that knows the per-case Dataset layout; everything it
calls works on plain arrays.

Choices
-------
* Squeak peaks are those of the acceleration *vector*: the spectra of ẍ and ÿ are
  analysed separately and their peaks merged by amplitude (a peak found in both, within
  1 %, counts once with the larger amplitude). ``|a|`` is not used: rectifying a vector
  doubles frequencies.
* Stick: in contact and |v_t| < ``analysis.stick_threshold_m_s`` (default: the friction
  regularisation velocity v_ε, below which the regularised law acts as stuck).
* Response class: :func:`hipstudy.analysis.classify.classify_series` on the tangential
  acceleration ẍ, with the model's largest Lyapunov exponent (tangent-linear, from the
  kernel: ``lyapunov_exponent`` of the per-case Dataset) as evidence and the
  gait period as forcing period (stroboscopic sections are used when ``solver.cycles``
  gives at least 16 periods). ẍ carries the squeak vibration; the penetration δ(t) is
  dominated by the slow quasi-static gait load, so the oversampling guard decimates it
  to a few samples. Over a single gait cycle the response is not stationary (the load
  and sliding speed change through the cycle): the 0-1 test then tends to call it
  chaotic while a negative Lyapunov exponent says regular, and the class is honestly
  ``unresolved`` — simulate more cycles for a stroboscopic verdict.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from omegaconf import DictConfig

from hipstudy.analysis.classify import classify_series
from hipstudy.analysis.contact import contact_statistics
from hipstudy.analysis.spectrum import SqueakSpectrum, squeak_spectrum
from hipstudy.analysis.stickslip import stick_mask, stick_slip_fractions

SAME_PEAK_RTOL = 0.01
"""Peaks of ẍ and ÿ closer than this relative distance are one peak."""


def merge_peaks(spectra: list[SqueakSpectrum], n_peaks: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``n_peaks`` strongest distinct peaks of several spectra, NaN-padded.

    Returns
    -------
    frequencies_hz, amplitudes : ndarray
        Sorted by amplitude, descending.
    """
    freqs = np.concatenate([s.peak_frequencies_hz for s in spectra])
    amps = np.concatenate([s.peak_amplitudes for s in spectra])
    keep = np.isfinite(freqs)
    order = np.argsort(-amps[keep])
    freqs, amps = freqs[keep][order], amps[keep][order]
    chosen_f: list[float] = []
    chosen_a: list[float] = []
    for f, a in zip(freqs, amps, strict=True):
        if all(abs(f - g) > SAME_PEAK_RTOL * g for g in chosen_f):
            chosen_f.append(f)
            chosen_a.append(a)
    out_f = np.full(n_peaks, np.nan)
    out_a = np.full(n_peaks, np.nan)
    n = min(n_peaks, len(chosen_f))
    out_f[:n] = chosen_f[:n]
    out_a[:n] = chosen_a[:n]
    return out_f, out_a


def _valid_prefix(ds: xr.Dataset) -> slice:
    """Samples before the first NaN (a failed case is analysed up to its failure)."""
    finite = np.isfinite(ds["penetration"].values)
    n = int(np.argmin(finite)) if not finite.all() else finite.size
    return slice(0, n)


def analyse_case(ds: xr.Dataset, cfg: DictConfig,
                 lyapunov_exponent: float | None = None) -> xr.Dataset:
    """Add squeak peaks, stick/slip, contact statistics and the response class to ``ds``.

    Parameters
    ----------
    ds : xarray.Dataset
        A per-case Dataset from :func:`hipstudy.solver.simulate.trajectory_dataset`.
    cfg : DictConfig
        The case's composed config (``analysis`` and ``friction`` groups are read).
    lyapunov_exponent : float, optional
        Largest Lyapunov exponent of the case [1/s]; by default the Dataset's
        ``lyapunov_exponent`` (NaN if not computed).

    Returns
    -------
    xarray.Dataset
        ``ds`` with the analysis variables (units in attrs) and a ``peak`` dimension.
    """
    an = cfg.analysis
    if lyapunov_exponent is None:
        lyapunov_exponent = float(ds["lyapunov_exponent"]) if "lyapunov_exponent" in ds else np.nan
    valid = _valid_prefix(ds)
    times = ds["time"].values[valid]
    rate_hz = float(cfg.solver.sample_rate_hz)
    n_peaks = int(an.n_peaks)
    band = (float(an.band_hz[0]), float(an.band_hz[1]))
    penetration = ds["penetration"].values[valid]
    in_contact = ds["in_contact"].values[valid]
    threshold = an.stick_threshold_m_s or cfg.friction.regularization_velocity_m_s

    out: dict[str, tuple] = {}
    stick = np.zeros(ds.sizes["time"], dtype=bool)
    stick[valid] = stick_mask(in_contact, ds["sliding_velocity"].values[valid], threshold)
    out["stick"] = ("time", stick, {"long_name": "stick: in contact and |v_t| < threshold",
                                   "threshold_m_s": float(threshold)})

    enough = times.size >= 64
    spectra = [
        squeak_spectrum(ds[name].values[valid], sample_rate_hz=rate_hz, band_hz=band,
                        n_peaks=n_peaks, prominence_db=float(an.prominence_db))
        for name in ("ax", "ay")
    ] if enough else []
    freqs, amps = merge_peaks(spectra, n_peaks) if spectra else (np.full(n_peaks, np.nan),) * 2
    out["peak_frequency"] = ("peak", freqs, {"units": "Hz", "long_name": "squeak peak frequency"})
    out["peak_amplitude"] = ("peak", amps, {
        "units": "m/s^2", "long_name": "RMS acceleration of the squeak peak"})
    out["dominant_frequency"] = ((), freqs[0], {
        "units": "Hz", "long_name": "strongest squeak peak of the head acceleration"})
    out["squeak_amplitude"] = ((), amps[0], {
        "units": "m/s^2", "long_name": "RMS acceleration of the strongest squeak peak"})
    for axis, spectrum in zip("xy", spectra, strict=False):
        out[f"dominant_frequency_{axis}"] = ((), spectrum.dominant_frequency_hz, {
            "units": "Hz", "long_name": f"strongest squeak peak of a{axis}"})

    stats = contact_statistics(times, penetration, ds["normal_force"].values[valid], in_contact)
    stick_fraction, slip_fraction = stick_slip_fractions(in_contact, stick[valid])
    scalars = {
        "max_penetration": (stats["max_penetration_m"], "m", "maximum penetration"),
        "peak_normal_force": (stats["peak_normal_force_n"], "N", "peak normal contact force"),
        "contact_fraction": (stats["contact_fraction"], "1", "fraction of time in contact"),
        "mean_contact_duration": (stats["mean_contact_duration_s"], "s",
                                  "mean duration of a contact episode"),
        "stick_fraction": (stick_fraction, "1", "stick fraction of contact time"),
        "slip_fraction": (slip_fraction, "1", "slip fraction of contact time"),
    }
    for name, (value, units, description) in scalars.items():
        out[name] = ((), value, {"units": units, "long_name": description})

    period = float(ds.attrs["gait_period_s"])
    result = classify_series(ds["ax"].values[valid], 1.0 / rate_hz, forcing_period=period,
                             lyapunov_exponent=lyapunov_exponent) if enough else None
    out["response_class"] = ((), result.label if result else "unresolved",
                            {"long_name": "periodic / quasi-periodic / chaotic / unresolved"})
    out["classification_reason"] = ((), result.reason if result else "too few samples")
    out["k_01"] = ((), result.k_01 if result else np.nan, {
        "units": "1", "long_name": "Gottwald-Melbourne 0-1 test K of the tangential acceleration"})
    ds = ds.assign_coords(peak=("peak", np.arange(n_peaks), {"long_name": "peak rank"}))
    return ds.assign(out)  # one merge: assigning variables one by one costs ~1.5 ms each
