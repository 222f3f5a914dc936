"""Cost of the per-case analysis next to the simulation it analyses.

Prints, for the default case and a low-friction case (one gait cycle each): simulation
time without analysis, the Lyapunov twin's extra time, the data-only analysis time
(spectra, stick/slip, contact statistics, classification) and their ratios; and the time
of ``classify_series`` on 50 000 samples of the logistic map at r = 4 (its worst case:
no oversampling halving, the 0-1 test on its 20 000-sample cap).

Usage: ``python benchmarks/analysis.py [--json]``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import hipstudy
from hipstudy.analysis.case import analyse_case
from hipstudy.analysis.classify import classify_series
from hipstudy.config import build_case
from hipstudy.solver.integrate import LyapunovSettings, integrate
from hipstudy.solver.simulate import trajectory_dataset


def _best_of(n: int, fn):
    best, value = np.inf, None
    for _ in range(n):
        start = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - start)
    return best, value


def measure_case(overrides: list[str], repeats: int = 3) -> dict[str, float]:
    """Simulation, Lyapunov-twin and data-analysis wall times [s] of one case."""
    cfg = hipstudy.compose(overrides)
    case = build_case(cfg)
    hipstudy.simulate(cfg)  # compile / warm everything
    sim_s, run = _best_of(repeats, lambda: integrate(case))
    settings = LyapunovSettings(float(cfg.analysis.lyapunov_interval_s),
                                float(cfg.analysis.lyapunov_perturbation_m))
    twin_s, twin_run = _best_of(repeats, lambda: integrate(case, lyapunov=settings))
    ds = trajectory_dataset(case, twin_run)
    analysis_s, _ = _best_of(repeats, lambda: analyse_case(
        ds.copy(), cfg, twin_run.lyapunov_exponent_per_s, twin_run.lyapunov_intervals))
    return {
        "simulation_s": sim_s,
        "lyapunov_twin_extra_s": twin_s - sim_s,
        "analysis_s": analysis_s,
        "analysis_over_simulation": analysis_s / sim_s,
        "twin_over_simulation": (twin_s - sim_s) / sim_s,
        "steps": run.accepted_steps + run.rejected_steps,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = parser.parse_args()
    results = {name: measure_case(ov) for name, ov in
               {"default (dry)": [], "friction=low": ["friction=low"]}.items()}
    x = 4.0 * np.ones(50_000)
    x[0] = 0.3
    for i in range(1, x.size):
        x[i] = 4.0 * x[i - 1] * (1.0 - x[i - 1])
    classify_series(x[:2000], 1.0)
    classify_s, _ = _best_of(3, lambda: classify_series(x, 1.0))
    results["classify_series_50000_logistic_s"] = classify_s
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print(f"{'case':<16}{'sim [s]':>10}{'twin +[s]':>11}{'analysis [s]':>14}"
          f"{'analysis/sim':>14}{'twin/sim':>10}")
    for name, r in results.items():
        if isinstance(r, dict):
            print(f"{name:<16}{r['simulation_s']:>10.3f}{r['lyapunov_twin_extra_s']:>11.3f}"
                  f"{r['analysis_s']:>14.3f}{r['analysis_over_simulation']:>14.2f}"
                  f"{r['twin_over_simulation']:>10.2f}")
    print(f"classify_series on 50 000 logistic samples: {classify_s * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
