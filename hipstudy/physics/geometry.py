"""Geometry and material of a sphere in a conforming spherical cup (internal contact)."""

import math


def effective_modulus(
    youngs_modulus_head_pa: float,
    poisson_head: float,
    youngs_modulus_cup_pa: float,
    poisson_cup: float,
) -> float:
    r"""Effective contact modulus E* [Pa].

    .. math:: \frac{1}{E^*} = \frac{1-\nu_j^2}{E_j} + \frac{1-\nu_b^2}{E_b}
    """
    return 1.0 / (
        (1.0 - poisson_head**2) / youngs_modulus_head_pa
        + (1.0 - poisson_cup**2) / youngs_modulus_cup_pa
    )


def effective_radius(head_radius_m: float, cup_radius_m: float) -> float:
    r"""Effective radius R* [m] of a head inside a cup (internal contact).

    .. math:: R^* = \frac{R_j R_b}{R_b - R_j}

    The minus sign is what makes a conforming CoC joint so stiff: R* is of the
    order of metres for a 50 µm clearance.
    """
    return head_radius_m * cup_radius_m / (cup_radius_m - head_radius_m)


def contact_stiffness(effective_modulus_pa: float, effective_radius_m: float) -> float:
    r"""Hertz generalised stiffness K [N/m^1.5] of sphere-in-cup contact.

    .. math:: K = \tfrac{4}{3} E^* \sqrt{R^*}

    References
    ----------
    Lankarani, H. M. & Nikravesh, P. E. (1990). A contact force model with hysteresis
    damping for impact analysis of multibody systems. J. Mech. Des. 112, 369-376.
    """
    return 4.0 / 3.0 * effective_modulus_pa * math.sqrt(effective_radius_m)


def solid_head_mass(head_radius_m: float, density_kg_m3: float) -> float:
    r"""Mass [kg] of a solid sphere: :math:`\rho \tfrac{4}{3}\pi R_j^3`."""
    return density_kg_m3 * 4.0 / 3.0 * math.pi * head_radius_m**3
