"""Store benchmark: 10^3 to 10^5-case study stores built through the real write path.

The simulation is skipped: one real case is simulated once, and every case of the grid
gets its values, slightly changed per case (so chunks do not compress away), and its own
config YAML (the swept lines changed, as a study writes them). Each case then goes
through what a run does: the worker's :func:`~hipstudy.study.store.write_series` (its
``series`` chunk, and its record) and the driver's
:class:`~hipstudy.study.store.CaseWriter` (gathered, flushed in batches). Then it times
the readers: ``open_study``, ``cases_frame``, and the CLI's ``hipstudy query --where ...
--format csv``, ``hipstudy status`` and ``hipstudy report`` (its tables and comparison
plots over every case) as subprocesses (interpreter start included), and
reports files and bytes per case and the process's peak resident memory, and how much
it grew while writing every case (the driver's buffer and chunk cache plus the synthetic
worker, one process: flat if the driver's memory does not grow with the grid).

Usage::

    python benchmarks/store.py                                  # 1,000 and 10,000 cases
    python benchmarks/store.py --cases 100000 --duration-s 0.005
    python benchmarks/store.py --cases 1000 --time-series none --json
    python benchmarks/store.py --cases 1000000 --time-series none --duration-s 0.005 \\
        --dir /scratch/bench --keep --timeout-s 1800 --json
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from hipstudy.study import plan_study  # noqa: E402
from hipstudy.study.definition import StudyDefinition  # noqa: E402
from hipstudy.study.plan import probe_schema, series_stride  # noqa: E402
from hipstudy.study.query import cases_frame, open_study  # noqa: E402
from hipstudy.study.store import (  # noqa: E402
    CaseWriter,
    StoreLayout,
    create_store,
    write_series,
)
from hipstudy.study.worker import conform  # noqa: E402

WHERE = "cup_radius_mm >= 20 and status == 'ok'"


def _rss_now_mb() -> float:
    """Resident memory of this process now [MiB] (Linux ``/proc/self/statm``)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def _one_case(duration_s: float, time_series: str) -> tuple:
    """A real case: its plan, its values on a one-case layout, its config text."""
    from omegaconf import OmegaConf

    from hipstudy.pipeline import simulate

    overrides = [f"solver.duration_s={duration_s}"]
    if time_series != "full":
        overrides.append(f"study.time_series={time_series}")
    plan = plan_study(StudyDefinition("bench"), overrides)
    schema, other = probe_schema(plan)
    text = plan.cases[0].config_yaml
    ds = simulate(OmegaConf.create(text))
    return plan, schema, other, ds, text


def build(path: Path, n_cases: int, duration_s: float, time_series: str) -> dict:
    """Lay out an ``n_cases`` store and write every case through the real write path."""
    plan, schema, other, ds, text = _one_case(duration_s, time_series)
    radii = np.round(np.linspace(16.0, 28.0, max(1, n_cases // 100)), 6).tolist()
    rows = math.ceil(n_cases / len(radii))
    dynamic = np.round(np.linspace(0.02, 0.2, rows), 8).tolist()
    from omegaconf import OmegaConf

    rate = float(OmegaConf.create(plan.probe_yaml).solver.sample_rate_hz)
    stride = series_stride(time_series, rate)
    sizes = dict(other)
    if stride:
        sizes["time"] = -(-int(ds.sizes["time"]) // stride)
    else:
        schema = {name: spec for name, spec in schema.items() if "time" not in spec.dims}
    if "peak" in ds.sizes:
        sizes["peak"] = int(ds.sizes["peak"])
    layout = StoreLayout({"cup_radius_mm": radii, "friction_dynamic": dynamic}, {}, sizes,
                         rate / max(stride, 1), schema, series_stride=max(stride, 1))
    shape = layout.grid_shape
    ids = np.asarray([uuid.uuid4().hex[:16] for _ in range(int(np.prod(shape)))],
                     dtype=object).reshape(shape)
    create_store(path, layout, ids, {"study": {"name": "bench"}, "provenance": {},
                                     "runs": []})
    base = conform(ds, layout)
    lines = text.split("\n")
    at_radius = next(i for i, line in enumerate(lines) if line.strip().startswith("cup_radius_mm:"))
    at_dynamic = next(i for i, line in enumerate(lines) if line.strip().startswith("dynamic:"))
    writer = CaseWriter(path, layout)
    worker_s = 0.0
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    current_before = _rss_now_mb()
    samples = []
    every = max(1, int(np.prod(shape)) // 10)
    start = time.perf_counter()
    for flat, index in enumerate(np.ndindex(*shape)):
        if flat % every == 0 and flat:
            samples.append((flat, round(_rss_now_mb() - current_before, 1)))
        scale = 1.0 + 1e-6 * flat
        values = {name: (v * scale if v.dtype.kind == "f" else v) for name, v in base.items()}
        case_lines = list(lines)
        case_lines[at_radius] = lines[at_radius].split(":")[0] + f": {radii[index[0]]}"
        case_lines[at_dynamic] = lines[at_dynamic].split(":")[0] + f": {dynamic[index[1]]}"
        values.update({"config_yaml": np.asarray("\n".join(case_lines), dtype=object),
                       "overrides": np.asarray("[]", dtype=object),
                       "host": np.asarray("bench", dtype=object),
                       "run_id": np.asarray("bench", dtype=object),
                       "started_at": np.asarray("2026-01-01T00:00:00+00:00", dtype=object),
                       "finished_at": np.asarray("2026-01-01T00:00:01+00:00", dtype=object),
                       "case_wall_time": np.asarray(0.05)})
        values["status"] = np.asarray("ok", dtype=object)
        t0 = time.perf_counter()
        record = write_series(path, layout, index, values)
        worker_s += time.perf_counter() - t0
        writer.add(record)
        if writer.due():
            writer.flush()
    writer.flush()
    build_s = time.perf_counter() - start
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    n = int(np.prod(shape))
    return {"cases": n, "build_s": build_s, "worker_write_ms_per_case": 1e3 * worker_s / n,
            "driver_write_ms_per_case": 1e3 * writer.write_s / n,
            "peak_rss_mb": rss / 2**10, "rss_growth_mb": (rss - rss_before) / 2**10,
            "rss_now_growth_mb": _rss_now_mb() - current_before, "rss_samples": samples,
            "series_samples": sizes.get("time", 0)}


def _cli(args: list[str], timeout_s: float | None = None) -> float:
    """Wall time of ``hipstudy ARGS`` [s] (interpreter start included); NaN if it ran past
    ``timeout_s`` (then killed)."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    start = time.perf_counter()
    try:
        done = subprocess.run([sys.executable, "-m", "hipstudy", *args], env=env,
                              capture_output=True, text=True, check=False, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return math.nan
    if done.returncode:
        raise RuntimeError(done.stderr)
    return time.perf_counter() - start


def measure(path: Path, built: dict, timeout_s: float | None = None) -> dict:
    """Time the readers of the store at ``path`` and count its files and bytes (each CLI
    reader stopped after ``timeout_s``: NaN), with the 1-min load average after each."""
    load = {"build": os.getloadavg()[0]}
    start = time.perf_counter()
    ds = open_study(path)
    open_s = time.perf_counter() - start
    start = time.perf_counter()
    frame = cases_frame(ds)
    frame_s = time.perf_counter() - start
    load["open_and_frame"] = os.getloadavg()[0]
    rows = len(frame)
    del ds, frame
    files = [p for p in path.rglob("*") if p.is_file()]
    n = built["cases"]
    out = {**built, "open_study_s": open_s, "cases_frame_s": frame_s,
           "files_per_case": len(files) / n,
           "kb_per_case": sum(p.stat().st_size for p in files) / n / 1e3, "rows": rows}
    readers = {"query_cli_s": ["query", str(path), "--where", WHERE, "--format", "csv"],
               "status_cli_s": ["status", str(path)],
               "report_cli_s": ["report", str(path), "--out", str(path.parent / "report")]}
    for name, args in readers.items():
        out[name] = _cli(args, timeout_s)
        load[name] = os.getloadavg()[0]
        print(json.dumps({name: out[name], "load": load[name]}), file=sys.stderr, flush=True)
    return {**out, "load_1min": load, "timeout_s": timeout_s}


COLUMNS = [("cases", "{:d}"), ("series_samples", "{:d}"), ("build_s", "{:.1f}"),
           ("worker_write_ms_per_case", "{:.2f}"), ("driver_write_ms_per_case", "{:.3f}"),
           ("peak_rss_mb", "{:.0f}"), ("rss_growth_mb", "{:.0f}"), ("open_study_s", "{:.2f}"),
           ("cases_frame_s", "{:.2f}"), ("query_cli_s", "{:.2f}"), ("status_cli_s", "{:.2f}"),
           ("report_cli_s", "{:.1f}"),
           ("files_per_case", "{:.3f}"), ("kb_per_case", "{:.1f}")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[1000, 10000])
    parser.add_argument("--duration-s", type=float, default=0.05,
                        help="simulated time per case (sets the series length)")
    parser.add_argument("--time-series", default="full",
                        help="study.time_series: full, none or a rate [Hz]")
    parser.add_argument("--dir", default=None, help="where to build (default: a temp dir)")
    parser.add_argument("--keep", action="store_true",
                        help="keep the stores (in --dir, which must then be given)")
    parser.add_argument("--timeout-s", type=float, default=None,
                        help="stop each CLI reader after this long [s] (reported as nan)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.keep and not args.dir:
        raise SystemExit("--keep: give --dir DIR, where the stores are kept")
    results = []
    with tempfile.TemporaryDirectory(dir=args.dir) as tmp:
        for n in args.cases:
            path = (Path(args.dir) if args.keep else Path(tmp)) / f"bench{n}.zarr"
            if args.keep and path.exists():
                raise SystemExit(f"{path} exists: remove it or build elsewhere")
            built = build(path, n, args.duration_s, args.time_series)
            print(json.dumps(built), file=sys.stderr, flush=True)  # before the readers
            results.append(measure(path, built, args.timeout_s))
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print(" | ".join(name for name, _ in COLUMNS))
    for row in results:
        print(" | ".join(fmt.format(row[name]) for name, fmt in COLUMNS))


if __name__ == "__main__":
    main()
