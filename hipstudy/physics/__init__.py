"""Physics of the planar CoC hip model: geometry, contact, friction and gait profiles.

Pure functions with SI units; the numba kernel calls the scalar laws in
:mod:`hipstudy.physics.contact` and :mod:`hipstudy.physics.friction` directly.
"""

from hipstudy.physics.geometry import (
    contact_stiffness,
    effective_modulus,
    effective_radius,
    solid_head_mass,
)

__all__ = ["contact_stiffness", "effective_modulus", "effective_radius", "solid_head_mass"]
