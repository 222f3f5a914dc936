"""Restitution: the kernel's rebound/approach speed ratio vs a precise 1-D integration.

The Lankarani-Nikravesh law m δ̈ = -K δ^{3/2} (1 + 3(1 - c_e²)/4 · δ̇/δ̇⁻) does not return
exactly c_e: the ratio depends on c_e only (scale δ by (m δ̇⁻²/K)^{2/5} and t by δ/δ̇⁻ and
K, m, δ̇⁻ drop out) and approximates c_e well only near 1 (0.913 for 0.9, 0.847 for 0.8).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tests.solver.cases import run_case

CLEARANCE_M = 0.05e-3


def reference_ratio(restitution, stiffness=1.0, mass=1.0, impact_v=1.0):
    """Rebound/approach speed ratio of one 1-D LN impact (solve_ivp, rtol 1e-12, event)."""
    damping = 0.75 * (1.0 - restitution**2)
    scale_m = (mass * impact_v**2 / stiffness) ** 0.4

    def rhs(_, state):
        delta, rate = state
        force = stiffness * max(delta, 0.0) ** 1.5 * (1.0 + damping * rate / impact_v)
        return [rate, -max(force, 0.0) / mass]

    def separation(_, state):
        return state[0]

    separation.terminal = True
    separation.direction = -1
    sol = solve_ivp(rhs, (0.0, 20.0 * scale_m / impact_v), [0.0, impact_v], method="DOP853",
                    rtol=1e-12, atol=[1e-16 * scale_m, 1e-14 * impact_v], events=separation)
    assert sol.status == 1  # separated
    return -sol.y_events[0][0][1] / impact_v


@pytest.mark.parametrize(("restitution", "expected"), [(0.9, 0.913), (0.8, 0.847)])
def test_reference_ratio_depends_on_restitution_only(restitution, expected):
    ratio = reference_ratio(restitution)
    assert ratio == pytest.approx(expected, abs=5e-4)  # the quoted 3-digit values
    # K, m, δ̇⁻ of the default head (and other scales) give the same ratio: scale invariance
    # to the integration tolerance (1e-12 relative, 1e-10 asserted).
    for stiffness, mass, impact_v in [(9.6e11, 0.259, 0.05), (5.4e11, 0.045, 0.01),
                                      (1e3, 7.0, 3.0)]:
        assert reference_ratio(restitution, stiffness, mass, impact_v) == pytest.approx(
            ratio, rel=1e-10)


@pytest.mark.parametrize("restitution", [0.9, 0.8])
@pytest.mark.parametrize(("speed_m_s", "extra"), [
    (0.05, []), (0.01, []), (0.1, []),
    (0.05, ["implant.cup_radius_mm=14"]),  # other K and m
    (0.05, ["implant.head_mass_kg=1.0"]),  # other m
])
def test_kernel_rebound_ratio_matches_the_reference(restitution, speed_m_s, extra):
    ds, _ = run_case([
        "friction=none", "gait=constant", "gait.load_n=0", "gravity_m_s2=0",
        "initial.x_mm=0", "initial.y_mm=0", f"initial.vy_m_s={speed_m_s}",
        f"contact.restitution={restitution}",
        f"solver.duration_s={1.5 * CLEARANCE_M / speed_m_s!r}",  # one impact at the dome
        *extra,
    ])
    contact = ds["in_contact"].values
    assert ds["n_impacts"].item() == 1
    first = int(np.argmax(contact))
    after = first + int(np.argmax(~contact[first:]))
    assert after > first and not contact[after:].any()
    # Free flight with no forces: the speeds before and after are constants. The samples in
    # the step that crosses the contact exit come from a quintic Hermite across a point
    # where the trajectory is only C² (f_n ∝ δ^{3/2}): 1e-6 relative there (measured), so
    # the rebound speed is read at the end of the run and the others checked to 1e-5.
    approach = ds["vy"].values[0]
    rebound = -ds["vy"].values[after:]
    np.testing.assert_allclose(rebound, rebound[-1], rtol=1e-5)
    # The spec asks 1 %; 1e-3 is asserted (measured ≤ 4e-5 at the default rtol = 1e-6:
    # each of the ~20 contact steps commits a relative velocity error of order rtol).
    assert rebound[-1] / approach == pytest.approx(reference_ratio(restitution), rel=1e-3)
    assert np.all(ds["vx"].values == 0.0)  # a head-on impact stays on the axis
