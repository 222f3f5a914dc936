"""Gait tables read from files, with numpy only: the digitised ISO 14242-1 table and a
user's CSV profile (parsed and checked).

The config validation reads them in the driver, which runs no kernel: this module imports
neither numba nor scipy (:mod:`hipstudy.physics.gait` builds the kernel's profiles from
these tables).
"""

from __future__ import annotations

import csv
import math
from importlib import resources
from pathlib import Path

import numpy as np

from hipstudy.errors import ProfileError

ISO_TABLE = "iso14242_1.csv"


def read_iso_table() -> dict[str, np.ndarray]:
    """The digitised ISO 14242-1 table: phase [-], axial_load_n, flexion_deg, ... columns."""
    text = resources.files("hipstudy.physics").joinpath("data", ISO_TABLE).read_text()
    rows = [line for line in text.splitlines() if line and not line.startswith("#")]
    names = rows[0].split(",")
    data = np.array([[float(v) for v in row.split(",")] for row in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(names)}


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


def read_csv_table(path: str | Path, periodic: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """A user profile's table from a CSV of time, f_x, f_y, ω with units in the header.

    Returns
    -------
    knots_s : ndarray, shape (n,)
        Times from the first row [s] (the last is the period of a periodic table).
    values : ndarray, shape (3, n)
        f_x [N], f_y [N] and ω [rad/s] at the knots.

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
    return time - time[0], values
