"""``simulate``: one case from config to a labelled per-case :class:`xarray.Dataset`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import xarray as xr
from omegaconf import DictConfig

from hipstudy import __version__
from hipstudy.analysis.case import analyse_case
from hipstudy.config import build_case, compose
from hipstudy.config.case import Case, resolved_yaml
from hipstudy.solver import kernel as k
from hipstudy.solver.integrate import Integration, LyapunovSettings, integrate
from hipstudy.solver.tableaux import TABLEAUX

TIME_SERIES = {
    # name: (kernel channel or None, units, description)
    "x": ("x", "m", "head-centre horizontal position"),
    "y": ("y", "m", "head-centre vertical position (towards the cup dome)"),
    "vx": ("vx", "m/s", "head-centre horizontal velocity"),
    "vy": ("vy", "m/s", "head-centre vertical velocity"),
    "ax": ("ax", "m/s^2", "head-centre horizontal acceleration (from the right-hand side)"),
    "ay": ("ay", "m/s^2", "head-centre vertical acceleration (from the right-hand side)"),
    "penetration": ("penetration", "m", "penetration depth r - c (negative: gap)"),
    "penetration_rate": ("penetration_rate", "m/s", "penetration rate n . dq/dt"),
    "normal_force": ("normal_force", "N", "Lankarani-Nikravesh normal contact force"),
    "friction_force": ("friction_force", "N", "friction force mu(v_t) f_n along -t"),
    "friction_coefficient": ("friction_coefficient", "1", "signed friction coefficient"),
    "sliding_velocity": ("sliding_velocity", "m/s", "relative tangential velocity v_t"),
    "load_x": ("load_x", "N", "external horizontal load f_x"),
    "axial_load": ("load", "N", "external vertical (axial) load f_y"),
    "flexion_rate": ("flexion_rate", "rad/s", "prescribed flexion/extension rate omega"),
}

SCALARS = {
    "accepted_steps": ("1", "accepted solver steps"),
    "rejected_steps": ("1", "rejected solver steps (error or contact onset)"),
    "rhs_evaluations": ("1", "right-hand-side evaluations"),
    "wall_time": ("s", "wall-clock time of the integration"),
}


def lyapunov_settings(cfg: DictConfig) -> LyapunovSettings:
    """The ``analysis.lyapunov_*`` and ``analysis.floquet_cycles`` keys as settings."""
    an = cfg.analysis
    return LyapunovSettings(
        interval_s=float(an.lyapunov_interval_s), exponents=int(an.lyapunov_exponents),
        transient_fraction=float(an.lyapunov_transient_fraction),
        batches=int(an.lyapunov_batches), floquet_cycles=int(an.floquet_cycles),
        rtol=None if an.lyapunov_rtol is None else float(an.lyapunov_rtol))


def _padded(run: Integration, settings: LyapunovSettings) -> Integration:
    """``run`` with its exponent and monodromy arrays at the sizes the config fixes.

    The store needs the same per-case dims in every case: a run without the tangent
    equations, or with fewer simulated cycles than ``floquet_cycles``, is NaN-padded.
    """
    exponents = np.full(settings.exponents, np.nan)
    exponents[:run.lyapunov_exponents_per_s.size] = run.lyapunov_exponents_per_s
    n = run.monodromy.shape[0]
    monodromy = np.full((settings.floquet_cycles, k.N_TANGENT, k.N_TANGENT), np.nan)
    onsets = np.zeros(settings.floquet_cycles, dtype=int)
    if n:
        monodromy[-n:] = run.monodromy
        onsets[-n:] = run.monodromy_onsets
    return replace(run, lyapunov_exponents_per_s=exponents, monodromy=monodromy,
                   monodromy_onsets=onsets)


def _as_config(cfg_or_overrides: DictConfig | Sequence[str] | None) -> DictConfig:
    if isinstance(cfg_or_overrides, DictConfig):
        return cfg_or_overrides
    return compose(list(cfg_or_overrides or []))


SECTION = {
    # name: (column of Integration.section, units, description)
    "section_x": (0, "m", "stroboscopic section: x at the gait-cycle start t = nT"),
    "section_y": (1, "m", "stroboscopic section: y at t = nT"),
    "section_vx": (2, "m/s", "stroboscopic section: vx at t = nT"),
    "section_vy": (3, "m/s", "stroboscopic section: vy at t = nT"),
}


def _tangent_variables(run: Integration) -> dict[str, tuple]:
    """Section, Lyapunov and Floquet results on fixed per-case dims (NaN where absent)."""
    data: dict[str, tuple] = {
        "section_time": ("cycle", run.section_times_s, {
            "units": "s", "long_name": "time t = nT of the section point (NaN: padding)"}),
    }
    for name, (column, units, description) in SECTION.items():
        data[name] = ("cycle", run.section[:, column], {"units": units,
                                                        "long_name": description})
    data["lyapunov_exponent"] = ((), run.lyapunov_exponent_per_s, {
        "units": "1/s", "long_name": "largest Lyapunov exponent (tangent-linear, Benettin)",
        "intervals": int(run.lyapunov_intervals)})
    data["lyapunov_ci_halfwidth"] = ((), run.lyapunov_ci_halfwidth_per_s, {
        "units": "1/s", "long_name": "95 % confidence half-width of the largest Lyapunov "
        "exponent (batch means, Student t)", "batches": int(run.lyapunov_batches)})
    data["lyapunov_spectrum"] = ("exponent", run.lyapunov_exponents_per_s, {
        "units": "1/s", "long_name": "leading Lyapunov exponents, largest first"})
    periods = np.arange(1, run.monodromy.shape[0] + 1)
    data["floquet_multiplier"] = ((), run.floquet_multiplier(1), {
        "units": "1", "long_name": "largest Floquet multiplier |mu_max| of the last gait "
        "cycle's stroboscopic map (stable when < 1)"})
    data["floquet_exponent"] = ((), run.floquet_exponent_per_s(1), {
        "units": "1/s", "long_name": "ln|mu_max| / T of the last gait cycle"})
    data["floquet_multiplier_of_period"] = (
        "period", np.array([run.floquet_multiplier(int(p)) for p in periods]), {
            "units": "1", "long_name": "|mu_max| of the map over the last p gait cycles"})
    return data


def trajectory_dataset(case: Case, run: Integration) -> xr.Dataset:
    """The sampled trajectory, solver counters, stroboscopic section and tangent results.

    Besides the time series: ``section_x/y/vx/vy`` and ``section_time`` on ``cycle``
    (the last ``analysis.section_cycles`` gait-cycle starts, oldest first, NaN-padded;
    none for an unforced gait), ``lyapunov_exponent`` and ``lyapunov_ci_halfwidth``
    [1/s], ``lyapunov_spectrum`` on ``exponent``, ``floquet_multiplier`` (|μ_max|, p = 1),
    ``floquet_exponent`` [1/s] and ``floquet_multiplier_of_period`` on ``period``
    (p = 1 ... ``analysis.floquet_cycles``); NaN where not computed.
    """
    coords = {"time": ("time", run.times_s, {"units": "s", "long_name": "time"})}
    data = {}
    for name, (channel, units, description) in TIME_SERIES.items():
        column = run.samples[:, k.CHANNELS.index(channel)]
        data[name] = ("time", column, {"units": units, "long_name": description})
    penetration = run.samples[:, k.CHANNELS.index("penetration")]
    data["in_contact"] = ("time", penetration > 0.0, {"long_name": "head in contact"})
    data["accepted_steps"] = ((), run.accepted_steps)
    data["rejected_steps"] = ((), run.rejected_steps)
    data["rhs_evaluations"] = ((), run.rhs_evaluations)
    data["wall_time"] = ((), run.wall_time_s)
    data["n_impacts"] = ((), run.n_impacts, {"units": "1", "long_name": "contact onsets"})
    data["status"] = ((), run.status)
    data["error"] = ((), run.error)
    data.update(_tangent_variables(run))
    coords["cycle"] = ("cycle", np.arange(run.section.shape[0]),
                       {"long_name": "section point (oldest first)"})
    coords["period"] = ("period", np.arange(1, run.monodromy.shape[0] + 1),
                        {"units": "1", "long_name": "period p [gait cycles]"})
    coords["exponent"] = ("exponent", np.arange(1, run.lyapunov_exponents_per_s.size + 1),
                          {"long_name": "exponent rank"})
    ds = xr.Dataset(data, coords=coords)
    for name, (units, description) in SCALARS.items():
        ds[name].attrs.update(units=units, long_name=description)
    ds.attrs.update(
        case_id=case.case_id,
        hipstudy_version=__version__,
        head_mass_kg=case.head_mass_kg,
        contact_stiffness_n_m1p5=case.stiffness,
        clearance_m=case.clearance_m,
        head_radius_m=case.head_radius_m,
        cup_radius_m=case.cup_radius_m,
        gait_period_s=case.gait.period_s,
    )
    return ds


def simulate(cfg_or_overrides: DictConfig | Sequence[str] | None = None,
             analyse: bool = True) -> xr.Dataset:
    """Simulate one case and return its result Dataset (SPEC §3).

    Parameters
    ----------
    cfg_or_overrides : DictConfig or sequence of str, optional
        A composed config, or Hydra overrides applied to the defaults.
    analyse : bool
        Add the analysis results (squeak peaks, stick/slip, contact statistics,
        response class); the time series and counters are always there.

    Returns
    -------
    xarray.Dataset
        Time series on ``time`` [s] with ``units`` attrs, scalars, ``status`` (``ok`` or
        ``failed``), ``error`` and the ``case_id`` and resolved config in ``attrs``.

    Raises
    ------
    ConfigError
        Invalid configuration (nothing is simulated).
    """
    cfg = _as_config(cfg_or_overrides)
    case = build_case(cfg)
    an = cfg.analysis
    settings = lyapunov_settings(cfg)
    run = integrate(case, TABLEAUX[cfg.solver.method],
                    lyapunov=settings if analyse and an.lyapunov else None,
                    section_cycles=int(an.section_cycles))
    run = _padded(run, settings)
    ds = trajectory_dataset(case, run)
    ds.attrs["config_yaml"] = resolved_yaml(cfg)
    if analyse:
        ds = analyse_case(ds, cfg)
    if case.record_cycles is not None:
        ds = ds.isel(time=case.recorded_rows)
    return ds

