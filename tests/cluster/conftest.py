"""Real dask processes on loopback for the cluster tests: a scheduler and its workers.

Every process is started in its own session (process group) and killed with its group in
a finalizer, so a failing test leaves nothing running; waits are bounded.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from distributed import Client

from tests.study.conftest import hipstudy_env

START_TIMEOUT_S = 60.0
HERE = Path(__file__).resolve().parent


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@dataclass
class DaskProcesses:
    """A running ``dask scheduler`` and ``dask worker`` processes (each its own group)."""

    address: str
    scheduler: subprocess.Popen
    workers: list[subprocess.Popen] = field(default_factory=list)

    def kill_worker(self, i: int) -> None:
        """SIGKILL worker ``i`` and its nanny (its whole process group)."""
        _kill_group(self.workers[i])

    def n_workers(self) -> int:
        """Workers the scheduler currently knows."""
        with Client(self.address, timeout=10) as client:
            return len(client.nthreads())

    def stop(self) -> None:
        """Kill every process (workers first) and reap them."""
        for proc in [*self.workers, self.scheduler]:
            _kill_group(proc)


def _kill_group(proc: subprocess.Popen) -> None:
    # The whole group, even if its leader is gone: a nanny's worker may outlive it.
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)


def start_dask(tmp: Path, n_workers: int, preload: str = "hipstudy.study.preload",
               scheduler_env: dict | None = None) -> DaskProcesses:
    """Start ``dask scheduler`` on a free loopback port and ``n_workers`` ``dask worker``
    processes (one thread each, ``--preload``), and wait until all have joined."""
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = hipstudy_env()
    logs = tmp / "dask-logs"
    logs.mkdir(exist_ok=True)
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1", "--port", str(port),
         "--no-dashboard"], env={**env, **(scheduler_env or {})}, cwd=tmp,
        stdout=subprocess.DEVNULL, stderr=open(logs / "scheduler.log", "w"),  # noqa: SIM115
        start_new_session=True)
    procs = DaskProcesses(address, scheduler)
    try:
        for i in range(n_workers):
            procs.workers.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", address, "--nthreads", "1",
                 "--host", "127.0.0.1", "--no-dashboard", "--preload", preload,
                 "--local-directory", str(tmp / f"worker-{i}"), "--name", f"w{i}"],
                env=env, cwd=tmp, stdout=subprocess.DEVNULL,
                stderr=open(logs / f"worker-{i}.log", "w"),  # noqa: SIM115
                start_new_session=True))
        deadline = time.monotonic() + START_TIMEOUT_S
        while True:
            try:
                with Client(address, timeout=5) as client:
                    client.wait_for_workers(n_workers, timeout=deadline - time.monotonic())
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
    except BaseException:
        procs.stop()
        raise
    return procs


@pytest.fixture
def dask_processes(tmp_path: Path) -> Iterator[Callable[..., DaskProcesses]]:
    """Factory of :class:`DaskProcesses`; everything started is killed afterwards."""
    started: list[DaskProcesses] = []

    def start(n_workers: int = 2, **kwargs: object) -> DaskProcesses:
        procs = start_dask(tmp_path, n_workers, **kwargs)
        started.append(procs)
        return procs

    yield start
    for procs in started:
        procs.stop()
