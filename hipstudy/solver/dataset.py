"""The solver's part of a per-case :class:`xarray.Dataset`: trajectory, counters, section.

Names, dims and attrs come from the output table, :mod:`hipstudy.variables`; the
analysis adds its variables in :mod:`hipstudy.analysis.case`, and
:func:`hipstudy.pipeline.simulate` runs the whole case.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TypeVar

import numpy as np
import xarray as xr
from omegaconf import DictConfig

from hipstudy import __version__
from hipstudy.config.case import Case
from hipstudy.config.spatial_case import SpatialCase
from hipstudy.solver import spatial_kernel as sk
from hipstudy.solver.integrate import FloquetRun, Integration, LyapunovSettings, TangentRun
from hipstudy.solver.spatial_integrate import SpatialIntegration
from hipstudy.variables import KERNEL_CHANNELS, SPATIAL_CHANNELS, attrs, outputs_of


def lyapunov_settings(cfg: DictConfig) -> LyapunovSettings:
    """The ``analysis.lyapunov_*`` and ``analysis.floquet_cycles`` keys as settings."""
    an = cfg.analysis
    return LyapunovSettings(
        interval_s=float(an.lyapunov_interval_s), exponents=int(an.lyapunov_exponents),
        transient_fraction=float(an.lyapunov_transient_fraction),
        batches=int(an.lyapunov_batches), floquet_cycles=int(an.floquet_cycles),
        rtol=None if an.lyapunov_rtol is None else float(an.lyapunov_rtol))


AnyRun = TypeVar("AnyRun", bound=FloquetRun)


def padded(run: AnyRun, settings: LyapunovSettings) -> AnyRun:
    """``run`` (either model) with its exponent and monodromy arrays at the sizes the
    config fixes.

    The store needs the same per-case dims in every case: a run without the tangent
    equations, or with fewer simulated cycles than ``floquet_cycles``, is NaN-padded.
    """
    exponents = np.full(settings.exponents, np.nan)
    exponents[:run.lyapunov_exponents_per_s.size] = run.lyapunov_exponents_per_s
    n, width, _ = run.monodromy.shape
    monodromy = np.full((settings.floquet_cycles, width, width), np.nan)
    onsets = np.zeros(settings.floquet_cycles, dtype=int)
    if n:
        monodromy[-n:] = run.monodromy
        onsets[-n:] = run.monodromy_onsets
    return replace(run, lyapunov_exponents_per_s=exponents, monodromy=monodromy,
                   monodromy_onsets=onsets)


SECTION_COLUMNS = ("section_x", "section_y", "section_vx", "section_vy")
"""The section variables, in the column order of :attr:`Integration.section`."""

RUN_VARIABLES = ("accepted_steps", "rejected_steps", "rhs_evaluations", "wall_time",
                 "n_impacts", "status", "error")
"""The scalar solver counters and outcome, the same in both models' Datasets."""


def _run_variables(run: Integration | SpatialIntegration) -> dict[str, tuple]:
    """:data:`RUN_VARIABLES` of ``run`` (``wall_time`` is its ``wall_time_s``)."""
    return {name: ((), getattr(run, name if name != "wall_time" else "wall_time_s"),
                   attrs(name)) for name in RUN_VARIABLES}


def _section_coords(n_cycles: int, n_periods: int, n_exponents: int) -> dict[str, tuple]:
    """The ``cycle``, ``period`` and ``exponent`` coordinates of the per-case dims."""
    return {"cycle": ("cycle", np.arange(n_cycles), {"long_name": "section point (oldest first)"}),
            "period": ("period", np.arange(1, n_periods + 1),
                       {"units": "1", "long_name": "period p [gait cycles]"}),
            "exponent": ("exponent", np.arange(1, n_exponents + 1),
                         {"long_name": "exponent rank"})}


def _case_attrs(case: Case | SpatialCase, stiffness: float) -> dict[str, object]:
    """The Dataset attrs both models write: identity, version, mass, the (cap) contact
    stiffness ``stiffness`` [N/m^1.5] and the geometry."""
    return dict(case_id=case.case_id, hipstudy_version=__version__,
                head_mass_kg=case.head_mass_kg, contact_stiffness_n_m1p5=stiffness,
                clearance_m=case.clearance_m, head_radius_m=case.head_radius_m,
                cup_radius_m=case.cup_radius_m, gait_period_s=case.gait.period_s)


def _lyapunov_variables(run: TangentRun, n_exponents: int) -> dict[str, tuple]:
    """λ₁, its confidence half-width and the spectrum (NaN-padded to ``n_exponents``) of
    either model's run."""
    spectrum = np.full(n_exponents, np.nan)
    spectrum[:run.lyapunov_exponents_per_s.size] = run.lyapunov_exponents_per_s
    return {
        "lyapunov_exponent": ((), run.lyapunov_exponent_per_s, attrs(
            "lyapunov_exponent", intervals=int(run.lyapunov_intervals))),
        "lyapunov_ci_halfwidth": ((), run.lyapunov_ci_halfwidth_per_s, attrs(
            "lyapunov_ci_halfwidth", batches=int(run.lyapunov_batches))),
        "lyapunov_spectrum": ("exponent", spectrum, attrs("lyapunov_spectrum")),
    }


def _tangent_variables(run: Integration) -> dict[str, tuple]:
    """Section, Lyapunov and Floquet results on fixed per-case dims (NaN where absent)."""
    data: dict[str, tuple] = {"section_time": ("cycle", run.section_times_s,
                                               attrs("section_time"))}
    for column, name in enumerate(SECTION_COLUMNS):
        data[name] = ("cycle", run.section[:, column], attrs(name))
    data.update(_lyapunov_variables(run, run.lyapunov_exponents_per_s.size))
    data.update(_floquet_variables(run))
    return data


def _floquet_variables(run: FloquetRun) -> dict[str, tuple]:
    """|μ_max| and ln|μ_max|/T of the last cycle, and |μ_max| of the last p = 1 ...
    (kept cycles) cycles, of either model's (padded) run; NaN where not computed."""
    periods = np.arange(1, run.monodromy.shape[0] + 1)
    return {
        "floquet_multiplier": ((), run.floquet_multiplier(1), attrs("floquet_multiplier")),
        "floquet_exponent": ((), run.floquet_exponent_per_s(1), attrs("floquet_exponent")),
        "floquet_multiplier_of_period": (
            "period", np.array([run.floquet_multiplier(int(p)) for p in periods]),
            attrs("floquet_multiplier_of_period")),
    }


TRANSPOSE_BLOCK_ROWS = 512
"""Rows per block of :func:`channel_rows`: 512 rows x ~15 float64 channels (60 kB) stay in
cache while transposed (one pass over the samples ~0.7 ms instead of ~7 ms for a whole
``samples.T`` copy or per-column copies of a one-cycle case's 50 001 x 15 samples)."""


def channel_rows(samples: np.ndarray) -> np.ndarray:
    """``samples`` (n_samples, n_channels) as C-contiguous rows (n_channels, n_samples).

    The kernel writes one sample (every channel) per row, so a channel is a strided
    column; each consumer of a per-case Dataset variable (the analyses, the store's
    float32 cast) then reads with a stride of a whole row. Transposed once here, block by
    block, every channel is a contiguous row with the same float64 values.
    """
    samples = np.asarray(samples)
    out = np.empty(samples.shape[::-1], dtype=samples.dtype)
    for start in range(0, samples.shape[0], TRANSPOSE_BLOCK_ROWS):
        block = samples[start:start + TRANSPOSE_BLOCK_ROWS]
        out[:, start:start + block.shape[0]] = block.T
    return out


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
    rows = channel_rows(run.samples)
    for column, name in enumerate(KERNEL_CHANNELS):
        data[name] = ("time", rows[column], attrs(name))
    penetration = rows[KERNEL_CHANNELS.index("penetration")]
    data["in_contact"] = ("time", penetration > 0.0, attrs("in_contact"))
    data.update(_run_variables(run))
    data.update(_tangent_variables(run))
    coords.update(_section_coords(run.section.shape[0], run.monodromy.shape[0],
                                  run.lyapunov_exponents_per_s.size))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(_case_attrs(case, case.stiffness))
    return ds


SPATIAL_SECTION_COLUMNS = ("section_x", "section_y", "section_z", "section_vx", "section_vy",
                           "section_vz")
"""The spatial section variables, in the column order of :attr:`SpatialIntegration.section`."""


def spatial_trajectory_dataset(case: SpatialCase, run: SpatialIntegration,
                               settings: LyapunovSettings) -> xr.Dataset:
    """The sampled spatial trajectory, counters and section, on the planar Dataset's names.

    ``x, y, vx, ...`` are the pelvis-frame components (x anterior, y superior), ``z, vz,
    az`` the lateral ones; ``contact_polar_angle`` is in degrees from the cup pole;
    ``rim_contact`` is in contact on the rim fillet. ``lyapunov_exponent``,
    ``lyapunov_ci_halfwidth``, ``lyapunov_spectrum`` and the Floquet variables
    (``floquet_multiplier``, ``floquet_exponent``, ``floquet_multiplier_of_period``, from
    the 7 x 7 monodromy of (e, ė, δ̇⁻)) are the run's, as in the planar Dataset (NaN if
    not computed), all on dims of the sizes ``settings`` fixes (same dims as a planar
    case's, so reports and queries read both).
    """
    run = padded(run, settings)
    coords = {"time": ("time", run.times_s, {"units": "s", "long_name": "time"})}
    data = {}
    rows = dict(zip(sk.CHANNELS, channel_rows(run.samples), strict=True))
    for name, channel in SPATIAL_CHANNELS.items():
        values = rows[channel]
        if name == "contact_polar_angle":
            values = np.degrees(values)
        data[name] = ("time", values, attrs(name))
    penetration = rows["penetration"]
    data["in_contact"] = ("time", penetration > 0.0, attrs("in_contact"))
    data["rim_contact"] = ("time", (penetration > 0.0) & (rows["rim_contact"] > 0.5),
                           attrs("rim_contact"))
    data.update(_run_variables(run))
    data["section_time"] = ("cycle", run.section_times_s, attrs("section_time"))
    for column, name in enumerate(SPATIAL_SECTION_COLUMNS):
        data[name] = ("cycle", run.section[:, column], attrs(name))
    data.update(_lyapunov_variables(run, settings.exponents))
    data.update(_floquet_variables(run))
    coords.update(_section_coords(run.section.shape[0], settings.floquet_cycles,
                                  settings.exponents))
    order = [v.name for v in outputs_of("spatial") if v.name in data]
    ds = xr.Dataset({name: data[name] for name in order}, coords=coords)
    ds.attrs.update(
        _case_attrs(case, case.stiffness_cap),
        model="spatial",
        rim_stiffness_n_m1p5=case.stiffness_rim,
        **{f"cup_pole_{axis}": float(v) for axis, v in zip("xyz", case.pole, strict=True)},
        half_opening_deg=float(np.degrees(case.half_opening_rad)),
        rim_blend_start_deg=float(np.degrees(case.half_opening_rad - case.rim_transition_rad)),
    )
    return ds
