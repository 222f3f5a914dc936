"""Campaign benchmark: one grid on 1 and on 2 dask workers, embedded and external, in one run.

Prints throughput [cases/s], parallel efficiency from 1 to 2 workers (target >= 90 %)
and the per-case overhead beyond the integration (analysis, store write, dask; target
<= 10 % for the store write and analysis), as a table or ``--json``, for two clusters:
the embedded ``LocalCluster`` (``cluster=local``) and a real ``dask scheduler`` with
``dask worker`` processes this script starts on 127.0.0.1 (``cluster=address``). It also
measures dask's own cost per task (no-op tasks through the external scheduler).

Usage::

    python benchmarks/campaign.py                       # 8 cases x 0.5 s of gait
    python benchmarks/campaign.py --cases 6 --duration-s 1.0 --json
    python benchmarks/campaign.py --clusters local      # the embedded cluster only
    python benchmarks/campaign.py --no-analysis         # the solver and the store only
    python benchmarks/campaign.py --scale 1000 --duration-s 0.05   # one big grid

Timing: ``compute`` runs from the first task submitted to the last committed, after the
cluster start and the numba warm-up (fixed costs reported apart as ``startup``).
Efficiency = T(1 worker) / (2 T(2 workers)) on ``compute``.

``--scale N`` runs one N-case grid (cup radius x clearance) on the embedded cluster with
all cores and reports the end-to-end wall time (planning included), the driver's peak
resident memory (this process: planning, scheduler, collection), the store size and the
tasks' batch size.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks import store as store_bench  # noqa: E402  (its readers' timings)
from hipstudy.study import plan_study, run_study  # noqa: E402
from hipstudy.study.definition import StudyDefinition  # noqa: E402

EFFICIENCY_TARGET = 0.90
OVERHEAD_TARGET = 0.10


REPO = Path(__file__).resolve().parents[1]
NOOP_TASKS = 500


def _grid(n_cases: int) -> list[str]:
    radii = np.linspace(25.0, 16.0, n_cases)
    return ["implant.cup_radius_mm=" + ",".join(f"{r:.4g}" for r in radii)]


def _scale_grid(n_cases: int) -> list[str]:
    """About ``n_cases`` cases: cup radius x radial clearance, near-square."""
    n_radii = math.ceil(math.sqrt(n_cases * 1.6))
    n_clearances = math.ceil(n_cases / n_radii)
    radii = np.linspace(25.0, 14.0, n_radii)
    clearances = np.linspace(0.05, 0.10, n_clearances)
    return ["implant.cup_radius_mm=" + ",".join(f"{r:.4g}" for r in radii),
            "implant.clearance_mm=" + ",".join(f"{c:.4g}" for c in clearances)]


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def external_cluster(n_workers: int, folder: Path) -> Iterator[str]:
    """``dask scheduler`` + ``n_workers`` ``dask worker --nthreads 1`` on 127.0.0.1.

    Yields the scheduler address; every process (group) is killed on exit.
    """
    from distributed import Client

    address = f"tcp://127.0.0.1:{_free_port()}"
    env = dict(os.environ, PYTHONPATH=str(REPO),
               DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION="1.0")
    common = {"env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL,
              "start_new_session": True, "cwd": folder}
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host",
                               "127.0.0.1", "--port", address.rsplit(":", 1)[1],
                               "--no-dashboard"], **common)]
    try:
        procs += [subprocess.Popen([sys.executable, "-m", "dask", "worker", address,
                                    "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard",
                                    "--preload", "hipstudy.study.preload",
                                    "--local-directory", str(folder / f"w{i}")], **common)
                  for i in range(n_workers)]
        deadline = time.monotonic() + 60
        while True:
            try:
                with Client(address, timeout=5) as client:
                    client.wait_for_workers(n_workers, timeout=deadline - time.monotonic())
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        yield address
    finally:
        for proc in reversed(procs):
            with suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)


def task_overhead_s(address: str, n_tasks: int = NOOP_TASKS) -> float:
    """dask's wall time per no-op task on the scheduler at ``address`` [s] (submit to
    result, tasks in flight together, as a study submits them)."""
    from distributed import Client, wait

    with Client(address, timeout=10) as client:
        wait(client.map(int, range(50), pure=False))
        start = time.perf_counter()
        wait(client.map(int, range(n_tasks), pure=False))
        return (time.perf_counter() - start) / n_tasks


def _store_size_mb(path: Path) -> float:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file()) / 1e6


def measure(n_workers: int, n_cases: int, duration_s: float, analyse: bool,
            folder: Path, address: str | None = None) -> dict:
    """Run the grid on ``n_workers`` into a fresh store; timings and per-case means.

    ``address``: an external scheduler with exactly ``n_workers`` workers; default the
    embedded cluster.
    """
    kind = "external" if address else "local"
    store = folder / f"campaign_{kind}_{n_workers}w.zarr"
    cluster = (["cluster=address", f"cluster.address={address}"] if address
               else [f"cluster.n_workers={n_workers}"])
    plan = plan_study(StudyDefinition("campaign"),
                      [*_grid(n_cases), f"solver.duration_s={duration_s}", *cluster,
                       f"study.store={store}"],
                      multirun=True, analyse=analyse)
    summary = run_study(plan, fresh=True, progress=False, echo=lambda _: None)
    if summary.failed:
        raise RuntimeError(f"{summary.failed} cases failed: {summary.failures}")
    res = summary.results
    integration = np.array([r["integration_time"] for r in res])
    case = np.array([r["case_time"] for r in res])
    write = np.array([r["write_time"] for r in res])
    busy = summary.compute_s * summary.n_workers / n_cases
    return {
        "cluster": kind, "workers": summary.n_workers, "cases": n_cases,
        "compute_s": summary.compute_s, "batch_size": summary.batch_size,
        "startup_s": summary.elapsed_s - summary.compute_s,
        "throughput_cases_per_s": n_cases / summary.compute_s,
        "integration_s_per_case": float(integration.mean()),
        "analysis_s_per_case": float((case - integration).mean()),
        "write_s_per_case": float(write.mean()),
        "dask_s_per_case": float(busy - (case + write).mean()),
        "write_overhead": float(write.sum() / integration.sum()),
        "analysis_overhead": float((case - integration).sum() / integration.sum()),
        "store_mb_per_case": _store_size_mb(store) / n_cases,
    }


def scale(n_cases: int, duration_s: float, analyse: bool, folder: Path) -> dict:
    """One ``n_cases`` grid end to end on the embedded cluster (all cores)."""
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    store = folder / "scale.zarr"
    start = time.perf_counter()
    grid = _scale_grid(n_cases)
    n_grid = math.prod(len(axis.split(",")) for axis in grid)
    plan = plan_study(StudyDefinition("scale"),
                      [*grid, f"solver.duration_s={duration_s}", f"study.store={store}",
                       f"study.max_cases={n_grid}"], multirun=True, analyse=analyse)
    planned = time.perf_counter() - start
    summary = run_study(plan, fresh=True, progress=False, echo=lambda _: None)
    wall = time.perf_counter() - start
    if summary.failed:
        raise RuntimeError(f"{summary.failed} cases failed: {summary.failures[:3]}")
    write = np.array([r["write_time"] for r in summary.results])
    case = np.array([r["case_time"] for r in summary.results])
    return {"cases": len(plan.cases), "workers": summary.n_workers,
            "batch_size": summary.batch_size, "duration_s": duration_s, "wall_s": wall,
            "planning_s": planned, "compute_s": summary.compute_s,
            "cases_per_s": len(plan.cases) / summary.compute_s,
            "case_s_mean": float(np.nanmean(case)), "write_s_mean": float(np.nanmean(write)),
            "driver_peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "driver_rss_after_imports_mb": rss_before,
            "store_mb": _store_size_mb(store), "store_files": sum(1 for _ in store.rglob("*")),
            "readers": store_bench.measure(store, {"cases": len(plan.cases)})}


def _print_scale(r: dict) -> None:
    print(f"scale: {r['cases']} cases x {r['duration_s']:g} s simulated on {r['workers']} "
          f"workers, {r['batch_size']} case(s) per task")
    print(f"  wall {r['wall_s']:.1f} s end to end (planning {r['planning_s']:.1f} s, compute "
          f"{r['compute_s']:.1f} s, {r['cases_per_s']:.1f} cases/s)")
    print(f"  per case: simulate+analyse {r['case_s_mean'] * 1e3:.0f} ms, store write "
          f"{r['write_s_mean'] * 1e3:.0f} ms")
    print(f"  driver peak RSS {r['driver_peak_rss_mb']:.0f} MB "
          f"({r['driver_rss_after_imports_mb']:.0f} MB after imports)")
    print(f"  store {r['store_mb']:.1f} MB in {r['store_files']} files")
    q = r["readers"]
    print(f"  readers (benchmarks/store.py's): open_study {q['open_study_s']:.2f} s, "
          f"cases_frame {q['cases_frame_s']:.2f} s, `hipstudy query --where ... --format csv`"
          f" {q['query_cli_s']:.2f} s, `hipstudy status` {q['status_cli_s']:.2f} s; "
          f"{q['files_per_case']:.3f} files and {q['kb_per_case']:.1f} kB per case")


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print its table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=8)
    parser.add_argument("--duration-s", type=float, default=0.5,
                        help="simulated time per case [s]")
    parser.add_argument("--clusters", default="local,external",
                        help="comma-separated: local (embedded), external (dask scheduler)")
    parser.add_argument("--scale", type=int, default=0, metavar="N",
                        help="instead: one N-case grid end to end (time, memory, store)")
    parser.add_argument("--no-analysis", action="store_true")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    analyse = not args.no_analysis
    if args.scale:
        with tempfile.TemporaryDirectory() as tmp:
            result = scale(args.scale, args.duration_s, analyse, Path(tmp))
        print(json.dumps(result, indent=2)) if args.json else _print_scale(result)
        return 0
    clusters = [c.strip() for c in args.clusters.split(",") if c.strip()]
    rows, efficiency, overhead = [], {}, None
    with tempfile.TemporaryDirectory() as tmp:
        for kind in clusters:
            pair = []
            for n in (1, 2):
                if kind == "external":
                    with external_cluster(n, Path(tmp)) as address:
                        if n == 1:
                            overhead = task_overhead_s(address)
                        pair.append(measure(n, args.cases, args.duration_s, analyse,
                                            Path(tmp), address))
                else:
                    pair.append(measure(n, args.cases, args.duration_s, analyse, Path(tmp)))
            efficiency[kind] = pair[0]["compute_s"] / (2 * pair[1]["compute_s"])
            rows += pair
    one = rows[0]
    result = {"runs": rows, "parallel_efficiency": efficiency,
              "dask_task_overhead_s": overhead,
              "load_average_1min": os.getloadavg()[0], "cpu_count": os.cpu_count(),
              "efficiency_target": EFFICIENCY_TARGET, "overhead_target": OVERHEAD_TARGET,
              "duration_s": args.duration_s, "analyse": analyse}
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"campaign: {args.cases} cases x {args.duration_s:g} s simulated, analysis "
          f"{'on' if result['analyse'] else 'off'}")
    print(f"{'cluster':>8} {'workers':>7} {'compute s':>10} {'startup s':>10} {'cases/s':>8} "
          f"{'integr. s':>10} {'analysis s':>11} {'write s':>8} {'dask s':>7} {'MB/case':>8}")
    for r in rows:
        print(f"{r['cluster']:>8} {r['workers']:>7} {r['compute_s']:>10.2f} "
              f"{r['startup_s']:>10.2f} "
              f"{r['throughput_cases_per_s']:>8.2f} {r['integration_s_per_case']:>10.3f} "
              f"{r['analysis_s_per_case']:>11.3f} {r['write_s_per_case']:>8.3f} "
              f"{r['dask_s_per_case']:>7.3f} {r['store_mb_per_case']:>8.2f}")
    print(f"host load average {result['load_average_1min']:.2f} on {os.cpu_count()} cores "
          "(other processes skew the 2-worker figures)")
    for kind, value in efficiency.items():
        print(f"parallel efficiency 1 -> 2 workers, {kind}: {value:.1%} (target >= "
              f"{EFFICIENCY_TARGET:.0%})")
    if overhead is not None:
        print(f"dask cost per task (no-op tasks, external scheduler, 1 worker): "
              f"{overhead * 1e3:.2f} ms")
    print(f"store write / integration: {one['write_overhead']:.1%}; analysis / integration: "
          f"{one['analysis_overhead']:.1%} (target <= {OVERHEAD_TARGET:.0%})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
