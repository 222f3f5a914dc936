"""The model's named options and their kernel codes, importable without numba or scipy:
the config validation checks them in the driver, which runs no kernel."""

FRICTION_LAWS = {"none": 0, "coulomb": 1, "stribeck": 2}
"""``friction.law`` names and the codes the kernels branch on
(:mod:`hipstudy.physics.friction`)."""
GAIT_NAMES = ("iso14242_1", "constant", "csv")
"""The gait profiles (``gait.name``): :func:`~hipstudy.physics.gait.iso14242_1_profile`,
:func:`~hipstudy.physics.gait.constant_profile`, :func:`~hipstudy.physics.gait.csv_profile`;
:func:`hipstudy.config.case.build_gait` dispatches on them."""
RIM_CONTACT_LAWS = ("point", "elliptic")
"""Rim laws of the spatial model (``implant.rim_contact``, :mod:`hipstudy.physics.spatial`):
``point`` (SPEC §10 literally, R* = R_j r_e/(R_j + r_e), ellipticity neglected) or
``elliptic`` (Hertz elliptical contact with both principal relative curvatures of head and
fillet)."""
