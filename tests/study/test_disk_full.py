"""Issue #12 item 7: a full disk ends in one sentence, the run record is closed, and the
cases done are kept."""

from __future__ import annotations

import errno

import numpy as np
import pytest

from hipstudy import open_study
from hipstudy.cli import _fault_sentence, build_parser
from hipstudy.errors import DiskFullError
from hipstudy.study import plan_study, run_study
from hipstudy.study import runner as runner_module
from hipstudy.study.definition import default_study


def _plan(store):
    return plan_study(default_study(), ["implant.cup_radius_mm=25,16", "solver.duration_s=0.005",
                                        "cluster.n_workers=1", f"study.store={store}"],
                      multirun=True)


def test_disk_full_mid_run_is_one_sentence_and_closes_the_run(tmp_path, monkeypatch):
    store = tmp_path / "full.zarr"
    real = runner_module._execute

    def execute_then_fill_the_disk(client, plan, tasks, summary, progress):
        real(client, plan, tasks[:1], summary, progress)  # one case done
        raise OSError(errno.ENOSPC, "No space left on device", str(store / "status"))

    monkeypatch.setattr(runner_module, "_execute", execute_then_fill_the_disk)
    with pytest.raises(DiskFullError) as info:
        run_study(_plan(store), progress=False, echo=lambda _: None)
    assert str(info.value) == (f"disk full writing {store}; 1 cases done are safe; free space "
                               "and rerun the same command (it resumes).")
    ds = open_study(store)
    assert sorted(ds.status.values) == ["missing", "ok"]
    run = ds.attrs["runs"][-1]
    assert run["state"] == "disk full" and run["ok"] == 1 and "finished_at" in run
    # The rerun resumes: the case done is kept, the other is computed.
    monkeypatch.setattr(runner_module, "_execute", real)
    summary = run_study(_plan(store), progress=False, echo=lambda _: None)
    assert (summary.ok, summary.skipped) == (1, 1)
    assert np.all(open_study(store).status.values == "ok")


def test_disk_full_while_creating_leaves_nothing(tmp_path, monkeypatch):
    store = tmp_path / "new.zarr"
    from hipstudy.study import store as store_module

    def no_space(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(store_module, "update_attrs", no_space)
    with pytest.raises(DiskFullError, match=f"disk full creating {store}; nothing was written"):
        run_study(_plan(store), progress=False, echo=lambda _: None)
    assert not store.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["new.zarr.lock"]


def test_an_enospc_anywhere_in_the_cli_is_one_sentence():
    args = build_parser().parse_args(["query", "s.zarr"])
    text = _fault_sentence(args, OSError(errno.ENOSPC, "No space left on device", "s.zarr/x"))
    assert text == ("disk full writing s.zarr/x; cases done are safe (committed cases are "
                    "never lost); free space and rerun the same command.")
