"""Validation of a composed config: every key, its type and its valid range.

Each rule is data (key, kind, bounds); the message of a violation is one sentence naming
the key, the value and the valid range, e.g.
``implant.clearance_mm=-1: must be > 0 and < implant.cup_radius_mm (25).``
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import (
    InterpolationResolutionError,
    OmegaConfBaseException,
)

from hipstudy.errors import ConfigError
from hipstudy.physics.gait_tables import read_csv_table, read_iso_table
from hipstudy.physics.options import FRICTION_LAWS, GAIT_NAMES, RIM_CONTACT_LAWS
from hipstudy.solver.tableaux import TABLEAUX

BOOL_KEYS = ("initial.relative", "analysis.lyapunov", "gait.periodic")
MIN_PERIOD_S = 1e-3
"""Shortest gait cycle [s] (a table or ``gait.period_s`` below it is a unit mistake)."""
MAX_BAND_HZ = 5e6
"""Highest analysis band edge [Hz]: the Nyquist frequency of the highest sample rate."""
BYTES_PER_SAMPLE = 8 * 48
"""Rough memory of one output sample of a case on its worker (≈ 20 float64 time series,
the integrator's buffers and the Lyapunov twin) [B]; see :func:`check_case_size`."""
MEMORY_FRACTION = 0.5
"""A case may take at most this fraction of the host's memory."""
SOLVER_METHODS = tuple(TABLEAUX)
MAX_STEPS = 1e12
"""Largest ``solver.max_steps``: days of computing at ~0.5 µs a step, and well inside the
range where the float64 step counters count exactly (2**53)."""
MAX_CYCLES = 1e6
"""Largest ``solver.cycles`` and ``solver.record_cycles`` (and ``solver.duration_s`` [s],
one cycle lasting 1 s): 1e6 gait cycles is ~11 days of
walking, beyond any case's memory at the lowest sample rate (100 Hz: ~38 GB of output)."""
LYAPUNOV_INTERVAL_S = (1e-6, 1.0)
"""Range of ``analysis.lyapunov_interval_s`` [s]: a renormalisation per µs is finer than
the solver's steps, and every renormalisation is a row of the growth table (see
:func:`check_case_size`); up to 1 s the tangent vectors grow or shrink by e^(±|λ| 1 s)
between renormalisations, inside float64 (e^±709) for any |λ| the model shows (the default
case: λ₁ ≈ −74 1/s)."""

MAX_PERIOD_S = 1e4
"""Longest gait cycle [s]: a walking cycle lasts ~1 s; hours per cycle is a unit mistake."""
MAX_LOAD_N = 1e5
"""Largest gait force component [N]: ~30 times the ISO 14242-1 peak (3 kN), ~15 times the
highest hip contact forces measured in vivo (the limit of a CSV profile's forces too)."""
MAX_FLEXION_DEG = 180.0
"""Largest flexion mean and amplitude [deg] (the hip flexes about -20 to +120 deg)."""
MAX_LOAD_SCALE = 100.0
"""Largest ``gait.load_scale`` (the ISO 14242-1 table times 100 is a 300 kN peak)."""

MAX_SEPARATION_STIFFNESS_N_M = 1e10
"""Largest microseparation spring stiffness [N/m]: 1000 times the default 1e7 N/m (the
spring imposes a displacement; a stiffer one only makes the solver's steps shorter)."""

MAX_SPEED_M_S = 100.0
"""Largest initial head speed component [m/s]: walking moves the head in the cup at mm/s
to m/s; 100 m/s is beyond any impact in the joint (a faster head crosses the 50 µm
clearance in 0.5 µs and the solver's steps fall below ``solver.min_step_s``)."""
MAX_FRICTION = 10.0
"""Largest friction coefficient: ceramic-on-ceramic couples measure 0.05-0.5 (dry); above
about 10 no friction law describes a real couple."""
MAX_SLIDING_SCALE_M_S = 10.0
"""Largest Stribeck, regularisation, impact-floor and stick-threshold velocity [m/s]: the
sliding speed of the head in the cup stays below ~0.1 m/s in the ISO 14242-1 cycle."""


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
        return "finite"


RULES = (
    Rule("implant.cup_radius_mm", 0.0, 1000.0, open_low=True),
    Rule("implant.head_mass_kg", 0.0, 100.0, open_low=True, nullable=True),
    Rule("material.youngs_modulus_gpa", 0.0, 1e4, open_low=True),
    Rule("material.poisson_ratio", -1.0, 0.5, open_low=True, open_high=True),
    Rule("material.density_kg_m3", 0.0, 1e6, open_low=True),
    Rule("contact.restitution", 0.0, 1.0, open_low=True),
    Rule("contact.impact_velocity_floor_m_s", 0.0, MAX_SLIDING_SCALE_M_S, open_low=True),
    Rule("contact.onset_tolerance_m", 0.0, 1e-3, open_low=True),
    Rule("friction.static", 0.0, MAX_FRICTION),
    Rule("friction.dynamic", 0.0, MAX_FRICTION),
    Rule("friction.stribeck_velocity_m_s", 0.0, MAX_SLIDING_SCALE_M_S, open_low=True),
    Rule("friction.regularization_velocity_m_s", 0.0, MAX_SLIDING_SCALE_M_S,
         open_low=True),
    Rule("initial.x_mm"),
    Rule("initial.y_mm"),
    Rule("initial.vx_m_s", -MAX_SPEED_M_S, MAX_SPEED_M_S),
    Rule("initial.vy_m_s", -MAX_SPEED_M_S, MAX_SPEED_M_S),
    Rule("solver.rtol", 1e-14, 0.1),
    Rule("solver.atol_position_m", 0.0, 1e-3, open_low=True),
    Rule("solver.atol_velocity_m_s", 0.0, 1.0, open_low=True),
    Rule("solver.max_step_s", 0.0, 1.0, open_low=True),
    Rule("solver.min_step_s", 0.0, 1e-3, open_low=True),
    Rule("solver.max_steps", 1, MAX_STEPS, integer=True),
    Rule("solver.cycles", 1, MAX_CYCLES, integer=True),
    Rule("solver.record_cycles", 1, MAX_CYCLES, integer=True, nullable=True),
    Rule("solver.duration_s", 0.0, MAX_CYCLES, open_low=True, nullable=True),
    Rule("solver.sample_rate_hz", 100.0, 1e7),
    Rule("solver.wall_time_limit_s", 0.0, 1e7, open_low=True),
    Rule("gravity_m_s2", -1000.0, 1000.0),
    Rule("analysis.n_peaks", 1, 50, integer=True),
    Rule("analysis.prominence_db", 0.0, 300.0),
    Rule("analysis.squeak_floor_m_s2", 0.0, 1e6),
    Rule("analysis.stick_threshold_m_s", 0.0, MAX_SLIDING_SCALE_M_S, open_low=True,
         nullable=True),
    Rule("analysis.lyapunov_interval_s", *LYAPUNOV_INTERVAL_S),
    Rule("analysis.lyapunov_exponents", 1, 4, integer=True),
    Rule("analysis.lyapunov_rtol", 1e-12, 0.1, nullable=True),
    Rule("analysis.lyapunov_transient_fraction", 0.0, 0.9),
    Rule("analysis.lyapunov_batches", 2, 1000, integer=True),
    Rule("analysis.floquet_cycles", 0, 100, integer=True),
    Rule("analysis.section_cycles", 0, 100_000, integer=True),
)


GAIT_RULES = (
    Rule("gait.period_s", MIN_PERIOD_S, MAX_PERIOD_S),
    Rule("gait.load_n", -MAX_LOAD_N, MAX_LOAD_N),
    Rule("gait.load_x_n", -MAX_LOAD_N, MAX_LOAD_N),
    Rule("gait.load_scale", 0.0, MAX_LOAD_SCALE, open_low=True),
    Rule("gait.flexion_amplitude_deg", -MAX_FLEXION_DEG, MAX_FLEXION_DEG),
    Rule("gait.flexion_mean_deg", -MAX_FLEXION_DEG, MAX_FLEXION_DEG),
)
"""Keys of the gait options that have them (checked where present: the constant gait has
``load_n``, the ISO one ``load_scale`` and the flexion keys)."""


SPATIAL_RULES = (
    Rule("implant.inclination_deg", 0.0, 90.0),
    Rule("implant.anteversion_deg", -90.0, 90.0),
    Rule("implant.coverage_deg", 0.0, 180.0, open_low=True),
    Rule("implant.rim_radius_mm", 0.0, 100.0, open_low=True),
    Rule("implant.rim_blend_deg", 0.0, 90.0),
    Rule("gait.abduction_scale", 0.0, 10.0),
    Rule("gait.rotation_scale", 0.0, 10.0),
    Rule("gait.microseparation_mm", 0.0, 5.0),
    Rule("gait.microseparation_stiffness_n_m", 0.0, MAX_SEPARATION_STIFFNESS_N_M, open_low=True),
    Rule("gait.microseparation_on_phase", 0.0, 1.0),
    Rule("gait.microseparation_off_phase", 0.0, 1.0),
    Rule("gait.microseparation_ramp_phase", 0.0, 0.5, open_low=True),
    Rule("initial.z_mm"),
    Rule("initial.vz_m_s", -MAX_SPEED_M_S, MAX_SPEED_M_S),
    Rule("solver.max_penetration_mm", 0.0, 10.0, open_low=True),
)
"""Keys of ``model=spatial`` (conf/model/spatial.yaml), checked only for spatial cases."""
MODEL_NAMES = ("planar", "spatial")
SPATIAL_GAITS = ("iso14242_1",)
"""Gaits the spatial model runs: it needs the three ISO 14242-1 rotations."""


MISSING = "???"


class Section:
    """Attribute access to a plain resolved config dict, like a ``DictConfig``'s.

    ``section.key`` is the value (a nested dict as a :class:`Section`); a missing value
    (``???``) or an absent key raises the :class:`ConfigError` that :func:`validate` made
    of OmegaConf's ``MissingMandatoryValue`` and ``ConfigAttributeError``. ``get`` returns
    its default for both, as ``DictConfig.get`` does. With ``reads``, every dotted key read
    is added to it (a whole section for :attr:`data`; see :func:`trace_checks`).
    """

    __slots__ = ("_data", "_prefix", "_reads")

    def __init__(self, data: dict, prefix: str = "", reads: set[str] | None = None) -> None:
        self._data = data
        self._prefix = prefix
        self._reads = reads

    def _read(self, key: str, value: object) -> object:
        if isinstance(value, dict):
            return Section(value, f"{self._prefix}{key}.", self._reads)
        if self._reads is not None:
            self._reads.add(f"{self._prefix}{key}")
        return value

    def __getattr__(self, key: str) -> object:
        data = self._data      # a slot: found without __getattr__
        value = data.get(key, MISSING)
        if value is not MISSING and value != MISSING:
            return self._read(key, value)
        self._read(key, None)
        if key not in data:
            raise ConfigError(f"{self._prefix}{key}: missing (removed with ~?); every case "
                              "needs it, restore it or give a value.")
        raise ConfigError(f"{self._prefix}{key}=???: needs a value.")

    def get(self, key: str, default: object = None) -> object:
        """The value of ``key``, or ``default`` if it is absent or ``???``."""
        value = self._data.get(key, MISSING)
        return self._read(key, default) if value == MISSING else self._read(key, value)

    def select(self, key: str) -> object:
        """The value at dotted ``key`` below this section, None if absent or ``???``
        (``OmegaConf.select(cfg, key, default=None)``; a plain dict lookup, where select
        costs ~0.1 ms a key)."""
        if self._reads is not None:
            self._reads.add(f"{self._prefix}{key}")
        data = self._data
        for part in key.split("."):
            if not isinstance(data, dict) or part not in data:
                return None
            data = data[part]
        return None if data == MISSING else data

    @property
    def data(self) -> dict:
        """The plain dict (all of it counts as read)."""
        if self._reads is not None:
            self._reads.add(self._prefix.rstrip("."))
        return self._data

    def is_missing(self, key: str) -> bool:
        """True if ``key`` is ``???`` (``OmegaConf.is_missing``)."""
        return self._read(key, self._data.get(key)) == MISSING

    def __contains__(self, key: str) -> bool:
        """``key in section``, as for a ``DictConfig`` (with ``reads``, ``key`` is read)."""
        if self._reads is not None:
            self._reads.add(f"{self._prefix}{key}")
        return key in self._data

    def __repr__(self) -> str:
        return str(self._data)


def _fail(key: str, value: object, valid: str) -> ConfigError:
    return ConfigError(f"{key}={value}: must be {valid}.")


def _kind_range(kind: str, rule: Rule) -> str:
    valid = rule.describe()
    return f"a finite {kind.split()[-1]}" if valid == "finite" else f"{kind} {valid}"


@functools.cache
def _iso_peak_n() -> float:
    """The ISO 14242-1 table's axial-load peak [N] (read once)."""
    return float(read_iso_table()["axial_load_n"].max())


def _check_rule(cfg: Section, rule: Rule) -> None:
    value = cfg.select(rule.key)
    if value is None:
        if rule.nullable:
            return
        raise _fail(rule.key, "null", rule.describe())
    if isinstance(value, bool) or not isinstance(value, int | float):
        kind = "an integer" if rule.integer else "a number"
        raise _fail(rule.key, value, _kind_range(kind, rule))
    if rule.integer and not float(value).is_integer():
        raise _fail(rule.key, value, _kind_range("an integer", rule))
    if not math.isfinite(value):
        raise _fail(rule.key, value, _kind_range("a number", rule) if
                    rule.describe() == "finite" else rule.describe())
    low_bad = rule.low is not None and (value <= rule.low if rule.open_low else value < rule.low)
    high_bad = rule.high is not None and (
        value >= rule.high if rule.open_high else value > rule.high
    )
    if low_bad or high_bad:
        raise _fail(rule.key, value, rule.describe())


def validate(cfg: DictConfig | Section) -> dict:
    """Check a composed config; raise :class:`ConfigError` at the first invalid key.

    A key removed with ``~key`` or an interpolation that cannot be resolved
    (``${oc.env:NOPE}``, a self-reference) is a ConfigError naming the key, too. A
    :class:`Section` is a resolved config already: its plain mapping is checked as it is.

    Returns
    -------
    dict
        The resolved config checked (``OmegaConf.to_container(cfg, resolve=True)``), for
        a caller that needs it too (a case's identity: one conversion, not two).
    """
    if isinstance(cfg, Section):
        validate_resolved(cfg.data)
        return cfg.data
    try:
        resolved = OmegaConf.to_container(cfg, resolve=True, throw_on_missing=False)
    except InterpolationResolutionError as exc:
        raise ConfigError(f"{exc.full_key}: its interpolation cannot be resolved "
                          f"({_omegaconf_reason(exc)}); give a plain value or a ${{...}} that "
                          "resolves.") from None
    except OmegaConfBaseException as exc:
        raise ConfigError(f"{exc.full_key}: {_omegaconf_reason(exc)}.") from None
    validate_resolved(resolved)
    return resolved


def validate_resolved(resolved: dict,
                      gait_period_s: Callable[[Section], float] | None = None) -> None:
    """:func:`validate` on the resolved plain container of a config (what
    ``OmegaConf.to_container(cfg, resolve=True, throw_on_missing=False)`` returns).

    The same checks in the same order with the same messages, on plain dicts: a study
    planner validates every case this way without an OmegaConf config per case.

    Parameters
    ----------
    resolved : dict
        The resolved config (a missing value is the string ``???``).
    gait_period_s : callable, optional
        The gait cycle period [s] of a ``gait`` section (default :func:`gait_period`,
        which reads a CSV profile's file); a planner passes a cached one.
    """
    run_checks(resolved, range(len(CHECKS)), gait_period_s)


def run_checks(resolved: dict, which: Iterable[int],
               gait_period_s: Callable[[Section], float] | None = None) -> None:
    """Run the checks ``CHECKS[i]`` for ``i`` in ``which`` on ``resolved``, in that order."""
    cfg, period = Section(resolved), gait_period_s or gait_period
    for i in which:
        CHECKS[i](cfg, period)


def trace_checks(resolved: dict, gait_period_s: Callable[[Section], float] | None = None,
                 ) -> list[tuple[bool, frozenset[str]]]:
    """Each check of :data:`CHECKS` on ``resolved``: whether it passed and the dotted keys
    it read (a key whose value it never read cannot change its outcome).

    A planner traces a base config once; on a case that differs from it in a few keys it
    reruns only the checks that read one of them (:func:`run_checks`).
    """
    period = gait_period_s or gait_period
    out = []
    for check in CHECKS:
        reads: set[str] = set()
        try:
            check(Section(resolved, reads=reads), period)
            passed = True
        except Exception:  # noqa: BLE001 - any failure: the full validation reports it
            passed = False
        out.append((passed, frozenset(reads)))
    return out


def _omegaconf_reason(exc: Exception) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return text.replace("KeyError raised while resolving interpolation: ", "").strip(
        "\"'").replace('"', "'").rstrip(".")


def _check_bool(key: str, cfg: Section, gait_period_s: Period) -> None:
    value = cfg.select(key)
    if value is not None and not isinstance(value, bool):
        raise _fail(key, value, "true or false")


def _check_band(cfg: Section, gait_period_s: Period) -> None:
    band = cfg.select("analysis.band_hz")
    rate = float(cfg.solver.sample_rate_hz)
    ok = isinstance(band, list) and len(band) == 2 and all(
        isinstance(b, int | float) and not isinstance(b, bool) and math.isfinite(b)
        for b in band)
    shown = "[" + ", ".join(f"{b:g}" if isinstance(b, int | float) else str(b)
                            for b in band) + "]" if isinstance(band, list) else band
    if not ok or not 0.0 < band[0] < band[1] <= MAX_BAND_HZ:
        raise _fail("analysis.band_hz", shown,
                    f"[LOW, HIGH] in Hz with 0 < LOW < HIGH <= {MAX_BAND_HZ:g}")
    nyquist = rate / 2.0
    if band[1] > nyquist:
        # The output is the integrator's state read at that rate, not low-pass filtered:
        # motion above the Nyquist frequency folds onto lower frequencies, and the spectrum
        # would report those (1 kHz output: a 2.15 kHz squeak read as 337 Hz).
        raise ConfigError(
            f"analysis.band_hz={shown} with solver.sample_rate_hz={rate:g}: the band must end "
            f"at or below the Nyquist frequency, {nyquist:g} Hz (solver.sample_rate_hz / 2; "
            f"the output is not low-pass filtered, so faster motion aliases onto lower "
            f"frequencies); give solver.sample_rate_hz >= {2.0 * band[1]:g} or a band that "
            f"ends by {nyquist:g} Hz.")


def gait_period(gait: Section) -> float:
    """The gait cycle period [s]: a CSV profile's from its file, else ``gait.period_s``."""
    if gait.name == "csv":
        if gait.is_missing("path"):
            raise ConfigError("gait.path=???: gait=csv needs gait.path=FILE.csv (a CSV profile).")
        knots_s, _ = read_csv_table(gait.path, periodic=bool(gait.get("periodic", True)))
        return float(knots_s[-1])
    return float(gait.get("period_s", 1.0) or 1.0)


def _check_each_rule(rule: Rule, cfg: Section, gait_period_s: Period) -> None:
    _check_rule(cfg, rule)


def _check_clearance(cfg: Section, gait_period_s: Period) -> None:
    cup, clearance = cfg.implant.cup_radius_mm, cfg.implant.clearance_mm
    if isinstance(clearance, bool) or not isinstance(clearance, int | float) or not (
        0.0 < clearance < cup
    ):
        raise _fail("implant.clearance_mm", clearance, f"> 0 and < implant.cup_radius_mm ({cup:g})")


def _check_friction(cfg: Section, gait_period_s: Period) -> None:
    fr = cfg.friction
    if fr.law not in FRICTION_LAWS:
        raise _fail("friction.law", fr.law, "one of " + ", ".join(FRICTION_LAWS))
    if fr.law == "stribeck" and fr.static < fr.dynamic:
        # Both keys named: either may be the one given (friction.dynamic=1.5 was reported
        # as a fault of friction.static, which the user never set).
        raise ConfigError(f"friction.static={fr.static:g} with friction.dynamic="
                          f"{fr.dynamic:g}: the static coefficient must be >= the dynamic one "
                          "(the Stribeck curve falls from static to dynamic); raise "
                          "friction.static or lower friction.dynamic.")


def _check_solver(cfg: Section, gait_period_s: Period) -> None:
    if cfg.solver.min_step_s > cfg.solver.max_step_s:
        raise _fail("solver.min_step_s", cfg.solver.min_step_s,
                    f"<= solver.max_step_s ({cfg.solver.max_step_s:g})")
    if cfg.solver.method not in SOLVER_METHODS:
        raise _fail("solver.method", cfg.solver.method, "one of " + ", ".join(SOLVER_METHODS))


def _check_gait(cfg: Section, gait_period_s: Period) -> None:
    if cfg.gait.name not in GAIT_NAMES:
        raise _fail("gait.name", cfg.gait.name, "one of " + ", ".join(GAIT_NAMES))
    swing = cfg.select("gait.swing_load_n")
    if swing is not None:
        scale = float(cfg.gait.get("load_scale", 1.0))
        peak = _iso_peak_n() * scale
        _check_rule(cfg, Rule("gait.swing_load_n", 0.0, peak, open_high=True))
    for rule in GAIT_RULES:
        if cfg.select(rule.key) is not None:
            _check_rule(cfg, rule)
    gait_period_s(cfg.gait)


def _check_model(cfg: Section, gait_period_s: Period) -> None:
    model = cfg.select("model.name")
    model = "planar" if model is None else model
    if model not in MODEL_NAMES:
        raise _fail("model.name", model, "one of " + ", ".join(MODEL_NAMES))
    if model == "spatial":
        _validate_spatial(cfg)
    else:
        _check_initial(cfg)


def _check_size(cfg: Section, gait_period_s: Period) -> None:
    check_case_size(cfg, gait_period_s(cfg.gait))


def _validate_spatial(cfg: Section) -> None:
    """The keys of ``model=spatial``: ranges, the rim blend inside the cap, the swing
    window, the gait and the initial position inside the clearance sphere."""
    for rule in SPATIAL_RULES:
        _check_rule(cfg, rule)
    imp, gait = cfg.implant, cfg.gait
    if imp.rim_radius_mm >= imp.cup_radius_mm:
        raise _fail("implant.rim_radius_mm", imp.rim_radius_mm,
                    f"> 0 and < implant.cup_radius_mm ({imp.cup_radius_mm:g})")
    if imp.rim_blend_deg >= imp.coverage_deg / 2.0:
        raise _fail("implant.rim_blend_deg", imp.rim_blend_deg,
                    f">= 0 and < implant.coverage_deg / 2 ({imp.coverage_deg / 2.0:g})")
    if imp.rim_contact not in RIM_CONTACT_LAWS:
        raise _fail("implant.rim_contact", imp.rim_contact,
                    f"one of {', '.join(RIM_CONTACT_LAWS)}")
    if cfg.gait.name not in SPATIAL_GAITS:
        raise _fail("gait", cfg.gait.name, "iso14242_1 under model=spatial (it needs the "
                    "three ISO 14242-1 rotations)")
    on, off = gait.microseparation_on_phase, gait.microseparation_off_phase
    if off <= on:
        raise _fail("gait.microseparation_off_phase", off,
                    f"> gait.microseparation_on_phase ({on:g}) and <= 1")
    ramp = gait.microseparation_ramp_phase
    if ramp > (off - on) / 2.0:
        raise _fail("gait.microseparation_ramp_phase", ramp,
                    f"> 0 and <= half the swing window ({(off - on) / 2.0:g})")
    _check_initial(cfg, spatial=True)


Period = Callable[[Section], float]
CHECKS: tuple[Callable[[Section, Period], None], ...] = (
    *(functools.partial(_check_each_rule, rule) for rule in RULES),
    _check_clearance, _check_friction,
    *(functools.partial(_check_bool, key) for key in BOOL_KEYS),
    _check_band, _check_solver, _check_gait, _check_model, _check_size)
"""Every check of :func:`validate`, in order; ``check(cfg, gait_period_s)`` raises
:class:`ConfigError` at the first invalid key it reads."""


def host_memory_bytes() -> int | None:
    """Physical memory of this host [B] (None if unknown)."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def check_case_size(cfg: DictConfig | Section, period_s: float) -> None:
    """Refuse a case whose output would not fit in memory, before anything starts.

    One case keeps ``duration * solver.sample_rate_hz`` samples of every time series in
    memory on its worker (:data:`BYTES_PER_SAMPLE` each, roughly): e.g.
    ``solver.duration_s=1e6`` at 50 kHz is 5e10 samples, ~17 TiB. With
    ``analysis.lyapunov`` it also keeps a row of ``1 + analysis.lyapunov_exponents``
    float64 per renormalisation (``duration / analysis.lyapunov_interval_s`` rows).
    """
    sol = cfg.solver
    duration = sol.duration_s if sol.duration_s is not None else sol.cycles * period_s
    samples = float(duration) * float(sol.sample_rate_hz)
    memory = host_memory_bytes()
    need = samples * BYTES_PER_SAMPLE
    if memory and need > MEMORY_FRACTION * memory:
        most_s = MEMORY_FRACTION * memory / BYTES_PER_SAMPLE / float(sol.sample_rate_hz)
        key, value = (("solver.duration_s", sol.duration_s) if sol.duration_s is not None
                      else ("solver.cycles", sol.cycles))
        raise ConfigError(
            f"{key}={value}: one case would hold {samples:.3g} samples "
            f"(≈ {need / 2**30:.3g} GiB at solver.sample_rate_hz={sol.sample_rate_hz:g}), more "
            f"than half this host's memory ({memory / 2**30:.3g} GiB); simulate less time "
            f"(at most {most_s / (1.0 if key == 'solver.duration_s' else period_s):.3g} "
            f"{'s' if key == 'solver.duration_s' else 'cycles'}) or lower "
            "solver.sample_rate_hz.")
    an = cfg.analysis
    if not an.lyapunov or not memory:
        return
    rows = float(duration) / float(an.lyapunov_interval_s)
    need = rows * 8 * (1 + int(an.lyapunov_exponents))
    if need > MEMORY_FRACTION * memory:
        fewest_s = float(an.lyapunov_interval_s) * need / (MEMORY_FRACTION * memory)
        raise ConfigError(
            f"analysis.lyapunov_interval_s={an.lyapunov_interval_s:g}: one case would keep "
            f"{rows:.3g} renormalisations (≈ {need / 2**30:.3g} GiB), more than half this "
            f"host's memory ({memory / 2**30:.3g} GiB); renormalise less often "
            f"(analysis.lyapunov_interval_s >= {fewest_s:.3g}), simulate less time or set "
            "analysis.lyapunov=false.")


def _check_initial(cfg: Section, spatial: bool = False) -> None:
    init = cfg.initial
    clearance = cfg.implant.clearance_mm
    scale = clearance if init.relative else 1.0
    z = init.z_mm if spatial else 0.0
    radius = math.hypot(init.x_mm * scale, init.y_mm * scale, z * scale)
    if radius > clearance * (1.0 + 1e-12):
        unit = "c" if init.relative else "mm"
        limit = "1" if init.relative else f"{clearance:g} (implant.clearance_mm)"
        keys, values = ("initial.x_mm, initial.y_mm", f"{init.x_mm:g}, {init.y_mm:g}")
        if spatial:
            keys, values = keys + ", initial.z_mm", values + f", {z:g}"
        where = "sphere" if spatial else "circle"
        raise ConfigError(
            f"{keys}=({values}) {unit}: the head centre must lie inside the clearance "
            f"{where}, radius <= {limit}; it is at {radius / scale:g}."
        )
