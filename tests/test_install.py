"""Both install routes of README "Install", as written: a wheel built by ``python -m build``
installed into a fresh venv, and the clone's ``make run`` (editable install into a venv).

Marked ``slow`` (``make test-slow``): each creates a venv and installs hipstudy's
dependencies from the configured index and pip's cache. Measured on this 2-core machine
(shared by other work): the wheel route 222 s (build ≈ 15 s, install ≈ 140 s with a cold pip
cache, the first case ≈ 50 s as numba compiles in the fresh venv, the study and the report
≈ 40 s each), the clone route ≈ 170 s.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr

from tests.test_readme import README, _commands, _sections

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow
TIMEOUT_S = 1200
SHORT = "0.01"
"""Simulated time of the cases these tests run [s]."""


def _clean_env(home: Path, path_first: Path | None = None) -> dict[str, str]:
    """No PYTHONPATH, no HIPSTUDY_* variable, HOME in the test's directory."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("HIPSTUDY_", "PYTHON", "VIRTUAL_ENV"))}
    env["HOME"] = str(home)
    if path_first is not None:
        env["PATH"] = f"{path_first}{os.pathsep}{env.get('PATH', '')}"
    return env


def _sh(command: str, cwd: Path, env: dict) -> subprocess.CompletedProcess:
    done = subprocess.run(["bash", "-ec", command], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=TIMEOUT_S)
    assert done.returncode == 0, f"{command}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done


def _copy_of_repo(tmp_path: Path) -> Path:
    clone = tmp_path / "clone"
    shutil.copytree(REPO, clone, ignore=shutil.ignore_patterns(
        ".git", ".venv", "results", "dist", "build", "*.egg-info", "__pycache__",
        ".pytest_cache", ".ruff_cache", "reports", "benchmarks"))
    return clone


def _install_commands() -> list[str]:
    section = _sections(README.read_text(encoding="utf-8"))["Install"]
    block = section.split("```bash\n", 1)[1].split("```", 1)[0]
    return _commands(block)


def test_wheel_route_from_the_readme(tmp_path):
    clone = _copy_of_repo(tmp_path)
    home = tmp_path / "home"
    home.mkdir()
    # "python" of the README: a fresh interpreter environment, not the test's own.
    subprocess.run([sys.executable, "-m", "venv", str(tmp_path / "py")], check=True)
    env = _clean_env(home, tmp_path / "py" / "bin")
    build, venv, install, run = _install_commands()
    assert "python -m build" in build and "hipstudy run" in run
    _sh(build, clone, env)
    wheels = sorted((clone / "dist").glob("hipstudy-*-py3-none-any.whl"))
    assert [w.name for w in wheels] == ["hipstudy-0.1.0-py3-none-any.whl"]
    _sh(venv, clone, env)
    _sh(install, clone, env)
    bin_dir = home / "hipstudy-env" / "bin"
    # From an empty directory, no environment variable: the README's run (shortened) ...
    empty = tmp_path / "empty"
    empty.mkdir()
    out = _sh(f"{run.split('&&', 1)[1].strip()} solver.duration_s={SHORT} "
              "cluster.n_workers=1 --no-progress", empty, env).stdout
    assert "1 ok, 0 failed" in out
    # ... a named study, python -m hipstudy, and a report of it.
    out = _sh(f"{bin_dir}/python -m hipstudy run --study implant_size "
              f"solver.duration_s={SHORT} cluster.n_workers=2 --no-progress", empty, env).stdout
    assert "4 ok, 0 failed" in out
    store = next((empty / "results").glob("implant_size*.zarr"))
    _sh(f"{bin_dir}/hipstudy report {store} --out rep", empty, env)
    assert (empty / "rep" / "index.html").is_file()
    site = _sh(f"{bin_dir}/python -c 'import hipstudy; print(hipstudy.__file__)'", empty,
               env).stdout
    assert str(home / "hipstudy-env") in site         # the installed copy, not the clone
    with xr.open_zarr(store) as ds:                   # warnings are errors in this suite
        assert ds.sizes["cup_radius_mm"] == 4


def test_clone_route_make_run(tmp_path):
    clone = _copy_of_repo(tmp_path)
    env = _clean_env(tmp_path)
    env["HIPSTUDY_DURATION_S"] = SHORT     # README "Using it": a quick look
    out = _sh(f"make run PYTHON={shutil.which('python3') or sys.executable}", clone, env).stdout
    assert "1 ok, 0 failed" in out
    where = _sh(f"{clone}/.venv/bin/python -c 'import hipstudy; print(hipstudy.__file__)'",
                tmp_path, env).stdout
    assert where.strip() == str(clone / "hipstudy" / "__init__.py")    # editable
    # make test's venv has the test extra and runs the suite (one file of it here)
    out = _sh(".venv/bin/python -m pytest -q -p no:cacheprovider tests/config/test_bad_input.py",
              clone, env).stdout
    assert " passed" in out
