"""Static Hertz: a constant load settles the head at δ = (F/K)^(2/3), F = load - m g."""

import numpy as np
import pytest

from tests.solver.cases import run_case

DURATION_S = 0.03
SETTLED_FROM_S = 0.02  # the impact transient decays with e-folding time ~0.1 ms (c_e = 0.9)


@pytest.mark.parametrize("cup_radius_mm", [25.0, 14.0])
@pytest.mark.parametrize("load_n", [300.0, 1000.0, 3000.0])
def test_settled_mean_penetration_is_hertz(cup_radius_mm, load_n):
    ds, case = run_case([
        "friction=none", "gait=constant", f"gait.load_n={load_n}",
        f"implant.cup_radius_mm={cup_radius_mm}", f"solver.duration_s={DURATION_S}",
    ])
    settled = ds["time"].values >= SETTLED_FROM_S
    penetration = ds["penetration"].values[settled]
    # The load pushes the head into the dome (+y), gravity pulls it away: the contact
    # carries F = load - m g (m g = 2.5 N for the 25 mm cup, 0.44 N for the 14 mm cup).
    force = load_n - case.head_mass_kg * case.gravity_m_s2
    hertz = (force / case.stiffness) ** (2.0 / 3.0)
    # Settled: the residual oscillation is < 1e-6 of δ (measured), so the mean equals the
    # static value to second order in it; the solver's position error (rtol · c ≈ 5e-11 m)
    # is < 1e-4 of δ. The spec asks 1 %; 1e-4 is asserted (measured ≤ 2e-8), tight enough
    # to see the m g term, (2/3) m g / F of δ: 0.56 % at 300 N and 0.056 % at 3000 N in the
    # 25 mm cup.
    assert penetration.std() < 1e-4 * hertz
    assert penetration.mean() == pytest.approx(hertz, rel=1e-4)
    assert np.all(ds["in_contact"].values[settled])
