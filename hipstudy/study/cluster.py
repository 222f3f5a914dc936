"""Make or reach the dask cluster a study runs on, and check its config first.

``cluster.name`` picks one of: ``local`` (a :class:`~distributed.LocalCluster` made here),
``address`` (a running ``dask scheduler``, probed before connecting), or a batch system
(``slurm`` / ``pbs`` through dask-jobqueue). :func:`dask_client` yields a connected
client for any of them and closes what it made; :func:`check_cluster` validates the
config before anything is started. The run loop is :mod:`hipstudy.study.runner`.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import math
import os
import re
import signal
import socket
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

import dask
from distributed import Client, LocalCluster

from hipstudy.errors import ClusterError, ConfigError

CONNECT_TIMEOUT_S = 30.0
PROBE_TIMEOUT_S = 10.0
"""Bound on reaching an external scheduler: TCP connect, dask handshake, identity [s]."""
JOBQUEUE_CLASSES = {"slurm": "SLURMCluster", "pbs": "PBSCluster"}
JOB_KEYS = ("cores", "processes", "memory", "walltime", "queue", "account",
            "job_extra_directives", "job_script_prologue", "local_directory", "interface")
WORKER_PRELOAD = ["--preload", "hipstudy.study.preload"]
EMBEDDED_PRELOAD = "hipstudy.study.embedded_worker"
"""The embedded cluster's worker preload: SIGINT, SIGTERM and SIGHUP are the driver's."""
JOB_START_TIMEOUT_S = 3600.0
NO_WORKERS_TIMEOUT_S = 60.0
"""Default ``cluster.no_workers_timeout_s``: how long a study waits with no worker left."""
MAX_LOCAL_WORKERS_PER_CORE = 4
"""A local cluster runs one single-threaded process per worker: past a few per core they
only add memory (~150 MB each) and context switches, and 10^5 would fork-bomb the machine."""
MAX_WAIT_S = 1e7
"""Longest ``cluster.no_workers_timeout_s`` [s] (~116 days, like ``solver.wall_time_limit_s``)."""
MAX_COUNTS = {"allowed_failures": 1000, "batch_size": 1_000_000, "n_jobs": 10_000,
              "cores": 4096, "processes": 4096}
"""Largest value of each count of ``cluster.*``: beyond them a value is a typo (10^4 batch
jobs, 4096 cores or worker processes per job, a case retried 1000 times)."""
DASHBOARD = re.compile(r"^(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]*):(?P<port>[0-9]{1,5})$")
CLUSTER_NAMES = ("local", "address", *JOBQUEUE_CLASSES)
ADDRESS = re.compile(r"^(?:(?P<scheme>[A-Za-z0-9+.-]+)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|"
                     r"[A-Za-z0-9_.-]+):(?P<port>[0-9]{1,5})$")
ADDRESS_SCHEMES = ("tcp", "tls")


def _int_key(cluster: dict, key: str, low: int, null: str | None,
             high: int | None = None) -> None:
    value = cluster.get(key)
    if value is None:
        if null is not None:
            return
        raise ConfigError(f"cluster.{key}=null: must be an integer >= {low}.")
    if (isinstance(value, bool) or not isinstance(value, int) or value < low
            or (high is not None and value > high)):
        valid = f"in [{low}, {high}]" if high is not None else f">= {low}"
        also = f" (or null: {null})" if null else ""
        raise ConfigError(f"cluster.{key}={value}: must be an integer {valid}{also}.")


def check_address(address: object) -> str:
    """``address`` as a scheduler address ``tcp://HOST:PORT`` (or ``tls://``); ConfigError if
    it is not one (a bare ``HOST:PORT`` is taken as tcp)."""
    match = ADDRESS.match(str(address)) if isinstance(address, str) else None
    scheme = (match.group("scheme") or "tcp").lower() if match else None
    if not match or scheme not in ADDRESS_SCHEMES or not 0 < int(match.group("port")) < 65536:
        raise ConfigError(f"cluster.address={address}: must be a dask scheduler address "
                          "tcp://HOST:PORT (or tls://HOST:PORT), e.g. "
                          "cluster.address=tcp://127.0.0.1:8786.")
    return f"{scheme}://{match.group('host')}:{int(match.group('port'))}"


def check_cluster(cluster: dict) -> None:
    """Validate the ``cluster`` config before anything is started, deleted or written.

    Raises
    ------
    ConfigError
        An unknown ``cluster.name``, a malformed ``cluster.address``, or a count or time
        that is not in range (one sentence naming key, value and valid range).
    """
    name = cluster.get("name")
    if name not in CLUSTER_NAMES:
        raise ConfigError(f"cluster.name={name}: must be one of {', '.join(CLUSTER_NAMES)}.")
    _int_key(cluster, "n_workers", 1, "all cores" if name == "local" else "",
             MAX_LOCAL_WORKERS_PER_CORE * (os.cpu_count() or 1) if name == "local" else None)
    _int_key(cluster, "allowed_failures", 0, "dask's default", MAX_COUNTS["allowed_failures"])
    _int_key(cluster, "batch_size", 1, "automatic", MAX_COUNTS["batch_size"])
    timeout = cluster.get("no_workers_timeout_s")
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(
            timeout, int | float) or not math.isfinite(timeout) or not 0 < timeout <= MAX_WAIT_S):
        raise ConfigError(f"cluster.no_workers_timeout_s={timeout}: must be a number of "
                          f"seconds in (0, {MAX_WAIT_S:g}].")
    check_dashboard(cluster.get("dashboard_address"))
    if name == "address":
        check_address(cluster.get("address"))
    if name in JOBQUEUE_CLASSES:
        for key in ("n_jobs", "cores", "processes"):
            _int_key(cluster, key, 1, "1", MAX_COUNTS[key])
        _check_job_strings(cluster)


def check_dashboard(address: object) -> None:
    """Refuse a ``cluster.dashboard_address`` that is not ``[HOST]:PORT`` (or null: none).

    Raises
    ------
    ConfigError
        Not a string ``HOST:PORT`` / ``:PORT`` with a port in [0, 65535].
    """
    if address is None:
        return
    match = DASHBOARD.match(address) if isinstance(address, str) else None
    if not match or int(match.group("port")) > 65535:
        raise ConfigError(f"cluster.dashboard_address={address}: must be [HOST]:PORT with a "
                          "port in [0, 65535] (e.g. :8787; :0 picks a free port) or null "
                          "(no dashboard).")


WALLTIME = re.compile(r"^(\d+-)?\d{1,3}(:\d{2}){0,2}$")
"""A batch walltime: [DAYS-]HOURS[:MM[:SS]] or MINUTES (what SLURM and PBS accept)."""


def _check_job_strings(cluster: dict) -> None:
    """``cluster.memory`` (dask's byte sizes, e.g. 16GB) and ``cluster.walltime``."""
    from dask.utils import parse_bytes

    memory = cluster.get("memory")
    if memory is not None:
        try:
            size = parse_bytes(memory) if isinstance(memory, str) else None
        except (ValueError, TypeError):
            size = None
        if not size or size <= 0:
            raise ConfigError(f"cluster.memory={memory}: must be a size per job such as 16GB "
                              "or 4000MB.")
    walltime = cluster.get("walltime")
    if walltime is not None and not (isinstance(walltime, str) and WALLTIME.match(walltime)):
        raise ConfigError(f"cluster.walltime={walltime}: must be HH:MM:SS (or DAYS-HH:MM:SS), "
                          "e.g. 02:00:00.")


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def probe_scheduler(address: str, timeout_s: float = PROBE_TIMEOUT_S) -> None:
    """Check within ``timeout_s`` that a dask scheduler answers at ``address``: the TCP
    connection and dask's handshake and an ``identity`` call, all bounded (a port that
    speaks another protocol, e.g. the dashboard's HTTP, never completes the handshake).

    Raises
    ------
    ConfigError
        Nothing listens there, or what listens is not a dask scheduler.
    """
    from distributed.core import rpc

    hint = "start one with `dask scheduler` and workers with `dask worker ADDRESS`"
    host, port = address.split("://", 1)[1].rsplit(":", 1)
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s):
            pass
    except OSError as exc:
        raise ConfigError(f"cluster.address={address}: nothing answers there "
                          f"({exc.strerror or exc}); {hint}.") from None
    if address.startswith("tls://"):
        return  # the handshake needs the security config: Client's own timeout bounds it

    async def identity() -> dict:
        async with rpc(address, timeout=timeout_s) as scheduler:
            return await scheduler.identity()

    try:
        info = asyncio.run(asyncio.wait_for(identity(), timeout_s))
    except Exception:  # noqa: BLE001 - whatever answered, it is not a usable scheduler
        info = None
    if not isinstance(info, dict) or info.get("type") != "Scheduler":
        raise ConfigError(f"cluster.address={address}: something listens there but it is not "
                          f"a dask scheduler (no dask handshake within {timeout_s:g} s, e.g. "
                          f"the dashboard's HTTP port); {hint}.")


def prepare_scheduler(client: Client, address: str) -> None:
    """Have the external scheduler at ``address`` import the task code now
    (:func:`~hipstudy.study.preload.import_task_code`), before the study's clock.

    A scheduler imports the module of every function a task names when it unpickles the
    first such task: done then, the import (~1.7 s, 0.8 CPU-s on a loaded 2-core machine)
    held the study's first tasks and cost each fresh scheduler a fixed delay inside the
    run (the campaign benchmark's 1 -> 2 worker efficiency of 78-85 %). A no-op on a
    scheduler that already has it (``--preload hipstudy.study.preload``, a second study).

    Raises
    ------
    ClusterError
        The scheduler cannot import hipstudy (another Python environment): it could not
        unpickle any of the study's tasks either.
    """
    from hipstudy.study import preload

    modules = preload.TASK_MODULES
    try:
        client.run_on_scheduler(preload.import_task_code, modules)
    except Exception as exc:  # noqa: BLE001 - whatever the scheduler raised, it cannot run us
        raise ClusterError(f"cluster.address={address}: the dask scheduler there cannot "
                           f"import {', '.join(modules)} ({_first_line(exc)}); start "
                           "it from the Python environment hipstudy is installed in (it "
                           "unpickles every task).") from None


def jobqueue_cluster(cluster: dict) -> object:
    """A dask-jobqueue cluster (``SLURMCluster`` or ``PBSCluster``) from a ``cluster`` config.

    Nothing is submitted: the caller scales it (``cluster.scale(jobs=n)``), and
    ``job_script()`` shows what would be. Workers run ``processes`` per job with one
    thread each and the :mod:`hipstudy.study.preload` warm-up.

    Raises
    ------
    ConfigError
        dask-jobqueue is not installed, or ``cluster.name`` is not ``slurm``/``pbs``.
    """
    name = cluster.get("name")
    if name not in JOBQUEUE_CLASSES:
        raise ConfigError(f"cluster.name={name}: a batch-system preset is one of "
                          f"{', '.join(JOBQUEUE_CLASSES)}.")
    try:
        import dask_jobqueue
    except ImportError:
        raise ConfigError(f"cluster={name} needs dask-jobqueue: pip install "
                          "'hipstudy[hpc]'.") from None
    options = {key: cluster[key] for key in JOB_KEYS if cluster.get(key) not in (None, [])}
    processes = int(options.get("processes", 1))
    options["cores"] = int(options.get("cores", processes))
    options.setdefault("memory", "4GB")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r"Port \d+ is already in use",
                                category=UserWarning)
        return getattr(dask_jobqueue, JOBQUEUE_CLASSES[name])(
            **options, worker_extra_args=WORKER_PRELOAD,
            scheduler_options={"dashboard_address": cluster.get("dashboard_address",
                                                                ":8787")})


def scheduler_config(cluster: dict) -> dict:
    """dask config for a scheduler hipstudy starts: bounded retries, one task per worker.

    ``worker-saturation`` 1.0 sends a worker its next task only when it is free: a task
    dask has already queued on a worker counts as a failure when that worker dies, so
    with the default (1.1, a second task queued) an innocent case next to one that kills
    its workers would be blamed, and retried, with it.
    """
    allowed = cluster.get("allowed_failures")
    config = {"distributed.scheduler.worker-saturation": 1.0}
    if allowed is None:
        return config
    if int(allowed) < 0:
        raise ConfigError(f"cluster.allowed_failures={allowed}: must be >= 0.")
    return {**config, "distributed.scheduler.allowed-failures": int(allowed)}


@contextmanager
def dask_client(cluster: dict, n_tasks: int | None = None) -> Iterator[Client]:
    """A dask client: a cluster made and closed here, or an existing scheduler.

    Parameters
    ----------
    cluster : dict
        The ``cluster`` config. ``name``: ``local`` (``n_workers``: default all cores,
        processes with one thread each, ``dashboard_address``), ``address``
        (``address``: ``tcp://HOST:PORT`` of a running ``dask scheduler``, made to import
        hipstudy's task code first: :func:`prepare_scheduler`), or ``slurm``
        / ``pbs`` (``n_jobs`` batch jobs, see :func:`jobqueue_cluster`). ``local`` and
        the batch presets run the scheduler here, with ``allowed_failures``.
    n_tasks : int, optional
        Tasks to run: a local cluster starts no more workers than that.

    Raises
    ------
    ConfigError
        ``cluster.address`` does not answer, ``cluster.n_workers`` is not positive, or a
        batch preset without dask-jobqueue.
    ClusterError
        An external scheduler without workers for ``cluster.no_workers_timeout_s``, or
        one that cannot import hipstudy.
    """
    with _quiet_dask_logs() as quiet:
        yield from _dask_client(cluster, n_tasks, quiet)


@contextmanager
def _quiet_dask_logs() -> Iterator[dict]:
    """Silence distributed's, tornado's and asyncio's log records while hipstudy drives the
    cluster: every fault they would log (a lost scheduler's reconnect tracebacks, ...) is
    reported by hipstudy itself in one sentence. They stay silent after a client that lost
    its scheduler (its background tasks log their cancellation later, at exit)."""
    prefixes = ("distributed", "tornado", "asyncio")
    names = [n for n in logging.root.manager.loggerDict if n.split(".")[0] in prefixes]
    loggers = [logging.getLogger(n) for n in {*prefixes, *names}]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    state = {"keep_quiet": False}
    try:
        yield state
    finally:
        if not state["keep_quiet"]:
            for lg, level in zip(loggers, levels, strict=True):
                lg.setLevel(level)


def _dask_client(cluster: dict, n_tasks: int | None, quiet: dict) -> Iterator[Client]:
    name = cluster.get("name")
    if name == "address":
        address = check_address(cluster.get("address"))
        probe_scheduler(address)
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise ConfigError(f"cluster.address={address}: no dask scheduler answered "
                              f"({_first_line(exc)}); start one with `dask scheduler` and "
                              "workers with `dask worker ADDRESS`.") from None
        try:
            patience = float(cluster.get("no_workers_timeout_s") or NO_WORKERS_TIMEOUT_S)
            try:
                client.wait_for_workers(1, timeout=patience)
            except TimeoutError:
                raise ClusterError(f"cluster.address={address}: no workers for {patience:g} "
                                   "s (cluster.no_workers_timeout_s); giving up, nothing was "
                                   "run; start workers with `dask worker "
                                   f"{address}`.") from None
            prepare_scheduler(client, address)
            yield client
        finally:
            quiet["keep_quiet"] = client.status != "running"
            with contextlib.suppress(Exception):
                client.close(timeout=5)
        return
    if name in JOBQUEUE_CLASSES:
        with dask.config.set(scheduler_config(cluster)):
            batch = jobqueue_cluster(cluster)
        with batch, Client(batch) as client:
            batch.scale(jobs=int(cluster.get("n_jobs") or 1))
            client.wait_for_workers(1, timeout=JOB_START_TIMEOUT_S)
            yield client
        return
    n_workers = cluster.get("n_workers") or os.cpu_count() or 1
    if int(n_workers) < 1:
        raise ConfigError(f"cluster.n_workers={n_workers}: must be >= 1 (or null: all cores).")
    n_workers = min(int(n_workers), n_tasks or int(n_workers))
    start_resource_tracker()
    with warnings.catch_warnings(), dask.config.set(scheduler_config(cluster)):
        # distributed moves the dashboard to a free port and says so; we print the link.
        warnings.filterwarnings("ignore", message=r"Port \d+ is already in use",
                                category=UserWarning)
        local = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                             dashboard_address=cluster.get("dashboard_address", ":8787"),
                             silence_logs=logging.ERROR,
                             preload=[*dask.config.get("distributed.worker.preload", []),
                                      EMBEDDED_PRELOAD])  # the user's preloads kept
    with local, Client(local) as client:
        yield client


def start_resource_tracker() -> None:
    """Start :mod:`multiprocessing`'s resource tracker, if not running, deaf to SIGHUP.

    The embedded cluster's worker processes are spawned through :mod:`multiprocessing`,
    which first starts a resource-tracker process in the driver's process group. Python
    makes it ignore SIGINT and SIGTERM, not SIGHUP: a shell whose terminal went away
    sends SIGHUP to its job's whole group, the tracker died of it and, relaunched, printed
    a ``KeyError`` traceback for every semaphore the workers released. A signal blocked
    when the tracker is spawned stays blocked in it (``exec`` keeps the signal mask), so
    it is started here with SIGHUP blocked; the driver's own SIGHUP, if one comes in that
    instant, is delivered when it is unblocked.
    """
    from multiprocessing import resource_tracker

    hangup = {signal.SIGHUP}
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, hangup)
    try:
        resource_tracker.ensure_running()
    finally:
        if signal.SIGHUP not in blocked:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, hangup)


def dashboard_link(client: Client) -> str:
    """The dashboard address of ``client``'s scheduler, with a hint if bokeh is missing."""
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return f"{client.dashboard_link} (install bokeh for the live dashboard pages)"
    return client.dashboard_link
