"""Fixtures for study tests: the ``hipstudy`` command in a subprocess, a tiny study."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
TINY = ["solver.duration_s=0.005", "cluster.n_workers=1"]
"""5 ms of simulated time per case (251 samples): ~0.1 s per case with the analysis. One
worker: a second one costs ~3 s of CPU to start and warm on this 2-core machine, more than
these cases take; :func:`grid_store` keeps two (parallel writers)."""
GRID_FILE = """\
description: 2 cup radii x 2 friction cases, 5 ms each (tests).
overrides:
  - solver.duration_s=0.005
grid:
  implant.cup_radius_mm: 25,16
  friction: dry,low
"""


def hipstudy_env(studies: Path | None = None) -> dict:
    """Environment for a ``hipstudy`` subprocess (this checkout first on the path)."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    if studies is not None:
        env["HIPSTUDY_STUDIES"] = str(studies)
    return env


def run_cli(args: list[str], cwd: Path, studies: Path | None = None,
            timeout: float = 300.0) -> subprocess.CompletedProcess:
    """Run ``python -m hipstudy.cli ARGS`` and return the finished process.

    ``timeout`` [s] only guards against a hang, it asserts no speed: a spatial run that
    compiles its kernels into a cold numba cache on a loaded 2-core machine took over 120 s.
    """
    return subprocess.run([sys.executable, "-m", "hipstudy.cli", *args], cwd=cwd,
                          env=hipstudy_env(studies), capture_output=True, text=True,
                          timeout=timeout)


def written_cases(store: Path) -> int:
    """Cases whose time series a worker has written (one ``series`` chunk file each): the
    workers' progress, which the driver's batched ``status`` commits can lag by a flush
    (a test that kills mid-study waits on this, not on ``status``)."""
    chunks = store / "series" / "c"
    return sum(1 for p in chunks.rglob("*") if p.is_file()) if chunks.is_dir() else 0


def kill_mid_study(driver: subprocess.Popen, kill: Callable[[], None],
                   progress: Callable[[], int], at_least: int,
                   timeout_s: float) -> tuple[int, str, str]:
    """Wait until ``progress()`` (cases written) reaches ``at_least``, call ``kill`` (e.g.
    SIGKILL a worker), let the ``driver`` finish; return the progress at the kill and the
    driver's stdout and stderr (the driver is killed if it outlives ``timeout_s``)."""
    try:
        deadline = time.monotonic() + timeout_s
        while progress() < at_least and time.monotonic() < deadline and driver.poll() is None:
            time.sleep(0.01)
        kill()
        killed_at = progress()
        out, err = driver.communicate(timeout=timeout_s)
    finally:
        if driver.poll() is None:
            driver.kill()
            driver.wait()
    return killed_at, out, err


@pytest.fixture(scope="session")
def studies_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A studies folder with the test grid ``grid2x2``."""
    folder = tmp_path_factory.mktemp("studies")
    (folder / "grid2x2.yaml").write_text(GRID_FILE)
    return folder


@pytest.fixture(scope="session")
def grid_store(tmp_path_factory: pytest.TempPathFactory, studies_dir: Path) -> Path:
    """The ``grid2x2`` study run once from its study file (4 cases, all ok)."""
    work = tmp_path_factory.mktemp("grid")
    store = work / "grid.zarr"
    done = run_cli(["run", "--study", "grid2x2", "--no-progress", "cluster.n_workers=2",
                    f"study.store={store}"], work, studies_dir)
    assert done.returncode == 0, done.stderr
    return store
