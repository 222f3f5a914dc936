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
* Response class: :func:`hipstudy.analysis.classify.classify_model` on the model's own
  evidence, all in the per-case Dataset: the stroboscopic section (state at every kept
  gait-cycle start), judged periodic at the solver's precision
  (:func:`~hipstudy.analysis.classify.section_tolerance`), the largest Lyapunov
  exponent λ₁ ± its 95 % interval from the tangent-linear equations, the largest
  Floquet multiplier of the last cycle, and the 0-1 test and spectral lines of the
  tangential acceleration ẍ (which carries the squeak vibration). A run too short to
  show a repeating section is called a transient, with the cycles a converged verdict
  needs (``cycles_needed``), never a confident label.
* A spatial case (``model=spatial``, SPEC §10) gets the same analyses on its components:
  squeak peaks of ẍ, ÿ and z̈ merged, its six-component section (e, ė at t = nT), the 0-1
  test and spectral lines of ẍ, and λ₁ ± its interval and the Floquet multiplier |μ_max|
  of the last cycle from the spatial kernel's tangent-linear equations. Rim contact
  adds the fraction of time on the rim, the longest rim episode, the peak rim force and
  the largest contact polar angle.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from omegaconf import DictConfig

from hipstudy.analysis.classify import Classification, classify_model, section_tolerance
from hipstudy.analysis.contact import contact_statistics
from hipstudy.analysis.spectrum import SqueakSpectrum, squeak_spectrum
from hipstudy.analysis.stickslip import stick_mask, stick_slip_fractions
from hipstudy.physics.gait import whole_cycles
from hipstudy.variables import UNRESOLVED, attrs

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


SECTION_STATE = ("section_x", "section_y", "section_vx", "section_vy")
"""The stroboscopic section's components in the per-case Dataset (see simulate.py)."""
SPATIAL_SECTION_STATE = ("section_x", "section_y", "section_z", "section_vx", "section_vy",
                         "section_vz")
"""The same for a spatial case: positions first, then velocities."""


def _section(ds: xr.Dataset) -> np.ndarray | None:
    """The kept section points (n_points, 4 or 6), oldest first; None without a section."""
    names = SPATIAL_SECTION_STATE if "section_z" in ds else SECTION_STATE
    if not all(name in ds for name in names):
        return None
    section = np.column_stack([np.asarray(ds[name].values, dtype=float)
                               for name in names])
    section = section[np.isfinite(section).all(axis=1)]
    return section if len(section) else None


def _classify(ds: xr.Dataset, cfg: DictConfig, valid: slice, rate_hz: float) -> Classification:
    """The model's response class from its section, λ₁ ± interval, |μ_max| and ẍ."""
    forced = cfg.gait.name != "constant" and bool(cfg.gait.get("periodic", True))
    period = float(ds.attrs["gait_period_s"])
    sol = cfg.solver
    duration = sol.duration_s if sol.duration_s is not None else sol.cycles * period
    section = _section(ds)
    tolerance = None if section is None else section_tolerance(
        section, float(sol.rtol), float(sol.atol_position_m), float(sol.atol_velocity_m_s))

    def scalar(name: str) -> float | None:
        value = float(ds[name]) if name in ds else np.nan
        return value if np.isfinite(value) else None

    return classify_model(
        section, tolerance, scalar("lyapunov_exponent"), scalar("lyapunov_ci_halfwidth"),
        scalar("floquet_multiplier"), ds["ax"].values[valid], 1.0 / rate_hz,
        period if forced else None, whole_cycles(duration, period))


def analyse_case(ds: xr.Dataset, cfg: DictConfig) -> xr.Dataset:
    """Add squeak peaks, stick/slip, contact statistics and the response class to ``ds``.

    Parameters
    ----------
    ds : xarray.Dataset
        A per-case Dataset from :func:`hipstudy.solver.dataset.trajectory_dataset`.
    cfg : DictConfig
        The case's composed config (``analysis`` and ``friction`` groups are read).

    Returns
    -------
    xarray.Dataset
        ``ds`` with the analysis variables (units in attrs) and a ``peak`` dimension.
    """
    an = cfg.analysis
    valid = _valid_prefix(ds)
    times = ds["time"].values[valid]
    rate_hz = float(cfg.solver.sample_rate_hz)
    n_peaks = int(an.n_peaks)
    band = (float(an.band_hz[0]), float(an.band_hz[1]))
    floor = float(an.squeak_floor_m_s2)
    penetration = ds["penetration"].values[valid]
    in_contact = ds["in_contact"].values[valid]
    threshold = an.stick_threshold_m_s or cfg.friction.regularization_velocity_m_s

    spatial = "rim_contact" in ds
    out: dict[str, tuple] = {}
    stick = np.zeros(ds.sizes["time"], dtype=bool)
    stick[valid] = stick_mask(in_contact, ds["sliding_velocity"].values[valid], threshold)
    out["stick"] = ("time", stick, attrs("stick", threshold_m_s=float(threshold)))

    enough = times.size >= 64
    spectra = [
        squeak_spectrum(ds[name].values[valid], sample_rate_hz=rate_hz, band_hz=band,
                        n_peaks=n_peaks, prominence_db=float(an.prominence_db),
                        min_amplitude=floor)
        for name in (("ax", "ay", "az") if spatial else ("ax", "ay"))
    ] if enough else []
    freqs, amps = merge_peaks(spectra, n_peaks) if spectra else (np.full(n_peaks, np.nan),) * 2
    out["peak_frequency"] = ("peak", freqs, attrs("peak_frequency"))
    out["peak_amplitude"] = ("peak", amps, attrs("peak_amplitude"))
    out["dominant_frequency"] = ((), freqs[0], attrs("dominant_frequency"))
    out["squeak_amplitude"] = ((), amps[0], attrs("squeak_amplitude"))
    for axis, spectrum in zip("xy", spectra, strict=False):
        name = f"dominant_frequency_{axis}"
        out[name] = ((), spectrum.dominant_frequency_hz, attrs(name))

    stats = contact_statistics(times, penetration, ds["normal_force"].values[valid], in_contact)
    stick_fraction, slip_fraction = stick_slip_fractions(in_contact, stick[valid])
    scalars = {
        "max_penetration": stats["max_penetration_m"],
        "peak_normal_force": stats["peak_normal_force_n"],
        "contact_fraction": stats["contact_fraction"],
        "mean_contact_duration": stats["mean_contact_duration_s"],
        "stick_fraction": stick_fraction,
        "slip_fraction": slip_fraction,
    }
    for name, value in scalars.items():
        out[name] = ((), value, attrs(name))

    result = _classify(ds, cfg, valid, rate_hz) if enough else None
    out["response_class"] = ((), result.label if result else UNRESOLVED,
                            attrs("response_class"))
    reason = result.reason if result else "too few samples"
    out["classification_reason"] = ((), reason, attrs("classification_reason"))
    out["k_01"] = ((), result.k_01 if result else np.nan, attrs("k_01"))
    out["section_period"] = ((), float(result.section_period) if result and
                             result.section_period else np.nan, attrs("section_period"))
    out["cycles_needed"] = ((), float(result.cycles_needed) if result and
                            result.cycles_needed else np.nan, attrs("cycles_needed"))
    if spatial:
        out.update(_rim_statistics(ds, valid, in_contact))
    return _with_variables(ds, {"peak": ("peak", np.arange(n_peaks), {"long_name": "peak rank"}),
                                **out})


def _with_variables(ds: xr.Dataset, variables: dict[str, tuple]) -> xr.Dataset:
    """``ds`` with ``variables`` (name → (dims, values, attrs)) added in one merge.

    A Dataset of :class:`xarray.Variable` merged once: ``assign_coords`` then ``assign``
    of the tuples cost ~8 ms per case, this ~2 ms, for the identical Dataset (``peak``,
    named after its dimension, becomes its index coordinate as before).
    """
    return ds.merge(xr.Dataset({name: xr.Variable(*spec) for name, spec in variables.items()}))


def _rim_statistics(ds: xr.Dataset, valid: slice, in_contact: np.ndarray) -> dict[str, tuple]:
    """Rim-contact fraction [1], longest rim episode [s], peak rim force [N] and the
    largest contact polar angle [degree] of a spatial case."""
    rim = np.asarray(ds["rim_contact"].values[valid], dtype=bool)
    dt = float(ds["time"].values[1] - ds["time"].values[0]) if ds.sizes["time"] > 1 else 0.0
    longest = 0
    if rim.any():
        edges = np.diff(np.concatenate([[0], rim.astype(np.int8), [0]]))
        longest = int(np.max(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)))
    force = np.asarray(ds["normal_force"].values[valid], dtype=float)
    polar = np.asarray(ds["contact_polar_angle"].values[valid], dtype=float)
    values = {
        "rim_contact_fraction": float(rim.mean()) if rim.size else np.nan,
        "rim_contact_duration": longest * dt,
        "peak_rim_force": float(force[rim].max()) if rim.any() else 0.0,
        "max_contact_polar_angle": float(polar[in_contact].max()) if in_contact.any()
        else np.nan,
    }
    return {name: ((), value, attrs(name)) for name, value in values.items()}
