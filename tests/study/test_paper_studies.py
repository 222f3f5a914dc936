"""The shipped paper studies run through the real CLI (reduced: 2 ms, one cycle, no twin).

Each store must have exactly the grid the paper's experiment describes: the swept axis
with its values, every case ok. The physics of the full studies is in reports/paper/.
"""

from __future__ import annotations

import numpy as np
import pytest

import hipstudy
from tests.study.conftest import run_cli

REDUCED = ["solver.duration_s=0.002", "solver.cycles=1", "solver.record_cycles=null",
           "analysis.lyapunov=false", "cluster.n_workers=2", "--no-progress"]

EXPECTED = {
    "implant_size": {"cup_radius_mm": [25.0, 20.0, 16.0, 14.0]},
    "initial_position": {"initial": ["top", "top_offset", "centre_low", "side"]},
    "friction": {"friction": ["dry", "low"]},
    "clearance": {"clearance_mm": [0.1, 0.05, 0.02]},
    "friction_map": {"friction_level": 9, "clearance_mm": [0.1, 0.05, 0.02]},
}


@pytest.mark.slow  # 5 studies x ~10 s; CI runs them with make test-slow
@pytest.mark.parametrize("study", list(EXPECTED))
def test_reduced_paper_study_has_the_papers_grid(study, tmp_path):
    store = tmp_path / f"{study}.zarr"
    done = run_cli(["run", "--study", study, *REDUCED, f"study.store={store}"], tmp_path)
    assert done.returncode == 0, done.stderr
    ds = hipstudy.open_study(store)
    grid = EXPECTED[study]
    assert tuple(d for d in ds["status"].dims) == tuple(grid)
    for dim, values in grid.items():
        if isinstance(values, int):
            assert ds.sizes[dim] == values
        elif isinstance(values[0], str):
            assert list(ds[dim].values) == values
        else:
            np.testing.assert_allclose(ds[dim].values, values)
    assert (ds["status"].values == "ok").all()
    if study == "friction_map":
        # The zipped axis pairs each mu_d with mu_s = 1.5 mu_d.
        dynamic = ds["friction_level_dynamic"].values
        np.testing.assert_allclose(ds["friction_level_static"].values, 1.5 * dynamic,
                                   rtol=1e-12)
        assert dynamic.min() == pytest.approx(1e-4) and dynamic.max() == pytest.approx(0.3)

