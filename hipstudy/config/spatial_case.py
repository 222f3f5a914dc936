"""A spatial-hip case (SPEC §10) in SI units: plain parameters for the spatial kernel.

:func:`build_spatial_case` derives one from a composed ``model=spatial`` config (the keys
of ``conf/model/spatial.yaml`` plus every planar key with its planar meaning);
:func:`spatial_case` builds one from the SPEC §1 defaults plus keyword overrides (tests,
benchmarks), deriving the stiffnesses, mass and rotation series.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from omegaconf import DictConfig

from hipstudy.config.case import (
    CaseSettings,
    build_gait,
    cap_geometry,
    contact_settings,
    solver_settings,
)
from hipstudy.config.identity import resolved_case_id
from hipstudy.config.units import GPA_TO_PA, MM_TO_M
from hipstudy.config.validate import validate
from hipstudy.physics.gait import GaitProfile, iso14242_1_profile
from hipstudy.physics.geometry import (
    contact_stiffness,
    effective_modulus,
    effective_radius,
    solid_head_mass,
)
from hipstudy.physics.options import FRICTION_LAWS, RIM_CONTACT_LAWS
from hipstudy.physics.spatial import (
    cup_pole,
    iso14242_1_rotations,
    rim_stiffness,
    rim_stiffness_elliptic,
)


@dataclass(frozen=True, eq=False)
class SpatialCase(CaseSettings):
    """One spatial case, every quantity in SI units.

    Attributes
    ----------
    cup_radius_m, clearance_m, fillet_radius_m : float
        R_b, c = R_b − R_j and the rim fillet radius r_e [m].
    half_opening_rad : float
        θ_c, half the cup's angular coverage [rad].
    inclination_rad, anteversion_rad : float
        Radiographic α and β (Murray 1993) [rad].
    rim_transition_rad : float
        Δ, the band of head polar angles [θ_c − Δ, θ_c] over which the stiffness goes
        from K_cap to K_rim (0: a sharp switch) [rad].
    head_mass_kg, stiffness_cap, stiffness_rim : float
        m [kg], K_cap and K_rim [N/m^1.5].
    rotations_rad : ndarray (3, 2K+1)
        Fourier coefficients of flexion, abduction, internal rotation [rad].
    separation_m, separation_stiffness_n_m : float
        Microseparation target s [m] and spring k_s [N/m] (0: none).
    separation_on_phase, separation_off_phase, separation_ramp_phase : float
        Window of the spring in the gait phase [-].
    initial_position_m, initial_velocity_m_s : tuple of float
        e and ė at t = 0 [m, m/s].
    max_penetration_m : float
        A penetration beyond this ends the case as diverged [m] (rim contact can exceed c).
    rim_contact : str
        The rim law ``stiffness_rim`` was derived with (:data:`RIM_CONTACT_LAWS`):
        ``elliptic`` (default; Hertz elliptical contact with both principal relative
        curvatures at the fillet's tangent point) or ``point`` (SPEC §10 literally,
        R* = R_j r_e/(R_j + r_e)). A record only: :meth:`replace` does not recompute
        ``stiffness_rim``; build a new case with :func:`spatial_case` to change the law.
    case_id : str
        Hash of the canonical physics config ('' when not built from a config).

    The contact, friction, gravity and solver fields are those of
    :class:`~hipstudy.config.case.CaseSettings` (g along −y of P; of the gait only the load
    on the head (f_x, f_y) [N] is used, not its ω).
    """

    cup_radius_m: float
    clearance_m: float
    fillet_radius_m: float
    half_opening_rad: float
    inclination_rad: float
    anteversion_rad: float
    rim_transition_rad: float
    head_mass_kg: float
    stiffness_cap: float
    stiffness_rim: float
    rotations_rad: np.ndarray = field(repr=False)
    separation_m: float
    separation_stiffness_n_m: float
    separation_on_phase: float
    separation_off_phase: float
    separation_ramp_phase: float
    initial_position_m: tuple[float, float, float]
    initial_velocity_m_s: tuple[float, float, float]
    max_penetration_m: float
    rim_contact: str = "elliptic"
    case_id: str = ""

    @property
    def head_radius_m(self) -> float:
        """R_j = R_b − c [m]."""
        return self.cup_radius_m - self.clearance_m

    @property
    def pole(self) -> np.ndarray:
        """Unit pole axis in P (:func:`hipstudy.physics.spatial.cup_pole`)."""
        return cup_pole(self.inclination_rad, self.anteversion_rad)

    def replace(self, **changes) -> SpatialCase:
        """A copy with ``changes`` (no derived quantity is recomputed)."""
        return dataclasses.replace(self, **changes)


def spatial_case(
    cup_radius_mm: float = 25.0,
    clearance_mm: float = 0.05,
    fillet_radius_mm: float = 1.0,
    half_opening_deg: float = 80.0,
    inclination_deg: float = 45.0,
    anteversion_deg: float = 15.0,
    rim_transition_deg: float = 5.0,
    youngs_modulus_gpa: float = 380.0,
    poisson_ratio: float = 0.26,
    density_kg_m3: float = 3980.0,
    friction: str = "dry",
    gait: GaitProfile | None = None,
    rotations_rad: np.ndarray | None = None,
    separation_mm: float = 0.0,
    rim_contact: str = "elliptic",
    **overrides,
) -> SpatialCase:
    """A :class:`SpatialCase` from SPEC §1/§10 defaults; ``overrides`` set any field.

    ``friction`` is ``dry`` (0.15/0.10 Stribeck), ``low`` (1000x lower) or ``none``.
    The default gait is ISO 14242-1 with the three rotations; the head starts at rest at
    0.998 c along +y, seated on the load line (the planar default (0, 0.0499) mm). (From
    the pole of a tilted cup it would swing across the cap to the rim.) Microseparation
    (``separation_mm`` > 0) uses the spring window on at 62 % of the cycle (the swing
    phase), off at 97 %, 5 % ramps, k_s = 1e7 N/m. ``rim_contact`` picks the rim law
    K_rim is derived with: ``elliptic`` (default, evidence in
    :mod:`hipstudy.physics.spatial`) or ``point`` (SPEC §10 literal).
    """
    if rim_contact not in RIM_CONTACT_LAWS:
        raise ValueError(f"rim_contact must be one of {RIM_CONTACT_LAWS}, got "
                         f"{rim_contact!r}.")
    cup = cup_radius_mm * MM_TO_M
    clearance = clearance_mm * MM_TO_M
    head = cup - clearance
    fillet = fillet_radius_mm * MM_TO_M
    modulus = effective_modulus(youngs_modulus_gpa * GPA_TO_PA, poisson_ratio,
                                youngs_modulus_gpa * GPA_TO_PA, poisson_ratio)
    laws = {"dry": ("stribeck", 0.15, 0.10), "low": ("stribeck", 0.00015, 0.0001),
            "none": ("none", 0.0, 0.0)}
    law, mu_s, mu_d = laws[friction]
    start = (0.0, 0.998 * clearance, 0.0)
    values = dict(
        cup_radius_m=cup,
        clearance_m=clearance,
        fillet_radius_m=fillet,
        half_opening_rad=math.radians(half_opening_deg),
        inclination_rad=math.radians(inclination_deg),
        anteversion_rad=math.radians(anteversion_deg),
        rim_transition_rad=math.radians(rim_transition_deg),
        head_mass_kg=solid_head_mass(head, density_kg_m3),
        stiffness_cap=contact_stiffness(modulus, effective_radius(head, cup)),
        stiffness_rim=(rim_stiffness(modulus, head, fillet) if rim_contact == "point" else
                       rim_stiffness_elliptic(modulus, head, cup, fillet,
                                              math.radians(half_opening_deg))),
        restitution=0.9,
        impact_velocity_floor_m_s=1e-4,
        onset_tolerance_m=1e-9,
        friction_law=FRICTION_LAWS[law],
        friction_static=mu_s,
        friction_dynamic=mu_d,
        stribeck_velocity_m_s=0.01,
        regularization_velocity_m_s=0.001,
        gravity_m_s2=9.81,
        gait=gait if gait is not None else iso14242_1_profile(),
        rotations_rad=rotations_rad if rotations_rad is not None else iso14242_1_rotations(),
        separation_m=separation_mm * MM_TO_M,
        separation_stiffness_n_m=1e7 if separation_mm > 0.0 else 0.0,
        separation_on_phase=0.62,
        separation_off_phase=0.97,
        separation_ramp_phase=0.05 if separation_mm > 0.0 else 0.0,
        initial_position_m=start,
        initial_velocity_m_s=(0.0, 0.0, 0.0),
        duration_s=1.0,
        sample_rate_hz=50_000.0,
        rtol=1e-6,
        atol_position_m=1e-12,
        atol_velocity_m_s=1e-8,
        max_step_s=1e-4,
        min_step_s=1e-15,
        max_steps=50_000_000,
        wall_time_limit_s=900.0,
        max_penetration_m=1e-4,
        rim_contact=rim_contact,
    )
    unknown = set(overrides) - set(values)
    if unknown:
        raise TypeError(f"spatial_case got unknown field(s) {sorted(unknown)}; valid: "
                        f"{sorted(values)}.")
    values.update(overrides)
    return SpatialCase(**values)


def build_spatial_case(cfg: DictConfig) -> SpatialCase:
    """Validate a ``model=spatial`` config and derive its SI :class:`SpatialCase`.

    The planar keys keep their meaning: ``initial.x_mm`` / ``y_mm`` (and ``vx_m_s`` /
    ``vy_m_s``) are the anterior and superior components of the head centre in the pelvis
    frame (the planar model's plane is the sagittal x-y plane), ``initial.z_mm`` /
    ``vz_m_s`` the lateral ones; ``initial.relative`` scales all three by the clearance.
    The cap stiffness is the planar K; the rim's follows ``implant.rim_contact`` (elliptic
    Hertz contact by default, or SPEC §10's point contact).
    """
    resolved = validate(cfg)
    imp, ini, sol, gait = cfg.implant, cfg.initial, cfg.solver, cfg.gait
    cup, clearance, head, modulus, mass = cap_geometry(cfg)
    fillet = imp.rim_radius_mm * MM_TO_M
    scale = clearance if ini.relative else MM_TO_M
    separation = float(gait.microseparation_mm) * MM_TO_M
    profile = build_gait(gait)
    return SpatialCase(
        cup_radius_m=cup,
        clearance_m=clearance,
        fillet_radius_m=fillet,
        half_opening_rad=math.radians(imp.coverage_deg / 2.0),
        inclination_rad=math.radians(imp.inclination_deg),
        anteversion_rad=math.radians(imp.anteversion_deg),
        rim_transition_rad=math.radians(imp.rim_blend_deg),
        head_mass_kg=mass,
        stiffness_cap=contact_stiffness(modulus, effective_radius(head, cup)),
        stiffness_rim=(rim_stiffness(modulus, head, fillet) if imp.rim_contact == "point" else
                       rim_stiffness_elliptic(modulus, head, cup, fillet,
                                              math.radians(imp.coverage_deg / 2.0))),
        rim_contact=str(imp.rim_contact),
        rotations_rad=iso14242_1_rotations(float(gait.flexion_mean_deg),
                                           float(gait.flexion_amplitude_deg),
                                           float(gait.abduction_scale),
                                           float(gait.rotation_scale)),
        separation_m=separation,
        separation_stiffness_n_m=(float(gait.microseparation_stiffness_n_m)
                                  if separation > 0.0 else 0.0),
        separation_on_phase=float(gait.microseparation_on_phase),
        separation_off_phase=float(gait.microseparation_off_phase),
        separation_ramp_phase=(float(gait.microseparation_ramp_phase)
                               if separation > 0.0 else 0.0),
        initial_position_m=(ini.x_mm * scale, ini.y_mm * scale, ini.z_mm * scale),
        initial_velocity_m_s=(float(ini.vx_m_s), float(ini.vy_m_s), float(ini.vz_m_s)),
        max_penetration_m=float(sol.max_penetration_mm) * MM_TO_M,
        case_id=resolved_case_id(resolved),
        **contact_settings(cfg),
        gait=profile,
        **solver_settings(cfg, profile.period_s),
    )
