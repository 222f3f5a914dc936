"""Issue #12 item 3: ``--fresh`` validates everything before it deletes anything."""

from __future__ import annotations

import shutil

from tests.study.conftest import run_cli


def test_fresh_with_a_bad_value_deletes_nothing(grid_store, tmp_path, studies_dir):
    store = tmp_path / "copy.zarr"
    shutil.copytree(grid_store, store)
    before = sorted(p.relative_to(store) for p in store.rglob("*"))
    for bad in ("cluster.batch_size=0", "cluster.n_workers=abc", "cluster.allowed_failures=x",
                "cluster=address", "implant.clearance_mm=-1"):
        extra = ["cluster.address=garbage"] if bad == "cluster=address" else []
        done = run_cli(["run", "--study", "grid2x2", "--fresh", "--no-progress", bad, *extra,
                        f"study.store={store}"], tmp_path, studies_dir)
        assert done.returncode == 2, (bad, done.stderr)
        assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr
        assert sorted(p.relative_to(store) for p in store.rglob("*")) == before, bad
    status = run_cli(["status", str(store)], tmp_path)
    assert "ok 4, failed 0, missing 0" in status.stdout
