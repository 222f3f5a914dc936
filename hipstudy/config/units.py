"""Units carried by config key names: hipstudy names every dimensional key with its unit
(``cup_radius_mm``, ``duration_s``, ``band_hz``)."""

from __future__ import annotations

UNIT_SUFFIXES = (("_mm", "mm"), ("_m_s2", "m/s^2"), ("_m_s", "m/s"), ("_gpa", "GPa"),
                 ("_kg_m3", "kg/m^3"), ("_kg", "kg"), ("_hz", "Hz"), ("_deg", "deg"),
                 ("_n", "N"), ("_s", "s"), ("_m", "m"))
"""(name suffix, unit), longest suffixes of a unit family first."""
MM_TO_M = 1e-3
"""Metres per millimetre (config lengths in mm → SI)."""
M_TO_MM = 1e3
"""Millimetres per metre (SI → millimetres shown in figures)."""
GPA_TO_PA = 1e9
"""Pascals per gigapascal (config moduli in GPa → SI)."""


def key_unit(name: str) -> str:
    """The unit a key or column name carries (``implant.cup_radius_mm`` → ``mm``), or ''."""
    leaf = name.rsplit(".", 1)[-1]
    return next((unit for suffix, unit in UNIT_SUFFIXES if leaf.endswith(suffix)), "")
