"""Class maps stay legible: cell labels never overlap, and angle axes carry their unit."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from hipstudy.report.comparison_figures import (
    SHORT_CLASS_NAMES,
    StudyTable,
    axis_label,
    bifurcation_figure,
    class_map_figure,
)

AXES = ("inclination_deg", "anteversion_deg", "microseparation_mm")


def _study(n_inclinations: int) -> StudyTable:
    """The cup_orientation grid's shape: inclination x anteversion x 3 microseparations."""
    rows = [{"inclination_deg": 30.0 + 5 * i, "anteversion_deg": a, "microseparation_mm": s,
             "response_class": "periodic" if i == n_inclinations - 1 else "unresolved"}
            for i, a, s in itertools.product(range(n_inclinations), (0.0, 10.0, 20.0, 30.0),
                                             (0.0, 0.5, 1.0))]
    return StudyTable("cup", pd.DataFrame(rows), AXES, AXES)


def _cell_labels(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    return [[(t.get_text(), t.get_window_extent(renderer)) for t in ax.texts]
            for ax in fig.axes if ax.texts]


@pytest.mark.parametrize("n_inclinations", [8, 3])
def test_cell_labels_do_not_overlap_their_neighbours(n_inclinations):
    # The first cup_orientation report wrote "unresolvedunresolved..." across 8 columns of
    # three facets: each label was wider than its cell.
    fig = class_map_figure([_study(n_inclinations)], ("inclination_deg", "anteversion_deg"))
    panels = _cell_labels(fig)
    assert len(panels) == 3
    for labels in panels:
        assert len(labels) == 4 * n_inclinations
        for (_, a), (_, b) in itertools.combinations(labels, 2):
            assert not a.overlaps(b)
    names = {text for labels in panels for text, _ in labels}
    # 8 columns in 3 facets leave 0.46 in per cell: the short names; 3 columns fit the full.
    assert names == ({"unres.", "per."} if n_inclinations == 8 else {"unresolved", "periodic"})
    assert set(SHORT_CLASS_NAMES) >= {"periodic", "quasi-periodic", "chaotic", "unresolved"}


def test_angle_axes_are_labelled_in_degrees():
    assert axis_label("inclination_deg") == "inclination [°]"
    assert axis_label("cup_radius_mm") == "cup radius [mm]"
    assert axis_label("restitution") == "restitution [-]"


@pytest.mark.parametrize(("low", "high"), [(0.003, 200.0), (2.0, 9.0)])
def test_log_axis_labels_are_plain_text(low, high):
    # With text.parse_math off (labels are user data), matplotlib's own log labels printed
    # verbatim as "$\mathdefault{10^{2}}$" in the cup_orientation report.
    from hipstudy.report.style import log_scale, new_figure, styled

    @styled
    def draw():
        fig = new_figure(3, 3)
        ax = fig.subplots()
        ax.plot([1, 2], [low, high])
        log_scale(ax.yaxis)
        ax.set_ylim(low, high)
        return fig

    fig = draw()
    FigureCanvasAgg(fig).draw()
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_yticklabels() + ax.get_yticklabels(minor=True)]
    shown = [t for t in labels if t]
    assert shown and not any(c in t for t in shown for c in "$\\{}")
    if low < 1:  # decades: 10⁻², 10⁻¹, 10⁰, 10¹, 10²
        assert {"10⁻²", "10⁰", "10²"} <= set(shown)
    else:  # within one decade the minor ticks carry the labels
        assert "2×10⁰" in shown and "6×10⁰" in shown


def _lyapunov_study(intervals):
    """A bifurcation study: λ₁ -20 ... -2240 1/s, one interval per case."""
    lam = [-20.0, -25.0, -30.0, -900.0, -2240.0]
    rows = [{"inclination_deg": 30.0 + 5 * i, "response_class": "unresolved",
             "lyapunov_exponent_per_s": value, "lyapunov_ci_per_s": ci,
             "section_x_um": [0.1, 0.2]}
            for i, (value, ci) in enumerate(zip(lam, intervals, strict=True))]
    return StudyTable("cup", pd.DataFrame(rows), ("inclination_deg",), ("inclination_deg",))


def test_one_wide_lyapunov_interval_puts_the_panel_on_a_symlog_axis():
    # cup_orientation's 1 mm microseparation cases carry ±12 000 1/s intervals: on a
    # linear axis the other cases (|λ₁| + interval ≈ 20-50 1/s) sat on the zero line.
    # Median extent here 70 1/s, largest 12 900: > 100x, so symlog, linear within ±10.
    fig = bifurcation_figure([_lyapunov_study([10.0, 30.0, 40.0, 12000.0, 50.0])],
                             "inclination_deg")
    FigureCanvasAgg(fig).draw()
    bottom = fig.axes[1]
    assert bottom.get_yscale() == "symlog"
    assert bottom.yaxis.get_transform().linthresh == 10.0
    assert bottom.get_ylabel() == "λ₁ [1/s] (95 % interval; log beyond ±10)"
    labels = [t.get_text() for t in bottom.get_yticklabels()]
    assert "−10³" in labels and "0" in labels
    assert not [text for text in labels if "$" in text or "^" in text]


def test_comparable_lyapunov_intervals_keep_a_linear_axis():
    # Largest extent 2290 vs median 70 1/s: < 100x, a linear axis shows every case.
    fig = bifurcation_figure([_lyapunov_study([10.0, 30.0, 40.0, 100.0, 50.0])],
                             "inclination_deg")
    assert fig.axes[1].get_yscale() == "linear"


def test_the_squeak_spectrum_panel_labels_its_decades_in_plain_text():
    # The case figure's spectrum panel drew with semilogy, bypassing log_scale: its decades
    # printed as "$\mathdefault{10^{3}}$" in every case figure (seen in a report's PNG).
    import hipstudy
    from hipstudy.report.case_figures import draw_spectrum
    from hipstudy.report.style import new_figure, styled

    case = hipstudy.simulate(["solver.duration_s=0.2"])

    @styled
    def draw():
        fig = new_figure(4, 3)
        draw_spectrum(fig.subplots(), case)
        return fig

    fig = draw()
    FigureCanvasAgg(fig).draw()
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    shown = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert len(shown) >= 3 and all(t.startswith("10") for t in shown)
    assert not any(c in t for t in shown for c in "$\\{}")


def test_a_second_swept_axis_stands_side_by_side_in_the_bifurcation_diagram():
    # 2 clearances x 3 cup radii, each case a period-1 orbit (one section point): stacked
    # at each clearance the three radii read as an irregular spread (seen in a report).
    rows = [{"clearance_mm": c, "cup_radius_mm": r, "response_class": "periodic",
             "lyapunov_exponent_per_s": -20.0, "lyapunov_ci_per_s": 1.0,
             "section_x_um": [r / 10.0]}
            for c in (0.02, 0.1) for r in (14.0, 20.0, 26.0)]
    study = StudyTable("grid", pd.DataFrame(rows), ("clearance_mm", "cup_radius_mm"),
                       ("clearance_mm", "cup_radius_mm"))
    top = bifurcation_figure([study], "clearance_mm").axes[0]
    xs = sorted(float(line.get_xdata()[0]) for line in top.get_lines())
    # Three columns at each clearance, 0.5 x the 0.08 mm step wide in all: offsets
    # -1/3, 0, +1/3 of 0.04 mm; neighbouring values stay apart.
    assert xs == pytest.approx([0.02 - 0.04 / 3, 0.02, 0.02 + 0.04 / 3,
                                0.1 - 0.04 / 3, 0.1, 0.1 + 0.04 / 3], rel=1e-12)


def test_the_spectrum_panel_draws_the_squeak_floor_and_spans_the_analysis_range():
    # The floor is drawn as the PSD peak of a bin-centred tone of that RMS amplitude
    # (amplitude^2 / ENBW, Hann over 0.1 s segments: 15 Hz), and the axis spans 120 dB below
    # the strongest bin, not the ~300 decades to a component that is zero to rounding; a
    # case with no motion in the band gets an axis around the floor alone.
    import xarray as xr

    import hipstudy
    from hipstudy.report.case_figures import draw_spectrum
    from hipstudy.report.style import new_figure, styled

    case = hipstudy.simulate(["solver.duration_s=0.2"])
    still = case.copy()
    still["ax"] = xr.zeros_like(case["ax"])
    still["ay"] = xr.zeros_like(case["ay"])

    @styled
    def draw(data):
        fig = new_figure(4, 3)
        draw_spectrum(fig.subplots(), data, floor_m_s2=1e-3)
        return fig

    for data in (case, still):
        ax = draw(data).axes[0]
        floor = [line for line in ax.get_lines() if line.get_linestyle() == ":"]
        assert len(floor) == 1 and floor[0].get_label().startswith("squeak floor: a 0.001")
        assert floor[0].get_ydata()[0] == pytest.approx(1e-6 / 15.0, rel=1e-3)
        low, high = ax.get_ylim()
        strongest = max(np.max(line.get_ydata()) for line in ax.get_lines()[:2])
        if data is case:
            assert low == pytest.approx(strongest * 1e-12, rel=1e-6) and high > strongest
        else:
            assert (low, high) == pytest.approx((1e-6 / 15.0 / 1000.0, 1e-6 / 15.0 * 10.0))
