"""Fixtures for report tests: small real study stores made by the ``hipstudy`` command."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr

import hipstudy

REPO = Path(__file__).resolve().parents[2]
SHORT = ["solver.duration_s=0.05", "cluster.n_workers=1"]
"""50 ms per case (2501 samples at 50 kHz): enough for a 20 ms spectrogram and peaks. One
worker: the 4 cases take ~0.6 s, a second worker ~5 CPU-s to start and warm (parallel
writers are tested with :func:`tests.study.conftest.grid_store`)."""


def run_cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """Run ``python -m hipstudy.cli ARGS`` with this checkout first on the path."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-m", "hipstudy.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


GRID = ["implant.cup_radius_mm=25,16", "friction=dry,low"]


@pytest.fixture(scope="session")
def grid_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """cup_radius_mm (25, 16) × friction (dry, low) by ``hipstudy run -m``: 4 cases, all ok."""
    work = tmp_path_factory.mktemp("report_store")
    store = work / "grid.zarr"
    done = run_cli(["run", "-m", "--no-progress", *GRID, *SHORT, f"study.store={store}"], work)
    assert done.returncode == 0, done.stderr
    return store


@pytest.fixture(scope="session")
def low_friction_study(grid_store: Path) -> xr.Dataset:
    """The grid's low-friction half as a study of its own: sweeps cup_radius_mm only, so it
    shares one axis with the grid and has the friction config fixed (to ``low``)."""
    return hipstudy.open_study(grid_store).sel(friction="low", drop=True).load()


@pytest.fixture(scope="session")
def unrelated_study(grid_store: Path) -> xr.Dataset:
    """A study sweeping an axis the grid does not (``lubricant``): nothing to match on."""
    ds = hipstudy.open_study(grid_store).sel(cup_radius_mm=25.0, drop=True).load()
    return ds.rename({"friction": "lubricant"})
