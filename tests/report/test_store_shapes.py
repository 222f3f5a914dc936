"""A report builds for every shape of store a user can have (issue #10).

One case, one axis (with a failed case), two axes, a zipped axis, every case failed, and
a store with a case missing (an interrupted run). Each store is made by the real CLI.
"""

from __future__ import annotations

import html
import shutil
from pathlib import Path

import numpy as np
import pytest
import zarr

import hipstudy
from hipstudy.report import build_report
from tests.report.conftest import run_cli

TINY = ["solver.duration_s=0.02", "cluster.n_workers=1", "--no-progress"]
"""20 ms per case (1001 samples): enough for spectra, panels and audio, ~0.1 s a case; one
worker (a second costs more to start than these cases take)."""

SHAPES = {
    "one_case": [],
    "one_axis_some_failed": ["-m", "solver.max_steps=10,50000000"],
    "zipped": ["-m", "initial.x_mm=0,0.01", "initial.y_mm=0.0499,0.0489",
               "--zip", "position=initial.x_mm,initial.y_mm"],
    "all_failed": ["solver.max_steps=10"],
}
EXPECTED_ROWS = {"one_case": 1, "one_axis_some_failed": 2, "zipped": 2, "all_failed": 1}
EXPECTED_EXIT = {"one_case": 0, "one_axis_some_failed": 1, "zipped": 0, "all_failed": 1}
"""``hipstudy run`` exits 1 when any case failed (solver.max_steps=10 fails every case)."""


@pytest.fixture(scope="module")
def shaped_stores(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Every shape of :data:`SHAPES`, run once by ``hipstudy run``."""
    work = tmp_path_factory.mktemp("shapes")
    stores = {}
    for name, args in SHAPES.items():
        store = work / f"{name}.zarr"
        done = run_cli(["run", *TINY, *args, f"study.store={store}"], work)
        assert done.returncode == EXPECTED_EXIT[name], done.stderr
        stores[name] = store
    return stores


def _results_rows(index: Path) -> int:
    html = index.read_text(encoding="utf-8")
    table = html.split('class="results"', 1)[1].split("</table>", 1)[0]
    return table.count("<tr") - 1


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_report_builds_for_every_store_shape(shaped_stores: dict[str, Path], shape: str,
                                             tmp_path: Path) -> None:
    index = build_report([shaped_stores[shape]], tmp_path / "report")
    assert _results_rows(index) == EXPECTED_ROWS[shape]
    html = index.read_text(encoding="utf-8")
    if shape == "all_failed":
        assert "failed" in html and "<audio" not in html
    else:
        assert "<audio" in html and "level:" in html
    assert "Drawn up to the failure" not in html or shape in ("one_axis_some_failed",
                                                               "all_failed")


def test_report_of_a_store_with_a_missing_case(grid_store: Path, tmp_path: Path) -> None:
    """A case whose status was never committed (a run killed mid-case) reads as missing."""
    store = tmp_path / "interrupted.zarr"
    shutil.copytree(grid_store, store)
    status = zarr.open_array(str(store), path="status", mode="r+")
    status[0, 0] = ""
    index = build_report([store], tmp_path / "report")
    assert _results_rows(index) == 4
    assert "missing" in index.read_text(encoding="utf-8")


def test_compare_two_single_cases(shaped_stores: dict[str, Path], tmp_path: Path) -> None:
    """Two one-case stores (e.g. dry vs low friction) compare one to one."""
    index = build_report([shaped_stores["one_case"], shaped_stores["all_failed"]],
                         tmp_path / "report")
    assert index.is_file()
    assert (tmp_path / "report" / "summary.csv").read_text().count("\n") == 3


def test_report_audio_shares_one_scale(grid_store: Path, tmp_path: Path) -> None:
    """Every WAV of a report has one scale: file peaks keep the ratio of the cases' own
    band-passed acceleration peaks (recomputed here from the store), the loudest at 0.9
    of full scale, and each panel states its level in dB."""
    from scipy.io import wavfile

    import hipstudy
    from hipstudy.analysis.sound import squeak_audio
    from hipstudy.report.build import REPORT_AUDIO_RATE_HZ

    index = build_report([grid_store], tmp_path / "report")
    ds = hipstudy.open_study(grid_store)
    pcm_peak, signal_peak, signal_rms = {}, {}, {}
    for radius in (25, 16):
        for friction in ("dry", "low"):
            slug = f"cup_radius_mm_{radius}_friction_{friction}"
            _, pcm = wavfile.read(tmp_path / "report" / "audio" / f"{slug}.wav")
            pcm_peak[slug] = float(np.max(np.abs(pcm.astype(float))))
            ay = np.asarray(ds.sel(cup_radius_mm=radius, friction=friction)["ay"], dtype=float)
            audio = squeak_audio(ay, 50_000.0, (300.0, 10_000.0), REPORT_AUDIO_RATE_HZ)
            signal_peak[slug] = float(np.max(np.abs(audio)))
            signal_rms[slug] = float(np.sqrt(np.mean(audio ** 2)))
    loudest = max(signal_peak, key=signal_peak.get)
    assert pcm_peak[loudest] == pytest.approx(0.9 * 32767, abs=1.0)
    for slug, peak in signal_peak.items():
        # 16-bit rounding: +-0.5 of a step, plus 1e-6 relative for float arithmetic.
        expected = 0.9 * 32767 * peak / signal_peak[loudest]
        assert pcm_peak[slug] == pytest.approx(expected, abs=0.5 + 1e-6 * expected)
    # Each panel gives its RMS and peak level against the report's largest (the RMS is
    # closer to the loudness heard: one impact's click can set the peak).
    text = html.unescape(index.read_text(encoding="utf-8"))
    for slug in signal_peak:
        rms_db = round(20 * np.log10(signal_rms[slug] / max(signal_rms.values())))
        peak_db = round(20 * np.log10(signal_peak[slug] / signal_peak[loudest]))
        if rms_db == peak_db == 0 and signal_peak[slug] == signal_peak[loudest]:
            continue
        assert f"RMS {rms_db or 0} dB, peak {peak_db or 0} dB against the loudest case's" in text
    assert text.count("against the loudest case's") + text.count(
        "the loudest case of this report, by peak and by RMS") == 4


def test_bifurcation_diagram_of_a_swept_axis(tmp_path: Path) -> None:
    """Cases with sections get a bifurcation diagram per numeric axis: section points and
    lambda_1 with its interval (issue #11)."""
    from hipstudy.report.data import case_table, open_store

    store = tmp_path / "sections.zarr"
    # A 10 ms gait period: 4 cycles in 40 ms, so every case keeps a 4-point section.
    done = run_cli(["run", "-m", "--no-progress", "cluster.n_workers=1", "gait.period_s=0.01",
                    "solver.cycles=4", "implant.clearance_mm=0.05,0.03", "initial=top_relative",
                    f"study.store={store}"], tmp_path)
    assert done.returncode == 0, done.stderr
    table = case_table(open_store(store))
    assert [len(points) for points in table["section_x_um"]] == [4, 4]
    # Each case's λ₁ interval in the report's table is the one the pipeline computes for it
    # in this process, to the bit (the same compiled kernel and analysis; the store keeps
    # per-case scalars as float64).
    for _, row in table.iterrows():
        direct = hipstudy.simulate(["gait.period_s=0.01", "solver.cycles=4",
                                    f"implant.clearance_mm={row['clearance_mm']:g}",
                                    "initial=top_relative"])
        assert row["lyapunov_ci_per_s"] == direct["lyapunov_ci_halfwidth"].item()
    index = build_report([store], tmp_path / "report")
    html = index.read_text(encoding="utf-8")
    assert "figures/bifurcation_clearance_mm.png" in html
    assert (tmp_path / "report" / "figures" / "bifurcation_clearance_mm.png").stat().st_size > 0


def test_user_text_cannot_inject_html_or_mathtext(grid_store: Path, tmp_path: Path) -> None:
    """A study description with <script> is escaped in report.md, and a "$" in a swept
    value prints as a dollar sign instead of breaking matplotlib's mathtext (issue #12)."""
    import hipstudy
    from hipstudy.report.build import build_from_datasets
    from hipstudy.report.data import numeric_zipped_axes

    ds = numeric_zipped_axes(hipstudy.open_study(grid_store)).load()
    ds.attrs["study"] = {**ds.attrs.get("study", {}),
                         "description": "<script>alert(1)</script> dry vs low"}
    ds = ds.assign_coords(friction=["dry $5", "low $"])
    index = build_from_datasets([ds], ["inject"], [str(grid_store)], tmp_path / "report")
    markdown = (tmp_path / "report" / "report.md").read_text(encoding="utf-8")
    assert "<script>" not in markdown and "&lt;script&gt;" in markdown
    assert "<script>" not in index.read_text(encoding="utf-8")
    assert (tmp_path / "report" / "figures" / "classes_cup_radius_mm_friction.png").is_file()
