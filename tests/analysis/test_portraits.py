"""Phase-portrait pairs and the trajectory in the clearance circle."""

import numpy as np
import pytest

from hipstudy.analysis.portraits import phase_portraits, trajectory_in_clearance


def test_phase_portraits_pair_rates_with_accelerations():
    a = np.arange(4.0)
    portraits = phase_portraits(a, 2 * a, 3 * a, 4 * a, 5 * a, 6 * a)
    assert set(portraits) == {"penetration", "vertical", "horizontal"}
    np.testing.assert_array_equal(portraits["vertical"][0], 3 * a)
    np.testing.assert_array_equal(portraits["horizontal"][1], 6 * a)


def test_phase_portrait_shapes_must_match():
    with pytest.raises(ValueError, match="penetration"):
        phase_portraits(np.zeros(3), np.zeros(4), *(np.zeros(3),) * 4)


def test_trajectory_is_normalised_by_the_clearance():
    clearance = 5e-5
    traj = trajectory_in_clearance(np.array([0.0, 5e-5]), np.array([4.99e-5, 0.0]), clearance)
    np.testing.assert_allclose(traj.x, [0.0, 1.0])
    np.testing.assert_allclose(traj.y, [0.998, 0.0])
    # The circle is the clearance boundary: unit radius, closed.
    np.testing.assert_allclose(np.hypot(traj.circle_x, traj.circle_y), 1.0)
    assert traj.circle_x[0] == pytest.approx(traj.circle_x[-1])
