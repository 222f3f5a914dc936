"""Run a planned study on dask: check or create the store, lock it, run what is missing.

Resume: a case whose ``status`` is ``ok`` is skipped (its id is the planned id, checked
with the grid); failed and missing cases run again. Every case is a dask task that
simulates, writes and commits its own region (see :mod:`hipstudy.study.store`); the
driver only collects small summaries as tasks complete. dask does the scheduling,
retries after worker loss (``distributed.scheduler.allowed-failures``) and load balance.
"""

from __future__ import annotations

import logging
import os
import sys
import time
import uuid
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from distributed import Client, LocalCluster, as_completed
from tqdm import tqdm

from hipstudy.errors import ConfigError, StoreError
from hipstudy.study.lock import StoreLock
from hipstudy.study.plan import StudyPlan, layout_of, probe_schema
from hipstudy.study.provenance import git_commit, provenance, utc_now
from hipstudy.study.store import (
    StoreLayout,
    create_store,
    read_status,
    remove_store,
    store_attrs,
    update_attrs,
)
from hipstudy.study.worker import CaseTask, WarmUp, record_failure, run_case

CONNECT_TIMEOUT_S = 30.0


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
    results : list of dict
        Per-case task summaries with timings (see :func:`~hipstudy.study.worker.run_case`).
    n_workers : int
        dask workers used (0 when nothing needed to run).
    elapsed_s : float
        Wall time of the run [s].
    compute_s : float
        Wall time from the first task submitted to the last one done, after the
        cluster start and numba warm-up [s].
    """

    store: Path
    run_id: str
    ok: int = 0
    failed: int = 0
    skipped: int = 0
    failures: list = field(default_factory=list)
    results: list = field(default_factory=list)
    n_workers: int = 0
    elapsed_s: float = 0.0
    compute_s: float = 0.0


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
    if old["sizes"] != new["sizes"] or old["sample_rate_hz"] != new["sample_rate_hz"]:
        return (f"its per-case extents are {old['sizes']} at {old['sample_rate_hz']:g} Hz, "
                f"this run's {new['sizes']} at {new['sample_rate_hz']:g} Hz")
    if old["variables"] != new["variables"]:
        changed = sorted(set(old["variables"]) ^ set(new["variables"])) or sorted(
            k for k in new["variables"] if old["variables"][k] != new["variables"][k])
        return (f"it was written with another result schema (variables differ: "
                f"{', '.join(changed[:5])})")
    planned = plan.case_ids()
    differs = np.argwhere(np.asarray(stored_ids != planned).reshape(planned.shape))
    if differs.size:
        where = plan.cases[int(np.ravel_multi_index(tuple(differs[0]), planned.shape))] \
            if planned.ndim else plan.cases[0]
        return (f"the case at {where.grid_case.labels or 'its single point'} has another "
                "config (the fixed overrides changed)")
    return None


def _check_store(plan: StudyPlan, layout: StoreLayout) -> bool:
    """True if the store exists and matches the plan; StoreError if it conflicts."""
    if not plan.store.exists():
        return False
    attrs = store_attrs(plan.store)
    _, stored_ids = read_status(plan.store)
    conflict = _describe_conflict(attrs, layout, plan, stored_ids)
    if conflict:
        raise StoreError(f"{plan.store}: this store belongs to another grid: {conflict}; "
                         "rerun with --fresh to replace it, or set study.store=PATH.")
    return True


@contextmanager
def dask_client(cluster: dict, n_tasks: int | None = None) -> Iterator[Client]:
    """A dask client: a local cluster made and closed here, or an existing scheduler.

    Parameters
    ----------
    cluster : dict
        The ``cluster`` config: ``name`` ``local`` (``n_workers``: default all cores,
        processes with one thread each, ``dashboard_address``) or ``address``
        (``address``: ``tcp://HOST:PORT`` of a running ``dask scheduler``).
    n_tasks : int, optional
        Cases to run: a local cluster starts no more workers than that.

    Raises
    ------
    ConfigError
        ``cluster.address`` does not answer, or ``cluster.n_workers`` is not positive.
    """
    if cluster.get("name") == "address":
        address = cluster.get("address")
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise ConfigError(f"cluster.address={address}: no dask scheduler answered "
                              f"({exc}); start one with `dask scheduler` and workers with "
                              "`dask worker ADDRESS`.") from None
        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S)
            yield client
        finally:
            client.close()
        return
    n_workers = cluster.get("n_workers") or os.cpu_count() or 1
    if int(n_workers) < 1:
        raise ConfigError(f"cluster.n_workers={n_workers}: must be >= 1 (or null: all cores).")
    n_workers = min(int(n_workers), n_tasks or int(n_workers))
    with warnings.catch_warnings():
        # distributed moves the dashboard to a free port and says so; we print the link.
        warnings.filterwarnings("ignore", message=r"Port \d+ is already in use",
                                category=UserWarning)
        local = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                             dashboard_address=cluster.get("dashboard_address", ":8787"),
                             silence_logs=logging.ERROR)
    with local, Client(local) as client:
        yield client


def _dashboard(client: Client) -> str:
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return f"{client.dashboard_link} (install bokeh for the live dashboard pages)"
    return client.dashboard_link


def _record_run(plan: StudyPlan, record: dict) -> None:
    runs = list(store_attrs(plan.store).get("runs", []))
    runs = [r for r in runs if r.get("run_id") != record["run_id"]] + [record]
    update_attrs(plan.store, {"runs": runs})


def _tasks(plan: StudyPlan, layout: StoreLayout, pending: list[int], run_id: str) -> list:
    return [CaseTask(str(plan.store), layout, plan.cases[i].grid_case.index,
                     plan.cases[i].config_yaml, plan.cases[i].grid_case.overrides,
                     plan.cases[i].case_id, run_id, plan.analyse) for i in pending]


def _execute(client: Client, plan: StudyPlan, tasks: list[CaseTask], summary: RunSummary,
             progress: bool) -> None:
    client.register_plugin(WarmUp(plan.probe_yaml, plan.analyse))
    start = time.perf_counter()
    futures = {client.submit(run_case, task, key=f"hipstudy-{task.case_id}-{task.run_id}",
                             pure=False): task for task in tasks}
    bar = tqdm(total=len(tasks), desc=plan.definition.name, unit="case", file=sys.stderr,
               disable=not progress, dynamic_ncols=True, mininterval=0.2)
    with bar:
        for future in as_completed(futures):
            task = futures[future]
            try:
                result = future.result()
            except Exception as exc:  # noqa: BLE001 - a lost task is one failed case
                reason = f"{type(exc).__name__}: {exc}"
                record_failure(task, reason)
                result = {"index": task.index, "case_id": task.case_id, "status": "failed",
                          "error": reason}
            summary.results.append(result)
            if result["status"] == "ok":
                summary.ok += 1
            else:
                summary.failed += 1
                labels = plan.cases[int(np.ravel_multi_index(task.index, plan.grid.shape))
                                    if task.index else 0].grid_case.labels
                summary.failures.append((labels, result["error"]))
            bar.set_postfix(ok=summary.ok, failed=summary.failed,
                            remaining=len(tasks) - summary.ok - summary.failed, refresh=False)
            bar.update(1)
    summary.compute_s = time.perf_counter() - start


def run_study(plan: StudyPlan, fresh: bool = False, progress: bool = True,
              echo: Callable[[str], None] = print, argv: list[str] | None = None) -> RunSummary:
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
    if plan.store.exists():
        store_attrs(plan.store)
    schema, other_sizes = probe_schema(plan)
    layout = layout_of(plan, schema, other_sizes)
    exists = _check_store(plan, layout)
    run_id = uuid.uuid4().hex[:12]
    summary = RunSummary(plan.store, run_id)
    with StoreLock(plan.store):
        if exists and not fresh:
            status, _ = read_status(plan.store)
            flat = np.asarray(status, dtype=object).reshape(-1)
            pending = [i for i, s in enumerate(flat) if s != "ok"]
        else:
            pending = list(range(len(plan.cases)))
        summary.skipped = len(plan.cases) - len(pending)
        record = {"run_id": run_id, "started_at": utc_now(), "host": provenance()["host"],
                  "argv": argv or [], "git_commit": git_commit(), "pending": len(pending),
                  "state": "running"}
        if not pending:
            _record_run(plan, {**record, "state": "done", "finished_at": utc_now(), "ok": 0,
                               "failed": 0, "skipped": summary.skipped})
            summary.elapsed_s = time.perf_counter() - start
            return summary
        with dask_client(plan.cluster, len(pending)) as client:
            if exists and fresh:
                remove_store(plan.store)
            if fresh or not exists:
                create_store(plan.store, layout, plan.case_ids(),
                             {"study": plan.to_dict(), "provenance": provenance(), "runs": []})
            summary.n_workers = len(client.nthreads())
            echo(f"dask dashboard: {_dashboard(client)}  ({summary.n_workers} workers)")
            _record_run(plan, record)
            state = "interrupted"
            try:
                _execute(client, plan, _tasks(plan, layout, pending, run_id), summary,
                         progress)
                state = "done"
            finally:
                _record_run(plan, {**record, "state": state, "finished_at": utc_now(),
                                   "ok": summary.ok, "failed": summary.failed,
                                   "skipped": summary.skipped})
    summary.elapsed_s = time.perf_counter() - start
    return summary

