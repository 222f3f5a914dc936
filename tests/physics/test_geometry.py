"""Geometry of a head in a conforming cup: E*, R* (internal contact), K and head mass."""

import math

import pytest

from hipstudy.config import build_case, compose
from hipstudy.physics.geometry import (
    contact_stiffness,
    effective_modulus,
    effective_radius,
    solid_head_mass,
)

# Default implant and alumina, written out by hand (SPEC §1 table).
E_PA, NU, RHO = 380e9, 0.26, 3980.0
R_CUP, CLEARANCE = 25e-3, 0.05e-3
R_HEAD = R_CUP - CLEARANCE
# Float rounding only: every quantity below is a closed-form expression of the inputs.
REL = 1e-12


def test_effective_modulus_of_two_alumina_bodies():
    # Identical bodies: 1/E* = 2 (1 - ν²)/E, i.e. E* = 203.78 GPa for alumina.
    expected = E_PA / (2.0 * (1.0 - NU**2))
    assert effective_modulus(E_PA, NU, E_PA, NU) == pytest.approx(expected, rel=REL)
    assert expected == pytest.approx(203.775e9, rel=1e-5)  # hand value, 5 digits


def test_effective_radius_uses_the_internal_contact_minus():
    # R* = R_j R_b / (R_b - R_j) = 24.95 mm * 25 mm / 0.05 mm = 12.475 m (not R_j R_b/(R_b+R_j)).
    assert effective_radius(R_HEAD, R_CUP) == pytest.approx(12.475, rel=REL)


def test_default_contact_stiffness_and_mass_reach_the_case():
    modulus = E_PA / (2.0 * (1.0 - NU**2))
    k_expected = 4.0 / 3.0 * modulus * math.sqrt(R_HEAD * R_CUP / CLEARANCE)
    assert contact_stiffness(modulus, 12.475) == pytest.approx(k_expected, rel=REL)
    assert k_expected == pytest.approx(9.5966e11, rel=1e-4)  # hand value, 5 digits
    case = build_case(compose())
    assert case.stiffness == pytest.approx(k_expected, rel=REL)
    mass = RHO * 4.0 / 3.0 * math.pi * R_HEAD**3
    assert solid_head_mass(R_HEAD, RHO) == pytest.approx(mass, rel=REL)
    assert case.head_mass_kg == pytest.approx(mass, rel=REL)
    assert case.head_radius_m == pytest.approx(R_HEAD, rel=REL)


def test_user_head_mass_overrides_the_solid_head():
    assert build_case(compose(["implant.head_mass_kg=0.1"])).head_mass_kg == 0.1


def test_stiffness_falls_with_cup_radius():
    # At fixed clearance R* ≈ R²/c, so K ∝ R: the 14 mm cup is ~(13.95*14)/(24.95*25) softer.
    k25 = build_case(compose()).stiffness
    k14 = build_case(compose(["implant.cup_radius_mm=14"])).stiffness
    assert k14 / k25 == pytest.approx(math.sqrt(13.95 * 14 / (24.95 * 25)), rel=REL)
