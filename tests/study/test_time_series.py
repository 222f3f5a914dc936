"""``study.time_series``: every sample (``full``), a decimated rate, or none; the scalars
are the same in every case (the analysis runs on the full trajectory on the worker)."""

from __future__ import annotations

import numpy as np
import pytest

from hipstudy import open_study
from tests.study.conftest import run_cli


def _run(tmp_path, studies_dir, name, value):
    store = tmp_path / f"{name}.zarr"
    done = run_cli(["run", "--study", "grid2x2", "--no-progress", "cluster.n_workers=1",
                    f"study.time_series={value}", f"study.store={store}"], tmp_path,
                   studies_dir)
    assert done.returncode == 0, done.stderr
    return open_study(store)


@pytest.mark.parametrize("value", ["10000", "none"])
def test_decimated_and_no_time_series_keep_the_scalars(grid_store, tmp_path, studies_dir,
                                                       value):
    full = open_study(grid_store)
    ds = _run(tmp_path, studies_dir, f"ts{value}", value)
    for name in ("max_penetration", "peak_normal_force", "n_impacts", "response_class"):
        np.testing.assert_array_equal(ds[name].values, full[name].values)
    # The report builds from either store: the comparison plots and tables from the
    # scalars; a case figure only where the series are stored (a summary-only store
    # raised "No variable named 'ay'" and blamed a damaged store).
    out = tmp_path / f"report{value}"
    done = run_cli(["report", str(tmp_path / f"ts{value}.zarr"), "--out", str(out)],
                   tmp_path, studies_dir)
    assert done.returncode == 0, done.stderr
    text = (out / "report.md").read_text()
    case_figures = list((out / "figures").glob("case_*.png"))
    if value == "none":
        assert "time" not in ds.dims and "x" not in ds and "series" not in ds
        assert "No time series in this store (study.time_series=none)" in text
        assert not case_figures and list((out / "figures").glob("*.png"))
        return
    # 5 ms cases at 10 kHz keep 51 samples (t = 0 ... 5 ms): too few for a case figure,
    # and said so (the report used to claim the cases had failed before producing samples).
    assert not case_figures
    assert "Only 51 samples stored for this case (at 10000 Hz)" in text
    assert "failed before producing samples" not in text
    # 50 kHz output kept at 10 kHz: every 5th sample, at its true time.
    assert ds.attrs["layout"]["sample_rate_hz"] == 10000.0
    np.testing.assert_array_equal(ds.time.values, full.time.values[::5])
    np.testing.assert_array_equal(ds.y.values, full.y.values[..., ::5])


def test_a_rate_that_does_not_divide_the_output_rate_is_refused(tmp_path, studies_dir):
    store = tmp_path / "bad.zarr"
    done = run_cli(["run", "--study", "grid2x2", "--no-progress", "study.time_series=7000",
                    f"study.store={store}"], tmp_path, studies_dir)
    assert done.returncode == 2
    assert done.stderr == ("hipstudy: error: study.time_series=7000: must be full, none, or "
                           "a rate in Hz that divides solver.sample_rate_hz=50000 (e.g. "
                           "5000).\n")
    assert not store.exists()
