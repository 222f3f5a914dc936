"""Cost of the per-case analysis next to the simulation it analyses.

Prints, for the default case and a low-friction case (one gait cycle each): simulation
time without analysis, the time with the tangent-linear λ₁ (kernel) and with λ₁ and the
last cycle's monodromy matrix, their ratios to the plain simulation (target for λ₁:
<= 1.5x), the exponents each gives, a two-trajectory twin estimate as a cross-check only
(a perturbed copy 1e-10 m away, renormalised every interval: not in the product, it reads
the integration error), the data-only analysis time (spectra, stick/slip, contact
statistics, classification) and its ratio; and the time
of ``classify_series`` on 50 000 samples of the logistic map at r = 4 (its worst case:
no oversampling halving, the 0-1 test on its 20 000-sample cap).

Usage: ``python benchmarks/analysis.py [--json] [--lyapunov-rtol 1e-5,1e-4]``: with a list
of tangent tolerances, each case is measured at each (rows side by side in one run).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

import numpy as np

import hipstudy
from hipstudy.analysis.case import analyse_case
from hipstudy.analysis.classify import classify_series
from hipstudy.config import build_case
from hipstudy.config.case import Case
from hipstudy.solver import kernel as k
from hipstudy.solver.dataset import lyapunov_settings, trajectory_dataset
from hipstudy.solver.integrate import LYAPUNOV_VELOCITY_SCALE_HZ, Stepper, integrate


def _best_of(n: int, fn):
    best, value = np.inf, None
    for _ in range(n):
        start = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - start)
    return best, value


def twin_exponent(case: Case, interval_s: float, perturbation_m: float = 1e-10) -> float:
    """Two-trajectory largest exponent [1/s] (cross-check only; first 10 % not averaged)."""
    ref, twin = Stepper(case, 0), Stepper(case, 0)
    twin.state[k.S_X] += perturbation_m
    index = [k.S_X, k.S_Y, k.S_VX, k.S_VY]
    scale = np.array([case.clearance_m] * 2
                     + [case.clearance_m * 2 * np.pi * LYAPUNOV_VELOCITY_SCALE_HZ] * 2)

    def distance():
        return float(np.linalg.norm((twin.state[index] - ref.state[index]) / scale))

    d0, growth, counted, t = distance(), 0.0, 0, 0.0
    while t < case.duration_s - 1e-12:
        t = min(t + interval_s, case.duration_s)
        if not (ref.run_until(t, np.inf) and twin.run_until(t, np.inf)):
            return np.nan
        d = distance()
        if t > 0.1 * case.duration_s:
            growth, counted = growth + np.log(d / d0), counted + 1
        twin.state[index] = ref.state[index] + (twin.state[index] - ref.state[index]) * d0 / d
        twin.counters[k.C_STARTED] = 0
    return growth / (counted * interval_s)


def measure_case(overrides: list[str], repeats: int = 3) -> dict[str, float]:
    """Simulation, tangent-linear Lyapunov/Floquet and data-analysis wall times [s]."""
    cfg = hipstudy.compose(overrides)
    case = build_case(cfg)
    hipstudy.simulate(cfg)  # compile / warm everything
    settings = lyapunov_settings(cfg)
    lambda_only = replace(settings, floquet_cycles=0)
    sim_s, run = _best_of(repeats, lambda: integrate(case))
    lam_s, lam_run = _best_of(repeats, lambda: integrate(case, lyapunov=lambda_only))
    floquet_s, floquet_run = _best_of(repeats, lambda: integrate(case, lyapunov=settings))
    ds = trajectory_dataset(case, floquet_run)
    analysis_s, _ = _best_of(repeats, lambda: analyse_case(ds.copy(), cfg))
    return {
        "simulation_s": sim_s,
        "lyapunov_s": lam_s,
        "lyapunov_floquet_s": floquet_s,
        "lyapunov_over_simulation": lam_s / sim_s,
        "lyapunov_floquet_over_simulation": floquet_s / sim_s,
        "lyapunov_exponent_per_s": lam_run.lyapunov_exponent_per_s,
        "lyapunov_ci_halfwidth_per_s": lam_run.lyapunov_ci_halfwidth_per_s,
        "floquet_exponent_per_s": floquet_run.floquet_exponent_per_s(1),
        "twin_exponent_per_s": twin_exponent(case, settings.interval_s),
        "analysis_s": analysis_s,
        "analysis_over_simulation": analysis_s / sim_s,
        "steps": run.accepted_steps + run.rejected_steps,
        "steps_with_tangent": lam_run.accepted_steps + lam_run.rejected_steps,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--lyapunov-rtol", default="",
                        help="comma-separated analysis.lyapunov_rtol values to measure each "
                             "case at (default: the config's)")
    args = parser.parse_args()
    # One gait cycle per case (the default run simulates 5), so the figures compare with
    # the kernel benchmark's and with earlier ones.
    one_cycle = ["solver.cycles=1", "solver.record_cycles=null"]
    tolerances = [t for t in args.lyapunov_rtol.split(",") if t] or [None]
    cases = {"default (dry)": [], "friction=low": ["friction=low"]}
    results = {}
    for name, overrides in cases.items():
        for rtol in tolerances:
            label = name if rtol is None else f"{name}, {rtol}"
            extra = [] if rtol is None else [f"analysis.lyapunov_rtol={rtol}"]
            results[label] = measure_case(one_cycle + overrides + extra)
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
    width = max(16, *(len(n) + 1 for n in results))
    print(f"{'case':<{width}}{'sim [s]':>9}{'+λ1 [s]':>9}{'+λ1+M [s]':>10}{'λ1/sim':>8}"
          f"{'λ1+M/sim':>9}{'λ1±CI [1/s]':>16}{'ln|μ|/T':>9}{'twin':>8}"
          f"{'analysis [s]':>13}{'an./sim':>8}")
    for name, r in results.items():
        if isinstance(r, dict):
            ci = f"{r['lyapunov_exponent_per_s']:.1f}±{r['lyapunov_ci_halfwidth_per_s']:.1f}"
            print(f"{name:<{width}}{r['simulation_s']:>9.3f}{r['lyapunov_s']:>9.3f}"
                  f"{r['lyapunov_floquet_s']:>10.3f}{r['lyapunov_over_simulation']:>8.2f}"
                  f"{r['lyapunov_floquet_over_simulation']:>9.2f}{ci:>16}"
                  f"{r['floquet_exponent_per_s']:>9.1f}{r['twin_exponent_per_s']:>8.1f}"
                  f"{r['analysis_s']:>13.3f}{r['analysis_over_simulation']:>8.2f}")
    print(f"classify_series on 50 000 logistic samples: {classify_s * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
