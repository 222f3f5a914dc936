"""``cluster=slurm`` for real: dask-jobqueue jobs on a one-node SLURM started here.

The cluster (munged, slurmctld, slurmd; see :mod:`tests.cluster.slurm`) lives in a
temporary folder and is torn down after the module. Skipped, with the reason, where the
SLURM or munge programs are not installed (``apt-get install slurm-wlm munge``) or the
tests do not run as root (``SlurmUser=root``).
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from hipstudy import open_study
from tests.cluster.slurm import PARTITION, SlurmCluster, missing_tools, start_slurm
from tests.study.conftest import REPO, run_cli, written_cases
from tests.study.test_run import assert_same_results

pytestmark = pytest.mark.slurm

RUN_TIMEOUT_S = 300.0
"""Bound on one driver run (job start ≈ 5 s, planning ≈ 10 s on a loaded machine)."""
NO_WORKERS_S = 10


def _slurm_args(tmp: Path, store: Path) -> list[str]:
    return ["cluster=slurm", "cluster.n_jobs=1", "cluster.cores=2", "cluster.processes=2",
            f"cluster.queue={PARTITION}", "cluster.memory=2GB", "cluster.walltime=00:05:00",
            "cluster.interface=lo", "cluster.dashboard_address=127.0.0.1:0",
            f"cluster.local_directory={tmp / 'worker-scratch'}",
            f"cluster.no_workers_timeout_s={NO_WORKERS_S}", "--no-progress",
            f"study.store={store}"]


@pytest.fixture(scope="module")
def slurm(tmp_path_factory: pytest.TempPathFactory) -> Iterator[SlurmCluster]:
    """A running one-node SLURM cluster (2 CPUs, partition ``debug``)."""
    missing = missing_tools()
    if missing:
        pytest.skip(f"SLURM/munge programs not found: {', '.join(missing)} "
                    "(apt-get install slurm-wlm munge)")
    if os.geteuid() != 0:
        pytest.skip("the test SLURM cluster runs as root (SlurmUser=root)")
    cluster = start_slurm(tmp_path_factory.mktemp("slurm"))
    try:
        yield cluster
    finally:
        cluster.stop()


class Driver:
    """``hipstudy run`` in a subprocess with the cluster's ``SLURM_CONF``, its stdout lines
    timestamped, and ``squeue`` sampled while it runs."""

    def __init__(self, slurm: SlurmCluster, args: list[str], cwd: Path) -> None:
        self.slurm = slurm
        self.lines: list[tuple[float, str]] = []
        self.err: list[str] = []
        self.jobs: list[tuple[float, list[dict]]] = []
        self.start = time.monotonic()
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "hipstudy.cli", "run", *args], cwd=cwd,
            # PYTHONFAULTHANDLER: a driver that outlives its timeout is sent SIGABRT and
            # prints every thread's stack to stderr before it is killed (see wait()).
            env=dict(slurm.env, PYTHONPATH=str(REPO), PYTHONFAULTHANDLER="1"),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)
        self._threads = [threading.Thread(target=self._read, daemon=True),
                         threading.Thread(target=lambda: self.err.extend(self.proc.stderr),
                                          daemon=True),
                         threading.Thread(target=self._sample, daemon=True)]
        for thread in self._threads:
            thread.start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append((time.monotonic(), line.rstrip("\n")))

    def _sample(self) -> None:
        while self.proc.poll() is None:
            with contextlib.suppress(subprocess.SubprocessError, OSError):
                self.jobs.append((time.monotonic(), self.slurm.jobs()))
            time.sleep(0.2)

    def wait(self, timeout: float = RUN_TIMEOUT_S) -> tuple[int, str, str]:
        """The driver's exit code, stdout and stderr; past ``timeout`` it is sent SIGABRT
        (its threads' stacks go to stderr), then killed, and the test fails with what it
        printed, its stacks and the squeue samples of its last 30 s."""
        try:
            self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.send_signal(signal.SIGABRT)
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.proc.wait(timeout=10)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
        for thread in self._threads:
            thread.join(timeout=10)
        out = "\n".join(line for _, line in self.lines)
        err = "".join(self.err)
        if self.proc.returncode == -signal.SIGABRT:
            recent = [jobs for t, jobs in self.jobs if t > time.monotonic() - 40]
            pytest.fail(f"the driver did not end within {timeout:g} s\n--- stdout\n{out}\n"
                        f"--- stderr (stacks)\n{err}\n--- squeue\n{recent}")
        return self.proc.returncode, out, err

    def first(self, pattern: str) -> float | None:
        """When a stdout line matching ``pattern`` was printed (monotonic), or None."""
        return next((t for t, line in self.lines if re.search(pattern, line)), None)

    def first_job(self, state: str | None = None) -> tuple[float, dict] | None:
        """When squeue first showed a job (in ``state``), and that job."""
        for t, jobs in self.jobs:
            for job in jobs:
                if state is None or job["state"] == state:
                    return t, job
        return None


def _throughput(ds) -> str:
    """Cases per second from the per-case start and finish times in the store (ISO
    seconds: the span is rounded to whole seconds, so a range)."""
    start = [datetime.fromisoformat(str(s)) for s in ds.started_at.values.ravel()]
    end = [datetime.fromisoformat(str(s)) for s in ds.finished_at.values.ravel()]
    span = (max(end) - min(start)).total_seconds()
    fastest = f"{len(start) / span:.1f}" if span else "inf"
    return f"{len(start) / (span + 1):.1f}-{fastest}"


def test_demo_study_runs_in_a_slurm_job(slurm, tmp_path):
    short = ["solver.duration_s=0.02"]
    reference = tmp_path / "local.zarr"
    local = run_cli(["run", "--study", "demo", *short, "cluster.n_workers=2", "--no-progress",
                     f"study.store={reference}"], tmp_path, timeout=RUN_TIMEOUT_S)
    assert local.returncode == 0, local.stderr
    store = tmp_path / "slurm.zarr"
    driver = Driver(slurm, ["--study", "demo", *short, *_slurm_args(tmp_path, store)],
                    tmp_path)
    code, out, err = driver.wait()
    assert code == 0, f"{out}\n{err}\n{slurm.log('slurmctld')[-2000:]}"
    assert re.search(r"slurm\.zarr: 4 ok, 0 failed, 0 skipped \(already done\) in [\d.]+ s",
                     out), out
    assert re.search(r"^dask dashboard: http://127\.0\.0\.1:\d+/status  \(\d workers?\)$",
                     out, re.M), out
    # The job was seen running in squeue, on the node, under dask-jobqueue's job name.
    seen = driver.first_job("RUNNING")
    assert seen is not None, driver.jobs
    submitted_at, job = driver.first_job()
    assert job["name"] == "dask-worker" and seen[1]["nodes"] == "hipnode"
    # Both worker processes of the job ran the preload and joined the scheduler.
    log = (tmp_path / f"slurm-{job['id']}.out").read_text()
    assert log.count("Run preload setup: hipstudy.study.preload") == 2, log
    assert log.count("Registered to:") == 2, log
    # Every case once, ok, from this run; bit-for-bit what the local run computed.
    ds, ref = open_study(store), open_study(reference)
    assert (ds.status.values == "ok").all()
    assert len(set(ds.run_id.values.ravel())) == 1
    assert_same_results(ds, ref)
    np.testing.assert_array_equal(ds.max_penetration.values, ref.max_penetration.values)
    joined_at = driver.first(r"^dask dashboard:")
    print(f"\nSLURM job start latency (in squeue -> worker joined): "
          f"{joined_at - submitted_at:.1f} s; {_throughput(ds)} cases/s "
          f"({ds.status.size} cases x 0.02 s); driver {time.monotonic() - driver.start:.1f} s")


def test_cancelled_job_fails_the_unfinished_cases_and_a_new_job_resumes(slurm, tmp_path):
    # 0.5 s cases (about 1 s of wall time each): ten of them on the job's worker outlast a
    # few driver flushes, and the cancel waits on the worker's progress (its series
    # chunks), not on the driver's batched commits (CI finished 0.2 s cases in one flush).
    sweep = ["-m", "implant.cup_radius_mm=range(16,26)", "solver.duration_s=0.5",
             "cluster.batch_size=1"]
    store = tmp_path / "cancelled.zarr"
    driver = Driver(slurm, [*sweep, *_slurm_args(tmp_path, store)], tmp_path)
    deadline = time.monotonic() + RUN_TIMEOUT_S
    while (written_cases(store) < 2 and driver.proc.poll() is None
           and time.monotonic() < deadline):
        time.sleep(0.05)
    running = [j for j in slurm.jobs() if j["state"] == "RUNNING"]
    assert running, "the job should be running mid-study"
    slurm.run("scancel", running[0]["id"])
    cancelled_at = time.monotonic()
    code, out, err = driver.wait()
    gave_up_after = time.monotonic() - cancelled_at
    assert code == 1, f"{out}\n{err}"
    message = (f"no workers for {NO_WORKERS_S} s (all left or were killed, e.g. the batch job "
               "reached its walltime or was cancelled); giving up")
    lines = out.splitlines()
    summary = next(line for line in lines if line.startswith(f"{message}: "))
    lost = int(re.search(r": (\d+) unfinished cases? recorded failed\.$", summary).group(1))
    # At least one case was unfinished when the job went. Every case may be: the two
    # workers' finished results can die with them before the driver fetches them (they are
    # then recomputed, and with no worker left the driver gives up on them too).
    assert 1 <= lost <= 10
    assert f"cancelled.zarr: {10 - lost} ok, {lost} failed, 0 skipped" in out, out
    assert gave_up_after < NO_WORKERS_S + 30, gave_up_after
    ds = open_study(store, mask=False)
    status = ds.status.values
    assert sorted(set(status)) == ["failed", "ok"] and (status == "failed").sum() == lost
    assert {str(e) for e in ds.error.values[status == "failed"]} == {message}
    assert not [j for j in slurm.jobs() if j["state"] == "RUNNING"]
    # A new run (a new job) reruns just the failed cases.
    resumed = Driver(slurm, [*sweep, *_slurm_args(tmp_path, store)], tmp_path)
    code, out, err = resumed.wait()
    assert code == 0, f"{out}\n{err}"
    assert f"{lost} ok, 0 failed, {10 - lost} skipped" in out, out
    assert (open_study(store).status.values == "ok").all()
