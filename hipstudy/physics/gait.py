"""Gait profiles: external load (f_x, f_y) [N] and flexion rate ω [rad/s] over time.

A profile is data: knots [s], values and PCHIP slopes of (f_x, f_y, ω_table), plus an
analytic sinusoidal flexion rate. The kernel evaluates it with :func:`profile_at`
(cubic Hermite per segment) and lands its steps on the knots.

Profiles
--------
``iso14242_1``
    ISO 14242-1 walking cycle. The standard's curves are not published as a table;
    ``data/iso14242_1.csv`` is a digitised approximation of the double-peak axial load
    (3000 N peaks at 12.5 % and 50 %, ~2000 N valley at 30 %, 300 N swing phase from 62 %),
    interpolated by periodic PCHIP (shape preserving: no overshoot past 3000 N).
    Flexion/extension is analytic, θ(t) = θ_m + θ_a cos(2πt/T), so ω = -θ_a (2π/T) sin(2πt/T).
``constant``
    Fixed load, ω = 0 (validation).
``csv``
    A user table with columns ``time [s]``, ``f_x [N]``, ``f_y [N]``, ``omega [rad/s]``
    (units in the header; ms, kN and deg/s are converted), interpolated by PCHIP.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit
from scipy.interpolate import PchipInterpolator

from hipstudy.physics.gait_tables import read_csv_table, read_iso_table
from hipstudy.physics.options import GAIT_NAMES

__all__ = ["GAIT_NAMES", "GaitProfile", "constant_profile", "csv_profile",
           "iso14242_1_profile", "pchip_slopes", "profile_at", "read_iso_table",
           "whole_cycles"]


@dataclass(frozen=True)
class GaitProfile:
    """A load and flexion-rate profile in the form the kernel evaluates.

    Attributes
    ----------
    name : str
        Profile name (``iso14242_1``, ``constant``, ``csv``).
    knots_s : ndarray, shape (n,)
        Breakpoints [s], increasing; the solver lands steps on them.
    values : ndarray, shape (3, n)
        f_x [N], f_y [N] and tabulated ω [rad/s] at the knots.
    slopes : ndarray, shape (3, n)
        Their time derivatives at the knots (PCHIP) [N/s, N/s, rad/s^2].
    period_s : float
        Cycle period [s]; the table repeats with it when ``periodic``.
    periodic : bool
        Whether the table repeats; otherwise the end values hold beyond the table.
    omega_sine_rad_s : float
        Amplitude of the analytic flexion rate ω = a sin(2π t / period_s) [rad/s].
    """

    name: str
    knots_s: np.ndarray
    values: np.ndarray
    slopes: np.ndarray
    period_s: float
    periodic: bool
    omega_sine_rad_s: float = 0.0

    def at(self, times_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate (f_x [N], f_y [N], ω [rad/s]) at ``times_s`` (vectorised)."""
        times = np.atleast_1d(np.asarray(times_s, dtype=float))
        out = np.empty((3, times.size))
        for i, t in enumerate(times):
            out[:, i] = profile_at(t, *self.kernel_arrays())
        return out[0], out[1], out[2]

    def kernel_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
        """The arguments of :func:`profile_at` after ``t``."""
        period = self.period_s if self.periodic else 0.0
        return self.knots_s, self.values, self.slopes, period, self.omega_sine_rad_s


def whole_cycles(duration_s: float, period_s: float) -> int:
    """Whole gait cycles of ``period_s`` [s] in ``duration_s`` [s]; the relative 1e-12
    absorbs the rounding of a duration that is a whole number of cycles."""
    return int(math.floor(duration_s / period_s * (1.0 + 1e-12)))


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def profile_at(t, knots, values, slopes, period, omega_sine):
    """(f_x, f_y, ω) at time ``t`` [s] by cubic Hermite interpolation of the table.

    ``period`` > 0 repeats the table; 0 holds the end values outside it. The analytic
    flexion rate ``omega_sine * sin(2π t / period)`` is added to the tabulated ω.
    """
    n = knots.size
    tau = t
    if period > 0.0:
        tau = knots[0] + (t - knots[0]) % period
    if tau <= knots[0]:
        i = 0
        s = 0.0
    elif tau >= knots[n - 1]:
        i = n - 2
        s = 1.0
    else:
        i = np.searchsorted(knots, tau, side="right") - 1
        s = (tau - knots[i]) / (knots[i + 1] - knots[i])
    h = knots[i + 1] - knots[i]
    s2 = s * s
    s3 = s2 * s
    h00 = 2.0 * s3 - 3.0 * s2 + 1.0
    h10 = (s3 - 2.0 * s2 + s) * h
    h01 = -2.0 * s3 + 3.0 * s2
    h11 = (s3 - s2) * h
    fx = h00 * values[0, i] + h10 * slopes[0, i] + h01 * values[0, i + 1] + h11 * slopes[0, i + 1]
    fy = h00 * values[1, i] + h10 * slopes[1, i] + h01 * values[1, i + 1] + h11 * slopes[1, i + 1]
    om = h00 * values[2, i] + h10 * slopes[2, i] + h01 * values[2, i + 1] + h11 * slopes[2, i + 1]
    if omega_sine != 0.0 and period > 0.0:
        om += omega_sine * math.sin(2.0 * math.pi * t / period)
    return fx, fy, om


def pchip_slopes(knots: np.ndarray, values: np.ndarray, periodic: bool) -> np.ndarray:
    """PCHIP derivatives at the knots of each row of ``values``.

    For a periodic table (last row repeats the first) the data are wrapped by two knots on
    each side before PCHIP, so slopes at the ends agree and the cycle closes smoothly.
    """
    if not periodic or knots.size < 4:
        return np.atleast_2d(PchipInterpolator(knots, values, axis=1).derivative()(knots))
    period = knots[-1] - knots[0]
    ext_knots = np.concatenate([knots[-3:-1] - period, knots, knots[1:3] + period])
    ext_values = np.concatenate([values[:, -3:-1], values, values[:, 1:3]], axis=1)
    slopes = PchipInterpolator(ext_knots, ext_values, axis=1).derivative()(ext_knots)
    return slopes[:, 2:-2]


def iso14242_1_profile(
    period_s: float = 1.0,
    flexion_amplitude_deg: float = 21.5,
    load_scale: float = 1.0,
    swing_load_n: float | None = None,
) -> GaitProfile:
    """ISO 14242-1 walking cycle: axial load along +y (into the dome), analytic flexion.

    Parameters
    ----------
    period_s : float
        Cycle period T [s].
    flexion_amplitude_deg : float
        θ_a [deg] of θ(t) = θ_m + θ_a cos(2πt/T).
    load_scale : float
        Factor on the tabulated axial load [-].
    swing_load_n : float, optional
        Swing-phase minimum of the axial load [N] (the table's is 300 N x ``load_scale``):
        the load is mapped affinely, L' = s + (L - L_min) (L_max - s) / (L_max - L_min),
        so the peaks stay and the swing phase goes down to ``s``, e.g. near 0 N where the
        head may leave the wall. An affine map keeps PCHIP's shape (no overshoot).
    """
    table = read_iso_table()
    knots = table["phase"] * period_s
    load = table["axial_load_n"] * load_scale
    if swing_load_n is not None:
        low, high = float(load.min()), float(load.max())
        load = swing_load_n + (load - low) * (high - swing_load_n) / (high - low)
    values = np.vstack([np.zeros_like(load), load, np.zeros_like(load)])
    omega_sine = -math.radians(flexion_amplitude_deg) * 2.0 * math.pi / period_s
    return GaitProfile(
        name="iso14242_1",
        knots_s=knots,
        values=values,
        slopes=pchip_slopes(knots, values, periodic=True),
        period_s=period_s,
        periodic=True,
        omega_sine_rad_s=omega_sine,
    )


def constant_profile(load_n: float, load_x_n: float = 0.0, period_s: float = 1.0) -> GaitProfile:
    """Fixed load (f_x, f_y) = (load_x_n, load_n) [N] and ω = 0."""
    knots = np.array([0.0, period_s])
    values = np.array([[load_x_n, load_x_n], [load_n, load_n], [0.0, 0.0]])
    return GaitProfile("constant", knots, values, np.zeros_like(values), period_s, periodic=True)


def csv_profile(path: str | Path, periodic: bool = True) -> GaitProfile:
    """A user profile from a CSV of time, f_x, f_y, ω with units in the header
    (:func:`~hipstudy.physics.gait_tables.read_csv_table`), interpolated by PCHIP.

    Raises
    ------
    ProfileError
        The CSV is not a valid profile (see :func:`read_csv_table`).
    """
    knots, values = read_csv_table(path, periodic)
    return GaitProfile(
        name="csv",
        knots_s=knots,
        values=values,
        slopes=pchip_slopes(knots, values, periodic=periodic),
        period_s=float(knots[-1]),
        periodic=periodic,
    )
