"""A study plan: the grid expanded into validated cases with their ids and the store layout.

Planning composes and validates every case before anything runs or is written, so a bad
value anywhere in the grid is reported up front (one sentence, nothing written).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from hipstudy.config import Composer, build_case, case_id, compose
from hipstudy.errors import ConfigError
from hipstudy.study.definition import StudyDefinition
from hipstudy.study.grid import Grid, GridCase, build_grid, split_overrides, zip_coordinates
from hipstudy.study.store import StoreLayout, VariableSpec, schema_of

PROBE_DURATION_S = 0.002
"""Simulated time of the probe case that tells the store which variables a case has [s]."""


@dataclass(frozen=True)
class PlannedCase:
    """One case of a plan: grid position, labels, overrides, resolved config and id."""

    grid_case: GridCase
    config_yaml: str
    case_id: str
    n_time: int


@dataclass(frozen=True)
class StudyPlan:
    """Everything needed to create or resume a store and run its cases.

    Attributes
    ----------
    definition : StudyDefinition
        The study file (or the default study) the plan came from.
    command_overrides : tuple of str
        Overrides given on the command line.
    grid : Grid
        Fixed overrides and axes.
    cases : list of PlannedCase
        Every case in C order over the grid.
    store : Path
        The store path (``study.store``).
    cluster : dict
        The resolved ``cluster`` config.
    analyse : bool
        Run the analysis on every case.
    probe_yaml : str
        A tiny case's resolved config, used to warm numba on each worker.
    """

    definition: StudyDefinition
    command_overrides: tuple[str, ...]
    grid: Grid
    cases: list[PlannedCase]
    store: Path
    cluster: dict
    analyse: bool
    probe_yaml: str

    def case_ids(self) -> np.ndarray:
        """Planned case ids over the grid shape (object array)."""
        ids = np.empty(len(self.cases), dtype=object)
        ids[:] = [c.case_id for c in self.cases]
        return ids.reshape(self.grid.shape)

    def to_dict(self) -> dict:
        """The study definition as run (stored in the store's provenance)."""
        return {**self.definition.to_dict(), "command_overrides": list(self.command_overrides),
                "fixed_overrides": list(self.grid.fixed),
                "axes": [a.to_dict() for a in self.grid.axes], "analyse": self.analyse}


def _n_samples(cfg: DictConfig) -> tuple[int, float]:
    """Samples on the uniform output grid (the solver's rule: t = 0, dt, ..., ≤ duration)."""
    case = build_case(cfg)
    n = int(math.floor(case.duration_s * case.sample_rate_hz + 1e-9)) + 1
    return n, case.sample_rate_hz


def plan_study(definition: StudyDefinition, command_overrides: Sequence[str] = (),
               multirun: bool = False, zips: dict | None = None,
               analyse: bool = True) -> StudyPlan:
    """Expand a study and the command line into validated cases.

    Parameters
    ----------
    definition : StudyDefinition
        The study file.
    command_overrides : sequence of str
        Hydra overrides from the command line; sweeps need ``multirun``.
    multirun : bool
        Allow sweeps on the command line (``-m``).
    zips : dict, optional
        Extra zipped groups (name → keys) on top of the study file's.
    analyse : bool
        Run the analysis on each case.

    Raises
    ------
    ConfigError
        A malformed sweep, an unknown key or option, an invalid value in any case,
        a sweep without ``-m``, two cases with the same id, or cases that disagree on
        the time grid.
    """
    file_sweeps = [f"{k}={v}" for k, v in definition.sweeps]
    file_fixed, file_axes = split_overrides(list(definition.overrides) + file_sweeps)
    cli_fixed, cli_axes = split_overrides(command_overrides)
    if cli_axes and not multirun:
        key = cli_axes[0][0]
        raise ConfigError(f"{key}={','.join(cli_axes[0][1])}: a sweep needs -m "
                          "(hipstudy run -m ...); a list value is written [a,b].")
    study_name = [f"study.name={definition.name}"]
    grid = build_grid(study_name + file_fixed + cli_fixed, file_axes + cli_axes,
                      {**definition.zips, **(zips or {})})
    cases, seen = [], {}
    rates, stores = set(), set()
    cfg = None
    composer = Composer()
    for grid_case in grid.cases():
        cfg = composer(grid_case.overrides)
        cid = case_id(cfg)
        if cid in seen:
            raise ConfigError(f"grid points {seen[cid]} and {grid_case.labels} are the same case "
                              f"({cid}); remove the duplicate value.")
        seen[cid] = grid_case.labels
        n_time, rate = _n_samples(cfg)
        rates.add(rate)
        stores.add(str(cfg.study.store))
        cases.append(PlannedCase(grid_case, OmegaConf.to_yaml(cfg, resolve=True), cid, n_time))
    if len(rates) > 1:
        raise ConfigError(f"solver.sample_rate_hz={sorted(rates)}: every case of a study shares "
                          "one time axis; give a single sample rate.")
    if cfg.cluster.name == "address" and OmegaConf.is_missing(cfg.cluster, "address"):
        raise ConfigError("cluster.address=???: cluster=address needs the scheduler, e.g. "
                          "cluster.address=tcp://HOST:8786.")
    probe = compose(list(grid.cases()[0].overrides) + [f"solver.duration_s={PROBE_DURATION_S}"])
    return StudyPlan(definition, tuple(command_overrides), grid, cases, Path(stores.pop()),
                     OmegaConf.to_container(cfg.cluster, resolve=True), analyse,
                     OmegaConf.to_yaml(probe, resolve=True))


def layout_of(plan: StudyPlan, schema: dict[str, VariableSpec],
              other_sizes: dict[str, int]) -> StoreLayout:
    """The store layout of ``plan`` given the per-case schema and dim sizes of a probe case.

    ``time`` spans the longest case and ``peak`` the largest ``analysis.n_peaks``; other
    per-case dims keep the probe's size.
    """
    grid_coords = {axis.name: list(axis.labels) for axis in plan.grid.axes}
    extra = {name: (axis.name, list(values)) for axis in plan.grid.axes
             for name, values in zip_coordinates(axis).items()}
    sizes = {**other_sizes, "time": max(c.n_time for c in plan.cases)}
    if any("peak" in spec.dims for spec in schema.values()):
        sizes["peak"] = max(int(OmegaConf.create(c.config_yaml).analysis.n_peaks)
                            for c in plan.cases)
    rate = OmegaConf.create(plan.probe_yaml).solver.sample_rate_hz
    return StoreLayout(grid_coords, extra, sizes, float(rate), schema)


def probe_schema(plan: StudyPlan) -> tuple[dict[str, VariableSpec], dict[str, int]]:
    """Simulate the tiny probe case; its variables, dims and the sizes of other dims."""
    from hipstudy.solver import simulate

    ds = simulate(OmegaConf.create(plan.probe_yaml), analyse=plan.analyse)
    other = {d: n for d, n in ds.sizes.items() if d not in ("time", "peak")}
    return schema_of(ds), other
