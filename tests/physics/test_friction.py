"""Friction laws μ(v): limits, symmetry and the Stribeck peak."""

import math

import numpy as np
import pytest

from hipstudy.physics.friction import FRICTION_LAWS, friction_coefficient

MU_S, MU_D, V_S, V_EPS = 0.15, 0.10, 0.01, 0.001  # the `dry` case


def mu(v, law):
    return friction_coefficient(v, FRICTION_LAWS[law], MU_S, MU_D, V_S, V_EPS)


def test_none_is_frictionless():
    assert all(mu(v, "none") == 0.0 for v in (-1.0, 0.0, 1e-4, 1.0))


@pytest.mark.parametrize("law", ["coulomb", "stribeck"])
def test_laws_are_odd_and_vanish_at_rest(law):
    assert mu(0.0, law) == 0.0
    for v in (1e-5, 1e-3, 0.02, 1.0):
        assert mu(-v, law) == -mu(v, law)  # exactly: tanh and v² are odd/even


def test_coulomb_saturates_at_the_dynamic_coefficient():
    # tanh(v/v_ε) = 1 - 2e^{-2v/v_ε}: at v = 50 v_ε the gap to μ_d is 1e-44, below rounding.
    assert mu(50 * V_EPS, "coulomb") == pytest.approx(MU_D, rel=1e-15)
    assert mu(0.5 * V_EPS, "coulomb") == pytest.approx(MU_D * math.tanh(0.5), rel=1e-15)


def test_stribeck_limits():
    # Fast sliding (v = 10 v_s): exp(-100) ≈ 4e-44, so μ is μ_d to rounding.
    assert mu(10 * V_S, "stribeck") == pytest.approx(MU_D, rel=1e-15)
    # v_ε ≪ v ≪ v_s: with v_ε = 1e-6 m/s and v = 1e-5 m/s, tanh(10) = 1 - 4e-9 and
    # μ ≈ μ_s - (μ_s - μ_d)(v/v_s)² = 0.15 - 5e-8 (next term 1e-12 relative).
    v = 1e-5
    value = friction_coefficient(v, FRICTION_LAWS["stribeck"], MU_S, MU_D, V_S, 1e-6)
    assert value == pytest.approx(MU_S - (MU_S - MU_D) * (v / V_S) ** 2, rel=1e-7)
    # At the Stribeck velocity the static excess has decayed by 1/e.
    expected = (MU_D + (MU_S - MU_D) / math.e) * math.tanh(V_S / V_EPS)
    assert mu(V_S, "stribeck") == pytest.approx(expected, rel=1e-14)


def test_stribeck_never_exceeds_the_static_coefficient_and_falls_to_dynamic():
    v = np.linspace(0.0, 0.1, 10001)
    values = np.array([mu(x, "stribeck") for x in v])
    assert values.max() <= MU_S
    # With v_s/v_ε = 10 the tanh ramp and the Stribeck decay overlap: the peak is 0.1452
    # (97 % of μ_s) near 3 v_ε, so a static friction well above μ_d is available.
    assert values.max() > 0.96 * MU_S
    peak = int(np.argmax(values))
    # Past the peak the coefficient decreases monotonically to μ_d (velocity weakening).
    assert np.all(np.diff(values[peak:]) <= 1e-15)
    assert values[-1] == pytest.approx(MU_D, rel=1e-12)
