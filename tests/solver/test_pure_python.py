"""The compiled kernel and its pure-Python twin (NUMBA_DISABLE_JIT=1) give the same result."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hipstudy.config import build_case, compose
from hipstudy.solver.integrate import LyapunovSettings, integrate
from tests.solver.cases import run_case

REPO = Path(__file__).resolve().parents[2]
CHANNELS = ("x", "y", "vx", "vy", "ax", "ay", "penetration", "penetration_rate",
            "normal_force", "friction_force", "sliding_velocity")
COUNTERS = ("accepted_steps", "rejected_steps", "rhs_evaluations", "n_impacts")
CASES = {
    # Onset and sustained contact under the ISO load with dry friction and rotation.
    "default": ["solver.duration_s=0.003"],
    # Two frictional impacts and a separation, no load.
    "impacts": ["gait=constant", "gait.load_n=0", "initial.x_mm=0", "initial.y_mm=0.001",
                "initial.vx_m_s=0.05", "solver.duration_s=0.004"],
}
SCRIPT = """
import sys
import numpy as np
from tests.solver.test_pure_python import CASES, result, tangent_result
out = {name: result(overrides) for name, overrides in CASES.items()}
out["tangent"] = tangent_result()
np.savez(sys.argv[1], **out)
"""


def result(overrides):
    """Sampled channels followed by the counters, as one float array."""
    ds, _ = run_case(overrides)
    samples = np.column_stack([ds[c].values for c in CHANNELS]).ravel()
    return np.concatenate([samples, [float(ds[c].item()) for c in COUNTERS]])


def tangent_result():
    """The tangent path on the two impacts (two onset saltations and an exit): counters,
    the final tangent-driven state, the growth log and the exponents, as one float array."""
    case = build_case(compose(CASES["impacts"]))
    run = integrate(case, lyapunov=LyapunovSettings(interval_s=2e-4, exponents=2))
    counters = [run.accepted_steps, run.rejected_steps, run.rhs_evaluations, run.n_impacts]
    return np.concatenate([counters, run.state, run.renormalisation_times_s,
                           run.log_stretch.ravel(), run.lyapunov_exponents_per_s])


@pytest.fixture(scope="module")
def pure_python(tmp_path_factory):
    path = tmp_path_factory.mktemp("nojit") / "out.npz"
    env = dict(os.environ, NUMBA_DISABLE_JIT="1",
               PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]))
    subprocess.run([sys.executable, "-c", SCRIPT, str(path)], cwd=REPO, env=env, check=True,
                   capture_output=True, timeout=300)
    with np.load(path) as data:
        return {name: data[name] for name in [*CASES, "tangent"]}


@pytest.mark.parametrize("name", list(CASES))
def test_compiled_and_pure_python_kernels_agree(pure_python, name):
    compiled = result(CASES[name])
    twin = pure_python[name]
    n = len(COUNTERS)
    # The same algorithm takes the same steps: identical counters.
    np.testing.assert_array_equal(compiled[-n:], twin[-n:])
    a = compiled[:-n].reshape(-1, len(CHANNELS))
    b = twin[:-n].reshape(-1, len(CHANNELS))
    # Measured: bit-identical (every difference 0) since the kernel takes √δ with math.sqrt.
    # A compiled x**0.5 differed from CPython's pow in the last bit for ~0.1 % of arguments;
    # such a 1-ulp difference (~1e-20 m in y) at a contact sample is amplified by δ = r - c
    # (~7 digits cancel) and the stiff contact to ≤ 1e-11 of a channel's maximum, so the
    # bounds leave room for it: positions to 1e-13 c, every channel to 1e-9 of its maximum.
    clearance = 0.05e-3
    np.testing.assert_allclose(a[:, :2], b[:, :2], rtol=0, atol=1e-13 * clearance)
    scale = np.abs(a).max(axis=0)
    assert np.all(np.abs(a - b) <= 1e-9 * scale), np.max(np.abs(a - b) / scale, axis=0)


def test_tangent_path_compiled_and_pure_python_agree(pure_python):
    compiled = tangent_result()
    twin = pure_python["tangent"]
    # Same steps (the tangent vectors share the step control): identical counters.
    np.testing.assert_array_equal(compiled[:4], twin[:4])
    # Measured bit-identical; the bound allows the 1-ulp math-library differences the
    # sample check above describes, amplified by the contact, in every logged stretch.
    np.testing.assert_allclose(compiled[4:], twin[4:], rtol=1e-9, atol=1e-12)
