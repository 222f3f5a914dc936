"""A validated case in SI units: what the solver needs, derived from a composed config."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from omegaconf import DictConfig

from hipstudy.config.identity import resolved_case_id
from hipstudy.config.resolved import load_resolved
from hipstudy.config.units import GPA_TO_PA, MM_TO_M
from hipstudy.config.validate import Section, gait_period, validate
from hipstudy.physics.geometry import (
    contact_stiffness,
    effective_modulus,
    effective_radius,
    solid_head_mass,
)
from hipstudy.physics.options import FRICTION_LAWS

if TYPE_CHECKING:
    from hipstudy.physics.gait import GaitProfile


def output_rows(duration_s: float, sample_rate_hz: float) -> int:
    """Rows of the uniform output grid t = 0, dt, ..., <= ``duration_s`` (dt = 1 / rate);
    the 1e-9 absorbs the rounding of a duration that is a whole number of samples."""
    return int(math.floor(duration_s * sample_rate_hz + 1e-9)) + 1


def recorded_rows(n_samples: int, record_cycles: int | None, period_s: float,
                  sample_rate_hz: float) -> slice:
    """The last ``record_cycles`` periods of ``n_samples`` output rows (both ends
    included), or every row when ``record_cycles`` is None."""
    if record_cycles is None:
        return slice(0, n_samples)
    kept = int(math.floor(record_cycles * period_s * sample_rate_hz + 1e-9))
    return slice(max(0, n_samples - 1 - kept), n_samples)


@dataclass(frozen=True, eq=False)
class CaseSettings:
    """The fields the planar :class:`Case` and the spatial
    :class:`~hipstudy.config.spatial_case.SpatialCase` share, with the same meaning and
    the same config keys (``contact.*``, ``friction.*``, ``gravity_m_s2``, ``gait``,
    ``solver.*``; see :func:`contact_settings` and :func:`solver_settings`).

    Attributes
    ----------
    restitution, impact_velocity_floor_m_s, onset_tolerance_m : float
        c_e [-], floor of δ̇⁻ [m/s], contact-onset rejection depth [m].
    friction_law : int
        Code from :data:`hipstudy.physics.friction.FRICTION_LAWS`.
    friction_static, friction_dynamic : float
        μ_s, μ_d [-].
    stribeck_velocity_m_s, regularization_velocity_m_s : float
        v_s, v_ε [m/s].
    gravity_m_s2 : float
        g [m/s^2], acting along -y (the planar j).
    gait : GaitProfile
        Load profile (the planar model also takes its flexion rate).
    duration_s, sample_rate_hz : float
        Simulated time [s] and output rate [Hz].
    rtol, atol_position_m, atol_velocity_m_s, max_step_s, min_step_s : float
        Step control.
    max_steps : int
        Step guard.
    wall_time_limit_s : float
        Wall-clock guard [s].
    record_cycles : int or None
        Gait cycles at the end of the run whose time series the result keeps (None: all;
        keyword-only).
    """

    restitution: float
    impact_velocity_floor_m_s: float
    onset_tolerance_m: float
    friction_law: int
    friction_static: float
    friction_dynamic: float
    stribeck_velocity_m_s: float
    regularization_velocity_m_s: float
    gravity_m_s2: float
    gait: GaitProfile
    duration_s: float
    sample_rate_hz: float
    rtol: float
    atol_position_m: float
    atol_velocity_m_s: float
    max_step_s: float
    min_step_s: float
    max_steps: int
    wall_time_limit_s: float
    record_cycles: int | None = field(default=None, kw_only=True)

    @property
    def n_samples(self) -> int:
        """Rows of the uniform output grid (:func:`output_rows`)."""
        return output_rows(self.duration_s, self.sample_rate_hz)

    @property
    def recorded_rows(self) -> slice:
        """The output rows the result keeps: the last ``record_cycles`` periods (inclusive
        of both ends), or every row."""
        return recorded_rows(self.n_samples, self.record_cycles, self.gait.period_s,
                             self.sample_rate_hz)


@dataclass(frozen=True)
class Case(CaseSettings):
    """One planar simulation case, every quantity in SI units.

    Attributes
    ----------
    cup_radius_m, head_radius_m, clearance_m : float
        R_b, R_j = R_b - c and c [m].
    head_mass_kg : float
        m [kg].
    stiffness : float
        K [N/m^1.5].
    initial_state : tuple of float
        (x [m], y [m], ẋ [m/s], ẏ [m/s]).
    case_id : str
        Hash of the canonical physics config.

    The contact, friction, gait and solver fields are those of :class:`CaseSettings`.
    """

    cup_radius_m: float
    head_radius_m: float
    clearance_m: float
    head_mass_kg: float
    stiffness: float
    initial_state: tuple[float, float, float, float]
    case_id: str


def build_gait(gait: DictConfig) -> GaitProfile:
    """The :class:`GaitProfile` named by the ``gait`` config group."""
    from hipstudy.physics.gait import constant_profile, csv_profile, iso14242_1_profile

    if gait.name == "iso14242_1":
        return iso14242_1_profile(gait.period_s, gait.flexion_amplitude_deg, gait.load_scale,
                                  gait.get("swing_load_n"))
    if gait.name == "constant":
        return constant_profile(gait.load_n, gait.get("load_x_n", 0.0), gait.period_s)
    return csv_profile(gait.path, periodic=bool(gait.get("periodic", True)))


def cap_geometry(cfg: DictConfig) -> tuple[float, float, float, float, float]:
    """Cup radius R_b, clearance c, head radius R_j [m], effective modulus E* [Pa] and head
    mass m [kg] from the ``implant`` and ``material`` groups (both models)."""
    imp, mat = cfg.implant, cfg.material
    cup = imp.cup_radius_mm * MM_TO_M
    clearance = imp.clearance_mm * MM_TO_M
    head = cup - clearance
    modulus = effective_modulus(mat.youngs_modulus_gpa * GPA_TO_PA, mat.poisson_ratio,
                                mat.youngs_modulus_gpa * GPA_TO_PA, mat.poisson_ratio)
    mass = imp.head_mass_kg if imp.head_mass_kg is not None else solid_head_mass(
        head, mat.density_kg_m3)
    return cup, clearance, head, modulus, float(mass)


def contact_settings(cfg: DictConfig) -> dict[str, object]:
    """The contact, friction and gravity fields of :class:`CaseSettings` from ``cfg``."""
    con, fr = cfg.contact, cfg.friction
    return dict(
        restitution=float(con.restitution),
        impact_velocity_floor_m_s=float(con.impact_velocity_floor_m_s),
        onset_tolerance_m=float(con.onset_tolerance_m),
        friction_law=FRICTION_LAWS[fr.law],
        friction_static=float(fr.static),
        friction_dynamic=float(fr.dynamic),
        stribeck_velocity_m_s=float(fr.stribeck_velocity_m_s),
        regularization_velocity_m_s=float(fr.regularization_velocity_m_s),
        gravity_m_s2=float(cfg.gravity_m_s2),
    )


def solver_settings(cfg: DictConfig, period_s: float) -> dict[str, object]:
    """The ``solver.*`` fields of :class:`CaseSettings` (the duration is
    ``solver.duration_s`` or ``solver.cycles`` gait periods of ``period_s`` [s])."""
    sol = cfg.solver
    return dict(
        duration_s=duration_s(sol, period_s),
        sample_rate_hz=float(sol.sample_rate_hz),
        rtol=float(sol.rtol),
        atol_position_m=float(sol.atol_position_m),
        atol_velocity_m_s=float(sol.atol_velocity_m_s),
        max_step_s=float(sol.max_step_s),
        min_step_s=float(sol.min_step_s),
        max_steps=int(sol.max_steps),
        wall_time_limit_s=float(sol.wall_time_limit_s),
        record_cycles=None if sol.record_cycles is None else int(sol.record_cycles),
    )


def duration_s(solver: DictConfig, period_s: float) -> float:
    """A case's simulated time [s]: ``solver.duration_s``, or ``solver.cycles`` gait
    periods of ``period_s`` [s]."""
    if solver.duration_s is not None:
        return float(solver.duration_s)
    return float(solver.cycles * period_s)


def simulated_s(config_yaml: str) -> float:
    """The simulated time [s] of a resolved case config, without building its case (no
    kernel or gait table is imported; a CSV gait's file is read for its period)."""
    cfg = Section(load_resolved(config_yaml))
    return duration_s(cfg.solver, gait_period(cfg.gait))


def build_case(cfg: DictConfig) -> Case:
    """Validate ``cfg`` and derive the SI :class:`Case` (stiffness, mass, initial state)."""
    resolved = validate(cfg)
    ini = cfg.initial
    gait = build_gait(cfg.gait)
    cup, clearance, head, modulus, mass = cap_geometry(cfg)
    scale = clearance if ini.relative else MM_TO_M
    return Case(
        cup_radius_m=cup,
        head_radius_m=head,
        clearance_m=clearance,
        head_mass_kg=mass,
        stiffness=contact_stiffness(modulus, effective_radius(head, cup)),
        initial_state=(ini.x_mm * scale, ini.y_mm * scale, float(ini.vx_m_s), float(ini.vy_m_s)),
        case_id=resolved_case_id(resolved),
        **contact_settings(cfg),
        gait=gait,
        **solver_settings(cfg, gait.period_s),
    )
