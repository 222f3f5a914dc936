"""Run a planned study on dask: check or create the store, lock it, run what is missing.

Resume: a case whose ``status`` is ``ok`` is skipped (its id is the planned id, checked
with the grid); failed and missing cases run again.

Who writes the store: two writers with disjoint arrays (see :mod:`hipstudy.study.store`).
A worker writes a case's time series (the bulk: ~0.1 MB per 0.05 s case, MBs for seconds
of gait) into its own ``series`` chunk, so they never travel through the scheduler or the
driver and are written in parallel; it returns the case's other values (a few kB:
scalars, peaks, bookkeeping, the manifest). The driver is the single writer of those: it
gathers them into a :class:`~hipstudy.study.store.CaseWriter` and flushes them into
case-major chunks (thousands of cases per chunk) every few hundred ms (at most
``FLUSH_S``), data first and ``status`` last. One writer per chunk means no lost writes
without any locking; a query reads a variable in a few chunk reads. A kill -9 of the
driver loses the cases not yet flushed (in flight), a dead worker the cases of its task
(dask reruns them); the driver's memory holds at most one flush interval of small
records. The price is a store every worker can reach at the same path (a shared file
system, or an ``s3://`` URL every worker has credentials for). The driver also records
a ``failed`` status for a case whose task was lost.

dask does the scheduling, load balance and fault tolerance: a task whose worker dies is
rerun elsewhere (cases of it already committed by this run are kept, see
:func:`~hipstudy.study.worker.run_cases`); a task that took down
``distributed.scheduler.allowed-failures`` + 1 workers raises ``KilledWorker``, and the
driver reruns a batch's unfinished cases one per task to isolate the culprit and records
a lone case that kills its workers as ``failed`` with that reason, instead of looping.

Tasks: a case is one task unless it is very short. dask's cost per task on loopback is a
few ms (scheduling, two messages, the summary back; ``benchmarks/campaign.py`` measures
it); cases estimated under
:data:`MIN_TASK_S` are grouped so one task takes about that long, and never fewer than
:data:`TASKS_PER_WORKER` tasks per worker, so load balance and loss after a worker death
stay small.
"""

from __future__ import annotations

import contextlib
import errno
import itertools
import math
import sys
import time
import uuid
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import zarr
from distributed import CancelledError, Client, KilledWorker, as_completed
from tqdm import tqdm

from hipstudy.config.case import simulated_s
from hipstudy.errors import ConfigError, DiskFullError, StoreError
from hipstudy.study.cluster import (
    NO_WORKERS_TIMEOUT_S,
    check_cluster,
    dashboard_link,
    dask_client,
)
from hipstudy.study.lock import held_check, store_lock
from hipstudy.study.objectstore import exists as store_exists
from hipstudy.study.objectstore import zarr_store
from hipstudy.study.plan import StudyPlan, layout_of, probe_schema
from hipstudy.study.preload import local_numba_cache
from hipstudy.study.provenance import (
    code_version,
    git_commit,
    other_code_versions,
    provenance,
    utc_now,
)
from hipstudy.study.store import (
    CaseWriter,
    StoreLayout,
    channels,
    check_store,
    create_store,
    is_half_created,
    looks_like_store,
    read_status,
    remove_store,
    repair_store,
    store_attrs,
    update_attrs,
)
from hipstudy.study.worker import (
    CaseTask,
    WarmUp,
    failure_record,
    kept_result,
    probe_seconds,
    run_cases,
)

MIN_TASK_S = 0.05
"""Cases estimated shorter than this [s] are grouped into tasks of about this length."""
TASKS_PER_WORKER = 4
"""Batching never leaves fewer tasks than this per worker."""
POLL_S = 0.02
"""How often [s] the driver looks for finished tasks while none is ready."""
IN_FLIGHT_PER_THREAD = 4
"""Batches submitted ahead per worker thread; the rest wait, unbuilt, in the driver."""
MIN_IN_FLIGHT = 16
"""Batches submitted ahead however few workers there are yet."""


class CaseResults(Sequence[dict]):
    """The per-case task summaries of a run, in the order they came, kept as columns.

    Each item reads as the summary dict it was given (``index``, ``case_id``, ``status``,
    ``error``, ``case_time``, ``integration_time``, ``write_time`` [s], NaN when not given,
    and ``reused`` when true). A dict per case held ~0.5 kB in the driver (~0.5 GB for 10^6
    cases); here a case takes its index (int64 per grid dim), 16 bytes of id, two flag
    bytes and three float64 timings: 58 bytes for a 2-dim grid.
    """

    TIMES = ("case_time", "integration_time", "write_time")

    def __init__(self) -> None:
        self._n = 0
        self._index = np.empty((0, 0), dtype=np.int64)
        self._ids = np.empty(0, dtype="S16")
        self._status = np.empty(0, dtype=np.int8)
        self._reused = np.empty(0, dtype=bool)
        self._times = np.empty((0, len(self.TIMES)), dtype=np.float64)
        self._codes: list[str] = []
        self._errors: dict[int, str] = {}

    def _grow(self, ndim: int) -> None:
        size = max(64, 2 * len(self._ids))
        if self._n == 0:
            self._index = np.empty((0, ndim), dtype=np.int64)
        self._index = np.resize(self._index, (size, self._index.shape[1]))
        self._ids = np.resize(self._ids, size)
        self._status = np.resize(self._status, size)
        self._reused = np.resize(self._reused, size)
        self._times = np.resize(self._times, (size, len(self.TIMES)))

    def append(self, result: Mapping) -> None:
        """Keep one case's summary."""
        index = tuple(int(i) for i in result["index"])
        if self._n == len(self._ids):
            self._grow(len(index))
        if len(index) != self._index.shape[1]:
            raise ValueError(f"index={index}: a run's cases have "
                             f"{self._index.shape[1]} grid dims")
        case_id = str(result["case_id"])
        if len(case_id) > 16 or not case_id.isascii():
            raise ValueError(f"case_id={case_id!r}: must be at most 16 ASCII characters")
        status = str(result["status"])
        if status not in self._codes:
            self._codes.append(status)
        i = self._n
        self._index[i] = index
        self._ids[i] = case_id
        self._status[i] = self._codes.index(status)
        self._reused[i] = bool(result.get("reused", False))
        self._times[i] = [float(result.get(name, np.nan)) for name in self.TIMES]
        if result.get("error"):
            self._errors[i] = str(result["error"])
        self._n += 1

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, i: int | slice) -> dict | list[dict]:
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(self._n))]
        i = range(self._n)[i]
        out = {"index": tuple(int(k) for k in self._index[i]),
               "case_id": self._ids[i].decode(), "status": self._codes[self._status[i]],
               "error": self._errors.get(i, ""),
               **{name: float(t) for name, t in zip(self.TIMES, self._times[i],
                                                    strict=True)}}
        if self._reused[i]:
            out["reused"] = True
        return out


@dataclass
class RunSummary:
    """What one ``run_study`` did.

    Attributes
    ----------
    store : Path
        The store.
    run_id : str
        Id of this run (stored per case in ``run_id``).
    ok, failed, skipped : int
        Cases run successfully, run and failed, and skipped (already ``ok``).
    failures : list of (dict, str)
        Grid labels and error of each failed case.
    results : CaseResults
        Per-case task summaries with timings (see :func:`~hipstudy.study.worker.run_case`),
        a sequence of dicts kept as columns.
    n_workers : int
        dask workers used (0 when nothing needed to run).
    elapsed_s : float
        Wall time of the run [s].
    compute_s : float
        Wall time from the first task submitted to the last one done, after the
        cluster start and numba warm-up [s].
    driver_write_s : float
        Time the driver spent writing the gathered cases into the store [s].
    batch_size : int
        Cases per dask task (see :func:`batch_size`).
    unfinished : int
        Cases this run should have run that the store does not hold as done (e.g. the
        scheduler went away); a rerun runs them.
    note : str
        Why the run stopped early, in one sentence ("" when it did not).
    """

    store: Path
    run_id: str
    ok: int = 0
    failed: int = 0
    skipped: int = 0
    failures: list = field(default_factory=list)
    results: CaseResults = field(default_factory=lambda: CaseResults())
    n_workers: int = 0
    elapsed_s: float = 0.0
    compute_s: float = 0.0
    driver_write_s: float = 0.0
    batch_size: int = 1
    unfinished: int = 0
    note: str = ""


def _describe_conflict(stored: dict, layout: StoreLayout, plan: StudyPlan,
                       stored_ids: np.ndarray) -> str | None:
    old = stored["layout"]
    new = layout.fingerprint()
    if list(old["grid"]) != list(new["grid"]):
        return (f"its grid dims are ({', '.join(old['grid']) or 'none'}), this run's are "
                f"({', '.join(new['grid']) or 'none'})")
    for dim, values in new["grid"].items():
        if old["grid"][dim] != values:
            return f"it holds {dim}={old['grid'][dim]}, this run {dim}={values}"
    if old["sizes"] != new["sizes"] or old["sample_rate_hz"] != new["sample_rate_hz"] or \
            old.get("time_start_row", 0) != new["time_start_row"]:
        return (f"its per-case extents are {old['sizes']} at {old['sample_rate_hz']:g} Hz, "
                f"this run's {new['sizes']} at {new['sample_rate_hz']:g} Hz")
    if old["variables"] != new["variables"]:
        changed = sorted(set(old["variables"]) ^ set(new["variables"])) or sorted(
            k for k in new["variables"] if old["variables"][k] != new["variables"][k])
        return (f"it was written with another result schema (variables differ: "
                f"{', '.join(changed[:5])})")
    # Time series are channels of one array by position: another order would write each
    # case's values under another variable's name.
    old_series = [k for k, (dims, _) in old["variables"].items() if "time" in dims]
    if old_series != channels(layout):
        return (f"its time series are stored in another channel order "
                f"({', '.join(old_series[:4])}, ...; this run {', '.join(channels(layout)[:4])}"
                ", ...)")
    planned = plan.case_ids()
    # Compare element by element as booleans: np.argwhere finds nothing on a 0-d array,
    # which once let a one-case store of another config pass as this run's.
    differs = np.asarray(np.asarray(stored_ids, dtype=object) != planned,
                         dtype=bool).reshape(planned.shape)
    if differs.any():
        first = int(np.argmax(differs.reshape(-1)))
        where = plan.cases[first]
        stored = np.asarray(stored_ids, dtype=object).reshape(-1)[first]
        return (f"the case at {where.grid_case.labels or 'its single point'} has another "
                f"config (this run's case is {where.case_id}, the store's {stored})")
    return None


def _check_store(plan: StudyPlan, layout: StoreLayout) -> bool:
    """True if the store exists and matches the plan; StoreError if it conflicts."""
    if not store_exists(plan.store):
        return False
    attrs = store_attrs(plan.store)
    _, stored_ids = read_status(plan.store, damaged_ok=True)
    conflict = _describe_conflict(attrs, layout, plan, stored_ids)
    if conflict:
        raise StoreError(f"{plan.store}: this store belongs to another grid: {conflict}; "
                         "rerun with --fresh to replace it, or set study.store=PATH.")
    return True


def _note_mixed_code(plan: StudyPlan, current: str, kept: int,
                     echo: Callable[[str], None]) -> None:
    """Say so when a resumed store's finished cases came from other code than this run's:
    the case identity covers the config and input files, not the code, so the store will
    mix versions (each run's version is in its ``runs`` record)."""
    others = other_code_versions(list(store_attrs(plan.store).get("runs", [])), current)
    if others:
        echo(f"note: {plan.store}: the {kept} finished cases kept were computed by other "
             f"code ({', '.join(v[:12] for v in others)}) than this run ({current[:12]}); "
             "rerun with --fresh to compute every case with this code.")


def _record_run(plan: StudyPlan, record: dict, guard: Callable[[], None] = lambda: None
                ) -> None:
    guard()
    runs = list(store_attrs(plan.store).get("runs", []))
    runs = [r for r in runs if r.get("run_id") != record["run_id"]] + [record]
    update_attrs(plan.store, {"runs": runs})


class PendingTasks(Sequence[CaseTask]):
    """The tasks of the cases to run, each built (with its config YAML) when asked for.

    ``_execute`` iterates it while it submits, so the driver holds the tasks of the
    batches in flight only, not one config per case of the study.
    """

    def __init__(self, plan: StudyPlan, layout: StoreLayout, pending: Sequence[int],
                 run_id: str) -> None:
        self._plan, self._layout, self._pending, self._run_id = plan, layout, pending, run_id

    def __len__(self) -> int:
        return len(self._pending)

    def __getitem__(self, i: int | slice) -> CaseTask | list[CaseTask]:
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        case = self._plan.cases[self._pending[i]]
        return CaseTask(str(self._plan.store), self._layout, case.grid_case.index,
                        case.config_yaml, case.grid_case.overrides, case.case_id,
                        self._run_id, self._plan.analyse)


def _batches(tasks: Sequence[CaseTask], size: int) -> Iterator[tuple[CaseTask, ...]]:
    """``tasks`` in consecutive tuples of ``size`` (the last may be shorter), built lazily."""
    it = iter(tasks)
    while batch := tuple(itertools.islice(it, size)):
        yield batch


def batch_size(cluster: dict, case_s: float, n_cases: int, n_workers: int) -> int:
    """Cases per task: ``cluster.batch_size``, or enough short cases for a ~50 ms task.

    Parameters
    ----------
    cluster : dict
        The ``cluster`` config (``batch_size``: an int, or null for automatic).
    case_s : float
        Estimated time of one case [s].
    n_cases, n_workers : int
        Cases to run and workers to run them.

    Raises
    ------
    ConfigError
        ``cluster.batch_size`` is not a positive integer.
    """
    fixed = cluster.get("batch_size")
    if fixed is not None:
        if not isinstance(fixed, int) or fixed < 1:
            raise ConfigError(f"cluster.batch_size={fixed}: must be a positive integer "
                              "(or null: automatic).")
        return fixed
    if not case_s >= 0 or case_s >= MIN_TASK_S:
        return 1
    wanted = math.ceil(MIN_TASK_S / max(case_s, 1e-6))
    most = max(1, n_cases // (TASKS_PER_WORKER * max(n_workers, 1)))
    return max(1, min(wanted, most))


def estimate_case_s(client: Client, plan: StudyPlan) -> float:
    """An upper estimate of one case's simulation and analysis time on the workers [s].

    The probe case, timed warm by each worker's :class:`~hipstudy.study.worker.WarmUp`
    (the slowest worker's time), scaled by the longest case's simulated time over the
    probe's: its fixed costs scale too, so short cases are never underestimated. NaN if no
    worker timed it (then every case is its own task).
    """
    timings = [t for t in client.run(probe_seconds, on_error="ignore").values()
               if isinstance(t, float) and math.isfinite(t)]
    if not timings:
        return math.nan
    longest = max(simulated_s(plan.cases[i].config_yaml) for i in (0, len(plan.cases) - 1))
    return max(timings) * max(1.0, longest / simulated_s(plan.probe_yaml))


def _lost(task: CaseTask, exc: BaseException) -> str:
    if isinstance(exc, KilledWorker):
        return (f"worker lost: every worker that ran this case died ({exc.allowed_failures + 1}"
                f" attempts, distributed.scheduler.allowed-failures={exc.allowed_failures}; "
                f"last on {exc.last_worker.address}), e.g. out of memory")
    return f"{type(exc).__name__}: {exc}"


def _execute(client: Client, plan: StudyPlan, tasks: Sequence[CaseTask],
             summary: RunSummary, progress: bool) -> str | None:
    """Run ``tasks``, tallying into ``summary`` and committing the cases' records (flushed
    in batches, and whatever is gathered when it ends in any way); the give-up message if
    no worker was left for ``cluster.no_workers_timeout_s`` (see :func:`_completed`).
    Before each flush the writer checks that this run still holds the store's lock
    (:func:`~hipstudy.study.lock.held_check`: an S3 lease can be lost).

    Batches are built and submitted as earlier ones finish, at most
    :func:`_in_flight_limit` at a time (a study of 10^5 cases never holds 10^5 tasks).
    """
    client.register_plugin(WarmUp(plan.probe_yaml, plan.analyse))
    case_s = estimate_case_s(client, plan)
    size = batch_size(plan.cluster, case_s, len(tasks), len(client.nthreads()))
    summary.batch_size = size
    start = time.perf_counter()
    writer = CaseWriter(plan.store, tasks[0].layout, held_check(plan.store))
    queue = _batches(tasks, size)
    limit = _in_flight_limit(client)

    batches: dict = {}

    def submit(batch: tuple[CaseTask, ...]) -> object:
        key = f"hipstudy-{batch[0].case_id}-{len(batch)}-{batch[0].run_id}"
        future = client.submit(run_cases, batch, key=key, pure=False)
        batches[future] = batch
        return future

    def top_up() -> None:
        while len(batches) < limit():
            batch = next(queue, None)
            if batch is None:
                return
            futures.add(submit(batch))

    def flush_if_due() -> None:
        if writer.due():
            writer.flush()

    futures = as_completed()
    top_up()
    bar = tqdm(total=len(tasks), desc=plan.definition.name, unit="case", file=sys.stderr,
               disable=not progress, dynamic_ncols=True, mininterval=0.2)
    patience = float(plan.cluster.get("no_workers_timeout_s") or NO_WORKERS_TIMEOUT_S)
    watch = WorkerWatch(client, patience)
    gave_up = None
    try:
        with bar:
            try:
                for future in _completed(futures, watch, flush_if_due):
                    batch = batches[future]
                    try:
                        results = _fetch(future, watch, flush_if_due)
                    except (NoWorkersLeftError, SchedulerLostError):
                        raise
                    except Exception as exc:  # noqa: BLE001 - a lost task is failed cases
                        if isinstance(exc, CancelledError) or client.status != "running":
                            # The scheduler went away: the batch's fate is what the store
                            # says.
                            raise SchedulerLostError from None
                        results = _lost_batch(batch, exc, writer, futures, submit)
                    del batches[future]
                    for result in results:
                        if "record" in result:
                            writer.add(result.pop("record"))
                        _tally(plan, summary, result)
                    # The counts first, then the bar's advance, which redraws it: the other
                    # way round the bar showed 4/4 beside the previous "ok=3, remaining=1".
                    bar.set_postfix(ok=summary.ok, failed=summary.failed,
                                    remaining=len(tasks) - summary.ok - summary.failed,
                                    refresh=False)
                    bar.update(len(results))
                    flush_if_due()
                    top_up()
            except NoWorkersLeftError:
                gave_up = _give_up(plan, summary, batches, patience, writer, queue)
    finally:
        writer.flush()
        summary.compute_s = time.perf_counter() - start
        summary.driver_write_s = writer.write_s
    return gave_up


def _in_flight_limit(client: Client) -> Callable[[], int]:
    """Batches to keep submitted: :data:`IN_FLIGHT_PER_THREAD` per worker thread, at least
    :data:`MIN_IN_FLIGHT` (the thread count asked of the scheduler at most once a second,
    so workers that join later get work)."""
    last = [-math.inf, MIN_IN_FLIGHT]

    def limit() -> int:
        now = time.monotonic()
        if now - last[0] >= 1.0:
            with contextlib.suppress(Exception):
                last[1] = max(MIN_IN_FLIGHT,
                              IN_FLIGHT_PER_THREAD * sum(client.nthreads().values()))
            last[0] = now
        return last[1]

    return limit


def _lost_batch(batch: tuple[CaseTask, ...], exc: BaseException, writer: CaseWriter,
                futures: as_completed, submit: Callable) -> list[dict]:
    """The results of ``batch``, whose task raised ``exc``: its cases a worker committed
    stay ok; after a :class:`KilledWorker` the others are resubmitted one case a task (one
    of them may be what kills the workers), otherwise they are recorded failed."""
    done = {t.index for t in batch if writer.done(t.index) == ("ok", t.run_id)}
    unfinished = [t for t in batch if t.index not in done]
    results = [kept_result(t) for t in batch if t.index in done]
    if isinstance(exc, KilledWorker) and len(unfinished) > 1:
        for task in unfinished:
            futures.add(submit((task,)))
        return results
    for task in unfinished:
        reason = _lost(task, exc)
        writer.add(failure_record(task, reason))
        results.append({"index": task.index, "case_id": task.case_id, "status": "failed",
                        "error": reason})
    return results


class NoWorkersLeftError(Exception):
    """No worker was left for ``cluster.no_workers_timeout_s`` while cases were unfinished
    (e.g. every batch job ended at its walltime or was cancelled: dask would wait for new
    workers for ever)."""


class SchedulerLostError(Exception):
    """The dask scheduler went away during the run (killed, or its job ended)."""


class WorkerWatch:
    """Whether a run still has a scheduler and workers, asked at most every
    ``min(1 s, patience_s / 4)``.

    :meth:`check` raises :class:`SchedulerLostError` when the client lost its scheduler
    and :class:`NoWorkersLeftError` once no worker has been seen for ``patience_s``.
    """

    def __init__(self, client: Client, patience_s: float) -> None:
        self.client = client
        self.patience_s = patience_s
        self.interval_s = min(1.0, patience_s / 4)
        self._checked = -math.inf
        self._alone_since: float | None = None

    def check(self) -> None:
        """Ask the scheduler (if due); raise if the run cannot go on."""
        now = time.monotonic()
        if now - self._checked < self.interval_s:
            return
        self._checked = now
        if self.client.status != "running":
            raise SchedulerLostError
        try:
            workers = self.client.nthreads()
        except Exception:  # noqa: BLE001 - no answer from the scheduler: it is gone
            raise SchedulerLostError from None
        if workers:
            self._alone_since = None
        elif self._alone_since is None:
            self._alone_since = now
        elif now - self._alone_since >= self.patience_s:
            raise NoWorkersLeftError


def _completed(futures: as_completed, watch: WorkerWatch,
               idle: Callable[[], None] = lambda: None) -> Iterator:
    """The futures of ``futures`` as they finish, while ``watch`` finds the run can go on
    (its exceptions propagate). ``idle`` is called while nothing is ready (the driver
    flushes its gathered cases)."""
    while not futures.is_empty():
        if futures.has_ready():
            yield next(futures)
            continue
        watch.check()
        idle()
        time.sleep(POLL_S)


def _fetch(future: object, watch: WorkerWatch, idle: Callable[[], None]) -> list[dict]:
    """The result of a finished ``future``, waited for in slices of ``watch.interval_s``
    while ``watch`` finds the run can go on (its exceptions propagate).

    A worker that dies after its task finished but before the driver fetched the result
    takes the result with it; dask then recomputes the task, and with no worker left an
    unbounded ``future.result()`` waits for ever (seen after a SLURM ``scancel``).
    """
    while True:
        try:
            return future.result(timeout=watch.interval_s)
        except TimeoutError:
            watch.check()
            idle()


def _store_truth(plan: StudyPlan, summary: RunSummary, pending: list[int]) -> int:
    """Recount ``summary``'s ok/failed cases from the store (what this run committed) and
    return how many pending cases are still unfinished; the store, not the driver's view of
    its futures, is the truth (a worker may commit a case the driver never heard of)."""
    group = zarr.open_group(zarr_store(plan.store), mode="r", zarr_format=3)
    status = np.asarray(group["status"][...], dtype=object).reshape(-1)
    run_ids = np.asarray(group["run_id"][...], dtype=object).reshape(-1)
    errors = np.asarray(group["error"][...], dtype=object).reshape(-1) \
        if "error" in group else np.full(status.shape, "", dtype=object)
    summary.ok = summary.failed = 0
    summary.failures = []
    unfinished = 0
    for i in pending:
        if run_ids[i] != summary.run_id or status[i] not in ("ok", "failed"):
            unfinished += 1
        elif status[i] == "ok":
            summary.ok += 1
        else:
            summary.failed += 1
            summary.failures.append((plan.cases.labels(i), str(errors[i])))
    return unfinished


def _give_up(plan: StudyPlan, summary: RunSummary, batches: dict, patience_s: float,
             writer: CaseWriter, unsubmitted: Iterator[tuple[CaseTask, ...]]) -> str:
    """Record the unfinished cases of ``batches`` and the ``unsubmitted`` ones failed (those
    a worker committed before it went stay ok) and return the one-line message."""
    reason = (f"no workers for {patience_s:g} s (all left or were killed, e.g. the batch job "
              "reached its walltime or was cancelled); giving up")
    lost = 0
    for future, batch in list(batches.items()):
        future.cancel()
        for task in batch:
            if writer.done(task.index) == ("ok", task.run_id):
                _tally(plan, summary, kept_result(task))
                continue
            writer.add(failure_record(task, reason))
            lost += 1
            _tally(plan, summary, {"index": task.index, "case_id": task.case_id,
                                   "status": "failed", "error": reason})
    batches.clear()
    for batch in unsubmitted:
        for task in batch:
            writer.add(failure_record(task, reason))
            lost += 1
            _tally(plan, summary, {"index": task.index, "case_id": task.case_id,
                                   "status": "failed", "error": reason})
    return f"{reason}: {lost} unfinished case{'s' if lost != 1 else ''} recorded failed."


def _tally(plan: StudyPlan, summary: RunSummary, result: dict) -> None:
    summary.results.append(result)
    if result["status"] == "ok":
        summary.ok += 1
        return
    summary.failed += 1
    index = result["index"]
    labels = plan.cases.labels(int(np.ravel_multi_index(index, plan.grid.shape))
                               if index else 0)
    summary.failures.append((labels, result["error"]))


def run_study(plan: StudyPlan, fresh: bool = False, progress: bool = True,
              echo: Callable[[str], None] = print, argv: list[str] | None = None,
              repair: bool = False) -> RunSummary:
    """Run every case of ``plan`` that is not yet ``ok`` in its store.

    Parameters
    ----------
    plan : StudyPlan
        The validated study (see :func:`~hipstudy.study.plan.plan_study`).
    fresh : bool
        Replace an existing store (it must be a hipstudy store) instead of resuming it.
    progress : bool
        Show a progress bar (done, ok/failed/remaining, ETA) on stderr.
    echo : callable
        Where to print the dashboard address and notes.
    argv : list of str, optional
        The command line, for the run record.
    repair : bool
        First check the store (:func:`~hipstudy.study.store.check_store`) and rerun its
        damaged cases too.

    Returns
    -------
    RunSummary

    Raises
    ------
    StoreError
        The path is not a hipstudy store, its grid conflicts with the plan, or another
        run holds its lock. Nothing is written in these cases.
    """
    start = time.perf_counter()
    check_cluster(plan.cluster)
    if store_exists(plan.store) and is_half_created(plan.store):
        echo(f"{plan.store}: its creation was interrupted (no result in it); recreating it.")
        fresh = True
    if store_exists(plan.store) and not (fresh and looks_like_store(plan.store)):
        store_attrs(plan.store)  # a damaged hipstudy store may be replaced with --fresh
    local_numba_cache()
    schema, other_sizes = probe_schema(plan)
    layout = layout_of(plan, schema, other_sizes)
    exists = store_exists(plan.store) if fresh else _check_store(plan, layout)
    run_id = uuid.uuid4().hex[:12]
    summary = RunSummary(plan.store, run_id)
    with store_lock(plan.store) as lock:
        if getattr(lock, "took_over", ""):
            echo(f"{plan.store}: took over the lock of a run that ended without releasing it "
                 f"({lock.took_over}, e.g. kill -9).")
        if exists and not fresh and repair:
            report = check_store(plan.store)
            if report.damaged:
                repair_store(plan.store, report)
                echo(f"{plan.store}: {len(report.damaged)} damaged case"
                     f"{'s' * (len(report.damaged) != 1)} marked for rerun "
                     f"(first: {report.damaged[0][1]}).")
        if exists and not fresh:
            status, _ = read_status(plan.store, damaged_ok=True)
            flat = np.asarray(status, dtype=object).reshape(-1)
            pending = [i for i, s in enumerate(flat) if s != "ok"]
        else:
            pending = list(range(len(plan.cases)))
        summary.skipped = len(plan.cases) - len(pending)
        record = {"run_id": run_id, "started_at": utc_now(), "host": provenance()["host"],
                  "argv": argv or [], "git_commit": git_commit(),
                  "code_version": code_version(), "pending": len(pending),
                  "state": "running"}
        if pending and summary.skipped:
            _note_mixed_code(plan, record["code_version"], summary.skipped, echo)
        if not pending:
            _record_run(plan, {**record, "state": "done", "finished_at": utc_now(), "ok": 0,
                               "failed": 0, "skipped": summary.skipped}, lock.check)
            summary.elapsed_s = time.perf_counter() - start
            return summary
        with dask_client(plan.cluster, len(pending)) as client:
            if exists and fresh:
                remove_store(plan.store)
            if fresh or not exists:
                try:
                    create_store(plan.store, layout, plan.case_ids(),
                                 {"study": plan.to_dict(), "provenance": provenance(),
                                  "runs": []})
                except OSError as exc:
                    if exc.errno != errno.ENOSPC:
                        raise
                    raise DiskFullError(f"disk full creating {plan.store}; nothing was "
                                        "written; free space and rerun the same "
                                        "command.") from None
            summary.n_workers = len(client.nthreads())
            plural = "" if summary.n_workers == 1 else "s"
            echo(f"dask dashboard: {dashboard_link(client)}  ({summary.n_workers} worker{plural})")
            _record_run(plan, record, lock.check)
            state = "interrupted"
            try:
                gave_up = _execute(client, plan, PendingTasks(plan, layout, pending, run_id),
                                   summary, progress)
                state = "done"
                if gave_up:
                    state = "no workers"
                    echo(gave_up)
            except SchedulerLostError:
                state = "scheduler lost"
            except OSError as exc:
                if exc.errno != errno.ENOSPC:
                    raise
                state = "disk full"
            finally:
                # On a full disk, the store's truth and the run record are best effort.
                with contextlib.suppress(OSError) if state == "disk full" else \
                        contextlib.nullcontext():
                    summary.unfinished = _store_truth(plan, summary, pending)
                    _record_run(plan, {**record, "state": state, "finished_at": utc_now(),
                                       "ok": summary.ok, "failed": summary.failed,
                                       "skipped": summary.skipped}, lock.check)
            if state == "disk full":
                raise DiskFullError(f"disk full writing {plan.store}; {summary.ok} cases done "
                                    "are safe; free space and rerun the same command (it "
                                    "resumes).")
            if state == "scheduler lost":
                summary.note = (f"the dask scheduler went away during the run (killed, or its "
                                f"job ended); {summary.ok + summary.failed} cases done are "
                                f"safe in {plan.store}, {summary.unfinished} unfinished; "
                                "rerun the same command to finish them.")
    summary.elapsed_s = time.perf_counter() - start
    return summary

