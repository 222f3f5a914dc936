"""Lankarani-Nikravesh normal force: Hertz limit, hysteresis damping, no adhesion."""

import pytest

from hipstudy.physics.contact import normal_force

K = 9.6e11  # N/m^1.5, the default implant's order of magnitude
DELTA = 1e-6  # m
V_IMPACT = 0.05  # m/s
HERTZ = K * DELTA**1.5
REL = 1e-14  # closed-form expressions: rounding only


def test_no_force_out_of_contact():
    assert normal_force(0.0, 1.0, V_IMPACT, K, 0.9) == 0.0
    assert normal_force(-1e-7, -1.0, V_IMPACT, K, 0.9) == 0.0


def test_hertz_force_at_rest_and_for_elastic_contact():
    assert normal_force(DELTA, 0.0, V_IMPACT, K, 0.9) == pytest.approx(HERTZ, rel=REL)
    # c_e = 1: no damping whatever the rate.
    assert normal_force(DELTA, 0.3, V_IMPACT, K, 1.0) == pytest.approx(HERTZ, rel=REL)


@pytest.mark.parametrize("restitution", [0.9, 0.8, 0.5])
def test_hysteresis_damping_term(restitution):
    # At δ̇ = ±δ̇⁻: f_n = K δ^{3/2} (1 ± 3(1 - c_e²)/4).
    damping = 0.75 * (1 - restitution**2)
    loading = normal_force(DELTA, V_IMPACT, V_IMPACT, K, restitution)
    unloading = normal_force(DELTA, -V_IMPACT, V_IMPACT, K, restitution)
    assert loading == pytest.approx(HERTZ * (1 + damping), rel=REL)
    assert unloading == pytest.approx(HERTZ * (1 - damping), rel=REL)


def test_force_is_clipped_at_zero_no_adhesion():
    # A fast separation (δ̇ = -20 δ̇⁻ at c_e = 0.9: bracket 1 - 2.85 < 0) gives 0, not a pull.
    assert normal_force(DELTA, -20 * V_IMPACT, V_IMPACT, K, 0.9) == 0.0
