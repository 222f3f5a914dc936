"""Per-case figure panels: trajectory, squeak spectrum, spectrogram, stick/slip, portraits.

Each ``draw_*`` function draws one panel into a given Axes from a per-case Dataset
(``hipstudy.simulate`` output or one grid point of a study); :func:`case_figure` puts
them together into one Figure per case. The numbers come from
:mod:`hipstudy.analysis`; only the penetration acceleration is derived here (see
:func:`penetration_acceleration`).
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from hipstudy.analysis.portraits import phase_portraits, trajectory_in_clearance
from hipstudy.analysis.spectrum import (
    DEFAULT_BAND_HZ,
    DYNAMIC_RANGE,
    squeak_spectrogram,
    squeak_spectrum,
)
from hipstudy.analysis.stickslip import stick_intervals
from hipstudy.config.units import M_TO_MM
from hipstudy.report.data import CaseGeometry
from hipstudy.report.style import OKABE_ITO, log_scale, new_figure, styled

PENETRATION_ACCELERATION_NOTE = (
    "δ̈ = n·q̈ + (t·q̇)²/r, the exact time derivative of δ̇ = n·q̇, from the stored "
    "accelerations (ax, ay: the model's right-hand side) and velocities"
)
"""How the penetration acceleration of the portrait is obtained (shown in reports)."""


def _valid(case: xr.Dataset) -> slice:
    """Samples before the first NaN: a failed case is drawn up to its failure."""
    finite = np.isfinite(np.asarray(case["x"].values, dtype=float))
    return slice(0, finite.size if finite.all() else int(np.argmin(finite)))


def _series(case: xr.Dataset, name: str) -> np.ndarray:
    return np.asarray(case[name].values, dtype=float)[_valid(case)]


def sample_rate_hz(case: xr.Dataset) -> float:
    """Sampling rate of the case's uniform time grid [Hz]."""
    times = np.asarray(case["time"].values, dtype=float)
    return 1.0 / float(np.median(np.diff(times)))


def penetration_acceleration(case: xr.Dataset) -> np.ndarray:
    """Penetration acceleration δ̈ [m/s^2] from the stored kinematics.

    With r = |q|, n = q / r and t = (-n_y, n_x), δ = r - c gives δ̇ = n·q̇ and

    .. math:: \\ddot\\delta = n\\cdot\\ddot q + (t\\cdot\\dot q)^2 / r

    (the second term is the centripetal part of the radial acceleration).
    """
    x, y = _series(case, "x"), _series(case, "y")
    vx, vy = _series(case, "vx"), _series(case, "vy")
    ax, ay = _series(case, "ax"), _series(case, "ay")
    r = np.hypot(x, y)
    r_safe = np.where(r > 0, r, 1.0)
    nx, ny = np.where(r > 0, x / r_safe, 0.0), np.where(r > 0, y / r_safe, 1.0)
    tangential_speed = -ny * vx + nx * vy
    return nx * ax + ny * ay + np.where(r > 0, tangential_speed**2 / r_safe, 0.0)


def draw_trajectory(ax: Axes, case: xr.Dataset, geometry: CaseGeometry) -> None:
    """Head-centre path inside the clearance circle, in units of the clearance c."""
    path = trajectory_in_clearance(_series(case, "x"), _series(case, "y"), geometry.clearance_m)
    ax.plot(path.circle_x, path.circle_y, color="0.4", lw=1.0, label="clearance circle")
    ax.plot(path.x, path.y, color=OKABE_ITO[0], lw=0.6, label="head centre")
    ax.plot(path.x[:1], path.y[:1], "o", color=OKABE_ITO[1], ms=4, label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("horizontal position x / c [-]")
    ax.set_ylabel("vertical position y / c [-]")
    ax.set_title(f"Head-centre trajectory (c = {geometry.clearance_m * 1e6:g} µm)")
    ax.legend(loc="lower center", ncols=3, fontsize=7)
    inset = ax.inset_axes((0.3, 0.3, 0.42, 0.4))
    inset.plot(path.x, path.y, color=OKABE_ITO[0], lw=0.4)
    inset.plot(path.circle_x, path.circle_y, color="0.4", lw=1.0)
    span = max(float(np.ptp(path.x)), float(np.ptp(path.y)), 1e-3) * 0.6
    centre_x, centre_y = float(np.mean(path.x)), float(np.mean(path.y))
    inset.set_xlim(centre_x - span, centre_x + span)
    inset.set_ylim(centre_y - span, centre_y + span)
    inset.set_xlabel("x / c [-] (zoom)", fontsize=7)
    inset.set_ylabel("y / c [-]", fontsize=7)
    inset.tick_params(labelsize=6)


def draw_spectrum(ax: Axes, case: xr.Dataset, band_hz: tuple[float, float] = DEFAULT_BAND_HZ,
                  floor_m_s2: float = 0.0) -> None:
    """Welch PSD of ẍ and ÿ with the case's stored squeak peaks marked.

    A positive ``floor_m_s2`` (``analysis.squeak_floor_m_s2``) is drawn as the PSD peak of
    a bin-centred tone of that RMS amplitude: lines well below it are not squeak peaks (an
    off-bin tone peaks up to 1.4 dB lower, the Hann scalloping the peak refinement undoes).
    """
    rate = sample_rate_hz(case)
    curves = []
    for name, label, colour in (("ax", "horizontal ẍ", OKABE_ITO[0]),
                                ("ay", "vertical ÿ", OKABE_ITO[1])):
        spectrum = squeak_spectrum(_series(case, name), sample_rate_hz=rate, band_hz=band_hz)
        keep = (spectrum.frequencies_hz >= band_hz[0]) & (spectrum.frequencies_hz <= band_hz[1])
        curves.append((spectrum.frequencies_hz[keep], spectrum.psd[keep], colour, label))
    floor_psd = floor_m_s2**2 / spectrum.enbw_hz if floor_m_s2 > 0.0 else np.nan
    # The axis spans 120 dB below the band's strongest bin (and the floor): a component
    # that is zero to rounding (ẍ of a symmetric case) lies along the bottom instead of
    # stretching the axis over 300 decades; with no motion at all, the floor alone sets it.
    top = max((float(np.max(c[1])) for c in curves if c[1].size), default=0.0)
    levels = [v for v in (top, floor_psd) if np.isfinite(v) and v > 0]
    bottom = top * DYNAMIC_RANGE if top > 0 else np.nan
    if np.isfinite(floor_psd):
        bottom = np.nanmin([bottom, floor_psd / (10.0 if top > 0 else 1000.0)])
    for freqs, psd, colour, label in curves:
        shown = np.maximum(psd, bottom if np.isfinite(bottom) else np.finfo(float).tiny)
        ax.plot(freqs, shown, lw=0.8, color=colour, label=label)
    if np.isfinite(floor_psd):
        ax.axhline(floor_psd, color="0.4", lw=0.8, ls=":",
                   label=f"squeak floor: a {floor_m_s2:g} m/s² RMS tone")
    log_scale(ax.yaxis)  # plain-text decades: the report draws with text.parse_math off
    if np.isfinite(bottom):
        ax.set_ylim(bottom, max(levels) * 10.0)
    peaks = np.asarray(case["peak_frequency"].values, dtype=float) if (
        "peak_frequency" in case.variables) else np.array([])
    peaks = peaks[np.isfinite(peaks)]
    label = "stored squeak peaks" if peaks.size else "no squeak peak found"
    ax.plot([], [], color=OKABE_ITO[3], lw=0.8, ls="--", label=label)
    for f in peaks:
        ax.axvline(f, color=OKABE_ITO[3], lw=0.8, ls="--")
        ax.text(f, 0.02, f" {f:.0f} Hz", rotation=90, fontsize=7, color=OKABE_ITO[3],
                transform=ax.get_xaxis_transform(), ha="right", va="bottom")
    ax.set_xlim(band_hz)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("acceleration PSD [(m/s²)²/Hz]")
    ax.set_title("Squeak spectrum (Welch, Hann)")
    ax.legend(loc="upper right")


def draw_spectrogram(ax: Axes, case: xr.Dataset, geometry: CaseGeometry,
                     band_hz: tuple[float, float] = DEFAULT_BAND_HZ) -> None:
    """Spectrogram of ÿ over the gait phase, in dB."""
    rate = sample_rate_hz(case)
    times, freqs, power = squeak_spectrogram(_series(case, "ay"), rate, band_hz=band_hz)
    t0 = float(case["time"].values[0])
    phase = (t0 + times) / geometry.gait_period_s
    floor = max(float(np.max(power)) * 1e-12, np.finfo(float).tiny) if power.size else 1.0
    db = 10.0 * np.log10(np.maximum(power, floor))
    if phase.size >= 2 and freqs.size >= 2:
        mesh = ax.pcolormesh(phase, freqs, db, shading="nearest", rasterized=True)
        ax.figure.colorbar(mesh, ax=ax, label="ÿ PSD [dB re 1 (m/s²)²/Hz]")
    ax.set_xlabel("gait phase t / T [-]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Spectrogram of ÿ over the gait cycle")


def draw_stick_slip(ax: Axes, case: xr.Dataset, geometry: CaseGeometry) -> None:
    """Contact and stick intervals over the gait phase as bars above the axial load curve."""
    times = np.asarray(case["time"].values, dtype=float)[_valid(case)]
    period = geometry.gait_period_s
    # Stores written before the rename (``load`` shadowed Dataset.load) call it ``load``.
    load = _series(case, "axial_load" if "axial_load" in case else "load")
    ax.plot(times / period, load, color="0.2", lw=1.0, label="axial load f_y")
    rows = (("in contact", "in_contact", OKABE_ITO[0], 0.90),
            ("stick", "stick", OKABE_ITO[3], 0.82))
    for label, name, colour, bottom in rows:
        flags = np.asarray(case[name].values, dtype=bool)[_valid(case)]
        intervals = stick_intervals(times, flags, period)
        spans = list(zip(intervals["start_s"] / period, intervals["duration_s"] / period,
                         strict=True))
        ax.broken_barh(spans, (bottom, 0.06), transform=ax.get_xaxis_transform(),
                       color=colour, label=f"{label} intervals")
    top = float(np.nanmax(load)) if load.size else 1.0
    ax.set_ylim(0.0, max(top, 1.0) * 1.35)
    ax.set_xlim(times[0] / period, times[-1] / period)
    ax.set_xlabel("gait phase t / T [-]")
    ax.set_ylabel("axial load [N]")
    ax.set_title("Stick/slip over the gait cycle (stick: in contact and |v_t| below the "
                 "threshold), axial load under it")
    ax.legend(loc="center right")


def draw_portraits(axes: list[Axes], case: xr.Dataset) -> None:
    """Phase portraits of the penetration (δ̇, δ̈), vertical (ẏ, ÿ) and horizontal (ẋ, ẍ)."""
    portraits = phase_portraits(
        _series(case, "penetration_rate"), penetration_acceleration(case),
        _series(case, "vy"), _series(case, "ay"), _series(case, "vx"), _series(case, "ax"),
    )
    labels = {
        "penetration": ("penetration rate δ̇ [mm/s]", "penetration accel. δ̈ [m/s²]",
                        "Penetration (δ̇, δ̈)"),
        "vertical": ("vertical velocity ẏ [mm/s]", "vertical accel. ÿ [m/s²]",
                     "Vertical (ẏ, ÿ)"),
        "horizontal": ("horizontal velocity ẋ [mm/s]", "horizontal accel. ẍ [m/s²]",
                       "Horizontal (ẋ, ẍ)"),
    }
    for ax, (name, (rate, accel)) in zip(axes, portraits.items(), strict=True):
        ax.plot(rate * M_TO_MM, accel, lw=0.3, color=OKABE_ITO[2])
        xlabel, ylabel, title = labels[name]
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title)


@styled
def case_figure(case: xr.Dataset, geometry: CaseGeometry, title: str) -> Figure:
    """All panels of one case in one Figure.

    Parameters
    ----------
    case : xarray.Dataset
        Per-case Dataset (time series ``x, y, vx, vy, ax, ay, penetration_rate, axial_load,
        in_contact, stick`` on ``time`` [s], ``peak_frequency`` on ``peak`` [Hz]).
    geometry : CaseGeometry
        Clearance [m], gait period [s] and the squeak band [Hz] of the spectra.
    title : str
        Figure title (the case label).

    Returns
    -------
    matplotlib.figure.Figure
        Trajectory, spectrum, spectrogram (top row), stick/slip intervals above the load
        (middle row), the three phase portraits (bottom row). Not registered with pyplot.
    """
    fig = new_figure(13.0, 11.0)
    grid = fig.add_gridspec(3, 3, height_ratios=[3.2, 1.9, 2.6])
    draw_trajectory(fig.add_subplot(grid[0, 0]), case, geometry)
    draw_spectrum(fig.add_subplot(grid[0, 1]), case, geometry.band_hz,
                  geometry.squeak_floor_m_s2)
    draw_spectrogram(fig.add_subplot(grid[0, 2]), case, geometry, geometry.band_hz)
    draw_stick_slip(fig.add_subplot(grid[1, :]), case, geometry)
    draw_portraits([fig.add_subplot(grid[2, k]) for k in range(3)], case)
    fig.suptitle(title, fontsize=12)
    return fig
