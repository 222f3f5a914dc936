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
differ (its error takes part in the step control), so the ratio is per step attempt. Usage::

    python benchmarks/spatial_kernel.py [--duration 0.2] [--repeats 3]
"""

from __future__ import annotations

import argparse
import ctypes
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks import kernel as planar_bench  # noqa: E402  (its C build and C run)
from hipstudy.config import build_case, compose  # noqa: E402
from hipstudy.config.spatial_case import spatial_case  # noqa: E402
from hipstudy.physics.spatial import iso14242_1_rotations  # noqa: E402
from hipstudy.solver import kernel as k  # noqa: E402
from hipstudy.solver import spatial_kernel as sk  # noqa: E402
from hipstudy.solver.integrate import LyapunovSettings, Stepper, start_lyapunov  # noqa: E402
from hipstudy.solver.spatial_integrate import SpatialStepper  # noqa: E402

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


def run_spatial_c(lib: ctypes.CDLL, case, n_samples: int) -> tuple[float, SpatialStepper]:
    """One integration by the C mirror on the inputs :class:`SpatialStepper` gives the
    numba kernel (parameter vector, load table, rotation series, breakpoints).

    Returns
    -------
    tuple of (float, SpatialStepper)
        Wall time [s] and a SpatialStepper whose state, counters and output the C code
        filled (the stepper is only the container, as in :func:`benchmarks.kernel.run_c`).
    """
    run = SpatialStepper(case, n_samples)
    knots, values, slopes, load_period, _ = run.profile  # the load's ω is not used
    values = np.ascontiguousarray(values)
    slopes = np.ascontiguousarray(slopes)
    rotations = np.ascontiguousarray(run.rotations)
    start = time.perf_counter()
    status = lib.hip_spatial_advance(
        case.duration_s, 2**62, run.params, knots, knots.size, values, slopes, load_period,
        rotations, rotations.shape[1], run.breakpoints, run.breakpoints.size, run.state,
        run.counters, run.out, n_samples)
    elapsed = time.perf_counter() - start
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=0.2, help="simulated time [s]")
    parser.add_argument("--repeats", type=int, default=3)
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


if __name__ == "__main__":
    main()
