"""Validation of a composed config: every key, its type and its valid range.

Each rule is data (key, kind, bounds); the message of a violation is one sentence naming
the key, the value and the valid range, e.g.
``implant.clearance_mm=-1: must be > 0 and < implant.cup_radius_mm (25).``
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from omegaconf import DictConfig, OmegaConf

from hipstudy.errors import ConfigError
from hipstudy.physics.friction import FRICTION_LAWS
from hipstudy.physics.gait import csv_profile, read_iso_table

GAIT_NAMES = ("iso14242_1", "constant", "csv")
SOLVER_METHODS = ("rkf45", "dopri54")


@dataclass(frozen=True)
class Rule:
    """A numeric key with bounds; ``None`` means unbounded, ``open_*`` excludes the bound."""

    key: str
    low: float | None = None
    high: float | None = None
    open_low: bool = False
    open_high: bool = False
    integer: bool = False
    nullable: bool = False

    def describe(self) -> str:
        """The valid range in words, e.g. '> 0' or 'in [0, 1]'."""
        if self.low is not None and self.high is not None:
            lo, hi = ("(" if self.open_low else "["), (")" if self.open_high else "]")
            return f"in {lo}{self.low:g}, {self.high:g}{hi}"
        if self.low is not None:
            return f"{'>' if self.open_low else '>='} {self.low:g}"
        if self.high is not None:
            return f"{'<' if self.open_high else '<='} {self.high:g}"
        return "a finite number"


RULES = (
    Rule("implant.cup_radius_mm", 0.0, 1000.0, open_low=True),
    Rule("implant.head_mass_kg", 0.0, open_low=True, nullable=True),
    Rule("material.youngs_modulus_gpa", 0.0, open_low=True),
    Rule("material.poisson_ratio", -1.0, 0.5, open_low=True, open_high=True),
    Rule("material.density_kg_m3", 0.0, open_low=True),
    Rule("contact.restitution", 0.0, 1.0, open_low=True),
    Rule("contact.impact_velocity_floor_m_s", 0.0, open_low=True),
    Rule("contact.onset_tolerance_m", 0.0, open_low=True),
    Rule("friction.static", 0.0),
    Rule("friction.dynamic", 0.0),
    Rule("friction.stribeck_velocity_m_s", 0.0, open_low=True),
    Rule("friction.regularization_velocity_m_s", 0.0, open_low=True),
    Rule("initial.x_mm"),
    Rule("initial.y_mm"),
    Rule("initial.vx_m_s"),
    Rule("initial.vy_m_s"),
    Rule("solver.rtol", 1e-14, 0.1),
    Rule("solver.atol_position_m", 0.0, open_low=True),
    Rule("solver.atol_velocity_m_s", 0.0, open_low=True),
    Rule("solver.max_step_s", 0.0, open_low=True),
    Rule("solver.min_step_s", 0.0, open_low=True),
    Rule("solver.max_steps", 1, integer=True),
    Rule("solver.cycles", 1, integer=True),
    Rule("solver.record_cycles", 1, integer=True, nullable=True),
    Rule("solver.duration_s", 0.0, open_low=True, nullable=True),
    Rule("solver.sample_rate_hz", 100.0, 1e7),
    Rule("solver.wall_time_limit_s", 0.0, open_low=True),
    Rule("gravity_m_s2", -1000.0, 1000.0),
    Rule("analysis.n_peaks", 1, 50, integer=True),
    Rule("analysis.prominence_db", 0.0),
    Rule("analysis.stick_threshold_m_s", 0.0, open_low=True, nullable=True),
    Rule("analysis.lyapunov_interval_s", 0.0, open_low=True),
    Rule("analysis.lyapunov_exponents", 1, 4, integer=True),
    Rule("analysis.lyapunov_rtol", 1e-12, 0.1, nullable=True),
    Rule("analysis.lyapunov_transient_fraction", 0.0, 0.9),
    Rule("analysis.lyapunov_batches", 2, 1000, integer=True),
    Rule("analysis.floquet_cycles", 0, 100, integer=True),
    Rule("analysis.section_cycles", 0, 100_000, integer=True),
)


def _fail(key: str, value: object, valid: str) -> ConfigError:
    return ConfigError(f"{key}={value}: must be {valid}.")


def _check_rule(cfg: DictConfig, rule: Rule) -> None:
    value = OmegaConf.select(cfg, rule.key, throw_on_missing=False)
    if value is None:
        if rule.nullable:
            return
        raise _fail(rule.key, "null", rule.describe())
    if isinstance(value, bool) or not isinstance(value, int | float):
        kind = "an integer" if rule.integer else "a number"
        raise _fail(rule.key, value, f"{kind} {rule.describe()}")
    if rule.integer and not float(value).is_integer():
        raise _fail(rule.key, value, f"an integer {rule.describe()}")
    if not math.isfinite(value):
        raise _fail(rule.key, value, rule.describe())
    low_bad = rule.low is not None and (value <= rule.low if rule.open_low else value < rule.low)
    high_bad = rule.high is not None and (
        value >= rule.high if rule.open_high else value > rule.high
    )
    if low_bad or high_bad:
        raise _fail(rule.key, value, rule.describe())


def validate(cfg: DictConfig) -> None:
    """Check a composed config; raise :class:`ConfigError` at the first invalid key."""
    for rule in RULES:
        _check_rule(cfg, rule)
    cup, clearance = cfg.implant.cup_radius_mm, cfg.implant.clearance_mm
    if isinstance(clearance, bool) or not isinstance(clearance, int | float) or not (
        0.0 < clearance < cup
    ):
        raise _fail("implant.clearance_mm", clearance, f"> 0 and < implant.cup_radius_mm ({cup:g})")
    fr = cfg.friction
    if fr.law not in FRICTION_LAWS:
        raise _fail("friction.law", fr.law, "one of " + ", ".join(FRICTION_LAWS))
    if fr.law == "stribeck" and fr.static < fr.dynamic:
        raise _fail("friction.static", fr.static, f">= friction.dynamic ({fr.dynamic:g})")
    if cfg.solver.method not in SOLVER_METHODS:
        raise _fail("solver.method", cfg.solver.method, "one of " + ", ".join(SOLVER_METHODS))
    if cfg.gait.name not in GAIT_NAMES:
        raise _fail("gait.name", cfg.gait.name, "one of " + ", ".join(GAIT_NAMES))
    swing = OmegaConf.select(cfg, "gait.swing_load_n", default=None)
    if swing is not None:
        scale = float(cfg.gait.get("load_scale", 1.0))
        peak = float(read_iso_table()["axial_load_n"].max()) * scale
        _check_rule(cfg, Rule("gait.swing_load_n", 0.0, peak, open_high=True))
    for key in ("gait.period_s", "gait.load_n", "gait.load_x_n", "gait.load_scale",
                "gait.flexion_amplitude_deg", "gait.flexion_mean_deg"):
        if OmegaConf.select(cfg, key, default=None) is not None:
            low = 0.0 if key in ("gait.period_s", "gait.load_scale") else None
            _check_rule(cfg, Rule(key, low, open_low=low is not None))
    if cfg.gait.name == "csv":
        if OmegaConf.is_missing(cfg.gait, "path"):
            raise ConfigError("gait.path=???: gait=csv needs gait.path=FILE.csv (a CSV profile).")
        csv_profile(cfg.gait.path, periodic=bool(cfg.gait.get("periodic", True)))
    _check_initial(cfg)


def _check_initial(cfg: DictConfig) -> None:
    init = cfg.initial
    clearance = cfg.implant.clearance_mm
    scale = clearance if init.relative else 1.0
    radius = math.hypot(init.x_mm * scale, init.y_mm * scale)
    if radius > clearance * (1.0 + 1e-12):
        unit = "c" if init.relative else "mm"
        limit = "1" if init.relative else f"{clearance:g} (implant.clearance_mm)"
        raise ConfigError(
            f"initial.x_mm, initial.y_mm=({init.x_mm:g}, {init.y_mm:g}) {unit}: the head "
            f"centre must lie inside the clearance circle, radius <= {limit}; "
            f"it is at {radius / scale:g}."
        )
