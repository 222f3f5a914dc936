"""Spatial-kernel benchmark: ns per step of the 3-D kernel against the planar kernel.

Cases, each integrated with and without the 50 kHz output sampling, best of
``--repeats`` runs after a warm-up (compilation excluded):

* ``planar default``: the planar kernel (:class:`hipstudy.solver.integrate.Stepper`) on
  the default case (ISO load, flexion, dry friction);
* ``spatial in-plane``: the spatial kernel on the same case mapped to 3-D (pole +y,
  θ_c = 90°, flexion only) — it takes the same steps, so the ratio is the cost of the 3-D
  arithmetic alone;
* ``spatial default``: the default spatial case (α 45°, β 15°, θ_c 80°, three rotations);
* ``spatial microseparation``: the same with 0.5 mm ISO 14242-4 separation.

Reported per case: accepted/rejected steps, RHS evaluations, wall time, ns per step
attempt, ns per RHS evaluation and, for the spatial cases, the ratio to the planar kernel
per step and per degree of freedom (planar 2, spatial 3 translations). Then the cost of
the tangent-linear Lyapunov vector (one vector, the pipeline's settings: renormalisation
every 5 ms, tangent rtol 1e-4; no output): ns per step attempt without and with it, and
their ratio, for the planar kernel (analytic Jacobian) and the spatial one (central
directional differences, 2 right-hand sides per vector and stage). With the vector the steps
differ (its error takes part in the step control), so the ratio is per step attempt.

Last, the cost of the Floquet multipliers in a whole run as ``simulate`` makes it
(:func:`~hipstudy.solver.integrate.integrate` / :func:`integrate_spatial` with the output
sampling and the section, the pipeline's ``analysis`` settings, ``--cycles`` gait cycles):
no tangent, λ₁ only (``floquet_cycles=0``), λ₁ and the monodromy of the last cycle (the
default ``floquet_cycles=1``: 5 or 7 more vectors through that cycle), for the planar and
the spatial default case; wall time, its ratio to the plain run and to the λ₁-only run,
best of ``--floquet-repeats`` after a short warm-up. Usage::

    python benchmarks/spatial_kernel.py [--duration 0.2] [--repeats 3] [--cycles 3]
        [--floquet-repeats 1]
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from hipstudy.config import build_case, compose  # noqa: E402
from hipstudy.config.spatial_case import build_spatial_case, spatial_case  # noqa: E402
from hipstudy.physics.spatial import iso14242_1_rotations  # noqa: E402
from hipstudy.solver import kernel as k  # noqa: E402
from hipstudy.solver import spatial_kernel as sk  # noqa: E402
from hipstudy.solver.dataset import lyapunov_settings  # noqa: E402
from hipstudy.solver.integrate import (  # noqa: E402
    LyapunovSettings,
    Stepper,
    integrate,
    start_lyapunov,
)
from hipstudy.solver.spatial_integrate import SpatialStepper, integrate_spatial  # noqa: E402


def timed(make, duration_s, repeats):
    """Best wall time [s] of ``repeats`` runs of ``make()`` to ``duration_s``, and the stepper."""
    best, stepper = float("inf"), None
    for _ in range(repeats + 1):  # the first is a warm-up (compilation, caches)
        stepper = make()
        start = time.perf_counter()
        assert stepper.run_until(duration_s, time.perf_counter() + 3600.0), stepper.error
        best = min(best, time.perf_counter() - start)
    return best, stepper


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=0.2, help="simulated time [s]")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cycles", type=int, default=3,
                        help="gait cycles of the Floquet-cost runs")
    parser.add_argument("--floquet-repeats", type=int, default=1)
    args = parser.parse_args()
    duration = args.duration
    planar_case = build_case(compose([f"solver.duration_s={duration}"]))
    in_plane = spatial_case(
        half_opening_deg=90.0, inclination_deg=0.0, anteversion_deg=0.0,
        rotations_rad=iso14242_1_rotations(abduction_scale=0.0, rotation_scale=0.0),
        initial_position_m=(*planar_case.initial_state[:2], 0.0), duration_s=duration)
    cases = {
        "planar default": (planar_case, 2, k,
                           lambda c, n, n_tangent=0: Stepper(c, n, n_tangent=n_tangent)),
        "spatial in-plane": (in_plane, 3, sk, SpatialStepper),
        "spatial default": (spatial_case(duration_s=duration), 3, sk, SpatialStepper),
        "spatial microseparation": (spatial_case(separation_mm=0.5, duration_s=duration), 3,
                                    sk, SpatialStepper),
    }
    header = (f"{'case':26s} {'output':>6s} {'accepted':>9s} {'rejected':>9s} {'rhs':>10s} "
              f"{'wall s':>8s} {'ns/step':>8s} {'ns/rhs':>7s} {'x planar':>9s} {'x /DOF':>7s}")
    print(f"duration {duration} s, best of {args.repeats}")
    print(header)
    reference = {}
    for name, (case, dof, module, make) in cases.items():
        if name == "spatial microseparation" and duration < 0.7:
            case = case.replace(duration_s=1.0)  # the window is in the swing phase
        for output in (True, False):
            n = case.n_samples if output else 0
            wall, stepper = timed(lambda c=case, n=n, m=make: m(c, n), case.duration_s,
                                  args.repeats)
            c = stepper.counters
            attempts = int(c[module.C_ACCEPTED] + c[module.C_REJECTED])
            per_step = wall / attempts * 1e9
            per_rhs = wall / int(c[module.C_RHS]) * 1e9
            if name == "planar default":
                reference[output] = per_step
                ratio = per_dof = ""
            else:
                r = per_step / reference[output]
                ratio, per_dof = f"{r:9.2f}", f"{r * 2 / dof:7.2f}"
            print(f"{name:26s} {'yes' if output else 'no':>6s} {int(c[module.C_ACCEPTED]):9d} "
                  f"{int(c[module.C_REJECTED]):9d} {int(c[module.C_RHS]):10d} {wall:8.3f} "
                  f"{per_step:8.0f} {per_rhs:7.0f} {ratio:>9s} {per_dof:>7s}")
    tangent_cost(cases, duration, args.repeats)
    floquet_cost(args.cycles, args.floquet_repeats)


TANGENT = LyapunovSettings(interval_s=0.005, floquet_cycles=0, rtol=1e-4)
"""One Lyapunov vector with the pipeline's defaults (conf/analysis/default.yaml)."""


def tangent_cost(cases: dict, duration: float, repeats: int) -> None:
    """ns per step attempt without and with one tangent vector, and the ratio."""
    print(f"\ntangent-linear cost (one vector, no output), duration {duration} s")
    print(f"{'case':26s} {'vectors':>7s} {'accepted':>9s} {'rejected':>9s} {'wall s':>8s} "
          f"{'ns/step':>8s} {'x plain':>8s}")
    for name, (case, _, module, make) in cases.items():
        if name == "spatial microseparation":
            continue
        plain = None
        for vectors in (0, 1):
            def build(c=case, m=make, n=vectors):
                stepper = m(c, 0) if n == 0 else m(c, 0, n_tangent=n)
                if n:
                    start_lyapunov(stepper, c, TANGENT, np.empty(0))
                return stepper

            wall, stepper = timed(build, case.duration_s, repeats)
            c = stepper.counters
            attempts = int(c[module.C_ACCEPTED] + c[module.C_REJECTED])
            per_step = wall / attempts * 1e9
            plain = plain or per_step
            print(f"{name:26s} {vectors:7d} {int(c[module.C_ACCEPTED]):9d} "
                  f"{int(c[module.C_REJECTED]):9d} {wall:8.3f} {per_step:8.0f} "
                  f"{per_step / plain:8.2f}")


def floquet_cost(cycles: int, repeats: int) -> None:
    """Wall time of a whole run without tangent, with λ₁ only and with λ₁ + Floquet."""
    print(f"\nFloquet cost of a whole run ({cycles} gait cycles, 50 kHz output, section, "
          f"the pipeline's analysis settings), best of {repeats}")
    print(f"{'case':18s} {'tangent':>14s} {'accepted':>9s} {'rejected':>9s} {'wall s':>8s} "
          f"{'x plain':>8s} {'x λ1 only':>9s} {'|mu_max|':>9s} {'λ1 [1/s]':>16s}")
    models = {"planar default": ([], build_case, integrate),
              "spatial default": (["model=spatial"], build_spatial_case, integrate_spatial)}
    for name, (model, build, run_case) in models.items():
        cfg = compose(model + [f"solver.cycles={cycles}"])
        case = build(cfg)
        settings = lyapunov_settings(cfg)
        variants = {"none": None, "λ1 only": replace(settings, floquet_cycles=0),
                    "λ1 + Floquet": settings}
        warm = build(compose(model + ["solver.duration_s=0.01"]))
        walls = {}
        for label, lyapunov in variants.items():
            run_case(warm, lyapunov=lyapunov)  # compilation and caches
            best, run = float("inf"), None
            for _ in range(repeats):
                start = time.perf_counter()
                run = run_case(case, lyapunov=lyapunov, section_cycles=cycles)
                best = min(best, time.perf_counter() - start)
            assert run.status == "ok", run.error
            walls[label] = best
            lam = (f"{run.lyapunov_exponent_per_s:.3g} ± {run.lyapunov_ci_halfwidth_per_s:.2g}"
                   if lyapunov else "")
            only = f"{best / walls['λ1 only']:9.2f}" if "λ1 only" in walls else ""
            print(f"{name:18s} {label:>14s} {run.accepted_steps:9d} {run.rejected_steps:9d} "
                  f"{best:8.2f} {best / walls['none']:8.2f} {only:>9s} "
                  f"{run.floquet_multiplier(1):9.3g} {lam:>16s}")


if __name__ == "__main__":
    main()
