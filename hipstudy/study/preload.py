"""Make a dask worker ready for hipstudy cases: numba cache on local disk, kernels warm.

For workers started by hand or by a batch system::

    dask worker tcp://HOST:8786 --nthreads 1 --preload hipstudy.study.preload

``dask_setup`` runs once in each worker process before it takes tasks. Workers the
driver starts itself (``cluster=local``, ``slurm``, ``pbs``) get the same warm-up from the
:class:`~hipstudy.study.worker.WarmUp` plugin the driver registers, so the preload is
optional; with it, a worker is warm before it even joins the scheduler.

Compilation happens in each process from source (or is loaded from numba's cache);
nothing compiled travels over the network.

On a scheduler (``dask scheduler --preload hipstudy.study.preload``) ``dask_setup`` only
imports the task code (:func:`import_task_code`): a scheduler unpickles every task it is
sent, and the first one naming hipstudy's task function would otherwise import it then.
"""

from __future__ import annotations

import fcntl
import getpass
import os
import socket
import sys
import tempfile
import time
from pathlib import Path

CACHE_ENV = "NUMBA_CACHE_DIR"
PROBE_DURATION_S = 0.002
"""Simulated time of a probe case [s]: the warm-up's, and the planner's that tells the store
which variables a case has (a few samples, every kernel and analysis path)."""
WARM_PROBE = [f"solver.duration_s={PROBE_DURATION_S}"]
"""Overrides of the default case used to warm a worker (the kernels' types, not values,
decide what is compiled, so one tiny case compiles everything a study calls)."""


def local_numba_cache() -> Path:
    """Point numba's cache at a per-user, per-host folder on local disk, unless set.

    The default cache sits beside the source, which on a cluster is usually a shared file
    system: hosts with different CPUs would write one index. ``NUMBA_CACHE_DIR`` set by
    the user wins. Must run before :mod:`hipstudy.solver` is imported in this process to
    take effect (the cache is bound when a kernel is decorated).

    Returns
    -------
    Path
        The cache folder in use.
    """
    if not os.environ.get(CACHE_ENV):
        os.environ[CACHE_ENV] = str(Path(tempfile.gettempdir()) /
                                    f"hipstudy-numba-{getpass.getuser()}" /
                                    socket.gethostname())
    folder = Path(os.environ[CACHE_ENV])
    folder.mkdir(parents=True, exist_ok=True)
    if "numba" in sys.modules:  # numba reads its config when imported; re-read it
        from numba.core import config

        config.reload_config()
    return folder


def warm(probe_yaml: str | None = None, analyse: bool = True) -> None:
    """Compile (or load from cache) every kernel by simulating one tiny case.

    Warm-ups of the workers on one host take turns (an exclusive ``flock`` in the cache
    folder): the first compiles and writes the cache, the others then load it instead of
    compiling the same kernels in parallel and racing on the cache files.

    Parameters
    ----------
    probe_yaml : str, optional
        Resolved config of the case to simulate; default: the default case, 2 ms long.
    analyse : bool
        Also warm the analysis path.
    """
    folder = local_numba_cache()
    from omegaconf import OmegaConf

    from hipstudy.config import compose
    from hipstudy.pipeline import simulate

    cfg = OmegaConf.create(probe_yaml) if probe_yaml is not None else compose(WARM_PROBE)
    with open(folder / ".warm-up.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            simulate(cfg, analyse=analyse)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


def timed_probe(probe_yaml: str, analyse: bool) -> float:
    """Wall time [s] of simulating (and analysing) the probe case once, kernels warm: what a
    study scales to estimate its cases (:func:`hipstudy.study.runner.estimate_case_s`)."""
    from omegaconf import OmegaConf

    from hipstudy.pipeline import simulate

    cfg = OmegaConf.create(probe_yaml)
    start = time.perf_counter()
    simulate(cfg, analyse=analyse)
    return time.perf_counter() - start


TASK_MODULES = ("hipstudy.study.worker",)
"""What a study's tasks are pickled against (``run_cases``, ``CaseTask``, ``StoreLayout``)."""


def import_task_code(modules: tuple[str, ...] = TASK_MODULES) -> None:
    """Import ``modules`` (those a study's tasks name) in this process (a dask scheduler).

    dask's scheduler deserializes every task it receives, importing the module of each
    pickled function and class on first sight: ``hipstudy.study.worker`` with xarray,
    zarr and omegaconf, 1.7 s here on a loaded 2-core machine. Done before the study's
    clock starts (:func:`hipstudy.study.cluster.dask_client` calls this on an external
    scheduler), that import no longer holds the first tasks.
    """
    from importlib import import_module

    for module in modules:
        import_module(module)


def dask_setup(server: object) -> None:
    """dask's preload hook: warm a worker before it takes tasks; on a scheduler, import
    the task code only (no kernels are run there)."""
    from distributed import Scheduler

    if isinstance(server, Scheduler):
        import_task_code()
        return
    warm()
