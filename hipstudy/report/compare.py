"""Comparing studies: shared axes, cases matched on them, and the differences worth saying.

Studies are matched on the grid axes they share; the first study is the baseline. A
difference is called out when a matched case changes status or response class, when its
dominant squeak frequency, squeak amplitude, maximum penetration, peak normal force (or,
spatial, peak rim force) moves by more than :data:`RELATIVE_CHANGE`, or when its stick,
contact (or rim-contact) fraction moves by more than :data:`FRACTION_CHANGE`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from hipstudy.errors import StoreError
from hipstudy.report.data import format_value

RELATIVE_CHANGE = 0.05
"""Relative change of a result above which a matched case is called out (5 %)."""

FRACTION_CHANGE = 0.05
"""Change of a fraction of the simulated time (stick, contact, rim contact) above which a
matched case is called out: 0.05, i.e. 5 % of the time (a relative rule would miss a
fraction that starts at 0)."""

MAX_LISTED = 30
"""Differences listed one by one; the rest are counted."""

COMPARED = (
    # column, what, unit, format, how the change is judged and shown
    ("dominant_frequency_hz", "dominant squeak frequency", "Hz", "{:.0f}", "relative"),
    ("squeak_amplitude_m_s2", "squeak amplitude", "m/s² RMS", "{:.3g}", "level"),
    ("max_penetration_um", "max penetration", "µm", "{:.3g}", "relative"),
    ("peak_normal_force_n", "peak normal force", "N", "{:.4g}", "relative"),
    ("peak_rim_force_n", "peak rim force", "N", "{:.4g}", "relative"),
    ("stick_fraction", "stick fraction", "", "{:.3f}", "fraction"),
    ("contact_fraction", "contact fraction", "", "{:.3f}", "fraction"),
    ("rim_contact_fraction", "rim-contact fraction", "", "{:.3f}", "fraction"),
)
"""Results compared case by case. ``relative``: called out above :data:`RELATIVE_CHANGE`,
shown in %; ``level``: the same rule, shown in dB (amplitudes span decades); ``fraction``:
called out above :data:`FRACTION_CHANGE`, shown as the difference."""


def shared_axes(names: Sequence[str], axes: Sequence[Sequence[str]]) -> list[str]:
    """Grid axes common to every study, in the first study's order.

    One study, or studies that are each a single case, share the empty list (single cases
    compare one to one).

    Raises
    ------
    StoreError
        Several studies, some with swept axes, share no axis.
    """
    common = [a for a in axes[0] if all(a in other for other in axes[1:])]
    if not common and len(axes) > 1 and any(axes):
        described = "; ".join(f"{n}: {', '.join(a) or 'no axes'}"
                              for n, a in zip(names, axes, strict=True))
        raise StoreError(
            f"The compared studies share no swept parameter ({described}); compare studies "
            f"that sweep at least one common parameter."
        )
    return common


def matched_on(axes: Sequence[str]) -> str:
    """How the compared studies' cases were matched, for the report's prose."""
    if not axes:
        return "each a single case, compared one to one"
    return f"matched on the shared swept parameter{'s' if len(axes) > 1 else ''} " + \
        ", ".join(axes)


def matched_count(n: int, axes: Sequence[str]) -> str:
    """``n`` matched cases and what matched them, e.g. ``4 cases matched on cup_radius_mm``."""
    cases = f"{n} case{'' if n == 1 else 's'}"
    return f"{cases} matched one to one" if not axes else \
        f"{cases} matched on {', '.join(axes)}"


def matched_cases(base: pd.DataFrame, other: pd.DataFrame, axes: Sequence[str],
                  names: tuple[str, str]) -> pd.DataFrame:
    """Cases of two studies joined on the shared ``axes`` (columns suffixed by study name).

    Non-shared axes stay as columns, so a study with an extra axis matches each of its
    values against the baseline's case.
    """
    suffixes = (f" [{names[0]}]", f" [{names[1]}]")
    if not axes:  # single cases (or no shared axis): every case against every case
        return base.merge(other, how="cross", suffixes=suffixes)
    return base.merge(other, on=list(axes), how="inner", suffixes=suffixes)


def _relative(a: float, b: float) -> float:
    return abs(b - a) / abs(a) if np.isfinite(a) and np.isfinite(b) and a != 0 else np.nan


def _change(what: str, unit: str, fmt: str, rule: str, va: float, vb: float) -> str | None:
    """The note on one result of a matched case, or ``None`` when it did not change enough
    (see :data:`COMPARED`)."""
    def text(value: float) -> str:
        return fmt.format(value) + (f" {unit}" if unit else "") if np.isfinite(value) else "none"

    shown = f"{what} {text(va)} → {text(vb)}"
    if np.isfinite(va) != np.isfinite(vb):
        return shown
    if rule == "fraction":
        return f"{shown} ({vb - va:+.3f})" if abs(vb - va) > FRACTION_CHANGE else None
    if va == 0.0 and vb != 0.0:
        # From nothing: no relative change to give; called out if it shows in the digits.
        return shown if text(vb) != text(va) else None
    change = _relative(va, vb)
    if not (np.isfinite(change) and change > RELATIVE_CHANGE):
        return None
    if rule == "level" and va > 0 and vb > 0:
        return f"{shown} ({20.0 * np.log10(vb / va):+.1f} dB)"
    return f"{shown} ({(vb - va) / abs(va):+.0%})"  # abs: a gap is a negative penetration


def differences(base: pd.DataFrame, other: pd.DataFrame, axes: Sequence[str],
                names: tuple[str, str], fixed: tuple[dict[str, str], dict[str, str]],
                own_axes: Sequence[str] = ()) -> list[str]:
    """Sentences naming what differs between a baseline study and another.

    Parameters
    ----------
    base, other : pandas.DataFrame
        Results tables (:func:`hipstudy.report.data.case_table`).
    axes : sequence of str
        Shared grid axes.
    names : tuple of str
        Study names (baseline first).
    fixed : tuple of dict
        Fixed parameters of each study.
    own_axes : sequence of str
        Grid axes only one of the two studies sweeps (named in each case's label).

    Returns
    -------
    list of str
        Config differences, axis values only one study has, then per matched case the
        status/class changes and result changes above :data:`RELATIVE_CHANGE`.
    """
    a_name, b_name = names
    out = []
    for key in sorted(set(fixed[0]) | set(fixed[1])):
        va, vb = fixed[0].get(key, "—"), fixed[1].get(key, "—")
        if va != vb:
            out.append(f"Fixed parameter {key}: {va} in {a_name}, {vb} in {b_name}.")
    for axis in axes:
        only_a = sorted(set(base[axis]) - set(other[axis]), key=str)
        only_b = sorted(set(other[axis]) - set(base[axis]), key=str)
        for values, name in ((only_a, a_name), (only_b, b_name)):
            if values:
                out.append(f"{axis} = {', '.join(format_value(v) for v in values)} only in "
                           f"{name}.")
    merged = matched_cases(base, other, axes, names)
    sa, sb = f" [{a_name}]", f" [{b_name}]"
    extra_axes = [c for c in merged.columns
                  if c not in axes and not c.endswith(sa) and not c.endswith(sb)
                  and c not in base.columns.intersection(other.columns)]
    extra_axes = [c for c in extra_axes if c in own_axes]
    case_notes = []
    for _, row in merged.iterrows():
        label = ", ".join(f"{a}={format_value(row[a])}" for a in [*axes, *extra_axes]) or \
            "The case"  # single cases, compared one to one
        if row["status" + sa] != row["status" + sb]:
            case_notes.append(f"{label}: status {row['status' + sa]} → {row['status' + sb]}.")
            continue
        notes = []
        if row["response_class" + sa] != row["response_class" + sb]:
            notes.append(f"class {row['response_class' + sa]} → {row['response_class' + sb]}")
        for column, what, unit, fmt, rule in COMPARED:
            if column + sa not in row.index or column + sb not in row.index:
                continue  # a spatial result in a planar comparison
            if note := _change(what, unit, fmt, rule, float(row[column + sa]),
                               float(row[column + sb])):
                notes.append(note)
        if notes:
            case_notes.append(f"{label}: " + "; ".join(notes) + ".")
    summary = (f"{len(case_notes)} of {len(merged)} matched cases differ between {a_name} and "
               f"{b_name} (status, class, a result changed by more than "
               f"{RELATIVE_CHANGE:.0%} or a fraction of the time by more than "
               f"{FRACTION_CHANGE:g}).")
    listed = case_notes[:MAX_LISTED]
    if len(case_notes) > MAX_LISTED:
        listed.append(f"… and {len(case_notes) - MAX_LISTED} more (see summary.csv).")
    return [*out, summary, *listed]
