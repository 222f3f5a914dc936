"""Spatial-kernel benchmark: ns per step of the 3-D kernel and of its C mirror against the
planar kernel and its C mirror.

Cases, each integrated with and without the 50 kHz output sampling, best of
``--repeats`` runs after a warm-up (compilation excluded), the numba and the C runs
interleaved:

* ``planar default``: the planar kernel (:class:`hipstudy.solver.integrate.Stepper`) on
  the default case (ISO load, flexion, dry friction); C: ``benchmarks/c/hip_rkf45.c``;
* ``spatial in-plane``: the spatial kernel on the same case mapped to 3-D (pole +y,
  θ_c = 90°, flexion only) — it takes the same steps, so the ratio is the cost of the 3-D
  arithmetic alone;
* ``spatial default``: the default spatial case (α 45°, β 15°, θ_c 80°, three rotations);
* ``spatial microseparation``: the same with 0.5 mm ISO 14242-4 separation, over at least
  one gait cycle (the separation is in the swing phase).

The spatial cases' C is ``benchmarks/c/hip_spatial_rkf45.c``, the same algorithm as the
numba kernel's plain path, built by :func:`benchmarks.kernel.compile_c` (gcc, the planar
benchmark's flags). Reported per case: accepted/rejected steps, RHS evaluations; for numba
and for C the ns per step attempt, per step attempt and degree of freedom (planar 2,
spatial 3 translations) and per RHS evaluation; numba/C; and whether the C run took the
same steps and wrote the same samples bit for bit. Then, per DOF, each spatial case over
the planar default, for numba and for C: where the numba ratio exceeds the C one, numba
compiles the spatial kernel worse than the planar one; where they agree, the extra cost is
the 3-D algorithm's. Times are the thread's CPU time by default (``--clock wall`` for wall
time): on a shared machine wall time mostly measures the other processes.

Then the cost of the tangent-linear Lyapunov vector (one vector, the pipeline's settings:
renormalisation every 5 ms, tangent rtol 1e-4; no output; wall time): ns per step attempt
without and with it, and their ratio, for the planar kernel (analytic Jacobian) and the
spatial one (central directional differences, 2 right-hand sides per vector and stage).
With the vector the steps differ (its error takes part in the step control), so the ratio
is per step attempt.

Last, the cost of the Floquet multipliers in a whole run as ``simulate`` makes it
(:func:`~hipstudy.solver.integrate.integrate` / :func:`integrate_spatial` with the output
sampling and the section, the pipeline's ``analysis`` settings, ``--cycles`` gait cycles):
no tangent, λ₁ only (``floquet_cycles=0``), λ₁ and the monodromy of the last cycle (the
default ``floquet_cycles=1``: 5 or 7 more vectors through that cycle), for the planar and
the spatial default case; wall time, its ratio to the plain run and to the λ₁-only run,
best of ``--floquet-repeats`` after a short warm-up. Usage::

    python benchmarks/spatial_kernel.py [--duration 0.2] [--repeats 3] [--clock cpu]
        [--cycles 3] [--floquet-repeats 1] [--skip c tangent floquet]
"""

from __future__ import annotations

import argparse
import ctypes
import shutil
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks import kernel as planar_bench  # noqa: E402  (its C build and C run)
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

SPATIAL_C_SOURCE = ROOT / "benchmarks" / "c" / "hip_spatial_rkf45.c"


def build_spatial_c(directory: Path) -> ctypes.CDLL:
    """Compile ``benchmarks/c/hip_spatial_rkf45.c`` into ``directory`` and load it (the
    planar benchmark's gcc call and flags, :func:`benchmarks.kernel.compile_c`)."""
    lib = planar_bench.compile_c(SPATIAL_C_SOURCE, directory)
    doubles = np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS")
    ints = np.ctypeslib.ndpointer(np.int64, flags="C_CONTIGUOUS")
    lib.hip_spatial_advance.restype = ctypes.c_int
    lib.hip_spatial_advance.argtypes = [
        ctypes.c_double, ctypes.c_int64, doubles, doubles, ctypes.c_int64, doubles, doubles,
        ctypes.c_double, doubles, ctypes.c_int64, doubles, ctypes.c_int64, doubles, ints,
        doubles, ctypes.c_int64,
    ]
    return lib


def run_spatial_numba(case, n_samples: int) -> SpatialStepper:
    """One plain integration of the spatial ``case`` over ``case.duration_s`` through the
    library's :class:`SpatialStepper` (``n_samples`` output rows, 0: no sampling)."""
    stepper = SpatialStepper(case, n_samples)
    if not stepper.run_until(case.duration_s, float("inf")):
        raise RuntimeError(f"spatial numba kernel failed: {stepper.error}")
    return stepper


def run_spatial_c(lib: ctypes.CDLL, case, n_samples: int,
                  clock=time.perf_counter) -> tuple[float, SpatialStepper]:
    """One integration by the C mirror on the inputs :class:`SpatialStepper` gives the
    numba kernel (parameter vector, load table, rotation series, breakpoints); the call
    timed by ``clock`` (as :func:`benchmarks.kernel.run_c`).

    Returns
    -------
    tuple of (float, SpatialStepper)
        Time by ``clock`` [s] and a SpatialStepper whose state, counters and output the C code
        filled (the stepper is only the container, as in :func:`benchmarks.kernel.run_c`).
    """
    run = SpatialStepper(case, n_samples)
    knots, values, slopes, load_period, _ = run.profile  # the load's ω is not used
    values = np.ascontiguousarray(values)
    slopes = np.ascontiguousarray(slopes)
    rotations = np.ascontiguousarray(run.rotations)
    start = clock()
    status = lib.hip_spatial_advance(
        case.duration_s, 2**62, run.params, knots, knots.size, values, slopes, load_period,
        rotations, rotations.shape[1], run.breakpoints, run.breakpoints.size, run.state,
        run.counters, run.out, n_samples)
    elapsed = clock() - start
    if status != sk.STATUS_DONE:
        raise RuntimeError(f"spatial C version stopped with status {status}")
    return elapsed, run


def timed(make, duration_s, repeats):
    """Best wall time [s] of ``repeats`` runs of ``make()`` to ``duration_s``, and the stepper."""
    best, stepper = float("inf"), None
    for _ in range(repeats + 1):  # the first is a warm-up (compilation, caches)
        stepper = make()
        start = time.perf_counter()
        assert stepper.run_until(duration_s, time.perf_counter() + 3600.0), stepper.error
        best = min(best, time.perf_counter() - start)
    return best, stepper


CLOCKS = {"cpu": time.thread_time, "wall": time.perf_counter}
"""The clocks a run can be timed with [s]."""


def numba_and_c(make, run_c, case, n_samples: int, repeats: int, clock) -> dict:
    """Best times [s] by ``clock`` of the numba kernel and of its C mirror on ``case``.

    ``repeats`` runs of each after one warm-up (compilation, caches), interleaved so that
    load changes hit both alike. ``make(case, n_samples)`` builds the numba stepper;
    ``run_c(case, n_samples, clock)`` returns (time, container) or is None (no gcc).
    Returns the counters of both and whether the C run took the same steps and wrote the
    same samples (bit for bit).
    """
    numba_best = c_best = float("inf")
    stepper = c_run = None
    for repeat in range(repeats + 1):
        stepper = make(case, n_samples)
        start = clock()
        assert stepper.run_until(case.duration_s, time.perf_counter() + 3600.0), stepper.error
        wall = clock() - start
        if run_c is not None:
            c_wall, c_run = run_c(case, n_samples, clock)
        if repeat:
            numba_best = min(numba_best, wall)
            if run_c is not None:
                c_best = min(c_best, c_wall)
    figures = {"counters": stepper.counters.copy(), "numba_s": numba_best}
    if c_run is not None:
        figures["c_s"] = c_best
        figures["same"] = bool(np.array_equal(stepper.counters, c_run.counters)
                               and np.array_equal(stepper.out, c_run.out, equal_nan=True)
                               and np.array_equal(stepper.state, c_run.state))
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=0.2, help="simulated time [s]")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip", nargs="*", default=[], choices=["c", "tangent", "floquet"],
                        help="parts to leave out")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="cpu",
                        help="cpu: the thread's CPU time (default: on a shared machine "
                             "wall time mostly measures the other processes); wall")
    parser.add_argument("--cycles", type=int, default=3,
                        help="gait cycles of the Floquet-cost runs")
    parser.add_argument("--floquet-repeats", type=int, default=1)
    args = parser.parse_args()
    clock = CLOCKS[args.clock]
    duration = args.duration
    planar_case = build_case(compose([f"solver.duration_s={duration}"]))
    in_plane = spatial_case(
        half_opening_deg=90.0, inclination_deg=0.0, anteversion_deg=0.0,
        rotations_rad=iso14242_1_rotations(abduction_scale=0.0, rotation_scale=0.0),
        initial_position_m=(*planar_case.initial_state[:2], 0.0), duration_s=duration)
    # The microseparation window is in the swing phase: one whole cycle.
    separation = spatial_case(separation_mm=0.5, duration_s=max(duration, 1.0))
    with_c = "c" not in args.skip and shutil.which("gcc") is not None
    tmp = tempfile.TemporaryDirectory(prefix="hipstudy-c-")
    planar_lib = planar_bench.build_c(Path(tmp.name)) if with_c else None
    spatial_lib = build_spatial_c(Path(tmp.name)) if with_c else None
    planar_c = (lambda c, n, t: planar_bench.run_c(planar_lib, c, n, t)) if with_c else None
    spatial_c = (lambda c, n, t: run_spatial_c(spatial_lib, c, n, t)) if with_c else None
    cases = {
        "planar default": (planar_case, 2, k,
                           lambda c, n, n_tangent=0: Stepper(c, n, n_tangent=n_tangent),
                           planar_c),
        "spatial in-plane": (in_plane, 3, sk, SpatialStepper, spatial_c),
        "spatial default": (spatial_case(duration_s=duration), 3, sk, SpatialStepper,
                            spatial_c),
        "spatial microseparation": (separation, 3, sk, SpatialStepper, spatial_c),
    }
    print(f"duration {duration} s (microseparation {separation.duration_s} s), best of "
          f"{args.repeats}, {args.clock} time; C: gcc {' '.join(planar_bench.C_FLAGS)}"
          + ("" if with_c else " (not run: --skip c or no gcc)"))
    print(f"{'':55s}| {'numba':^19s} | {'C':^19s} |")
    print(f"{'case':24s} {'out':>3s} {'accepted':>8s} {'rejected':>8s} {'rhs':>9s} "
          f"| {'ns/step':>7s} {'/DOF':>5s} {'/rhs':>5s} | {'ns/step':>7s} {'/DOF':>5s} "
          f"{'/rhs':>5s} | {'numba/C':>7s} {'same':>5s}")
    per_dof = {}
    for name, (case, dof, module, make, run_c) in cases.items():
        for output in (True, False):
            fig = numba_and_c(make, run_c, case, case.n_samples if output else 0,
                              args.repeats, clock)
            c = fig["counters"]
            attempts = int(c[module.C_ACCEPTED] + c[module.C_REJECTED])
            rhs = int(c[module.C_RHS])
            cells = [f"{name:24s} {'yes' if output else 'no':>3s} "
                     f"{int(c[module.C_ACCEPTED]):8d} {int(c[module.C_REJECTED]):8d} "
                     f"{rhs:9d}"]
            for key in ("numba_s", "c_s"):
                if key not in fig:
                    cells.append(f"| {'-':>7s} {'-':>5s} {'-':>5s}")
                    continue
                step = fig[key] / attempts * 1e9
                per_dof[name, output, key] = step / dof
                cells.append(f"| {step:7.0f} {step / dof:5.0f} {fig[key] / rhs * 1e9:5.0f}")
            if "c_s" in fig:
                cells.append(f"| {fig['numba_s'] / fig['c_s']:7.2f} {str(fig['same']):>5s}")
            print(" ".join(cells))
    print("\nper DOF, spatial case / planar default (same output setting): numba, C")
    for name in cases:
        if name == "planar default":
            continue
        for output in (True, False):
            ratio = [per_dof.get((name, output, key)) for key in ("numba_s", "c_s")]
            ref = [per_dof.get(("planar default", output, key)) for key in ("numba_s", "c_s")]
            text = ["-" if r is None else f"{r / q:.2f}" for r, q in zip(ratio, ref,
                                                                        strict=True)]
            print(f"  {name:24s} {'yes' if output else 'no':>3s}  numba {text[0]:>5s}  "
                  f"C {text[1]:>5s}")
    tmp.cleanup()
    if "tangent" not in args.skip:
        tangent_cost({name: value[:4] for name, value in cases.items()}, duration,
                     args.repeats)
    if "floquet" not in args.skip:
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
