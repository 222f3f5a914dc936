"""Kernel benchmark: the numba RKF45 kernel against hand-written C and scipy's solve_ivp.

For the default case over one gait cycle it measures, in one run:

* the numba kernel (through :class:`hipstudy.solver.integrate.Stepper`, the library path):
  accepted/rejected steps, RHS evaluations, wall time, ns per step attempt and per RHS
  evaluation, with the 50 kHz output sampling and without it;
* the same algorithm hand-written in C (``benchmarks/c/hip_rkf45.c``), compiled here by
  gcc -O3 into a temporary directory and called through ctypes on the same inputs: its
  ns per step, the numba/C ratio (target <= 1.3) and whether both took the same steps and
  produced the same samples;
* numba compile time cold (fresh ``NUMBA_CACHE_DIR`` in a subprocess, target <= 20 s) and
  warm (a second subprocess loading that cache, target <= 2 s to the first result);
* ``scipy.integrate.solve_ivp(method="RK45")`` on the same equations written in plain
  Python, at matched accuracy: both solvers are compared with a tight DOP853 reference on an
  accuracy window, scipy's tolerances are tightened until its errors are no larger than
  the kernel's, and scipy is then timed over the whole cycle (or, with
  ``--scipy-window``, over a shorter window scaled by the kernel's step count); the per-case
  speed-up is reported (target >= 100).

The timings are best of ``--repeats`` runs. Usage::

    python benchmarks/kernel.py            # table
    python benchmarks/kernel.py --json     # JSON
"""

from __future__ import annotations

import argparse
import bisect
import ctypes
import dataclasses
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT))

from scipy.integrate import solve_ivp  # noqa: E402

from hipstudy.config import build_case, compose  # noqa: E402
from hipstudy.config.case import Case  # noqa: E402
from hipstudy.physics.friction import FRICTION_LAWS  # noqa: E402
from hipstudy.solver import kernel as k  # noqa: E402
from hipstudy.solver.integrate import Stepper  # noqa: E402

C_SOURCE = ROOT / "benchmarks" / "c" / "hip_rkf45.c"
# -ffp-contract=off: no fused multiply-add contraction, so C does the kernel's arithmetic
# operation for operation (numba does not contract either) and the step sequences agree.
C_FLAGS = ["-O3", "-march=native", "-ffp-contract=off", "-fPIC", "-shared"]
ACCURACY_WINDOW_S = 0.05
"""The accuracy comparison covers [0, this]: the contact onset and the first vibrations."""
REFERENCE_RTOL = 1e-12
REFERENCE_ATOL_FACTOR = 1e-5
"""The DOP853 reference runs at rtol 1e-12 and the kernel's atol times this factor."""
SCIPY_RTOL_FACTORS = (1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01)
"""scipy's tolerances (rtol and atol alike) are the kernel's times these, loosest first."""

COMPILE_CHILD = r"""
import json, time
start = time.perf_counter()
import dataclasses
from hipstudy.config import build_case, compose
from hipstudy.solver.integrate import integrate
imported = time.perf_counter()
case = dataclasses.replace(build_case(compose([])), duration_s=1e-3)
run = integrate(case)
done = time.perf_counter()
print(json.dumps({"import_s": imported - start, "first_call_s": done - imported,
                  "status": run.status}))
"""


# --- numba ------------------------------------------------------------------------------


def run_numba(case: Case, n_samples: int) -> Stepper:
    """One integration of ``case`` through the library's :class:`Stepper`.

    Parameters
    ----------
    case : Case
        The case, integrated over ``case.duration_s``.
    n_samples : int
        Output rows to fill (0: no output sampling).

    Returns
    -------
    Stepper
        The finished stepper: counters, final state, samples and ``wall_time_s`` [s].
    """
    stepper = Stepper(case, n_samples)
    if not stepper.run_until(case.duration_s, math.inf):
        raise RuntimeError(f"numba kernel failed: {stepper.error}")
    return stepper


# --- C ----------------------------------------------------------------------------------


def compile_c(source: Path, directory: Path) -> ctypes.CDLL:
    """Compile the C file ``source`` with gcc (:data:`C_FLAGS`) into ``directory``, load it.

    Shared by the planar (:func:`build_c`) and the spatial mirror
    (``benchmarks/spatial_kernel.py``), so both are built alike.
    """
    library = directory / f"{source.stem}.so"
    subprocess.run(["gcc", *C_FLAGS, "-o", str(library), str(source), "-lm"], check=True)
    return ctypes.CDLL(str(library))


def build_c(directory: Path) -> ctypes.CDLL:
    """Compile ``benchmarks/c/hip_rkf45.c`` with gcc into ``directory`` and load it."""
    lib = compile_c(C_SOURCE, directory)
    doubles = np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS")
    ints = np.ctypeslib.ndpointer(np.int64, flags="C_CONTIGUOUS")
    lib.hip_advance.restype = ctypes.c_int
    lib.hip_advance.argtypes = [
        ctypes.c_double, ctypes.c_int64, doubles, doubles, ctypes.c_int64, doubles, doubles,
        ctypes.c_double, ctypes.c_double, doubles, ints, doubles, ctypes.c_int64,
    ]
    return lib


def run_c(lib: ctypes.CDLL, case: Case, n_samples: int,
          clock=time.perf_counter) -> tuple[float, Stepper]:
    """One integration by the C version on the inputs :class:`Stepper` gives the kernel.

    Parameters
    ----------
    lib : ctypes.CDLL
        The library from :func:`build_c`.
    case : Case
        The case, integrated over ``case.duration_s``.
    n_samples : int
        Output rows to fill (0: no output sampling).
    clock : callable
        The clock the call is timed with [s] (wall time by default; ``time.thread_time``
        for CPU time, as ``benchmarks/spatial_kernel.py`` does on a shared machine).

    Returns
    -------
    tuple of (float, Stepper)
        Time by ``clock`` [s] and a Stepper whose state, counters and output the C code filled
        (the Stepper is only the container here).
    """
    run = Stepper(case, n_samples)
    knots, values, slopes, period, omega_sine = run.profile
    values = np.ascontiguousarray(values)
    slopes = np.ascontiguousarray(slopes)
    start = clock()
    status = lib.hip_advance(case.duration_s, 2**62, run.params, knots, knots.size, values,
                             slopes, period, omega_sine, run.state, run.counters, run.out,
                             n_samples)
    elapsed = clock() - start
    if status != k.STATUS_DONE:
        raise RuntimeError(f"C version stopped with status {status}")
    return elapsed, run


def kernel_and_c(case: Case, repeats: int, with_c: bool) -> dict:
    """numba and C figures, with and without output sampling (best of ``repeats``).

    Parameters
    ----------
    case : Case
        The case.
    repeats : int
        Timed runs of each; the best is reported.
    with_c : bool
        Also build and time the C version and compare its steps and samples.

    Returns
    -------
    dict
        ``{"sampled": {...}, "no_output": {...}}`` with counters, wall times [s], ns per
        step attempt and per RHS evaluation, and the C figures and agreement.
    """
    n_samples = case.n_samples
    run_numba(case, 0)  # compile / load from cache
    figures: dict = {}
    with tempfile.TemporaryDirectory(prefix="hipstudy-c-") as tmp:
        lib = build_c(Path(tmp)) if with_c else None
        for label, rows in (("sampled", n_samples), ("no_output", 0)):
            numba_times, c_times = [], []
            for _ in range(repeats):  # interleaved, so load changes hit both alike
                nb = run_numba(case, rows)
                numba_times.append(nb.wall_time_s)
                if lib is not None:
                    elapsed, cr = run_c(lib, case, rows)
                    c_times.append(elapsed)
            cnt = nb.counters
            attempts = int(cnt[k.C_ACCEPTED] + cnt[k.C_REJECTED])
            entry = {
                "accepted_steps": int(cnt[k.C_ACCEPTED]),
                "rejected_steps": int(cnt[k.C_REJECTED]),
                "rhs_evaluations": int(cnt[k.C_RHS]),
                "output_samples": rows,
                "numba_wall_s": min(numba_times),
                "numba_ns_per_step": min(numba_times) / attempts * 1e9,
                "numba_ns_per_rhs": min(numba_times) / int(cnt[k.C_RHS]) * 1e9,
            }
            if lib is not None:
                c_cnt = cr.counters
                entry.update(
                    c_wall_s=min(c_times),
                    c_ns_per_step=min(c_times) / attempts * 1e9,
                    c_ns_per_rhs=min(c_times) / int(cnt[k.C_RHS]) * 1e9,
                    numba_over_c=min(numba_times) / min(c_times),
                    c_accepted_steps=int(c_cnt[k.C_ACCEPTED]),
                    c_rejected_steps=int(c_cnt[k.C_REJECTED]),
                    same_steps=bool(np.array_equal(cnt[:k.C_NEXT_SAMPLE],
                                                   c_cnt[:k.C_NEXT_SAMPLE])),
                    max_state_difference=float(np.max(np.abs(nb.state - cr.state))),
                    max_sample_difference=(
                        float(np.nanmax(np.abs(nb.out - cr.out))) if rows else 0.0),
                )
            figures[label] = entry
    return figures


# --- compile time ---------------------------------------------------------------------


def compile_times() -> dict:
    """Cold and warm start of the kernel in fresh subprocesses sharing a new numba cache.

    ``*_first_result_s`` is the subprocess wall time from launch to the first (1 ms)
    integration, imports included; ``*_first_call_s`` the part spent in the first
    ``integrate`` call (compilation or cache load, plus config composition).
    """
    figures = {}
    cache = Path(tempfile.mkdtemp(prefix="hipstudy-numba-cache-"))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache),
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    env.pop("NUMBA_DISABLE_JIT", None)
    try:
        for label in ("cold", "warm"):
            start = time.perf_counter()
            done = subprocess.run([sys.executable, "-c", COMPILE_CHILD], env=env, cwd=ROOT,
                                  capture_output=True, text=True, check=True)
            wall = time.perf_counter() - start
            child = json.loads(done.stdout.strip().splitlines()[-1])
            figures[f"{label}_first_result_s"] = wall
            figures[f"{label}_first_call_s"] = child["first_call_s"]
            figures[f"{label}_import_s"] = child["import_s"]
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    return figures


# --- scipy ----------------------------------------------------------------------------


class PlainModel:
    """The hip model of SPEC §1 in plain Python, for ``solve_ivp`` (no numba).

    The same equations as :func:`hipstudy.solver.kernel.right_hand_side`: Lankarani-Nikravesh
    contact with a held, floored impact velocity (or, out of an episode, the state's own
    penetration rate as the trial value), Stribeck/Coulomb friction, the cubic-Hermite gait
    table with the analytic flexion rate, gravity.
    """

    def __init__(self, case: Case):
        gait = case.gait
        self.knots = [float(v) for v in gait.knots_s]
        self.values = [[float(v) for v in row] for row in gait.values]
        self.slopes = [[float(v) for v in row] for row in gait.slopes]
        self.period = float(gait.period_s) if gait.periodic else 0.0
        self.omega_sine = float(gait.omega_sine_rad_s)
        self.case = case
        self.damping = 0.75 * (1.0 - case.restitution**2)

    def profile(self, t: float) -> tuple[float, float, float]:
        """(f_x [N], f_y [N], ω [rad/s]) at ``t`` [s]."""
        knots = self.knots
        tau = t
        if self.period > 0.0:
            tau = knots[0] + (t - knots[0]) % self.period
        if tau <= knots[0]:
            i, s = 0, 0.0
        elif tau >= knots[-1]:
            i, s = len(knots) - 2, 1.0
        else:
            i = bisect.bisect_right(knots, tau) - 1
            s = (tau - knots[i]) / (knots[i + 1] - knots[i])
        h = knots[i + 1] - knots[i]
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = (s**3 - 2 * s**2 + s) * h
        h01 = -2 * s**3 + 3 * s**2
        h11 = (s**3 - s**2) * h
        fx, fy, omega = (h00 * v[i] + h10 * d[i] + h01 * v[i + 1] + h11 * d[i + 1]
                         for v, d in zip(self.values, self.slopes, strict=True))
        if self.omega_sine != 0.0 and self.period > 0.0:
            omega += self.omega_sine * math.sin(2.0 * math.pi * t / self.period)
        return fx, fy, omega

    def friction(self, v: float) -> float:
        """Signed friction coefficient μ(v) [-]."""
        c = self.case
        if c.friction_law == FRICTION_LAWS["none"]:
            return 0.0
        direction = math.tanh(v / c.regularization_velocity_m_s)
        if c.friction_law == FRICTION_LAWS["coulomb"]:
            return c.friction_dynamic * direction
        ratio = v / c.stribeck_velocity_m_s
        return (c.friction_dynamic
                + (c.friction_static - c.friction_dynamic) * math.exp(-ratio * ratio)) * direction

    def rhs(self, t: float, s: np.ndarray, impact_v: float) -> list[float]:
        """d/dt (x, y, ẋ, ẏ) with the episode's impact velocity ``impact_v`` (0: none)."""
        c = self.case
        x, y, vx, vy = s
        r = math.sqrt(x * x + y * y)
        nx, ny = (x / r, y / r) if r > 0.0 else (0.0, 1.0)
        tx, ty = -ny, nx
        delta = r - c.clearance_m
        rate = nx * vx + ny * vy
        fx, fy, omega = self.profile(t)
        fn = ft = 0.0
        if delta > 0.0:
            iv = max(impact_v if impact_v > 0.0 else rate, c.impact_velocity_floor_m_s)
            fn = max(c.stiffness * delta * math.sqrt(delta) * (1.0 + self.damping * rate / iv),
                     0.0)
            ft = self.friction(tx * vx + ty * vy + c.head_radius_m * omega) * fn
        m = c.head_mass_kg
        return [vx, vy, (fx - fn * nx - ft * tx) / m,
                (fy - fn * ny - ft * ty) / m - c.gravity_m_s2]

    def breakpoints(self, t_end: float) -> list[float]:
        """Profile knots in (0, t_end) and the ends."""
        points = [0.0]
        if self.period > 0.0:
            for cycle in range(int(math.ceil(t_end / self.period)) + 1):
                for knot in self.knots:
                    tb = cycle * self.period + knot - self.knots[0]
                    if points[-1] + 1e-12 < tb < t_end:
                        points.append(tb)
        else:
            points += [t for t in self.knots if 0.0 < t < t_end]
        return [*points, t_end]

    def solve(self, t_end: float, method: str, rtol: float, atol: np.ndarray,
              dense: bool) -> dict:
        """Integrate episode by episode and knot to knot with ``solve_ivp``.

        A terminal event on δ = 0 ends each piece: entering contact, δ̇⁻ is set to the
        (floored) penetration rate at the located onset and held; leaving, it is cleared.
        """
        t, state, impact_v = 0.0, np.array(self.case.initial_state), 0.0
        stops = self.breakpoints(t_end)
        stop = 1
        pieces, nfev, steps, impacts = [], 0, 0, 0
        clearance = self.case.clearance_m

        def gap(_t: float, s: np.ndarray) -> float:
            return math.hypot(s[0], s[1]) - clearance

        gap.terminal = True
        start = time.perf_counter()
        while stop < len(stops):
            gap.direction = 1.0 if impact_v == 0.0 else -1.0
            iv = impact_v
            sol = solve_ivp(lambda tt, s, iv=iv: self.rhs(tt, s, iv), (t, stops[stop]), state,
                            method=method, rtol=rtol, atol=atol, events=gap,
                            dense_output=dense)
            if sol.status < 0:
                raise RuntimeError(f"solve_ivp failed: {sol.message}")
            nfev += sol.nfev
            steps += sol.t.size - 1
            if dense:
                pieces.append((t, float(sol.t[-1]), sol.sol))
            t, state = float(sol.t[-1]), sol.y[:, -1].copy()
            if sol.status == 1:  # contact onset or separation
                if impact_v == 0.0:
                    r = math.hypot(state[0], state[1])
                    rate = (state[0] * state[2] + state[1] * state[3]) / r
                    impact_v = max(rate, self.case.impact_velocity_floor_m_s)
                    impacts += 1
                else:
                    impact_v = 0.0
            else:
                stop += 1
        return {"wall_s": time.perf_counter() - start, "nfev": nfev, "steps": steps,
                "impacts": impacts, "pieces": pieces}


def dense_values(pieces: list, times: np.ndarray) -> np.ndarray:
    """(x, y, ẋ, ẏ) at ``times`` from the dense outputs of :meth:`PlainModel.solve`."""
    out = np.full((times.size, 4), np.nan)
    for t0, t1, sol in pieces:
        inside = (times >= t0) & (times <= t1)
        if inside.any():
            out[inside] = sol(times[inside]).T
    return out


def errors(values: np.ndarray, reference: np.ndarray) -> tuple[float, float]:
    """Largest position [m] and velocity [m/s] error over the samples."""
    diff = np.abs(values - reference)
    return float(np.max(diff[:, :2])), float(np.max(diff[:, 2:]))


def scipy_figures(case: Case, numba_cycle: dict, scipy_window_s: float | None) -> dict:
    """scipy RK45 at matched accuracy, timed per case; see the module docstring.

    Parameters
    ----------
    case : Case
        The case.
    numba_cycle : dict
        The kernel's sampled figures from :func:`kernel_and_c` (the speed-up's baseline).
    scipy_window_s : float or None
        Time scipy on [0, this] only and scale by the kernel's step-attempt ratio; None
        times the whole case.

    Returns
    -------
    dict
        Errors of the kernel and of each scipy trial against the reference, the chosen
        tolerance, scipy's timing [s], steps and the per-case speed-up.
    """
    model = PlainModel(case)
    atol = np.array([case.atol_position_m] * 2 + [case.atol_velocity_m_s] * 2)
    window = dataclasses.replace(case, duration_s=ACCURACY_WINDOW_S)
    times = np.arange(window.n_samples) / window.sample_rate_hz
    wmodel = PlainModel(window)
    reference = wmodel.solve(ACCURACY_WINDOW_S, "DOP853", REFERENCE_RTOL,
                             atol * REFERENCE_ATOL_FACTOR, dense=True)
    ref_values = dense_values(reference["pieces"], times)
    kernel_run = run_numba(window, times.size)
    kernel_err = errors(kernel_run.out[:, :4], ref_values)
    trials = []
    chosen = None
    for factor in SCIPY_RTOL_FACTORS:
        trial = wmodel.solve(ACCURACY_WINDOW_S, "RK45", case.rtol * factor, atol * factor,
                             dense=True)
        err = errors(dense_values(trial["pieces"], times), ref_values)
        trials.append({"tolerance_factor": factor, "position_error_m": err[0],
                       "velocity_error_m_s": err[1], "steps": trial["steps"]})
        if err[0] <= kernel_err[0] and err[1] <= kernel_err[1]:
            chosen = trials[-1]
            break
    if chosen is None:
        chosen = trials[-1]
    factor = chosen["tolerance_factor"]
    span = case.duration_s if scipy_window_s is None else min(scipy_window_s, case.duration_s)
    timed = model.solve(span, "RK45", case.rtol * factor, atol * factor, dense=False)
    scale = 1.0
    if span < case.duration_s:
        part = run_numba(dataclasses.replace(case, duration_s=span), 0)
        part_attempts = int(part.counters[k.C_ACCEPTED] + part.counters[k.C_REJECTED])
        scale = (numba_cycle["accepted_steps"] + numba_cycle["rejected_steps"]) / part_attempts
    per_case = timed["wall_s"] * scale
    return {
        "accuracy_window_s": ACCURACY_WINDOW_S,
        "reference": f"solve_ivp DOP853 rtol={REFERENCE_RTOL:g}, "
                     f"atol=kernel atol x {REFERENCE_ATOL_FACTOR:g}",
        "kernel_position_error_m": kernel_err[0],
        "kernel_velocity_error_m_s": kernel_err[1],
        "trials": trials,
        "matched": bool(chosen["position_error_m"] <= kernel_err[0]
                        and chosen["velocity_error_m_s"] <= kernel_err[1]),
        "tolerance_factor": factor,
        "rtol": case.rtol * factor,
        "position_error_m": chosen["position_error_m"],
        "velocity_error_m_s": chosen["velocity_error_m_s"],
        "timed_span_s": span,
        "timed_wall_s": timed["wall_s"],
        "scaled_by_kernel_steps": scale,
        "per_case_wall_s": per_case,
        "steps": timed["steps"],
        "rhs_evaluations": timed["nfev"],
        "impacts": timed["impacts"],
        "us_per_step": timed["wall_s"] / max(timed["steps"], 1) * 1e6,
        "speedup": per_case / numba_cycle["numba_wall_s"],
    }


# --- report ---------------------------------------------------------------------------


def table(fig: dict) -> str:
    """The figures as a plain-text table."""
    s = fig["kernel"]["sampled"]
    n = fig["kernel"]["no_output"]
    lines = [
        f"hipstudy kernel benchmark: default case, {fig['duration_s']:g} s "
        f"(one gait cycle), {fig['sample_rate_hz']:g} Hz output; best of {fig['repeats']}",
        f"C flags: {fig['c_flags']}",
        f"{'':34}{'numba':>14}{'C (gcc -O3)':>14}{'numba/C':>10}",
    ]

    for name, entry in (("with 50 kHz sampling", s), ("without output", n)):
        lines.append(f"-- {name}")
        for label, key, scale, fmt in (("  wall time [ms]", "wall_s", 1e3, ".1f"),
                                       ("  ns per step attempt", "ns_per_step", 1.0, ".0f"),
                                       ("  ns per RHS evaluation", "ns_per_rhs", 1.0, ".1f")):
            c_value = entry.get(f"c_{key}")
            c_text = "-" if c_value is None else format(c_value * scale, fmt)
            ratio = "-" if c_value is None else f"{entry[f'numba_{key}'] / c_value:.2f}"
            lines.append(f"{label:34}{format(entry[f'numba_{key}'] * scale, fmt):>14}"
                         f"{c_text:>14}{ratio:>10}")
    lines.append(f"steps: accepted {s['accepted_steps']}, rejected {s['rejected_steps']}, "
                 f"RHS evaluations {s['rhs_evaluations']} (sampled), "
                 f"{n['rhs_evaluations']} (no output)")
    if "same_steps" in s:
        lines.append(
            f"C vs numba: same steps {s['same_steps'] and n['same_steps']} (C accepted "
            f"{s['c_accepted_steps']}, rejected {s['c_rejected_steps']}); max sample "
            f"difference {s['max_sample_difference']:.3g}, max final-state difference "
            f"{s['max_state_difference']:.3g}")
        lines.append(f"numba/C per step: {s['numba_over_c']:.2f} sampled, "
                     f"{n['numba_over_c']:.2f} no output (target <= 1.3)")
    comp = fig.get("compile")
    if comp:
        lines.append(
            f"compile: cold {comp['cold_first_result_s']:.1f} s from launch to first result "
            f"(target <= 20 s), warm {comp['warm_first_result_s']:.2f} s (target <= 2 s); "
            f"of which importing hipstudy {comp['cold_import_s']:.2f} / "
            f"{comp['warm_import_s']:.2f} s and the first integrate() call (compile or cache "
            f"load) {comp['cold_first_call_s']:.2f} / {comp['warm_first_call_s']:.2f} s")
    sp = fig.get("scipy")
    if sp:
        lines.append(
            f"accuracy on [0, {sp['accuracy_window_s']:g}] s vs {sp['reference']}: kernel "
            f"|dq| {sp['kernel_position_error_m']:.2e} m, |dv| "
            f"{sp['kernel_velocity_error_m_s']:.2e} m/s; scipy RK45 at rtol {sp['rtol']:.2g} "
            f"(kernel tolerances x {sp['tolerance_factor']:g}) |dq| "
            f"{sp['position_error_m']:.2e} m, |dv| {sp['velocity_error_m_s']:.2e} m/s"
            + ("" if sp["matched"] else "  (NOT matched: loosest tried is still less accurate)"))
        how = ("the whole cycle" if sp["scaled_by_kernel_steps"] == 1.0 else
               f"[0, {sp['timed_span_s']:g}] s, scaled x {sp['scaled_by_kernel_steps']:.2f} "
               "by the kernel's step count")
        lines.append(
            f"scipy solve_ivp RK45 (plain-Python RHS, no dense output), timed on {how}: "
            f"{sp['per_case_wall_s']:.1f} s per case, {sp['steps']} steps, "
            f"{sp['us_per_step']:.0f} us/step")
        lines.append(f"speed-up numba vs scipy per case: {sp['speedup']:.0f}x (target >= 100)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the table (or JSON with ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats (best of)")
    parser.add_argument("--scipy-window", type=float, default=None, metavar="SECONDS",
                        help="time scipy on [0, SECONDS] only and scale by the kernel's "
                             "step count (default: the whole cycle)")
    parser.add_argument("--skip", nargs="*", default=[], choices=["c", "compile", "scipy"],
                        help="parts to leave out")
    args = parser.parse_args(argv)
    # One gait cycle of the default case (the default run simulates 5 of them).
    case = build_case(compose(["solver.cycles=1"]))
    fig = {"duration_s": case.duration_s, "sample_rate_hz": case.sample_rate_hz,
           "repeats": args.repeats, "c_flags": " ".join(C_FLAGS)}
    fig["kernel"] = kernel_and_c(case, args.repeats, with_c="c" not in args.skip)
    if "compile" not in args.skip:
        fig["compile"] = compile_times()
    if "scipy" not in args.skip:
        fig["scipy"] = scipy_figures(case, fig["kernel"]["sampled"], args.scipy_window)
    print(json.dumps(fig, indent=2) if args.json else table(fig))
    return 0


if __name__ == "__main__":
    sys.exit(main())
