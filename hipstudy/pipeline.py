"""One case from config to its labelled Dataset: config → case → integrate → analyse.

The one place that chains the steps; the solver (:mod:`hipstudy.solver`) knows nothing of
the analysis and the analysis (:mod:`hipstudy.analysis`) nothing of the kernel. The
variables of the result are declared in :mod:`hipstudy.variables`.

Importing this module imports the numba kernel, which binds numba's cache folder: a
process that wants the cache elsewhere (a dask worker, see
:func:`hipstudy.study.preload.local_numba_cache`) sets it first and imports this module
inside a function (``tests/test_import_order.py`` checks that ``hipstudy.cli`` and the
study driver do not import the kernel at import time).
"""

from __future__ import annotations

from collections.abc import Sequence

import xarray as xr
from omegaconf import DictConfig

from hipstudy.analysis.case import analyse_case
from hipstudy.config import build_case, compose
from hipstudy.config.case import Case
from hipstudy.config.resolved import resolved_yaml
from hipstudy.config.spatial_case import SpatialCase, build_spatial_case
from hipstudy.config.validate import Section
from hipstudy.solver.dataset import (
    lyapunov_settings,
    padded,
    spatial_trajectory_dataset,
    trajectory_dataset,
)
from hipstudy.solver.integrate import integrate
from hipstudy.solver.spatial_integrate import integrate_spatial
from hipstudy.solver.tableaux import TABLEAUX


def _as_config(cfg_or_overrides: DictConfig | Section | Sequence[str] | None,
               ) -> DictConfig | Section:
    if isinstance(cfg_or_overrides, DictConfig | Section):
        return cfg_or_overrides
    return compose(list(cfg_or_overrides or []))


def simulate(cfg_or_overrides: DictConfig | Section | Sequence[str] | None = None,
             analyse: bool = True, *, config_yaml: str | None = None) -> xr.Dataset:
    """Simulate one case and return its result Dataset (SPEC §3).

    Parameters
    ----------
    cfg_or_overrides : DictConfig, Section or sequence of str, optional
        A composed config, a resolved one read without OmegaConf
        (:func:`~hipstudy.config.resolved.config_section`, as a study worker does), or
        Hydra overrides applied to the defaults.
    analyse : bool
        Add the analysis results (squeak peaks, stick/slip, contact statistics,
        response class); the time series and counters are always there.
    config_yaml : str, optional
        The resolved config's YAML (``OmegaConf.to_yaml(cfg, resolve=True)``) when the
        caller already has it, as a study task does: the ``config_yaml`` attr, not dumped
        again (~6 ms of CPU per case). Default: dumped from the config.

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
    if model_of(cfg) == "spatial":
        return _simulate_spatial(cfg, analyse, config_yaml)
    case = build_case(cfg)
    an = cfg.analysis
    settings = lyapunov_settings(cfg)
    run = integrate(case, TABLEAUX[cfg.solver.method],
                    lyapunov=settings if analyse and an.lyapunov else None,
                    section_cycles=int(an.section_cycles))
    run = padded(run, settings)
    return _finished(trajectory_dataset(case, run), cfg, case, analyse, config_yaml)


def model_of(cfg: DictConfig | Section) -> str:
    """The case's model, ``planar`` or ``spatial`` (config group ``model``)."""
    return str(cfg.model.name) if "model" in cfg else "planar"


def _simulate_spatial(cfg: DictConfig | Section, analyse: bool,
                      config_yaml: str | None) -> xr.Dataset:
    """:func:`simulate` of a ``model=spatial`` case: the spatial kernel (with its
    tangent-linear Lyapunov exponent and Floquet multipliers if ``analysis.lyapunov``, as
    the planar model), then every planar analysis that applies (SPEC §10)."""
    case = build_spatial_case(cfg)
    settings = lyapunov_settings(cfg)
    run = integrate_spatial(case, TABLEAUX[cfg.solver.method],
                            section_cycles=int(cfg.analysis.section_cycles),
                            lyapunov=settings if analyse and cfg.analysis.lyapunov else None)
    return _finished(spatial_trajectory_dataset(case, run, settings), cfg, case, analyse,
                     config_yaml)


def _finished(ds: xr.Dataset, cfg: DictConfig | Section, case: Case | SpatialCase,
              analyse: bool, config_yaml: str | None = None) -> xr.Dataset:
    """Both models' last stage: the provenance YAML (``config_yaml`` if given), the
    analyses if asked, then only the recorded rows (``solver.record_cycles``; the analyses
    saw every row)."""
    ds.attrs["config_yaml"] = resolved_yaml(cfg) if config_yaml is None else config_yaml
    if analyse:
        ds = analyse_case(ds, cfg)
    if case.record_cycles is not None:
        ds = ds.isel(time=case.recorded_rows)
    return ds
