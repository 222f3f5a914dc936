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

import csv
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from numba import njit
from scipy.interpolate import PchipInterpolator

from hipstudy.errors import ProfileError

ISO_TABLE = "iso14242_1.csv"
GAIT_NAMES = ("iso14242_1", "constant", "csv")
"""The gait profiles (``gait.name``): :func:`iso14242_1_profile`, :func:`constant_profile`,
:func:`csv_profile`; :func:`hipstudy.config.case.build_gait` dispatches on them."""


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


def read_iso_table() -> dict[str, np.ndarray]:
    """The digitised ISO 14242-1 table: phase [-], axial_load_n, flexion_deg, ... columns."""
    text = resources.files("hipstudy.physics").joinpath("data", ISO_TABLE).read_text()
    rows = [line for line in text.splitlines() if line and not line.startswith("#")]
    names = rows[0].split(",")
    data = np.array([[float(v) for v in row.split(",")] for row in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(names)}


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


_COLUMNS = {"time": "time", "t": "time", "f_x": "f_x", "fx": "f_x", "f_y": "f_y", "fy": "f_y",
            "omega": "omega", "ω": "omega"}
_UNITS = {
    "time": {"s": 1.0, "ms": 1e-3},
    "f_x": {"N": 1.0, "kN": 1e3},
    "f_y": {"N": 1.0, "kN": 1e3},
    "omega": {"rad/s": 1.0, "deg/s": math.pi / 180.0},
}
"""Accepted units per column (matched case-insensitively) and their factor to SI."""


PROFILE_LIMITS = {"f_x": (1e5, "N"), "f_y": (1e5, "N"), "omega": (1e3, "rad/s")}
"""Largest magnitude of a CSV profile's forces [N] and flexion speed [rad/s]: 100 kN is
~30 times the ISO 14242-1 peak (3 kN) and ~15 times the highest hip contact forces
measured in vivo (stumbling, ~8 body weights); walking flexes the hip at up to ~5 rad/s.
Beyond them a value is a unit mistake (and the solver's steps fall below
``solver.min_step_s``)."""


def _all_numbers(row: list[str]) -> bool:
    try:
        [float(v) for v in row]
    except ValueError:
        return False
    return True


MIN_PROFILE_S = 1e-3
"""Shortest time span of a CSV profile [s] (a shorter one is a unit mistake, and would
take millions of cycles to simulate a second)."""


def _read_rows(path: Path) -> list[list[str]]:
    """The non-empty, non-comment rows of a CSV, fields stripped of blanks and quotes; a
    UTF-8 byte-order mark is ignored; binary and non-UTF-8 files are refused."""
    raw = path.read_bytes()
    if b"\0" in raw:
        raise ProfileError(f"gait.path={path}: a binary file, not a CSV text; give a CSV of "
                           "time, f_x, f_y, omega with units in the header.")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ProfileError(f"gait.path={path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at "
                           f"offset {exc.start}); save the CSV as UTF-8.") from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    return [[field.strip().strip('"').strip("'").strip() for field in row]
            for row in csv.reader(lines, skipinitialspace=True)]


def _parse_header(header: list[str], path: Path) -> list[tuple[str, float]]:
    parsed = []
    for raw in header:
        name, _, unit = raw.strip().partition("[")
        key = _COLUMNS.get(name.strip().lower())
        unit = unit.rstrip("]").strip().lower()
        if key is None:
            parsed.append(("", 1.0))
            continue
        factors = {name.lower(): factor for name, factor in _UNITS[key].items()}
        if unit not in factors:
            valid = ", ".join(_UNITS[key])
            raise ProfileError(
                f"gait.path={path}: column '{raw.strip()}' needs a unit in brackets, one of "
                f"[{valid}]."
            )
        if key in [k for k, _ in parsed]:
            raise ProfileError(
                f"gait.path={path}: column '{raw.strip()}' repeats column {key}; give each of "
                "time, f_x, f_y and omega once."
            )
        parsed.append((key, factors[unit]))
    missing = [c for c in _UNITS if c not in [k for k, _ in parsed]]
    if missing:
        raise ProfileError(
            f"gait.path={path}: missing column(s) {', '.join(missing)}; the header must name "
            "'time [s]', 'f_x [N]', 'f_y [N]' and 'omega [rad/s]'."
        )
    return parsed


def csv_profile(path: str | Path, periodic: bool = True) -> GaitProfile:
    """A user profile from a CSV of time, f_x, f_y, ω with units in the header.

    Raises
    ------
    ProfileError
        Missing file or columns, unknown units, non-numeric or NaN values, fewer than two
        rows, non-increasing time, or a periodic table whose last row does not repeat the
        first.
    """
    path = Path(path)
    if not path.is_file():
        raise ProfileError(f"gait.path={path}: no such file; give the path of a CSV profile.")
    rows = _read_rows(path)
    if len(rows) < 3:
        raise ProfileError(f"gait.path={path}: needs a header and at least two rows of data.")
    columns = _parse_header(rows[0], path)
    for line, row in enumerate(rows[1:], 2):
        if len(row) != len(columns):
            raise ProfileError(f"gait.path={path}: data line {line} has {len(row)} values; "
                               f"every row must have {len(columns)}, one per header column.")
    try:
        data = np.array([[float(v) for v in row] for row in rows[1:]])
    except ValueError as exc:
        line = next(n for n, row in enumerate(rows[1:], 2) if not _all_numbers(row))
        raise ProfileError(f"gait.path={path}: a value is not a number ({exc}) at data line "
                           f"{line}.") from None
    cols = {key: data[:, k] * scale for k, (key, scale) in enumerate(columns) if key}
    for key, col in cols.items():
        if not np.all(np.isfinite(col)):
            row = int(np.flatnonzero(~np.isfinite(col))[0]) + 2
            raise ProfileError(f"gait.path={path}: column {key} has NaN/inf at line {row}.")
        limit = PROFILE_LIMITS.get(key)
        if limit is not None and np.any(np.abs(col) > limit[0]):
            row = int(np.flatnonzero(np.abs(col) > limit[0])[0])
            raise ProfileError(f"gait.path={path}: column {key} is {col[row]:g} {limit[1]} at "
                               f"line {row + 2}; it must be within ±{limit[0]:g} {limit[1]}.")
    time = cols["time"]
    if np.any(np.diff(time) <= 0.0):
        row = int(np.flatnonzero(np.diff(time) <= 0.0)[0]) + 3
        raise ProfileError(
            f"gait.path={path}: time must increase strictly; it does not at data line {row}."
        )
    if time[-1] - time[0] < MIN_PROFILE_S:
        raise ProfileError(
            f"gait.path={path}: the profile spans {time[-1] - time[0]:g} s; a gait cycle must "
            f"span at least {MIN_PROFILE_S:g} s (is the time column in the unit its header "
            "says?)."
        )
    values = np.vstack([cols["f_x"], cols["f_y"], cols["omega"]])
    if periodic and not np.allclose(values[:, 0], values[:, -1], rtol=1e-9, atol=1e-9):
        raise ProfileError(
            f"gait.path={path}: with gait.periodic=true the last row must repeat the first "
            "(one closed cycle); set gait.periodic=false to hold the end values instead."
        )
    knots = time - time[0]
    return GaitProfile(
        name="csv",
        knots_s=knots,
        values=values,
        slopes=pchip_slopes(knots, values, periodic=periodic),
        period_s=float(knots[-1]),
        periodic=periodic,
    )
