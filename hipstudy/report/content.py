"""The content of a report, independent of its format (HTML and Markdown render it).

Also the text shown about the model and the formatting of table cells, so that both
writers (and the tests) read the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import xarray as xr

from hipstudy.report.data import N_TABLE_PEAKS, format_value
from hipstudy.variables import RESULT_COLUMNS, VARIABLES

MODEL_SUMMARY = (
    "Planar multibody model of a ceramic-on-ceramic hip with radial clearance (Askari et al. "
    "2015): the femoral head moves in the plane inside the fixed cup under the ISO 14242-1 "
    "walking-cycle load and flexion, and touches the cup through a Lankarani–Nikravesh "
    "Hertzian contact with Stribeck (or Coulomb) friction, integrated by an adaptive "
    "RKF45 solver.",
    "The head acceleration is read as the squeak (peaks of its spectrum in the audible band), "
    "stick/slip is contact with sliding below a threshold, and the tangential acceleration "
    "with the model's Lyapunov exponent classifies the response as periodic, quasi-periodic, "
    "chaotic or unresolved (tangent-linear Lyapunov exponent, 0-1 test, stroboscopic "
    "periodicity).",
)
"""The model in two sentences."""

SPATIAL_MODEL_SUMMARY = (
    "Spatial model of the same hip (SPEC §10): the head centre moves in 3-D inside a "
    "spherical cap oriented by its radiographic inclination and anteversion (Murray 1993), "
    "whose rim is rounded by a fillet (Hertz contact on the rim, elliptical with both "
    "principal curvatures of head and fillet or a point contact: implant.rim_contact, "
    "among the parameters below; the conforming Lankarani–Nikravesh contact in the cap, "
    "blended over a band of polar angles), under "
    "the ISO 14242-1 load and its three rotations, with optional ISO 14242-4 "
    "microseparation in the swing phase; integrated by the same RKF45 solver.",
    "The squeak, stick/slip and classification analyses are the planar model's, on the "
    "3-D components, with the largest Lyapunov exponent and the Floquet multiplier from the "
    "spatial kernel's tangent-linear equations.",
)
"""The spatial model in two sentences (reports of spatial studies)."""


def model_summary(content: ReportContent) -> tuple[str, ...]:
    """The model sentences of a report: planar, spatial, or both for a mixed comparison."""
    spatial = ["rim_contact_fraction" in s.table.columns for s in content.studies]
    if all(spatial):
        return SPATIAL_MODEL_SUMMARY
    return MODEL_SUMMARY + SPATIAL_MODEL_SUMMARY if any(spatial) else MODEL_SUMMARY

def squeak_components(content: ReportContent) -> str:
    """The acceleration components whose spectra give the squeak peaks, e.g. ``ẍ and ÿ``."""
    spatial = ["rim_contact_fraction" in s.table.columns for s in content.studies]
    if all(spatial):
        return "ẍ, ÿ and z̈"
    return "ẍ and ÿ; ẍ, ÿ and z̈ in the spatial studies" if any(spatial) else "ẍ and ÿ"


DISPLAY_COLUMNS = {
    # column: (header, format of a number); results from the output table
    "status": ("status", None),
    "response_class": ("response class", None),
    "dominant_frequency_hz": None,
    "peaks": (f"top {N_TABLE_PEAKS} peaks [Hz]", VARIABLES["peak_frequency"].fmt),
    **{column: None for column in ("squeak_amplitude_m_s2", "max_penetration_um",
                                   "peak_normal_force_n", "stick_fraction",
                                   "lyapunov_exponent_per_s", "lyapunov_ci_per_s",
                                   "floquet_multiplier", "k_01")},
    "evidence": ("evidence / error", None),
}
for _column, _header in DISPLAY_COLUMNS.items():
    if _header is None:
        DISPLAY_COLUMNS[_column] = (RESULT_COLUMNS[_column].header, RESULT_COLUMNS[_column].fmt)
"""Columns of the displayed results table after the swept axes: (header, number format)."""
SPATIAL_DISPLAY_COLUMNS = {
    column: (RESULT_COLUMNS[column].header, RESULT_COLUMNS[column].fmt)
    for column in ("rim_contact_fraction", "rim_contact_duration_ms", "peak_rim_force_n",
                   "max_contact_polar_angle_deg")}
"""Columns a spatial study's results table shows besides, before the evidence."""


def _display_columns(table: pd.DataFrame) -> dict[str, tuple[str, str | None]]:
    """:data:`DISPLAY_COLUMNS`, with the spatial ones before the evidence if the table
    has them."""
    spatial = {c: h for c, h in SPATIAL_DISPLAY_COLUMNS.items() if c in table.columns}
    if not spatial:
        return DISPLAY_COLUMNS
    columns = {c: h for c, h in DISPLAY_COLUMNS.items() if c != "evidence"}
    return {**columns, **spatial, "evidence": DISPLAY_COLUMNS["evidence"]}

MISSING_CELL = "–"
"""Cell text of a value that is not there (failed or missing case, no peak)."""

PROVENANCE_SKIP = ("config_yaml", "layout", "hipstudy_store", "study.axes", "study.grid",
                   "study.description", "study.zip")
"""Study attributes not listed as provenance (store internals, or shown elsewhere)."""

RUN_FIELDS = ("started_at", "finished_at", "state", "ok", "failed", "skipped", "host",
              "git_commit")
"""Fields of each entry of a store's ``runs`` history shown as provenance."""

MAX_ATTR_CHARS = 300
"""Provenance values are cut to this many characters."""


def format_number(value: object, fmt: str) -> str:
    """A number with ``fmt``, or :data:`MISSING_CELL` for NaN / None."""
    if value is None:
        return MISSING_CELL
    number = float(value)
    return MISSING_CELL if not np.isfinite(number) else fmt.format(number)


MAX_TABLE_ROWS = 1000
"""Cases listed in the report's results table (HTML and Markdown); every case is in
``summary.csv``. A 10^5-case table was 170 s of HTML and 146 s of Markdown to write and a
page no browser scrolls."""


def table_note(table: pd.DataFrame, matched: bool = False) -> str:
    """The sentence under a results table, or (``matched``) a table of matched cases, cut at
    :data:`MAX_TABLE_ROWS` ('' if it is not)."""
    if len(table) <= MAX_TABLE_ROWS:
        return ""
    where = ("every case of both studies is in summary.csv (its study column)" if matched
             else "every case is in summary.csv")
    pairs = "matched cases" if matched else "cases"
    return f"The first {MAX_TABLE_ROWS} of {len(table)} {pairs} (grid order); {where}."


def display_rows(table: pd.DataFrame, axes: list[str]) -> tuple[list[str], list[list[str]]]:
    """Header and cell texts of the results table, one row per case (the first
    :data:`MAX_TABLE_ROWS`).

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`hipstudy.report.data.case_table` (a ``study`` column, if present, is
        shown first).
    axes : list of str
        Swept axes shown as the leading columns.
    """
    lead = (["study"] if "study" in table.columns else []) + list(axes)
    shown = _display_columns(table)
    header = lead + [h for h, _ in shown.values()]
    rows = []
    for _, row in table.head(MAX_TABLE_ROWS).iterrows():
        cells = [format_value(row[a]) for a in lead]
        for column, (_, fmt) in shown.items():
            if column == "peaks":
                peaks = [row[f"peak_{k + 1}_hz"] for k in range(N_TABLE_PEAKS)]
                texts = [fmt.format(p) for p in peaks if np.isfinite(p)]
                cells.append(", ".join(texts) or MISSING_CELL)
            elif column == "evidence":
                cells.append(str(row["error"] or row["evidence"]) or MISSING_CELL)
            elif fmt is None:
                cells.append(str(row[column]))
            else:
                cells.append(format_number(row[column], fmt))
        rows.append(cells)
    return header, rows


MATCHED_COLUMNS = {
    # column of the results table: (header, number format or None for text)
    "response_class": ("class", None),
    **{column: (RESULT_COLUMNS[column].header, RESULT_COLUMNS[column].fmt)
       for column in ("dominant_frequency_hz", "squeak_amplitude_m_s2", "max_penetration_um")},
}
"""Results shown side by side for cases matched across compared studies."""


def matched_rows(matched: pd.DataFrame, axes: list[str],
                 names: tuple[str, str]) -> tuple[list[str], list[list[str]]]:
    """Header and cells of two studies' matched cases side by side (the first
    :data:`MAX_TABLE_ROWS`; :func:`table_note` says so under the table).

    Parameters
    ----------
    matched : pandas.DataFrame
        From :func:`hipstudy.report.compare.matched_cases` (result columns suffixed
        ``" [name]"``).
    axes : list of str
        The shared axes the cases were matched on (leading columns).
    names : tuple of str
        Baseline and compared study names.
    """
    header = list(axes) + [f"{n}: {h}" for h, _ in MATCHED_COLUMNS.values() for n in names]
    rows = []
    for _, row in matched.head(MAX_TABLE_ROWS).iterrows():
        cells = [format_value(row[a]) for a in axes]
        for column, (_, fmt) in MATCHED_COLUMNS.items():
            for name in names:
                value = row[f"{column} [{name}]"]
                cells.append(str(value) if fmt is None else format_number(value, fmt))
        rows.append(cells)
    return header, rows


def _attr_text(value: object) -> str:
    if isinstance(value, dict):
        text = ", ".join(f"{k} {v}" for k, v in value.items())
    elif isinstance(value, list | tuple):
        text = " ".join(str(v) for v in value) if value else "none"
    else:
        text = str(value)
    return text if len(text) <= MAX_ATTR_CHARS else text[:MAX_ATTR_CHARS] + " …"


def provenance(ds: xr.Dataset) -> dict[str, str]:
    """The study's attributes as text: version, commit, host, packages, overrides, runs.

    Dict attributes are spread one level (``provenance.git_commit``); each entry of the
    ``runs`` history becomes one line of :data:`RUN_FIELDS`.
    """
    out = {}
    for key, value in ds.attrs.items():
        if key in PROVENANCE_SKIP:
            continue
        if key == "runs" and isinstance(value, list):
            for k, run in enumerate(value):
                if isinstance(run, dict):
                    out[f"run {k + 1}"] = ", ".join(
                        f"{f} {run[f]}" for f in RUN_FIELDS if f in run)
            continue
        if isinstance(value, dict):
            for sub, sub_value in value.items():
                name = f"{key}.{sub}" if key != "provenance" else str(sub)
                if name not in PROVENANCE_SKIP:
                    out[name] = _attr_text(sub_value)
            continue
        out[str(key)] = _attr_text(value)
    return out


def study_description(ds: xr.Dataset) -> str:
    """The study's own description (from its study file), or ``""``, followed by what was
    set outside the file: the command line wins over the file (``--study demo
    implant.cup_radius_mm=20`` runs 20 mm only), so "Cup radius 25/16 mm" alone would
    describe cases the store does not hold."""
    study = ds.attrs.get("study")
    if not isinstance(study, dict):
        return ""
    description = str(study.get("description") or "")
    changed = overrides_outside_study_file(study)
    if not changed:
        return description
    given = f"Set outside the study file, and winning over it: {', '.join(changed)}."
    return f"{description.rstrip()} {given}" if description else given


def overrides_outside_study_file(study: dict) -> list[str]:
    """The physics overrides of a stored study that its file did not give: the command
    line's (sweeps as typed) and the environment's (``HIPSTUDY_DURATION_S``, which wins
    over the command line's ``solver.duration_s``), one per key, the value that won;
    without the execution keys (``study.*``, ``cluster.*``, ``solver.wall_time_limit_s``,
    ...) that change no result."""
    from hipstudy.study.plan import physics_overrides

    from_file = {str(o) for o in study.get("overrides") or ()}
    from_file |= {f"{k}={v}" for k, v in (study.get("grid") or {}).items()}
    given = [str(o) for o in study.get("command_overrides") or ()]
    given += [str(o) for o in study.get("fixed_overrides") or ()
              if str(o) not in from_file and str(o) not in given]
    last = {o.split("=", 1)[0].lstrip("+~"): o for o in physics_overrides(given)}
    return list(last.values())


@dataclass
class FigureEntry:
    """A saved figure: title, one-sentence caption, path relative to the report."""

    title: str
    caption: str
    path: str
    width_px: int
    """Display width [CSS px]: the figure's size at 96 px per inch, so text sizes match."""


@dataclass
class CasePanel:
    """Per-case panel: the case label, its figure and squeak audio (relative paths)."""

    label: str
    summary: str
    figure: str | None
    audio: str | None
    note: str = ""
    width_px: int = 0
    """Display width of the figure [CSS px]."""
    audio_level_db: float | None = None
    """Peak level of the audio against the loudest case of the report [dB]: every WAV of a
    report shares one scale, so their loudness compares by ear."""
    audio_rms_db: float | None = None
    """RMS level of the audio against the report's largest RMS [dB]: closer to how loud it
    sounds than the peak, which one impact's click can set."""
    extra_figures: list[FigureEntry] = field(default_factory=list)
    """Further figures of the case (a spatial case's contact map on the cup)."""

    def audio_level_text(self) -> str:
        """The audio level in words, e.g. 'loudest case' or '-94 dB against the loudest'."""
        level, rms = self.audio_level_db, self.audio_rms_db
        if level is None:
            return ""
        if not level > -1e300:
            return "silent"
        if rms is None:
            return f"peak {_db(level)} against the loudest case (all audio shares one scale)"
        if level == 0.0 and rms == 0.0:
            return ("the loudest case of this report, by peak and by RMS (all audio shares "
                    "one scale)")
        return (f"RMS {_db(rms)}, peak {_db(level)} against the loudest case's (all audio "
                "shares one scale)")


def _db(level: float) -> str:
    """A level in whole dB, never "-0 dB"."""
    return f"{round(level):d} dB" if round(level) else "0 dB"


@dataclass
class StudySection:
    """One study of the report and what is said about it."""

    name: str
    path: str
    axes: list[str]
    grid: dict[str, list[str]]
    fixed: dict[str, str]
    provenance: dict[str, str]
    description: str
    counts: dict[str, int]
    table: pd.DataFrame


@dataclass
class ReportContent:
    """Everything a writer renders."""

    studies: list[StudySection]
    shared_axes: list[str]
    comparisons: list[FigureEntry]
    panels: list[CasePanel]
    panel_selection: str
    differences: dict[str, list[str]] = field(default_factory=dict)
    matched_tables: dict[str, pd.DataFrame] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
