"""``hipstudy run`` end to end in real subprocesses on a local dask cluster."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import zarr

import hipstudy
from hipstudy import open_study
from hipstudy.study.lock import StoreLock
from hipstudy.variables import RESPONSE_CLASSES
from tests.study.conftest import TINY, hipstudy_env, run_cli

VOLATILE = ("wall_time", "case_wall_time", "host", "run_id", "started_at", "finished_at",
            "overrides", "config_yaml")
"""Per-case values that record when/where/how a case ran, not what it computed (the
resolved config names the store; ``case_id``, compared, hashes its physics)."""


def assert_same_results(a, b):
    """Every computed variable identical: the solver is deterministic, so bit-equality."""
    names = [n for n in a.data_vars if n not in VOLATILE]
    assert sorted(names) == sorted(n for n in b.data_vars if n not in VOLATILE)
    for name in names:
        x, y = a[name].values, b[name].values
        if x.dtype.kind == "f":
            np.testing.assert_array_equal(x, y, err_msg=name)
        else:
            assert (x == y).all(), name


def test_study_file_and_multirun_give_the_same_store(grid_store, tmp_path, studies_dir):
    store = tmp_path / "m.zarr"
    done = run_cli(["run", "-m", "implant.cup_radius_mm=25,16", "friction=dry,low",
                    "--no-progress", *TINY, f"study.store={store}"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "4 ok, 0 failed, 0 skipped" in done.stdout
    a, b = open_study(grid_store), open_study(store)
    assert dict(a.sizes) == {"cup_radius_mm": 2, "friction": 2, "time": 251, "peak": 5,
                             "cycle": 20, "period": 1, "exponent": 1}
    assert_same_results(a, b)
    resumed = run_cli(["run", "-m", "implant.cup_radius_mm=25,16", "friction=dry,low",
                       "--no-progress", *TINY, f"study.store={grid_store}"], tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert "0 ok, 0 failed, 4 skipped" in resumed.stdout


def test_open_study_selects_by_parameter_values(grid_store):
    ds = open_study(grid_store)
    assert list(ds.cup_radius_mm.values) == [25.0, 16.0]
    case = ds.sel(cup_radius_mm=16, friction="low")
    assert case.status.item() == "ok"
    assert case.y.attrs["units"] == "m"
    # float32 storage: 24-bit significand, relative 6e-8 of values within the clearance.
    assert np.nanmax(np.abs(case.y.values)) < 0.05e-3 * 1.2
    assert case.time.values[-1] == 0.005


def test_failing_case_is_recorded_and_others_succeed(tmp_path):
    # solver.min_step_s above the first step (1e-7 s) trips the minimum-step guard at t=0.
    # (solver.max_steps is enforced exactly too: each kernel call's step budget is capped at
    # the steps left, tests/solver/test_guards.py; min_step_s fails at a known time.)
    store = tmp_path / "fail.zarr"
    args = ["run", "-m", "solver.min_step_s=1e-15,1e-6", "--no-progress", *TINY,
            f"study.store={store}"]
    done = run_cli(args, tmp_path)
    assert done.returncode == 1, done.stderr
    assert "1 ok, 1 failed" in done.stdout
    ds = open_study(store)
    assert list(ds.status.values) == ["ok", "failed"]
    assert "solver.min_step_s" in ds.error.values[1]
    assert np.isnan(ds.max_penetration.values[1])
    # Its analysis texts read blank like its NaN numbers: the "unresolved" of a trajectory
    # cut short at t = 0 ("too few samples") is no verdict; unmasked, it is still there.
    assert list(ds.response_class.values) == [ds.response_class.values[0], ""]
    assert ds.response_class.values[0] in RESPONSE_CLASSES
    assert ds.classification_reason.values[1] == ""
    raw = open_study(store, mask=False)
    assert raw.response_class.values[1] == "unresolved"
    assert raw.classification_reason.values[1] == "too few samples"
    # The ok case holds what the pipeline computes for it in this process, to the bit.
    direct = hipstudy.simulate(["solver.duration_s=0.005", "solver.min_step_s=1e-15"])
    assert ds.max_penetration.values[0] == direct["max_penetration"].item()
    status = run_cli(["status", str(store)], tmp_path)
    assert "ok 1, failed 1, missing 0" in status.stdout
    assert "min_step_s=1e-06" in status.stdout and "step size fell below" in status.stdout
    again = run_cli(args, tmp_path)
    assert again.returncode == 1 and "0 ok, 1 failed, 1 skipped" in again.stdout


def test_second_run_on_a_locked_store_is_refused(tmp_path):
    store = tmp_path / "locked.zarr"
    with StoreLock(store):
        done = run_cli(["run", "--no-progress", *TINY, f"study.store={store}"], tmp_path)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "in use by another hipstudy run" in done.stderr
    assert f"pid {os.getpid()}" in done.stderr
    assert not store.exists()


def _committed(store: Path) -> int:
    try:
        status = zarr.open_group(str(store), mode="r", zarr_format=3)["status"][...]
    except (FileNotFoundError, KeyError, ValueError, OSError):
        return 0
    return int(np.sum(np.asarray(status, dtype=object) != ""))


@pytest.mark.slow  # ~60 s; CI runs it with make test-slow
def test_kill_9_then_rerun_completes_each_case_once(tmp_path):
    # 16 cases of 0.25 s (≈ 0.3-0.5 s each on one worker): the driver commits the cases it
    # gathered in batches (every few hundred ms, at most 2 s apart), so the study must last
    # several flush intervals for a kill after the first commits to find cases left to
    # run; with 0.02 s cases an idle machine finished all 16 before the first flush.
    n = 16
    sweep = ["-m", f"implant.cup_radius_mm=range(18,{18 + n})", "solver.duration_s=0.25",
             "cluster.n_workers=1", "--no-progress"]
    reference = tmp_path / "reference.zarr"
    done = run_cli(["run", *sweep, f"study.store={reference}"], tmp_path)
    assert done.returncode == 0, done.stderr
    store = tmp_path / "killed.zarr"
    driver = subprocess.Popen([sys.executable, "-m", "hipstudy.cli", "run", *sweep,
                               f"study.store={store}"], cwd=tmp_path, env=hipstudy_env(),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 90
    while _committed(store) < 2 and time.monotonic() < deadline and driver.poll() is None:
        time.sleep(0.01)
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    time.sleep(1.0)  # the worker processes exit when their parent dies
    before = open_study(store, mask=False)
    done_before = {i for i, s in enumerate(before.status.values) if s == "ok"}
    assert 2 <= len(done_before) < n, "the kill should land mid-study"
    first_run = {i: before.run_id.values[i] for i in done_before}
    rerun = run_cli(["run", *sweep, f"study.store={store}"], tmp_path)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{n - len(done_before)} ok, 0 failed, {len(done_before)} skipped" in rerun.stdout
    after = open_study(store)
    assert (after.status.values == "ok").all()
    for i, run_id in first_run.items():  # finished cases were not recomputed
        assert after.run_id.values[i] == run_id
    runs = json.loads(json.dumps(after.attrs["runs"]))
    assert [r["state"] for r in runs] == ["running", "done"]
    assert_same_results(after, open_study(reference))
