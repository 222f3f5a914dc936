"""``simulate``: one case from config to a labelled per-case :class:`xarray.Dataset`."""

from __future__ import annotations

from collections.abc import Sequence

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


def _as_config(cfg_or_overrides: DictConfig | Sequence[str] | None) -> DictConfig:
    if isinstance(cfg_or_overrides, DictConfig):
        return cfg_or_overrides
    return compose(list(cfg_or_overrides or []))


def trajectory_dataset(case: Case, run: Integration) -> xr.Dataset:
    """The sampled trajectory and solver counters of one integration as a Dataset."""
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
    lyapunov = None
    if analyse and cfg.analysis.lyapunov:
        lyapunov = LyapunovSettings(float(cfg.analysis.lyapunov_interval_s),
                                    float(cfg.analysis.lyapunov_perturbation_m))
    run = integrate(case, TABLEAUX[cfg.solver.method], lyapunov=lyapunov)
    ds = trajectory_dataset(case, run)
    ds.attrs["config_yaml"] = resolved_yaml(cfg)
    if analyse:
        ds = analyse_case(ds, cfg, run.lyapunov_exponent_per_s, run.lyapunov_intervals)
    if case.record_cycles is not None:
        ds = ds.isel(time=case.recorded_rows)
    return ds

