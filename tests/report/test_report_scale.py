"""A report of 10^5 cases (issue #15): the vectorised paths give what the case-by-case
ones gave, and the tables and maps stay bounded."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml
from matplotlib.backends.backend_agg import FigureCanvasAgg

from hipstudy.report import compare
from hipstudy.report.comparison_figures import (
    CLASS_ORDER,
    EMPTY_PANEL_NOTES,
    MAX_MAP_HEIGHT_IN,
    MAX_MAP_TICKS,
    MAX_MAP_WIDTH_IN,
    TICK_LABEL_IN,
    StudyTable,
    _class_codes,
    class_map_figure,
    lines_figure,
)
from hipstudy.report.content import (
    DISPLAY_COLUMNS,
    MAX_TABLE_ROWS,
    display_rows,
    matched_rows,
    table_note,
)
from hipstudy.report.data import _same_config
from hipstudy.study.query import flat_config
from hipstudy.variables import UNRESOLVED


def _table(n_rows: int, n_cols: int) -> pd.DataFrame:
    rng = np.random.default_rng(1)
    rows, cols = np.meshgrid(np.arange(n_rows) * 0.5, np.arange(n_cols) + 10.0,
                             indexing="ij")
    labels = np.asarray([*CLASS_ORDER, "no such class", np.nan], dtype=object)
    table = pd.DataFrame({"clearance_mm": rows.ravel(), "cup_radius_mm": cols.ravel(),
                          "response_class": rng.choice(labels, rows.size),
                          "status": "ok"})
    for column in ("dominant_frequency_hz", "squeak_amplitude_m_s2", "max_penetration_um"):
        table[column] = rng.uniform(1.0, 2.0, rows.size)
    return table


def test_class_codes_are_those_of_the_case_by_case_loop():
    table = _table(7, 5).sample(frac=0.8, random_state=2)   # some cells without a case
    rows, cols = sorted(table.clearance_mm.unique()), sorted(table.cup_radius_mm.unique())
    expected = np.full((len(rows), len(cols)), CLASS_ORDER.index("missing"))
    for _, case in table.iterrows():
        label = case["response_class"]
        expected[rows.index(case.clearance_mm), cols.index(case.cup_radius_mm)] = (
            CLASS_ORDER.index(label) if label in CLASS_ORDER else CLASS_ORDER.index(UNRESOLVED))
    got = _class_codes(table, "clearance_mm", "cup_radius_mm", rows, cols)
    assert (got == expected).all()


def test_a_large_class_map_stays_a_page_tall_with_spread_ticks():
    study = StudyTable("s", _table(100, 300), ("cup_radius_mm", "clearance_mm"),
                       ("cup_radius_mm", "clearance_mm"))
    fig = class_map_figure([study], ("cup_radius_mm", "clearance_mm"))
    # Cells at most MAX_MAP_HEIGHT_IN tall in all, plus the 1.3 inch of title and labels.
    assert fig.get_size_inches()[1] <= MAX_MAP_HEIGHT_IN + 1.3 + 1e-9
    ax = fig.axes[0]
    # Column labels at least TICK_LABEL_IN apart over the map's 11 inch (12 of them).
    assert len(ax.get_xticks()) == int(MAX_MAP_WIDTH_IN / TICK_LABEL_IN)
    assert len(ax.get_yticks()) == MAX_MAP_TICKS
    assert ax.get_xticklabels()[-1].get_text() == "309"       # the last value is ticked


def test_many_combinations_are_one_line_per_panel():
    table = _table(40, 6)
    table.loc[table.index % 2 == 0, "squeak_amplitude_m_s2"] = 0.0   # on a log axis
    study = StudyTable("s", table, ("cup_radius_mm", "clearance_mm"),
                       ("cup_radius_mm", "clearance_mm"))
    fig = lines_figure([study], "cup_radius_mm")
    FigureCanvasAgg(fig).draw()
    for ax in fig.axes:
        grey, median = ax.lines
        x = grey.get_xdata()
        # 40 clearances: 6 radii each, a NaN between two (a gap).
        assert len(x) == 40 * 7 and np.isnan(x[6::7]).all() and np.isfinite(x[:6]).all()
        assert len(median.get_xdata()) == 6


def test_results_table_lists_the_first_rows_and_says_so():
    table = _table(MAX_TABLE_ROWS + 1, 1)
    for column in ("peak_1_hz", "peak_2_hz", "peak_3_hz", *DISPLAY_COLUMNS):
        table[column] = table.get(column, 1.0)
    table["evidence"], table["error"] = "rule", ""
    header, rows = display_rows(table, ["clearance_mm"])
    assert len(rows) == MAX_TABLE_ROWS and rows[-1][0] == f"{(MAX_TABLE_ROWS - 1) * 0.5:g}"
    assert table_note(table) == (f"The first {MAX_TABLE_ROWS} of {MAX_TABLE_ROWS + 1} cases "
                                 "(grid order); every case is in summary.csv.")
    assert table_note(table.head(MAX_TABLE_ROWS)) == ""


def test_matched_cases_table_is_bounded_too():
    # Two compared 10^5-case studies matched 10^5 rows into one HTML/Markdown table.
    base, other = _table(MAX_TABLE_ROWS + 5, 1), _table(MAX_TABLE_ROWS + 5, 1)
    matched = compare.matched_cases(base, other, ["clearance_mm"], ("a", "b"))
    assert len(matched) == MAX_TABLE_ROWS + 5
    header, rows = matched_rows(matched, ["clearance_mm"], ("a", "b"))
    assert len(rows) == MAX_TABLE_ROWS and rows[-1][0] == f"{(MAX_TABLE_ROWS - 1) * 0.5:g}"
    assert table_note(matched, matched=True) == (
        f"The first {MAX_TABLE_ROWS} of {MAX_TABLE_ROWS + 5} matched cases (grid order); "
        "every case of both studies is in summary.csv (its study column).")


CONFIG = ("implant:\n  cup_radius_mm: {r}\n  clearance_mm: 0.05\nfriction:\n  dynamic: {mu}\n"
          "analysis:\n  band_hz:\n  - 500\n  - 10000\n")


@pytest.mark.parametrize("values", [
    [(14.0, 0.1), (16.0, 0.1), (18.0, 0.1)],
    [(14.0, 0.1), (14, 0.1)],           # 14 == 14.0: the same value, another text
    [(14.0, ".nan"), (14.0, ".nan")],   # NaN is never the same as itself
    [(14.0, 0.1)],
])
def test_same_config_is_that_of_comparing_every_parsed_case(values):
    texts = [CONFIG.format(r=r, mu=mu) for r, mu in values]
    configs = [flat_config(yaml.safe_load(t), lists=True) for t in texts]
    expected = {k: v for k, v in configs[0].items()
                if all(c.get(k) == v for c in configs[1:])}
    got = _same_config(texts)
    assert list(got) == list(expected) and got == expected


def test_same_config_leaves_a_differing_list_item_to_the_case_by_case_path():
    texts = [CONFIG.format(r=14.0, mu=0.1), CONFIG.format(r=14.0, mu=0.1).replace("500", "400")]
    assert _same_config(texts) is None


def test_a_panel_with_nothing_to_draw_says_why_over_the_swept_range():
    # A summary-only store of cases without a squeak peak (frequency NaN, amplitude 0: the
    # 10^6-case bench store) drew empty frames on matplotlib's default -0.05..0.05 x range.
    table = _table(10, 3)
    table["dominant_frequency_hz"] = np.nan
    table["squeak_amplitude_m_s2"] = 0.0
    study = StudyTable("s", table, ("cup_radius_mm", "clearance_mm"),
                       ("cup_radius_mm", "clearance_mm"))
    fig = lines_figure([study], "cup_radius_mm")
    FigureCanvasAgg(fig).draw()
    frequency, amplitude, penetration = fig.axes
    assert [t.get_text() for t in frequency.texts] == [EMPTY_PANEL_NOTES["dominant_frequency_hz"]]
    assert [t.get_text() for t in amplitude.texts] == [EMPTY_PANEL_NOTES["squeak_amplitude_m_s2"]]
    assert frequency.get_xlim() == amplitude.get_xlim() == (10.0, 12.0)  # radii 10, 11, 12 mm
    assert not frequency.lines and not amplitude.lines  # zeros are not drawn through it
    assert not penetration.texts and penetration.get_legend() is not None
