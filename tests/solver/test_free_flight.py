"""Free flight: no load, no contact, gravity only → the head follows the parabola."""

import numpy as np

from tests.solver.cases import run_case

VX, VY = 0.005, 0.01  # m/s, launched from the cup centre
DURATION_S = 0.002  # peak height 5.1 µm, back to y = 0.4 µm; r stays < 12 µm ≪ c = 50 µm


def test_free_flight_follows_the_parabola():
    ds, case = run_case([
        "friction=none", "gait=constant", "gait.load_n=0", "initial.x_mm=0", "initial.y_mm=0",
        f"initial.vx_m_s={VX}", f"initial.vy_m_s={VY}", f"solver.duration_s={DURATION_S}",
    ])
    t = ds["time"].values
    g = case.gravity_m_s2
    assert np.all(ds["penetration"].values < -30e-6)  # never near the wall
    assert np.all(ds["normal_force"].values == 0.0) and ds["n_impacts"].item() == 0
    # RK of order >= 2 and the quintic Hermite dense output are exact for a quadratic
    # trajectory, so only rounding (~1e-20 m here) remains; the bound asserted is the
    # solver's own absolute position tolerance atol_position_m = 1e-12 m (and atol_velocity).
    np.testing.assert_allclose(ds["x"].values, VX * t, rtol=0, atol=case.atol_position_m)
    np.testing.assert_allclose(ds["y"].values, VY * t - 0.5 * g * t**2, rtol=0,
                               atol=case.atol_position_m)
    np.testing.assert_allclose(ds["vx"].values, VX, rtol=0, atol=case.atol_velocity_m_s)
    np.testing.assert_allclose(ds["vy"].values, VY - g * t, rtol=0,
                               atol=case.atol_velocity_m_s)
    # Accelerations come from the right-hand side: exactly (0, -g).
    assert np.all(ds["ax"].values == 0.0) and np.all(ds["ay"].values == -g)
    # The error estimate is zero in exact free flight, so the step grows to max_step_s at
    # once: about duration / max_step accepted steps (+ the ~5 growth steps from 1e-7 s).
    assert ds["accepted_steps"].item() <= DURATION_S / case.max_step_s + 6
