"""numba's cache folder is bound when the kernel module is imported (its functions are
decorated with ``cache=True``): a dask worker sets ``NUMBA_CACHE_DIR`` to local disk first
(:func:`hipstudy.study.preload.local_numba_cache`), so nothing the driver, the CLI or a
worker imports at module level may import the kernel. The pipeline is imported inside
functions; this test makes that rule fail loudly instead of silently sharing a cache."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

DRIVER_MODULES = ("hipstudy", "hipstudy.cli", "hipstudy.study", "hipstudy.study.runner",
                  "hipstudy.study.cluster", "hipstudy.study.worker", "hipstudy.study.preload",
                  "hipstudy.study.query", "hipstudy.report", "hipstudy.variables")
KERNEL = "hipstudy.solver.kernel"


def _run(code: str, env: dict | None = None) -> str:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, env=env)
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_driver_modules_do_not_import_the_kernel() -> None:
    imports = "; ".join(f"import {m}" for m in DRIVER_MODULES)
    out = _run(f"import sys; {imports}; print({KERNEL!r} in sys.modules)")
    assert out == "False"


def test_warm_binds_the_cache_to_the_local_folder(tmp_path) -> None:
    import os

    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["TMPDIR"] = str(tmp_path)
    out = _run(
               "from hipstudy.study.preload import local_numba_cache\n"
               "folder = local_numba_cache()\n"
               f"import {KERNEL} as k\n"
               "from numba.core import config\n"
               "print(config.CACHE_DIR == str(folder))",
               env)
    assert out == "True"


READER_HEAVY = ("hydra", "distributed", "numba", "matplotlib", "scipy.interpolate")
"""What ``hipstudy status`` / ``query`` must not import: they read a store, they neither
plan (Hydra), run (dask.distributed), simulate (numba, the gait's scipy.interpolate) nor
plot (matplotlib). Their start-up time is a target (issue #15)."""


STORE_ARGS = ["solver.duration_s=0.005", "cluster.n_workers=1"]


@pytest.fixture(scope="module")
def one_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A one-case store of a real (5 ms) run."""
    import os

    folder = tmp_path_factory.mktemp("one")
    store = folder / "one.zarr"
    done = subprocess.run([sys.executable, "-m", "hipstudy", "run", "--no-progress",
                           *STORE_ARGS, f"study.store={store}"], capture_output=True,
                          text=True, timeout=300, cwd=folder, env=dict(os.environ))
    assert done.returncode == 0, done.stderr
    return store


DRIVER_LIGHT = ("numba", "scipy.interpolate", "scipy.signal", "hipstudy.pipeline",
                "hipstudy.solver.integrate")
"""What the driver of ``hipstudy run`` need not import once the probe's schema is cached
(:mod:`hipstudy.study.probe`): it validates, plans and writes, the workers simulate."""


def test_a_run_with_a_cached_probe_schema_imports_no_kernel_in_the_driver(
        one_store: Path) -> None:
    argv = ["run", "--fresh", "--no-progress", *STORE_ARGS, f"study.store={one_store}"]
    out = _run("import sys\n"
               "from hipstudy.cli import main\n"
               f"code = main({argv!r})\n"
               f"light = {DRIVER_LIGHT!r}\n"
               "print(code, sorted(h for h in light if any(m == h or m.startswith(h + '.')"
               " for m in sys.modules)))")
    assert out.splitlines()[-1] == "0 []", out


def test_status_query_and_wav_do_not_import_hydra_dask_distributed_or_numba(
        one_store: Path, tmp_path: Path) -> None:
    store = str(one_store)
    query = ["query", store, "--where", "status == 'ok'", "--format", "csv"]
    from hipstudy.study.query import open_study

    case = str(open_study(store).case_id.values.item())
    wav = ["wav", store, "--case", case, "--out", str(tmp_path / "case.wav")]
    # wav filters with scipy.signal, which imports scipy.interpolate itself.
    for argv, heavy in ((["status", store], READER_HEAVY), (query, READER_HEAVY),
                        (wav, READER_HEAVY[:-1])):
        out = _run("import sys\n"
                   "from hipstudy.cli import main\n"
                   f"code = main({argv!r})\n"
                   f"heavy = {heavy!r}\n"
                   "print(code, sorted(h for h in heavy if any(m == h or m.startswith(h + '.')"
                   " for m in sys.modules)))")
        assert out.splitlines()[-1] == "0 []", (argv, out)
