"""Campaign benchmark: one grid on 1 and on 2 dask workers, in one run.

Prints throughput [cases/s], parallel efficiency from 1 to 2 workers (target >= 90 %)
and the per-case overhead beyond the integration (analysis, store write, dask; target
<= 10 % for the store write and analysis), as a table or ``--json``.

Usage::

    python benchmarks/campaign.py                       # 8 cases x 0.5 s of gait
    python benchmarks/campaign.py --cases 6 --duration-s 1.0 --json
    python benchmarks/campaign.py --no-analysis         # the solver and the store only

Timing: ``compute`` runs from the first task submitted to the last committed, after the
cluster start and the numba warm-up (fixed costs reported apart as ``startup``).
Efficiency = T(1 worker) / (2 T(2 workers)) on ``compute``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hipstudy.study import plan_study, run_study  # noqa: E402
from hipstudy.study.definition import StudyDefinition  # noqa: E402

EFFICIENCY_TARGET = 0.90
OVERHEAD_TARGET = 0.10


def _grid(n_cases: int) -> str:
    radii = np.linspace(25.0, 16.0, n_cases)
    return "implant.cup_radius_mm=" + ",".join(f"{r:.4g}" for r in radii)


def _store_size_mb(path: Path) -> float:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file()) / 1e6


def measure(n_workers: int, n_cases: int, duration_s: float, analyse: bool,
            folder: Path) -> dict:
    """Run the grid on ``n_workers`` into a fresh store; timings and per-case means."""
    store = folder / f"campaign_{n_workers}w.zarr"
    plan = plan_study(StudyDefinition("campaign"),
                      [_grid(n_cases), f"solver.duration_s={duration_s}",
                       f"cluster.n_workers={n_workers}", f"study.store={store}"],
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
        "workers": summary.n_workers, "cases": n_cases, "compute_s": summary.compute_s,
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


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print its table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=8)
    parser.add_argument("--duration-s", type=float, default=0.5,
                        help="simulated time per case [s]")
    parser.add_argument("--no-analysis", action="store_true")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        rows = [measure(n, args.cases, args.duration_s, not args.no_analysis, Path(tmp))
                for n in (1, 2)]
    efficiency = rows[0]["compute_s"] / (2 * rows[1]["compute_s"])
    one = rows[0]
    result = {"runs": rows, "parallel_efficiency": efficiency,
              "load_average_1min": os.getloadavg()[0], "cpu_count": os.cpu_count(),
              "efficiency_target": EFFICIENCY_TARGET, "overhead_target": OVERHEAD_TARGET,
              "duration_s": args.duration_s, "analyse": not args.no_analysis}
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"campaign: {args.cases} cases x {args.duration_s:g} s simulated, analysis "
          f"{'on' if result['analyse'] else 'off'}")
    print(f"{'workers':>8} {'compute s':>10} {'startup s':>10} {'cases/s':>8} "
          f"{'integr. s':>10} {'analysis s':>11} {'write s':>8} {'dask s':>7} {'MB/case':>8}")
    for r in rows:
        print(f"{r['workers']:>8} {r['compute_s']:>10.2f} {r['startup_s']:>10.2f} "
              f"{r['throughput_cases_per_s']:>8.2f} {r['integration_s_per_case']:>10.3f} "
              f"{r['analysis_s_per_case']:>11.3f} {r['write_s_per_case']:>8.3f} "
              f"{r['dask_s_per_case']:>7.3f} {r['store_mb_per_case']:>8.2f}")
    print(f"host load average {result['load_average_1min']:.2f} on {os.cpu_count()} cores "
          "(other processes skew the 2-worker figures)")
    print(f"parallel efficiency 1 -> 2 workers: {efficiency:.1%} (target >= "
          f"{EFFICIENCY_TARGET:.0%})")
    print(f"store write / integration: {one['write_overhead']:.1%}; analysis / integration: "
          f"{one['analysis_overhead']:.1%} (target <= {OVERHEAD_TARGET:.0%})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
