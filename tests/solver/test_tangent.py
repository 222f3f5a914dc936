"""The tangent-linear equations: the kernel's Jacobian against finite differences."""

import numpy as np
import pytest

import hipstudy
from hipstudy.config import build_case
from hipstudy.solver import kernel as k
from hipstudy.solver.integrate import kernel_parameters


def _acceleration(case, p, profile, state, impact_v):
    x, y, vx, vy, iv = state
    out = k.right_hand_side(0.137, x, y, vx, vy, iv if impact_v else 0.0, p, *profile)
    return np.array(out[:2]), out


def _random_states(case, rng, n, depth_m):
    """States at penetration ``depth_m`` (negative: a gap), random direction and velocity."""
    angle = rng.uniform(-0.6, 0.6, n)
    r = case.clearance_m + depth_m
    v = rng.normal(0.0, 0.02, (n, 2))
    iv = rng.uniform(0.001, 0.05, n)
    return np.column_stack([r * np.sin(angle), r * np.cos(angle), v, iv])


@pytest.mark.parametrize("friction", ["dry", "coulomb", "none"])
@pytest.mark.parametrize("depth_m", [2e-6, 2e-7, -1e-6])
@pytest.mark.parametrize("episode", [True, False])
def test_jacobian_matches_central_differences(friction, depth_m, episode):
    case = build_case(hipstudy.compose([f"friction={friction}"]))
    p = kernel_parameters(case)
    profile = case.gait.kernel_arrays()
    jac = np.zeros((1, k.N_JACOBIAN))
    rng = np.random.default_rng(11)
    # Central-difference steps: 1e-3 of the depth in position (truncation ~ (1e-3)^2 of
    # the Hertz curvature δ^{-1/2}) and 1e-4 of 2 cm/s in velocity and δ̇⁻ (round-off of an
    # acceleration ~1e4 m/s^2 dominated by the load: 1e-16 · 1e4 / 2e-6 ~ 5e-7 m/s^2 per
    # m/s; smaller steps were measured to lose digits to it).
    steps = np.array([1e-3 * abs(depth_m)] * 2 + [2e-6] * 3)
    for state in _random_states(case, rng, 20, depth_m):
        _, out = _acceleration(case, p, profile, state, episode)
        x, y, vx, vy, iv = state
        k.acceleration_jacobian(x, y, vx, vy, iv if episode else 0.0, *out[2:8], p, jac, 0)
        analytic = jac[0].reshape(2, k.N_TANGENT)
        numeric = np.empty_like(analytic)
        for j in range(k.N_TANGENT):
            step = np.zeros(k.N_TANGENT)
            step[j] = steps[j]
            plus, _ = _acceleration(case, p, profile, state + step, episode)
            minus, _ = _acceleration(case, p, profile, state - step, episode)
            numeric[:, j] = (plus - minus) / (2.0 * step[j])
        # Compare each column in its own units, against the column's largest entry:
        # measured agreement <= 2e-7; 1e-5 leaves room for the difference's truncation where
        # the tanh regularisation (v_ε = 1 mm/s) curves strongly.
        # A column that vanishes (∂/∂v of a trial episode, whose δ̇⁻ = δ̇ cancels the
        # damping's rate dependence, beyond the Stribeck range) is compared against
        # (|a| + f_n/m) / (the variable's scale): the difference's round-off is ~1e-16 of
        # the force terms (which cancel against the load) over the step, ~1e-10 of that.
        acc, _ = _acceleration(case, p, profile, state, episode)
        force_scale = np.abs(acc).max() + out[4] / case.head_mass_kg
        char = np.array([abs(depth_m)] * 2 + [0.02] * 3)
        for j in range(k.N_TANGENT):
            scale = max(np.abs(numeric[:, j]).max(), 1e-4 * force_scale / char[j])
            assert np.abs(analytic[:, j] - numeric[:, j]).max() <= 1e-5 * scale + 1e-30, (
                j, analytic[:, j], numeric[:, j])
        if depth_m < 0:
            assert np.all(analytic == 0.0)  # out of contact: gravity and load only
