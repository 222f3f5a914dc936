"""The C mirrors of the kernels take the numba kernels' steps: benchmarks/c/hip_rkf45.c
the planar one's, benchmarks/c/hip_spatial_rkf45.c the spatial one's (plain path).

The benchmarks' numba/C ratios mean something only while both run the same algorithm;
these tests fail as soon as one of them changes without the other (issues #14, #16).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import shutil
from pathlib import Path

import numpy as np
import pytest

from hipstudy.config import build_case, compose
from hipstudy.config.spatial_case import build_spatial_case
from hipstudy.solver import kernel as k
from hipstudy.solver import spatial_kernel as sk

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
WINDOW_S = 0.2
"""The default case's first 0.2 s: the impact, the first load peak and stick-slip (~35 000
steps), long enough that any difference in the step control shows."""
SPATIAL_CASES = {
    "default": ([], 0.2),
    "rim": (["implant.inclination_deg=65", "gait.microseparation_mm=1.0"], 1.0),
}
"""Spatial cases (``model=spatial`` plus these keys) and durations [s]. ``default``: the
first 0.2 s of the default spatial case (α 45°, β 15°, three rotations; ~48 000 step
attempts in the cap, the blend band not reached). ``rim``: one whole gait cycle at α 65°
with 1 mm microseparation (~80 000 attempts, 14 contact onsets): the separation spring
on from 0.62 to 0.97 s (its ramps and plateau), the loaded head in the stiffness blend
band for 60 % of the samples and on the rim fillet for 35 %: the cap, blend and rim
branches of the contact law and the spring all run."""

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc is not installed")


def _benchmark_module(name: str = "kernel"):
    """``benchmarks/<name>.py`` as a module (the benchmarks are scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(f"hipstudy_{name}_benchmark",
                                                  BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_c_mirror_takes_the_same_steps_and_samples(tmp_path: Path) -> None:
    bench = _benchmark_module()
    case = dataclasses.replace(build_case(compose([])), duration_s=WINDOW_S)
    n_samples = case.n_samples
    numba_run = bench.run_numba(case, n_samples)
    _, c_run = bench.run_c(bench.build_c(tmp_path), case, n_samples)
    counters = (k.C_ACCEPTED, k.C_REJECTED, k.C_RHS, k.C_IMPACTS)
    assert [int(c_run.counters[i]) for i in counters] == \
        [int(numba_run.counters[i]) for i in counters]
    # Same arithmetic in the same order (-ffp-contract=off): bit-identical, not close.
    np.testing.assert_array_equal(c_run.out, numba_run.out)
    np.testing.assert_array_equal(c_run.state, numba_run.state)


@pytest.fixture(scope="module")
def spatial_mirror(tmp_path_factory: pytest.TempPathFactory):
    """The spatial benchmark module and its C mirror, compiled once for both cases."""
    bench = _benchmark_module("spatial_kernel")
    return bench, bench.build_spatial_c(tmp_path_factory.mktemp("spatial-c"))


@pytest.mark.parametrize("name", sorted(SPATIAL_CASES))
def test_spatial_c_mirror_takes_the_same_steps_and_samples(spatial_mirror, name: str) -> None:
    bench, lib = spatial_mirror
    keys, duration = SPATIAL_CASES[name]
    case = build_spatial_case(compose(["model=spatial", *keys])).replace(duration_s=duration)
    numba_run = bench.run_spatial_numba(case, case.n_samples)
    _, c_run = bench.run_spatial_c(lib, case, case.n_samples)
    # The whole counter vector: accepted, rejected, RHS evaluations, onsets, samples written.
    np.testing.assert_array_equal(c_run.counters, numba_run.counters)
    if name == "rim":  # the case does what it is here for
        column = {c: numba_run.out[:, sk.CHANNELS.index(c)] for c in sk.CHANNELS}
        on_rim = (column["rim_contact"] == 1.0) & (column["normal_force"] > 0.0)
        assert on_rim.mean() > 0.2  # measured 0.35
        assert column["load_z"].max() > 0.0  # the separation spring pulled
    # Same arithmetic in the same order (-ffp-contract=off): bit-identical, not close.
    np.testing.assert_array_equal(c_run.out, numba_run.out)
    np.testing.assert_array_equal(c_run.state, numba_run.state)
