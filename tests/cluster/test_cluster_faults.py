"""Issue #12 item 5: cluster faults end in one sentence within a bounded time, and the
run's summary is the store's truth."""

from __future__ import annotations

import http.server
import re
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import zarr

from hipstudy import open_study
from tests.cluster.conftest import _kill_group, free_port
from tests.study.conftest import hipstudy_env, kill_mid_study, run_cli, written_cases

TINY = ["solver.duration_s=0.005", "--no-progress"]


def _one_sentence(done, text):
    assert done.returncode == 2, done.stdout + done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.startswith("hipstudy: error: ") and text in done.stderr, done.stderr


@pytest.fixture
def http_port():
    """A port that speaks HTTP (like the dask dashboard) and never a dask handshake."""
    server = http.server.HTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield server.server_port
    server.shutdown()


@pytest.mark.slow  # waits out the 10 s handshake bound (PROBE_TIMEOUT_S); CI runs it
def test_an_http_port_is_not_a_scheduler(http_port, tmp_path):
    store = tmp_path / "s.zarr"
    start = time.monotonic()
    done = run_cli(["run", *TINY, "cluster=address",
                    f"cluster.address=tcp://127.0.0.1:{http_port}", f"study.store={store}"],
                   tmp_path, timeout=120)
    assert time.monotonic() - start < 60
    _one_sentence(done, "something listens there but it is not a dask scheduler")
    assert not store.exists()


def test_nothing_listening_is_said_at_once(tmp_path):
    store = tmp_path / "s.zarr"
    start = time.monotonic()
    done = run_cli(["run", *TINY, "cluster=address",
                    f"cluster.address=tcp://127.0.0.1:{free_port()}", f"study.store={store}"],
                   tmp_path, timeout=120)
    assert time.monotonic() - start < 40  # was ~33 s of retries before the message alone
    _one_sentence(done, "nothing answers there (Connection refused)")
    assert not store.exists()


@pytest.mark.parametrize("address", ["garbage", "foo://127.0.0.1:8786", "tcp://127.0.0.1"])
def test_malformed_address_is_one_sentence(address, tmp_path):
    done = run_cli(["run", *TINY, "cluster=address", f"cluster.address={address}",
                    f"study.store={tmp_path / 's.zarr'}"], tmp_path)
    _one_sentence(done, f"cluster.address={address}: must be a dask scheduler address")
    assert not (tmp_path / "s.zarr").exists()


@pytest.mark.slow  # a real scheduler, a killed worker and a 3 s wait: ~14 s; CI runs it
def test_a_scheduler_without_workers_is_a_bounded_wait(dask_processes, tmp_path):
    cluster = dask_processes(1)
    cluster.kill_worker(0)
    deadline = time.monotonic() + 30
    while cluster.n_workers() and time.monotonic() < deadline:
        time.sleep(0.2)
    store = tmp_path / "s.zarr"
    start = time.monotonic()
    done = run_cli(["run", *TINY, "cluster=address", f"cluster.address={cluster.address}",
                    "cluster.no_workers_timeout_s=3", f"study.store={store}"], tmp_path)
    assert time.monotonic() - start < 60
    _one_sentence(done, "no workers for 3 s (cluster.no_workers_timeout_s); giving up")


def _status(store):
    try:
        return np.asarray(zarr.open_group(str(store), mode="r", zarr_format=3)["status"][...],
                          dtype=object).reshape(-1)
    except (FileNotFoundError, KeyError, ValueError, OSError):
        return np.array([], dtype=object)


@pytest.mark.slow
def test_scheduler_killed_mid_run_is_one_sentence_and_the_store_truth(dask_processes,
                                                                     tmp_path):
    cluster = dask_processes(1)
    store = tmp_path / "k.zarr"
    driver = subprocess.Popen(
        [sys.executable, "-m", "hipstudy.cli", "run", "-m", "implant.cup_radius_mm=range(16,24)",
         "solver.duration_s=0.1", "cluster.batch_size=1", "--no-progress", "cluster=address",
         f"cluster.address={cluster.address}", f"study.store={store}"],
        cwd=tmp_path, env=hipstudy_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)
    try:
        deadline = time.monotonic() + 120
        while (_status(store) == "ok").sum() < 1 and time.monotonic() < deadline and \
                driver.poll() is None:
            time.sleep(0.01)
        _kill_group(cluster.scheduler)
        out, err = driver.communicate(timeout=180)
    finally:
        if driver.poll() is None:
            driver.kill()
            driver.wait()
    assert driver.returncode == 1, out + err
    assert "Traceback" not in err and "CancelledError" not in err, err
    note = [line for line in err.splitlines() if line.startswith("hipstudy: ")]
    assert len(note) == 1 and "the dask scheduler went away during the run" in note[0], err
    counts = re.search(r"(\d+) ok, (\d+) failed, 0 skipped", out)
    assert counts, out
    status = _status(store)
    assert int(counts.group(1)) == int((status == "ok").sum()) >= 1
    assert int(counts.group(2)) == int((status == "failed").sum())
    unfinished = int((status == "").sum())
    assert f"{unfinished} unfinished" in note[0]
    assert open_study(store).attrs["runs"][-1]["state"] == "scheduler lost"


def test_a_result_lost_with_its_worker_ends_in_the_give_up_not_a_hang():
    # The SLURM cancel test's hang, reproduced in-process: a task finished, then its only
    # worker closed before the driver fetched the result. dask marks the result lost and
    # waits to recompute it; with no worker left a plain future.result() never returns
    # (checked below for 2 s). The driver's fetch must end with NoWorkersLeftError after
    # the patience (0.5 s) plus at most two watch intervals (0.125 s each): bound 3 s,
    # generous for a loaded machine.
    from distributed import Client, LocalCluster, wait

    from hipstudy.study.runner import NoWorkersLeftError, WorkerWatch, _fetch

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=":0") as cluster, Client(cluster) as client:
        future = client.submit(lambda: [{"index": ()}], pure=False)
        wait(future)
        worker = next(iter(cluster.workers.values()))
        client.sync(worker.close)
        deadline = time.monotonic() + 10
        while client.nthreads() and time.monotonic() < deadline:
            time.sleep(0.02)
        assert future.status == "lost" and not client.nthreads()
        with pytest.raises(TimeoutError):
            future.result(timeout=2)
        start = time.monotonic()
        with pytest.raises(NoWorkersLeftError):
            _fetch(future, WorkerWatch(client, patience_s=0.5), lambda: None)
        assert time.monotonic() - start < 3.0


@pytest.mark.slow  # a real scheduler and worker, ~30 s; CI runs it with make test-slow
def test_every_worker_killed_mid_run_is_a_bounded_give_up(dask_processes, tmp_path):
    # Issue #12 item 5, first fault: "all workers killed: the driver waits for ever with no
    # output". The worker dies after a few cases (not before the run, as in
    # test_a_scheduler_without_workers_is_a_bounded_wait); the driver must give up after
    # cluster.no_workers_timeout_s, keep the committed cases ok and record the rest failed.
    cluster = dask_processes(1)
    store = tmp_path / "w.zarr"
    driver = subprocess.Popen(
        [sys.executable, "-m", "hipstudy.cli", "run", "-m", "implant.cup_radius_mm=range(16,26)",
         "solver.duration_s=0.5", "cluster.batch_size=1", "cluster.no_workers_timeout_s=3",
         "--no-progress", "cluster=address", f"cluster.address={cluster.address}",
         f"study.store={store}"],
        cwd=tmp_path, env=hipstudy_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)
    killed_at, out, err = kill_mid_study(driver, lambda: cluster.kill_worker(0),
                                         lambda: written_cases(store), 2, timeout_s=120)
    assert killed_at < 10, "the kill should land mid-study"
    assert driver.returncode == 1, out + err
    assert "Traceback" not in err and "hipstudy: error" not in err, err
    # The give-up line is the run's outcome, printed with the summary (as under SLURM).
    gave_up = [line for line in out.splitlines() if line.startswith(
        "no workers for 3 s (all left or were killed, e.g. the batch job reached its walltime "
        "or was cancelled); giving up: ")]
    assert len(gave_up) == 1, out + err
    lost = int(re.search(r": (\d+) unfinished cases? recorded failed\.$", gave_up[0]).group(1))
    status = _status(store)
    assert lost == int((status == "failed").sum())
    counts = re.search(r"(\d+) ok, (\d+) failed, 0 skipped", out)
    assert counts, out
    assert int(counts.group(1)) == int((status == "ok").sum()) >= 1
    assert int(counts.group(2)) == int((status == "failed").sum()) == 10 - int(counts.group(1))
