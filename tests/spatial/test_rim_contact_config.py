"""``implant.rim_contact`` is honoured from the config: the point and elliptic rim laws give
their own stiffness in the built case, and an unknown law is refused in one sentence."""

from __future__ import annotations

import math

import pytest

from hipstudy.config import compose
from hipstudy.config.spatial_case import build_spatial_case
from hipstudy.config.units import GPA_TO_PA, MM_TO_M
from hipstudy.config.validate import validate
from hipstudy.errors import ConfigError
from hipstudy.physics.geometry import effective_modulus
from hipstudy.physics.spatial import rim_stiffness, rim_stiffness_elliptic

IMPLANT = ["model=spatial", "implant.cup_radius_mm=25", "implant.clearance_mm=0.05",
           "implant.rim_radius_mm=1.5", "implant.coverage_deg=164"]
"""A non-default implant, so the expected stiffness can only come from these values."""


def expected(law: str) -> float:
    """K_rim from the physics functions, with the implant above in SI units."""
    mat = compose(IMPLANT).material
    youngs = mat.youngs_modulus_gpa * GPA_TO_PA
    modulus = effective_modulus(youngs, mat.poisson_ratio, youngs, mat.poisson_ratio)
    cup, fillet = 25 * MM_TO_M, 1.5 * MM_TO_M
    head = cup - 0.05 * MM_TO_M
    if law == "point":
        return rim_stiffness(modulus, head, fillet)
    return rim_stiffness_elliptic(modulus, head, cup, fillet, math.radians(164 / 2.0))


@pytest.mark.parametrize("law", ["point", "elliptic"])
def test_the_rim_law_of_the_config_sets_the_rim_stiffness(law):
    case = build_spatial_case(compose([*IMPLANT, f"implant.rim_contact={law}"]))
    assert case.rim_contact == law
    assert case.stiffness_rim == expected(law)


def test_elliptic_is_the_default_and_differs_from_the_point_law():
    default = build_spatial_case(compose(IMPLANT))
    assert default.rim_contact == "elliptic"
    assert default.stiffness_rim == expected("elliptic")
    assert expected("elliptic") > 10.0 * expected("point")


def test_an_unknown_rim_law_is_one_sentence():
    with pytest.raises(ConfigError) as err:
        validate(compose([*IMPLANT, "implant.rim_contact=bad"]))
    assert str(err.value) == "implant.rim_contact=bad: must be one of point, elliptic."
