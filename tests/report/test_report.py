"""build_report on small real study stores: the page, its links, table, CSV and figures."""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr

import hipstudy
from hipstudy.errors import StoreError
from hipstudy.report import build_report
from hipstudy.report.build import build_from_datasets
from hipstudy.report.case_figures import case_figure, penetration_acceleration
from hipstudy.report.comparison_figures import (
    Comparison,
    StudyTable,
    choose_comparisons,
    comparison_figure,
)
from hipstudy.report.data import case_dataset, case_geometry, case_table, grid_axes
from tests.report.conftest import run_cli


class PageParser(HTMLParser):
    """Collects linked files and the cells of the results tables."""

    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.rows: list[list[str]] = []
        self._in_results = False
        self._cell: list[str] | None = None
        self._row: list[str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = dict(attrs)
        if tag in ("img", "audio") and values.get("src"):
            self.links.append(values["src"])
        if tag == "a" and values.get("href") and "#" not in values["href"]:
            self.links.append(values["href"])
        if tag == "table":
            self._in_results = values.get("class") == "results"
        if self._in_results and tag == "tr":
            self._row = []
        if self._in_results and tag == "td":
            self._cell = []

    def handle_endtag(self, tag: str) -> None:
        if tag == "td" and self._cell is not None and self._row is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        if tag == "tr" and self._row:
            self.rows.append(self._row)
            self._row = None
        if tag == "table":
            self._in_results = False

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)


def parse(index: Path) -> PageParser:
    parser = PageParser()
    parser.feed(index.read_text(encoding="utf-8"))
    parser.close()
    return parser


@pytest.fixture(scope="module")
def grid_report(grid_store: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build_report([grid_store], tmp_path_factory.mktemp("grid_report"))


def _assert_labelled(fig) -> None:
    """Every visible axes has x and y labels; colorbars carry their label on one axis."""
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        if ax.get_label() == "<colorbar>":
            assert ax.get_ylabel() or ax.get_xlabel()
            continue
        assert ax.get_xlabel(), ax.get_title()
        assert ax.get_ylabel(), ax.get_title()
        labelled = [line for line in ax.get_lines() if not line.get_label().startswith("_")]
        if len(labelled) >= 2:
            assert ax.get_legend() is not None, ax.get_title()


def test_page_parses_and_every_link_resolves(grid_report: Path) -> None:
    page = parse(grid_report)
    out = grid_report.parent
    media = [link for link in page.links if link.endswith((".png", ".wav"))]
    assert any(link.endswith(".wav") for link in media)
    assert sum(link.startswith("figures/case_") for link in media) == 4
    for link in page.links:
        assert not link.startswith(("http:", "https:", "/")), link
        assert (out / link).is_file() and (out / link).stat().st_size > 0, link
    markdown = (out / "report.md").read_text(encoding="utf-8")
    for link in media:
        assert f"({link})" in markdown


def test_results_table_one_row_per_case_with_the_stored_values(
        grid_report: Path, grid_store: Path) -> None:
    ds = hipstudy.open_study(grid_store)
    rows = parse(grid_report).rows
    assert len(rows) == ds.sizes["cup_radius_mm"] * ds.sizes["friction"] == 4
    for cells in rows:
        case = ds.sel(cup_radius_mm=float(cells[0]), friction=cells[1])
        assert cells[2] == "ok" == str(case["status"].values)
        assert cells[3] == str(case["response_class"].values)
        # Displayed to 1 Hz, 3 significant µm, 1 N: compare at that precision.
        assert float(cells[4]) == pytest.approx(float(case["dominant_frequency"]), abs=0.5)
        top = [float(f) for f in cells[5].split(",")]
        stored = case["peak_frequency"].values[: len(top)]
        np.testing.assert_allclose(top, stored, atol=0.5)
        # Amplitude and penetration are shown to 3 significant digits.
        assert float(cells[6]) == pytest.approx(float(case["squeak_amplitude"]), rel=5e-3)
        assert float(cells[7]) == pytest.approx(float(case["max_penetration"]) * 1e6, rel=5e-3)
        assert float(cells[8]) == pytest.approx(float(case["peak_normal_force"]), abs=0.5)


def test_summary_csv_matches_the_dataset(grid_report: Path, grid_store: Path) -> None:
    ds = hipstudy.open_study(grid_store)
    summary = pd.read_csv(grid_report.parent / "summary.csv")
    assert len(summary) == 4
    for _, row in summary.iterrows():
        case = ds.sel(cup_radius_mm=row["cup_radius_mm"], friction=row["friction"])
        assert row["response_class"] == str(case["response_class"].values)
        assert row["max_penetration_um"] == pytest.approx(float(case["max_penetration"]) * 1e6)
        assert row["dominant_frequency_hz"] == pytest.approx(float(case["dominant_frequency"]))
        assert row["stick_fraction"] == pytest.approx(float(case["stick_fraction"]))
        assert row["case_id"] == str(case["case_id"].values)


def test_every_figure_axis_is_labelled(grid_store: Path) -> None:
    ds = hipstudy.open_study(grid_store)
    table = case_table(ds)
    axes = grid_axes(ds)
    case = case_dataset(ds, table.iloc[0], axes)
    _assert_labelled(case_figure(case, case_geometry(case), "case"))
    studies = [StudyTable("grid", table, tuple(axes), ("cup_radius_mm",))]
    chosen = choose_comparisons(axes, ["cup_radius_mm"])
    assert [c.kind for c in chosen] == ["lines", "classes"]
    for comparison in [*chosen, Comparison("strips", ("friction",)),
                       Comparison("classes", ("friction",))]:
        _assert_labelled(comparison_figure(studies, comparison))


def test_penetration_acceleration_is_the_derivative_of_the_rate(grid_store: Path) -> None:
    ds = hipstudy.open_study(grid_store)
    case = ds.sel(cup_radius_mm=25.0, friction="dry").load()
    rate = np.asarray(case["penetration_rate"].values, dtype=float)
    times = np.asarray(case["time"].values, dtype=float)
    accel = penetration_acceleration(case)
    # Central differences at 50 kHz resolve the ~2-8 kHz squeak to a few per cent;
    # the store keeps float32 time series, so compare in the median.
    finite_difference = np.gradient(rate, times)
    scale = np.median(np.abs(accel))
    assert np.median(np.abs(finite_difference - accel)) < 0.05 * scale


def test_case_selector_limits_the_panels(grid_store: Path, tmp_path: Path) -> None:
    index = build_report([grid_store], tmp_path, cases="friction == 'dry' and cup_radius_mm > 20")
    figures = sorted(p.name for p in (tmp_path / "figures").glob("case_*.png"))
    assert figures == ["case_cup_radius_mm_25_friction_dry.png"]
    assert len(parse(index).rows) == 4


def test_failed_and_missing_cases_are_reported_not_plotted(grid_store: Path,
                                                           tmp_path: Path) -> None:
    ds = hipstudy.open_study(grid_store).load()
    status = ds["status"].values.astype(object)
    status[1, 0] = "failed"
    status[1, 1] = "missing"
    ds["status"] = (ds["status"].dims, status)
    ds["error"] = ds["error"].astype(object)
    ds["error"][1, 0] = "max_steps reached at t = 0 s"
    for name in ("x", "y", "vx", "vy", "ax", "ay"):
        ds[name][1] = np.nan
    index = build_from_datasets([ds], ["edited"], ["edited"], tmp_path, cases=None)
    rows = {(r[0], r[1]): r for r in parse(index).rows}
    assert rows[("16", "dry")][2:4] == ["failed", "failed"]
    assert rows[("16", "dry")][4] == "–"
    assert "max_steps reached" in rows[("16", "dry")][-1]
    assert rows[("16", "low")][2] == "missing"
    assert not (tmp_path / "figures" / "case_cup_radius_mm_16_friction_low.png").exists()
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert sorted(summary["status"]) == ["failed", "missing", "ok", "ok"]
    # The failed case's panel says why it has no figure (it used to claim the case had
    # failed before producing samples, when the store only read them as NaN).
    build_from_datasets([ds], ["edited"], ["edited"], tmp_path / "failed",
                        cases="status == 'failed'")
    markdown = (tmp_path / "failed" / "report.md").read_text(encoding="utf-8")
    assert ("No figure or audio: a failed case's results are not results, so the store "
            "reads its time series as NaN") in markdown


def test_compare_matches_on_shared_axes_and_calls_out_differences(
        grid_store: Path, low_friction_study: xr.Dataset, tmp_path: Path) -> None:
    grid = hipstudy.open_study(grid_store)
    index = build_from_datasets([grid, low_friction_study], ["grid", "low"],
                                [str(grid_store), "low"], tmp_path, cases="cup_radius_mm == 25")
    text = index.read_text(encoding="utf-8")
    # The grid sweeps friction, the other study fixes it to 'low': a config difference.
    assert "Fixed parameter friction.static: — in grid, 0.00015 in low." in text
    assert "matched cases differ between grid and low" in text
    summary = pd.read_csv(tmp_path / "summary.csv")
    assert summary["study"].value_counts().to_dict() == {"grid": 4, "low": 2}
    page = parse(index)
    assert len(page.rows) == 6
    # Cases present in both studies are listed once more, side by side, in one matched table.
    assert text.count('<table class="matched">') == 1
    assert "low: dominant frequency [Hz]" in (tmp_path / "report.md").read_text(encoding="utf-8")
    for link in page.links:
        assert (tmp_path / link).is_file() and (tmp_path / link).stat().st_size > 0


def test_bad_inputs_raise_store_errors(grid_store: Path, unrelated_study: xr.Dataset,
                                       tmp_path: Path) -> None:
    with pytest.raises(StoreError, match="nowhere.zarr: no such study store"):
        build_report([tmp_path / "nowhere.zarr"], tmp_path / "out")
    plain = tmp_path / "plain.zarr"
    xr.Dataset({"a": ("x", np.arange(3.0))}).to_zarr(plain, zarr_format=3, consolidated=False)
    with pytest.raises(StoreError, match="not a hipstudy"):
        build_report([plain], tmp_path / "out")
    with pytest.raises(StoreError, match="share no swept parameter"):
        build_from_datasets([hipstudy.open_study(grid_store), unrelated_study],
                            ["grid", "unrelated"], ["grid", "unrelated"], tmp_path / "out")
    with pytest.raises(StoreError, match="not a valid selection"):
        build_report([grid_store], tmp_path / "out", cases="no_such_column > 1")
    empty = hipstudy.open_study(grid_store).load()
    empty["status"] = (empty["status"].dims, np.full(empty["status"].shape, "missing"))
    with pytest.raises(StoreError, match="holds no finished or failed case"):
        build_from_datasets([empty], ["empty"], ["empty"], tmp_path / "out")
    assert not (tmp_path / "out").exists()


@pytest.mark.slow  # ~17 s; CI runs it with make test-slow
def test_a_100_case_report_lists_every_case_and_limits_the_panels(
        grid_store: Path, tmp_path: Path) -> None:
    # Tables and comparison plots cover all 100 cases; per-case panels stop at 8 (their
    # time is what a large report costs: benchmarks/report.py measures it).
    small = hipstudy.open_study(grid_store).load()
    big = small.isel(cup_radius_mm=np.arange(25) % 2, friction=np.arange(4) % 2)
    big = big.assign_coords(cup_radius_mm=np.linspace(14.0, 26.0, 25),
                            friction=["dry", "low", "coulomb", "none"])
    index = build_from_datasets([big], ["big"], ["big"], tmp_path)
    assert len(parse(index).rows) == 100
    assert len(list((tmp_path / "figures").glob("case_*.png"))) == 8


def test_cli_report_writes_the_page_and_refuses_a_non_store(grid_store: Path,
                                                            tmp_path: Path) -> None:
    ok = run_cli(["report", str(grid_store), "--out", str(tmp_path / "cli"),
                  "--cases", "cup_radius_mm == 16 and friction == 'low'"], tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert (tmp_path / "cli" / "index.html").is_file()
    assert (tmp_path / "cli" / "summary.csv").is_file()
    bad = run_cli(["report", str(tmp_path), "--out", str(tmp_path / "bad")], tmp_path)
    assert bad.returncode != 0
    assert "hipstudy: error:" in bad.stderr and "Traceback" not in bad.stderr


def test_a_selector_continued_over_lines_is_echoed_on_one(grid_store: Path,
                                                          tmp_path: Path) -> None:
    # make regimes continues its --cases over lines with backslashes; the shell keeps the
    # indentation inside the quotes, and the report echoed it ("and              clearance").
    cases = "cup_radius_mm == 25 and \\\n        friction == 'dry'".replace("\\\n", "")
    index = build_from_datasets([hipstudy.open_study(grid_store)], ["grid"],
                                [str(grid_store)], tmp_path, cases=cases)
    text = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert "Cases selected by --cases \"cup_radius_mm == 25 and friction == 'dry'\": 1 of 4." \
        in text
    assert index.is_file()
