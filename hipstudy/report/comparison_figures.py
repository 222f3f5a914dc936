"""Comparison plots across the swept parameters, chosen from the grid's axes.

* a numeric axis → dominant squeak frequency [Hz] and maximum penetration [µm] against
  it, one line per value (combination) of the other axes;
* any grid → response-class maps: a coloured grid over two axes (one facet per value of
  the remaining axes), a single row for a one-axis grid;
* categorical axes only → strips of the same two results per category;
* a numeric axis, when the cases kept stroboscopic sections → a bifurcation diagram: the
  section points (the head's tangential position x at every kept gait-cycle start) and
  the largest Lyapunov exponent λ₁ with its 95 % interval against the axis, coloured by
  response class.

Every function works on results tables (:func:`hipstudy.report.data.case_table`), one
per study, so compared studies share one plot; nothing is read from the stores here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import NullLocator

from hipstudy.report.data import format_value
from hipstudy.report.style import (
    CLASS_COLOURS,
    LINE_STYLES,
    OKABE_ITO,
    log_scale,
    new_figure,
    styled,
    symlog_scale,
)
from hipstudy.variables import CHAOTIC, PERIODIC, QUASI_PERIODIC, UNRESOLVED

RESULTS = (
    ("dominant_frequency_hz", "dominant squeak frequency [Hz]"),
    ("squeak_amplitude_m_s2", "squeak amplitude [m/s² RMS]"),
    ("max_penetration_um", "max penetration [µm]"),
)
"""Results plotted against the swept parameters: (table column, axis label)."""

LOG_RESULTS = ("squeak_amplitude_m_s2",)
"""Results spanning decades (silent to squeaking), drawn on a logarithmic axis."""

EMPTY_PANEL_NOTES = {
    "dominant_frequency_hz": "no case has a squeak peak in the band\n(every frequency missing)",
    "squeak_amplitude_m_s2": "no case squeaks\n(every amplitude 0 or missing)",
    "max_penetration_um": "no case has a penetration\n(every value missing)",
}
"""What a results panel says instead of an empty frame when no case has a value to draw."""

LOG_AXIS_SPAN = 100.0
"""A positive swept axis spanning more than this ratio is drawn on a logarithmic scale."""

MAX_LINES = len(OKABE_ITO)
"""More groups than this are drawn as thin grey lines with their median instead."""

MAX_FACETS = 6
"""Facets of a class map (values of the axes beyond the two mapped)."""

MAX_CLASS_MAPS = 3
"""Axis pairs that get a class map."""

MAX_CELL_LABELS = 200
"""Cells above which class names are not written into a class map."""

MAX_LABELLED_COLUMNS = 12
"""Columns above which cells are too narrow for class names (the colours remain)."""

MAX_MAP_WIDTH_IN = 11.0
"""Width available to the cells of a class-map row [inch]."""

MAX_MAP_HEIGHT_IN = 8.0
"""Height available to the cells of a class-map column [inch] (a 100-value row axis was
a 56-inch figure: 2.3 MB of PNG and 74 s of encoding)."""

MAX_MAP_TICKS = 25
"""Tick labels per class-map axis; more values get evenly spread ticks."""

TICK_LABEL_IN = 0.9
"""Width a spread tick label of a class map's column axis gets [inch] (``16.5045`` at the
report's tick size, with a gap)."""

CLASS_ORDER = tuple(CLASS_COLOURS)

SHORT_CLASS_NAMES = {PERIODIC: "per.", QUASI_PERIODIC: "q-per.", CHAOTIC: "chaos",
                     UNRESOLVED: "unres.", "failed": "failed", "missing": "–"}
"""Class names written into cells narrower than :data:`FULL_NAME_CELL_IN` (the legend
gives the full names)."""
FULL_NAME_CELL_IN = 0.75
"""Narrowest cell [inch] that holds "unresolved" at 7 pt without touching its neighbours."""


@dataclass(frozen=True)
class StudyTable:
    """One study in a comparison: its short name, results table and grid axes."""

    name: str
    table: pd.DataFrame
    axes: tuple[str, ...]
    numeric_axes: tuple[str, ...]


@dataclass(frozen=True)
class Comparison:
    """One chosen comparison plot: ``kind`` ∈ {lines, strips, classes} and its axes."""

    kind: str
    axes: tuple[str, ...]

    @property
    def slug(self) -> str:
        """File-name stem of the figure."""
        return f"{self.kind}_" + "_".join(self.axes)


def choose_comparisons(axes: Sequence[str], numeric_axes: Sequence[str],
                       sections: bool = False) -> list[Comparison]:
    """The comparison plots for a grid.

    Parameters
    ----------
    axes : sequence of str
        Grid axes (shared by every compared study).
    numeric_axes : sequence of str
        Those of ``axes`` with numeric values.
    sections : bool
        The cases kept stroboscopic sections: add a bifurcation diagram per numeric axis.

    Returns
    -------
    list of Comparison
        Line plots against every numeric axis (or strips per categorical axis when there
        is none), then class maps over up to :data:`MAX_CLASS_MAPS` axis pairs (one
        single-axis map for a one-axis grid); none for single cases (no axes).
    """
    if not axes:  # single cases: their panels and the table say it all
        return []
    chosen = [Comparison("lines", (a,)) for a in axes if a in numeric_axes]
    if not chosen:
        chosen = [Comparison("strips", (a,)) for a in axes]
    if sections:
        chosen += [Comparison("bifurcation", (a,)) for a in axes if a in numeric_axes]
    pairs = list(combinations(axes, 2))[:MAX_CLASS_MAPS] or [(axes[0],)]
    chosen += [Comparison("classes", tuple(p)) for p in pairs]
    return chosen


def _groups(table: pd.DataFrame, others: Sequence[str]) -> list[tuple[str, pd.DataFrame]]:
    """Rows grouped by the values of ``others`` (one unnamed group when there are none)."""
    if not others:
        return [("", table)]
    out = []
    for key, rows in table.groupby(list(others), sort=False):
        values = key if isinstance(key, tuple) else (key,)
        label = ", ".join(f"{a}={format_value(v)}" for a, v in zip(others, values, strict=True))
        out.append((label, rows))
    return out


@styled
def lines_figure(studies: Sequence[StudyTable], axis: str) -> Figure:
    """Dominant squeak frequency, its amplitude and max penetration against a numeric axis.

    Parameters
    ----------
    studies : sequence of StudyTable
        One or more studies; each gets its own line style.
    axis : str
        The numeric grid axis on the horizontal axis (its name carries its unit).

    Returns
    -------
    matplotlib.figure.Figure
        Three panels; one line per value combination of the other axes of each study.
        Cases that failed or are missing leave gaps.
    """
    fig = new_figure(14.0, 4.2)
    panels = fig.subplots(1, len(RESULTS))
    many = any(len(_groups(s.table, [a for a in s.axes if a != axis])) > MAX_LINES
               for s in studies)
    for ax, (column, label) in zip(panels, RESULTS, strict=True):
        drawn = _anything_to_draw(studies, column)
        for k, study in enumerate(studies if drawn else []):
            style = LINE_STYLES[k % len(LINE_STYLES)]
            prefix = f"{study.name}: " if len(studies) > 1 else ""
            others = [a for a in study.axes if a != axis]
            groups = _groups(study.table, others)
            if many:
                # Every combination's line in one Line2D, a NaN row between two (a gap, as
                # within a line): 10^3 Line2D artists per panel were 36 s of a 10^5-case
                # report, most of it the legend's search for the best place among them.
                gap = np.full((1, 2), np.nan)
                joined = np.concatenate([part for _, rows in groups for part in
                                         (rows.sort_values(axis)[[axis, column]]
                                          .to_numpy(float), gap)])
                ax.plot(joined[:, 0], joined[:, 1], color="0.75", lw=0.6, ls=style,
                        label=f"{prefix}each of {len(groups)} combinations")
            for g, (group_label, rows) in enumerate(groups if not many else []):
                rows = rows.sort_values(axis)
                ax.plot(rows[axis], rows[column], marker="o", ms=4, ls=style,
                        color=OKABE_ITO[g % len(OKABE_ITO)],
                        label=(prefix + group_label) or (study.name if prefix else None))
            if many:
                median = study.table.groupby(axis)[column].median()
                ax.plot(median.index, median.values, color="black", lw=2, ls=style,
                        marker="o", ms=4, label=f"{prefix}median over the other axes")
        ax.set_xlabel(axis_label(axis))
        ax.set_ylabel(label)
        if column in LOG_RESULTS and drawn:
            log_scale(ax.yaxis)
        values = np.concatenate([s.table[axis].to_numpy(float) for s in studies])
        if values.min() > 0 and values.max() > LOG_AXIS_SPAN * values.min():
            log_scale(ax.xaxis)
        ax.set_title(f"{label.split(' [')[0].capitalize()} vs {axis_name(axis)}")
        if not drawn:
            _say_nothing_to_draw(ax, column)
            if values.max() > values.min():  # the swept range, not matplotlib's ±0.05
                ax.set_xlim(values.min(), values.max())
        elif ax.get_legend_handles_labels()[0]:
            ax.legend()
    return fig


def _anything_to_draw(studies: Sequence[StudyTable], column: str) -> bool:
    """Whether any case of ``studies`` has a value of ``column`` a panel can draw (finite;
    positive on a log axis)."""
    values = np.concatenate([s.table[column].to_numpy(float) for s in studies])
    return bool((np.isfinite(values) & ((values > 0) if column in LOG_RESULTS else True))
                .any())


def _say_nothing_to_draw(ax: Axes, column: str) -> None:
    """Write :data:`EMPTY_PANEL_NOTES` on ``ax`` instead of an empty frame."""
    ax.text(0.5, 0.5, EMPTY_PANEL_NOTES[column], transform=ax.transAxes, ha="center",
            va="center", color="0.35")
    ax.set_yticks([])
    ax.yaxis.set_minor_locator(NullLocator())


@styled
def strips_figure(studies: Sequence[StudyTable], axis: str) -> Figure:
    """Dominant squeak frequency, its amplitude and max penetration per categorical value.

    Returns
    -------
    matplotlib.figure.Figure
        Three panels; every case is a point (studies side by side, offset), the median of
        each category a bar.
    """
    fig = new_figure(14.0, 4.2)
    panels = fig.subplots(1, len(RESULTS))
    categories = list(dict.fromkeys(v for s in studies for v in s.table[axis]))
    width = 0.8 / len(studies)
    rng = np.random.default_rng(0)
    for ax, (column, label) in zip(panels, RESULTS, strict=True):
        drawn = _anything_to_draw(studies, column)
        for k, study in enumerate(studies if drawn else []):
            colour = OKABE_ITO[k % len(OKABE_ITO)]
            offset = (k - (len(studies) - 1) / 2) * width
            for i, category in enumerate(categories):
                values = study.table.loc[study.table[axis] == category, column].dropna()
                if values.empty:
                    continue
                ax.bar(i + offset, values.median(), width=width * 0.9, color=colour, alpha=0.35,
                       label=f"{study.name} median" if i == 0 else None)
                jitter = rng.uniform(-0.25, 0.25, values.size) * width
                ax.plot(i + offset + jitter, values, "o", color=colour, ms=3,
                        label=f"{study.name} cases" if i == 0 else None)
        ax.set_xticks(range(len(categories)), [format_value(c) for c in categories])
        ax.set_xlabel(axis_label(axis, numeric=False))
        ax.set_ylabel(label)
        if column in LOG_RESULTS and drawn:
            log_scale(ax.yaxis)
        ax.set_title(f"{label.split(' [')[0].capitalize()} per {axis_name(axis)}")
        if not drawn:
            _say_nothing_to_draw(ax, column)
        elif ax.get_legend_handles_labels()[0]:
            ax.legend()
    return fig


def axis_name(axis: str) -> str:
    """A grid parameter's name in words, without its unit: ``inclination_deg`` →
    ``inclination``, ``friction`` → ``friction``."""
    return axis_label(axis).rsplit(" [", 1)[0]


def axis_label(axis: str, numeric: bool = True) -> str:
    """Axis label of a grid parameter: its name with the unit its suffix names.

    A categorical parameter (a config choice such as ``friction``) is labelled
    ``friction (config choice)``.
    """
    if not numeric:
        return f"{axis.replace('_', ' ')} (config choice)"
    for suffix, unit in (("_mm", "mm"), ("_m_s", "m/s"), ("_m", "m"), ("_hz", "Hz"),
                         ("_s", "s"), ("_n", "N"), ("_kg", "kg"), ("_deg", "°")):
        if axis.endswith(suffix):
            return f"{axis.removesuffix(suffix).replace('_', ' ')} [{unit}]"
    return f"{axis.replace('_', ' ')} [-]"


def _numeric(values: list) -> bool:
    return all(isinstance(v, int | float | np.number) and not isinstance(v, bool) for v in values)


def _class_codes(rows: pd.DataFrame, row_axis: str | None, col_axis: str,
                 row_values: list, col_values: list) -> np.ndarray:
    """Class index (into :data:`CLASS_ORDER`) per cell; ``missing`` where no case is.

    Vectorised (one index lookup per axis, one class lookup per distinct label): a
    10^5-case map was 65 s of row-by-row ``iterrows``."""
    codes = np.full((len(row_values), len(col_values)), CLASS_ORDER.index("missing"))
    if not len(rows):
        return codes
    i = pd.Index(row_values).get_indexer(rows[row_axis]) if row_axis else \
        np.zeros(len(rows), dtype=int)
    j = pd.Index(col_values).get_indexer(rows[col_axis])
    if (i < 0).any() or (j < 0).any():
        raise ValueError(f"a case's {row_axis or ''}/{col_axis} value is not on the map's axes.")
    labels = rows["response_class"].tolist()
    index = {c: CLASS_ORDER.index(c) for c in CLASS_ORDER}
    codes[i, j] = [index.get(label, index[UNRESOLVED]) if isinstance(label, str) else
                   index[UNRESOLVED] for label in labels]
    return codes


def _ticks(values: list, most: int = 0) -> tuple[list[int], list[str]]:
    """Positions and labels of a map axis' ticks: every value, or at most ``most`` (default
    :data:`MAX_MAP_TICKS`) evenly spread ones (first and last included)."""
    most = most or MAX_MAP_TICKS
    at = range(len(values)) if len(values) <= most else \
        np.unique(np.round(np.linspace(0, len(values) - 1, most)).astype(int)).tolist()
    return list(at), [format_value(values[k]) for k in at]


@styled
def class_map_figure(studies: Sequence[StudyTable], axes: tuple[str, ...]) -> Figure:
    """Response-class map over one or two grid axes.

    Parameters
    ----------
    studies : sequence of StudyTable
        One column of facets per study.
    axes : tuple of str
        ``(column_axis,)`` or ``(column_axis, row_axis)``.

    Returns
    -------
    matplotlib.figure.Figure
        Coloured cells (periodic / quasi-periodic / chaotic / unresolved / failed /
        missing); one facet per value combination of the remaining axes (at most
        :data:`MAX_FACETS` per study, the rest named in the title).
    """
    col_axis = axes[0]
    row_axis = axes[1] if len(axes) > 1 else None
    facets = []
    for study in studies:
        others = [a for a in study.axes if a not in axes]
        groups = _groups(study.table, others)
        for label, rows in groups[:MAX_FACETS]:
            title = " · ".join(t for t in (study.name if len(studies) > 1 else "", label) if t)
            facets.append((title, rows, len(groups)))
    n = len(facets)
    ncols = min(n, 3)
    nrows = -(-n // ncols)
    cmap = ListedColormap([CLASS_COLOURS[c] for c in CLASS_ORDER])
    norm = BoundaryNorm(np.arange(len(CLASS_ORDER) + 1) - 0.5, cmap.N)
    all_rows = pd.concat([s.table for s in studies])
    col_values = list(dict.fromkeys(sorted(all_rows[col_axis].unique())))
    row_values = list(dict.fromkeys(sorted(all_rows[row_axis].unique()))) if row_axis else [""]
    cell_in = min(0.9, MAX_MAP_WIDTH_IN / (ncols * max(len(col_values), 3)))
    width_cells = cell_in * max(len(col_values), 3)
    row_in = min(0.55, MAX_MAP_HEIGHT_IN / (nrows * max(len(row_values), 2)))
    fig = new_figure((width_cells + 1.2) * ncols + 1.6,
                     (row_in * max(len(row_values), 2) + 1.3) * nrows)
    panels = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    for ax, (title, rows, n_groups) in zip(panels, facets, strict=False):
        codes = _class_codes(rows, row_axis, col_axis, row_values, col_values)
        ax.imshow(codes, cmap=cmap, norm=norm, origin="lower", aspect="auto")
        if codes.size <= MAX_CELL_LABELS and len(col_values) <= MAX_LABELLED_COLUMNS:
            for (i, j), code in np.ndenumerate(codes):
                name = CLASS_ORDER[code]
                text = (SHORT_CLASS_NAMES.get(name, name) if cell_in < FULL_NAME_CELL_IN
                        else name.replace("-", "-\n", 1) if len(col_values) > 4 else name)
                ax.text(j, i, text,
                        ha="center", va="center", fontsize=7,
                        color="white" if name in (PERIODIC, CHAOTIC, "failed") else "black")
        ax.set_xticks(*_ticks(col_values, max(2, min(MAX_MAP_TICKS,
                                                     int(width_cells / TICK_LABEL_IN)))))
        ax.set_xlabel(axis_label(col_axis, _numeric(col_values)))
        if row_axis:
            ax.set_yticks(*_ticks(row_values))
            ax.set_ylabel(axis_label(row_axis, _numeric(row_values)))
        else:
            ax.set_yticks([0], ["all cases"])
            ax.set_ylabel("response class")
        ax.grid(False)
        extra = f" (first {MAX_FACETS} of {n_groups})" if n_groups > MAX_FACETS else ""
        ax.set_title((title or "Response class") + extra)
    for ax in panels[n:]:
        ax.set_visible(False)
    fig.legend(handles=[Patch(facecolor=CLASS_COLOURS[c], edgecolor="0.3", label=c)
                        for c in CLASS_ORDER],
               loc="outside right center", title="response class")
    return fig


SECTION_COLUMN = "section_x_um"
"""Table column holding each case's section points (x at t = nT [µm], a list)."""


@styled
def bifurcation_figure(studies: Sequence[StudyTable], axis: str) -> Figure:
    """Bifurcation diagram against a numeric axis: section points and λ₁ ± its interval.

    Parameters
    ----------
    studies : sequence of StudyTable
        Studies whose tables have :data:`SECTION_COLUMN`, ``lyapunov_exponent_per_s`` and
        ``lyapunov_ci_per_s``; each gets its own marker.
    axis : str
        The numeric grid axis.

    Returns
    -------
    matplotlib.figure.Figure
        Top: every kept section point x(nT) [µm] of every case (one column of points
        per case: a period-p orbit shows p distinct points, a quasi-periodic or chaotic one
        a spread). Bottom: λ₁ [1/s] with its 95 % batch-means interval, zero dashed. Both
        coloured by response class (the class map's colours).
    """
    fig = new_figure(8.0, 6.4)
    top, bottom = fig.subplots(2, 1, sharex=True)
    markers = ("o", "s", "^", "D")
    seen: set[str] = set()
    values = np.concatenate([s.table[axis].to_numpy(float) for s in studies])
    log_x = values.min() > 0 and values.max() > LOG_AXIS_SPAN * values.min()
    for k, study in enumerate(studies):
        marker = markers[k % len(markers)]
        # Cases that differ in another swept parameter stand side by side at each value:
        # stacked in one column, a period-1 orbit per case read as an irregular spread.
        groups = _groups(study.table, [a for a in study.axes if a != axis])
        for g, (_, rows) in enumerate(groups):
            for _, case in rows.iterrows():
                label = case["response_class"]
                colour = CLASS_COLOURS.get(label, CLASS_COLOURS[UNRESOLVED])
                x = _dodged(float(case[axis]), g, len(groups), values, log_x)
                points = case.get(SECTION_COLUMN)
                if isinstance(points, list | np.ndarray) and len(points):
                    top.plot(np.full(len(points), x), points, marker, color=colour, ms=3,
                             alpha=0.7, mec="none")
                lam, ci = case.get("lyapunov_exponent_per_s"), case.get("lyapunov_ci_per_s")
                if lam is not None and np.isfinite(lam):
                    bottom.errorbar(x, lam, yerr=ci if np.isfinite(ci) else None,
                                    fmt=marker, color=colour, ms=4, capsize=2,
                                    label=label if label not in seen else None)
                    seen.add(label)
    bottom.axhline(0.0, color="0.4", ls="--", lw=0.8)
    linthresh = _lyapunov_linthresh(studies)
    if linthresh is not None:
        symlog_scale(bottom.yaxis, linthresh)
    top.set_ylabel("section x(nT) [µm]")
    top.set_title(f"Stroboscopic section and largest Lyapunov exponent vs {axis_name(axis)}")
    bottom.set_ylabel("λ₁ [1/s] (95 % interval)" if linthresh is None else
                      f"λ₁ [1/s] (95 % interval; log beyond ±{linthresh:g})")
    bottom.set_xlabel(axis_label(axis))
    if log_x:
        log_scale(bottom.xaxis)
    if seen:
        bottom.legend(title="response class")
    return fig


DODGE_SPAN = 0.5
"""Fraction of the smallest step between an axis' values that the side-by-side columns of
one value span (the rest keeps neighbouring values apart)."""


def _dodged(x: float, g: int, n: int, values: np.ndarray, log_x: bool) -> float:
    """Position of group ``g`` of ``n`` at axis value ``x``: the groups side by side within
    :data:`DODGE_SPAN` of the smallest step between ``values`` (a ratio on a log axis)."""
    if n == 1:
        return x
    unique = np.unique(values[np.isfinite(values)])
    where = (g - (n - 1) / 2.0) / n
    if log_x:
        ratio = float(np.min(unique[1:] / unique[:-1])) if unique.size > 1 else 1.1
        return x * ratio ** (DODGE_SPAN * where)
    step = float(np.min(np.diff(unique))) if unique.size > 1 else 0.1 * (abs(x) or 1.0)
    return x + DODGE_SPAN * step * where


LYAPUNOV_SYMLOG_SPAN = 100.0
"""A bifurcation diagram's λ₁ panel goes on a symmetric log axis when its largest
|λ₁| + interval is more than this many times the median case's: one case's wide interval
(±12 000 1/s for a 1 mm microseparation over 3 cycles) would squash every other case to a
line at 0."""


def _lyapunov_linthresh(studies: Sequence[StudyTable]) -> float | None:
    """The symlog linear range for the λ₁ panel (the power of ten at or below the median
    case's |λ₁| + interval), or None when a linear axis shows every case."""
    extents = []
    for study in studies:
        if "lyapunov_exponent_per_s" not in study.table:
            continue
        lam = study.table["lyapunov_exponent_per_s"].to_numpy(float)
        ci = study.table.get("lyapunov_ci_per_s", pd.Series(np.nan, index=study.table.index))
        ci = np.nan_to_num(ci.to_numpy(float), nan=0.0)
        extents.extend((np.abs(lam) + ci)[np.isfinite(lam)])
    extents = np.asarray(extents)
    extents = extents[extents > 0]
    if not extents.size:
        return None
    typical = float(np.median(extents))
    if extents.max() <= LYAPUNOV_SYMLOG_SPAN * typical:
        return None
    return float(10.0 ** np.floor(np.log10(typical)))


def comparison_figure(studies: Sequence[StudyTable], comparison: Comparison) -> Figure:
    """The Figure of one chosen :class:`Comparison`."""
    if comparison.kind == "bifurcation":
        return bifurcation_figure(studies, comparison.axes[0])
    if comparison.kind == "lines":
        return lines_figure(studies, comparison.axes[0])
    if comparison.kind == "strips":
        return strips_figure(studies, comparison.axes[0])
    return class_map_figure(studies, comparison.axes)


def comparison_caption(comparison: Comparison, n_studies: int) -> str:
    """One sentence saying what a comparison plot shows."""
    side = " Studies are told apart by line style." if n_studies > 1 else ""
    if comparison.kind == "lines":
        return (f"Dominant squeak frequency, its RMS amplitude and maximum penetration against "
                f"{comparison.axes[0]}, one line per value of the other swept parameters; "
                f"failed or missing cases leave gaps.{side}")
    if comparison.kind == "strips":
        return (f"Dominant squeak frequency, its RMS amplitude and maximum penetration per "
                f"{comparison.axes[0]}: "
                f"each case a point, the median a bar.")
    if comparison.kind == "bifurcation":
        return (f"Bifurcation diagram: the head's tangential position x at every kept "
                f"gait-cycle start (stroboscopic section) and the largest Lyapunov exponent "
                f"λ₁ with its 95 % interval against {comparison.axes[0]}, coloured by "
                f"response class; one point per section of a period-1 orbit, a spread for "
                f"irregular motion. Where other parameters are swept too, each of their "
                f"combinations has its own column at each value, side by side in the results "
                f"table's order.{side}")
    over = " × ".join(comparison.axes)
    return f"Response class of every case over {over} (white: no case stored)."
