"""What runs on a dask worker: the numba warm-up and batches of cases, simulated and written.

A worker writes each case's time series into its own ``series`` chunk and returns the
case's other values to the driver, which commits them (see :mod:`hipstudy.study.store`).

Tasks and the plugin carry only plain data (config YAML, the store layout); the numba
kernels are imported and compiled (or loaded from numba's on-disk cache) inside each
worker process, never pickled.
"""

from __future__ import annotations

import json
import math
import socket
import time
from dataclasses import dataclass

import numpy as np
import xarray as xr
from distributed.diagnostics.plugin import WorkerPlugin

from hipstudy.config.resolved import config_section
from hipstudy.study.objectstore import location
from hipstudy.study.preload import timed_probe, warm
from hipstudy.study.provenance import utc_now
from hipstudy.study.store import (
    BOOKKEEPING,
    CASE_WALL_TIME,
    COMMIT_VARIABLE,
    StoreLayout,
    VariableSpec,
    case_record,
    write_series,
)


class WarmUp(WorkerPlugin):
    """Compile (or load from cache) the numba kernels on each worker before its first case.

    Parameters
    ----------
    probe_yaml : str
        Resolved config of a tiny case (a few ms of simulated time).
    analyse : bool
        Also warm the analysis path.
    """

    name = "hipstudy-warm-up"

    def __init__(self, probe_yaml: str, analyse: bool):
        self.probe_yaml = probe_yaml
        self.analyse = analyse
        self.probe_s = math.nan

    def setup(self, worker: object) -> None:
        """Simulate the probe case in this worker process (numba cache on local disk), then
        time it once warm (:attr:`probe_s` [s], read by :func:`probe_seconds`)."""
        warm(self.probe_yaml, self.analyse)
        self.probe_s = timed_probe(self.probe_yaml, self.analyse)


def probe_seconds(dask_worker: object) -> float:
    """The warm probe time [s] this worker's :class:`WarmUp` measured (NaN without one); run
    on every worker with ``client.run``."""
    return float(getattr(dask_worker.plugins.get(WarmUp.name), "probe_s", math.nan))


@dataclass(frozen=True)
class CaseTask:
    """One case to run and commit: plain data, cheap to send to a worker."""

    store: str
    layout: StoreLayout
    index: tuple[int, ...]
    config_yaml: str
    overrides: tuple[str, ...]
    case_id: str
    run_id: str
    analyse: bool


def _padded(values: np.ndarray, spec: VariableSpec, layout: StoreLayout,
            time_offset: int = 0) -> np.ndarray:
    """``values`` on the store's extents: ``time`` from row ``time_offset``, NaN elsewhere."""
    shape = tuple(layout.sizes[d] for d in spec.dims)
    starts = [time_offset if dim == "time" else 0 for dim in spec.dims]
    if values.shape == shape and not any(starts):
        return values
    for dim, have, want, start in zip(spec.dims, values.shape, shape, starts, strict=True):
        if start < 0 or start + have > want or dim not in ("time", "peak"):
            raise ValueError(f"{dim} has {have} entries from {start}, the store holds {want}")
    out = np.full(shape, "" if spec.kind == "str" else np.nan,
                  dtype=object if spec.kind == "str" else np.float64)
    out[tuple(slice(a, a + n) for a, n in zip(starts, values.shape, strict=True))] = values
    return out


def _missing(spec: VariableSpec, layout: StoreLayout) -> np.ndarray:
    shape = tuple(layout.sizes[d] for d in spec.dims)
    return np.full(shape, "" if spec.kind == "str" else np.nan,
                   dtype=object if spec.kind == "str" else np.float64)


def conform(ds: xr.Dataset, layout: StoreLayout) -> dict[str, np.ndarray]:
    """A per-case Dataset as arrays on the store's extents (NaN-padded, missing → fill).

    Raises
    ------
    ValueError
        A variable's dims differ from the store's, or it is longer than the store holds.
    """
    out = {}
    time_offset = 0
    kept = slice(None)
    if "time" in ds.coords and ds.sizes["time"]:
        # Output row of the case's first sample; with decimation, keep the output rows on
        # the stored grid (multiples of the stride).
        stride = layout.series_stride
        first_row = int(round(float(ds["time"].values[0]) * layout.sample_rate_hz * stride))
        skip = -first_row % stride
        kept = slice(skip, None, stride)
        time_offset = (first_row + skip) // stride - layout.time_start_row
    for name, spec in layout.schema.items():
        if (name in BOOKKEEPING and name != COMMIT_VARIABLE) or name == CASE_WALL_TIME:
            continue
        if name in ds.data_vars:
            var = ds.variables[name]  # the Variable: no DataArray built per name
            if tuple(var.dims) != spec.dims:
                raise ValueError(f"{name} has dims {var.dims}, the store holds {spec.dims}")
            values = np.asarray(var.values)
            if "time" in spec.dims:
                values = values[kept]
            out[name] = _padded(values, spec, layout, time_offset)
        elif name in ds.attrs:
            out[name] = np.asarray(ds.attrs[name])
        else:
            out[name] = _missing(spec, layout)
    return out


def _failed(layout: StoreLayout, reason: str) -> dict[str, np.ndarray]:
    out = {name: _missing(spec, layout) for name, spec in layout.schema.items()
           if name not in BOOKKEEPING and name != CASE_WALL_TIME}
    out[COMMIT_VARIABLE] = np.asarray("failed", dtype=object)
    if "error" in layout.schema:
        out["error"] = np.asarray(reason, dtype=object)
    return out


def failure_record(task: CaseTask, reason: str) -> dict:
    """The record that commits ``task``'s case as failed with ``reason`` (the task itself
    could not), for the driver's :class:`~hipstudy.study.store.CaseWriter`."""
    values = _failed(task.layout, reason)
    values.update(_bookkeeping(task, utc_now(), utc_now(), np.nan))
    return case_record(task.layout, task.index, values)


def _bookkeeping(task: CaseTask, started: str, finished: str, wall: float) -> dict:
    return {"config_yaml": np.asarray(task.config_yaml, dtype=object),
            "overrides": np.asarray(json.dumps(list(task.overrides)), dtype=object),
            "host": np.asarray(socket.gethostname(), dtype=object),
            "run_id": np.asarray(task.run_id, dtype=object),
            "started_at": np.asarray(started, dtype=object),
            "finished_at": np.asarray(finished, dtype=object),
            CASE_WALL_TIME: np.asarray(wall)}


def run_case(task: CaseTask) -> dict:
    """Simulate one case, write its time series into its ``series`` chunk, and return the
    rest for the driver to commit.

    A case that raises is recorded as ``failed`` with the exception as its error, so it
    never stops the study.

    Returns
    -------
    dict
        ``index``, ``case_id``, ``status``, ``error``, timings [s]: ``case_time``
        (simulate + analysis), ``integration_time`` (the solver alone) and ``write_time``
        (the series chunk), and ``record``: the case's values for
        :class:`~hipstudy.study.store.CaseWriter`.
    """
    from hipstudy.pipeline import simulate

    started = utc_now()
    start = time.perf_counter()
    try:
        # The task's YAML is the case's resolved config (plan.config_yaml dumps it as
        # simulate would): it is the Dataset's config_yaml attr as it is.
        ds = simulate(config_section(task.config_yaml), analyse=task.analyse,
                      config_yaml=task.config_yaml)
        values = conform(ds, task.layout)
        integration = float(ds["wall_time"]) if "wall_time" in ds else np.nan
    except Exception as exc:  # noqa: BLE001 - any failure of one case is data, not a crash
        values = _failed(task.layout, f"{type(exc).__name__}: {exc}")
        integration = np.nan
    case_time = time.perf_counter() - start
    values.update(_bookkeeping(task, started, utc_now(), case_time))
    write_start = time.perf_counter()
    record = write_series(location(task.store), task.layout, task.index, values)
    return {"index": task.index, "case_id": task.case_id,
            "status": str(values[COMMIT_VARIABLE]),
            "error": str(values["error"]) if "error" in values else "",
            "case_time": case_time, "integration_time": integration,
            "write_time": time.perf_counter() - write_start, "record": record}


def kept_result(task: CaseTask) -> dict:
    """The summary of a case this run had already committed (``reused``, NaN timings)."""
    return {"index": task.index, "case_id": task.case_id, "status": "ok", "error": "",
            "case_time": np.nan, "integration_time": np.nan, "write_time": np.nan,
            "reused": True}


def run_cases(tasks: tuple[CaseTask, ...]) -> list[dict]:
    """Run a batch of cases in one dask task, each simulated and written on its own.

    After a worker loss, dask reruns the whole task: its cases are recomputed (their
    records died with the worker; a rewritten ``series`` chunk holds the same values).

    Returns
    -------
    list of dict
        One :func:`run_case` summary per case.
    """
    return [run_case(task) for task in tasks]
