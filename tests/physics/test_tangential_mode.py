"""The head's tangential mode: a pendulum of length c + δ under the load.

Displaced along the cup wall under a constant load F (no friction), the head swings about
the cup centre like a pendulum of length L = c + δ_static in a "gravity" F/m, so

    f = (1 / 2π) sqrt(F_eff / (m L)) · (1 - θ0²/16 + ...),   F_eff = F - m g,

with the finite-amplitude correction for amplitude θ0. This mode is the squeak: it is why
the squeak frequency rises with the load through the gait cycle and with a smaller,
lighter head (m ∝ R³) or a smaller clearance.
"""

import numpy as np
import pytest

import hipstudy

CLEARANCE_M = 5e-5
AMPLITUDE_RAD = 0.02


def _zero_crossing_frequency(t, x):
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    t_cross = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    return (t_cross.size - 1) / (t_cross[-1] - t_cross[0])


@pytest.mark.parametrize(("load_n", "cup_radius_mm"), [(300.0, 25), (3000.0, 25), (1000.0, 14)])
def test_tangential_frequency_is_the_load_pendulum(load_n, cup_radius_mm):
    x0_mm = float(CLEARANCE_M * 1e3 * np.sin(AMPLITUDE_RAD))
    y0_mm = float(CLEARANCE_M * 1e3 * np.cos(AMPLITUDE_RAD))
    ds = hipstudy.simulate(
        ["gait=constant", f"gait.load_n={load_n}", "friction=none",
         f"implant.cup_radius_mm={cup_radius_mm}", "solver.duration_s=0.03",
         f"initial.x_mm={x0_mm!r}", f"initial.y_mm={y0_mm!r}"],
        analyse=False,
    )
    mass = ds.attrs["head_mass_kg"]
    load = load_n - mass * 9.81
    static_penetration = (load / ds.attrs["contact_stiffness_n_m1p5"]) ** (2 / 3)
    expected = (np.sqrt(load / (mass * (CLEARANCE_M + static_penetration))) / (2 * np.pi)
                * (1 - AMPLITUDE_RAD**2 / 16))
    measured = _zero_crossing_frequency(ds["time"].values, ds["x"].values)
    # Measured: agreement to ~1e-6 after the amplitude correction. 2e-5 allows for the
    # zero-crossing estimate over ~20-100 periods sampled at 50 kHz and the small radial
    # vibration the release excites (it starts at δ = 0, not at δ_static).
    assert measured == pytest.approx(expected, rel=2e-5)
