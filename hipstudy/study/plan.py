"""A study plan: the grid expanded into validated cases with their ids and the store layout.

Planning validates every case and computes its id before anything runs or is written, so
a bad value anywhere in the grid is reported up front (one sentence, nothing written).
Each case is built as a plain dict on a once-composed base (:mod:`hipstudy.study.cases`),
and the plan keeps only its id (16 bytes) and kept rows (16 bytes): 10^5 cases plan in
under a minute, 10^6 in about 4 min and 64 MiB on a loaded 2-core host
(``benchmarks/plan.py``).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from hipstudy.config import compose
from hipstudy.errors import ConfigError
from hipstudy.study.cases import CaseBuilder, config_yaml
from hipstudy.study.definition import StudyDefinition
from hipstudy.study.grid import (
    Grid,
    GridCase,
    build_grid,
    command_line_first,
    split_overrides,
    zip_coordinates,
)
from hipstudy.study.objectstore import location
from hipstudy.study.preload import PROBE_DURATION_S
from hipstudy.study.probe import cached_schema
from hipstudy.study.store import StoreLayout, VariableSpec

DURATION_ENV = "HIPSTUDY_DURATION_S"
"""Environment variable that sets every planned case's ``solver.duration_s`` [s] (quick
smoke runs of the README and the docs); it becomes part of each case's config and id."""
EXECUTION_KEYS = ("study.", "cluster.", "hydra.", "solver.wall_time_limit_s")
"""Override keys that choose where and how cases run: they do not name a store."""
MAX_CASES = 10_000
"""Default ``study.max_cases``: a larger grid is refused unless allowed (``--yes``)."""
ANNOUNCE_CASES = 1_000
"""Grids above this many cases print their count and planning estimate first."""
PLAN_S_PER_CASE = 5e-4
"""Planning time per case (build, validate, hash) [s], measured with benchmarks/plan.py
(0.2-0.5 ms on a loaded 2-core host)."""
ID_CHARS = 16
"""Hex digits of a case id (:func:`~hipstudy.config.identity.text_digest`)."""
DIGEST_BLOCK = 65_536
"""Case ids hashed at a time by :func:`grid_digest`."""
MAX_SLUG_CHARS = 80
"""Longest readable part of an ad-hoc store name (the hash keeps longer ones distinct)."""
UNSAFE_NAME_CHARS = re.compile(r"[^A-Za-z0-9._=,+-]")
STUDY_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9._=,+-]*$")


@dataclass(frozen=True)
class PlannedCase:
    """One case of a plan: grid position, labels, overrides, resolved config and id.

    ``time_rows`` are the rows (first, stop) of the output grid t = row / rate whose
    samples the case keeps (``solver.record_cycles``).
    """

    grid_case: GridCase
    config_yaml: str
    case_id: str
    time_rows: tuple[int, int]


class PlannedCases(Sequence[PlannedCase]):
    """The cases of a plan, in C order over the grid, built on demand.

    Planning keeps of each case only its id and kept time rows (a few dozen bytes); a
    :class:`PlannedCase` with its resolved config YAML is rebuilt from the grid when it is
    asked for (``cases[i]``, iteration), a few ms each, so a driver never holds 10^5
    configs.

    Parameters
    ----------
    builder : CaseBuilder
        Builds a case's resolved config (see :mod:`hipstudy.study.cases`).
    case_ids : ndarray of bytes (``S16``)
        Every case's id, flat, as ASCII bytes (16 bytes a case; the :attr:`ids` property
        gives them as ``str``).
    time_rows : ndarray of int, shape (n, 2)
        Every case's first and stop kept row.
    max_peaks : int
        The largest ``analysis.n_peaks`` of the cases.
    """

    def __init__(self, builder: CaseBuilder, case_ids: np.ndarray, time_rows: np.ndarray,
                 max_peaks: int):
        self._builder = builder
        self._ids = case_ids
        self.time_rows = time_rows
        self.max_peaks = max_peaks

    @property
    def ids(self) -> np.ndarray:
        """Every case's id, flat (object array of ``str``, built when asked for)."""
        return self._ids.astype(str).astype(object)

    def case_id(self, i: int) -> str:
        """The id of case ``i`` (flat)."""
        return self._ids[i].decode()

    def __len__(self) -> int:
        return len(self._ids)

    def __getitem__(self, i: int | slice) -> PlannedCase | list[PlannedCase]:
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        i = range(len(self))[i]
        grid_case = self._builder.grid.case(i)
        yaml_text = config_yaml(self._builder.resolved(grid_case, validated=False))
        return PlannedCase(grid_case, yaml_text, self.case_id(i),
                           (int(self.time_rows[i, 0]), int(self.time_rows[i, 1])))

    def labels(self, i: int) -> dict:
        """Grid labels of case ``i`` (flat), without building its config."""
        return self._builder.grid.case(i).labels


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
    cases : PlannedCases
        Every case in C order over the grid (built on demand).
    store : Path or str
        The store (``study.store``): a local path, or an ``s3://`` URL (a ``str``, see
        :mod:`hipstudy.study.objectstore`).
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
    cases: PlannedCases
    store: Path | str
    cluster: dict
    analyse: bool
    probe_yaml: str

    def case_ids(self) -> np.ndarray:
        """Planned case ids over the grid shape (object array)."""
        return self.cases.ids.reshape(self.grid.shape)

    def to_dict(self) -> dict:
        """The study definition as run (stored in the store's provenance)."""
        return {**self.definition.to_dict(), "command_overrides": list(self.command_overrides),
                "fixed_overrides": list(self.grid.fixed),
                "axes": [a.to_dict() for a in self.grid.axes], "analyse": self.analyse}


def _key(override: str) -> str:
    return override.split("=", 1)[0].lstrip("+~")


def physics_overrides(overrides: Sequence[str]) -> list[str]:
    """The overrides that change what a case computes (not where or how it runs)."""
    return [o for o in overrides
            if not any(_key(o) == k.rstrip(".") or _key(o).startswith(k)
                       for k in EXECUTION_KEYS)]


def grid_digest(grid: Grid, case_ids: Sequence[str] | np.ndarray) -> str:
    """8 hex digits identifying a grid: its dims, labels and every planned case id (``str``
    or ASCII ``bytes``).

    The SHA-256 of ``json.dumps({"axes": ..., "cases": [...]}, sort_keys=True)``, fed in
    blocks of :data:`DIGEST_BLOCK` ids: the text of 10^6 ids is never built at once
    (that text, its pieces and a list of the ids: planning 10^6 cases peaked 122 MiB
    higher, 186 instead of 64 MiB, benchmarks/plan.py).
    """
    axes = json.dumps([[a.name, list(map(str, a.labels))] for a in grid.axes])
    sha = hashlib.sha256(f'{{"axes": {axes}, "cases": ['.encode())
    for start in range(0, len(case_ids), DIGEST_BLOCK):
        block = case_ids[start:start + DIGEST_BLOCK]
        text = ", ".join(json.dumps(c.decode() if isinstance(c, bytes) else str(c))
                         for c in block)
        sha.update(((", " if start else "") + text).encode())
    sha.update(b"]}")
    return sha.hexdigest()[:8]


def ad_hoc_name(study: str, overrides: Sequence[str], digest: str) -> str:
    """Store name of a run with command-line overrides, e.g. ``default__friction=low__1a2b3c4d``.

    The readable part lists the overrides by their last key component; the digest of the
    planned cases (see :func:`grid_digest`) tells apart runs whose overrides read alike
    or whose input files changed, so a run never resumes another config's store.
    """
    parts = []
    for override in overrides:
        key, _, value = override.partition("=")
        parts.append(f"{key.lstrip('+~').split('.')[-1]}={value}")
    # ".." is refused in a store name (it reads as a parent directory): gait.path=../w.csv
    slug = re.sub(r"\.{2,}", ".", UNSAFE_NAME_CHARS.sub("-", "__".join(parts)))[:MAX_SLUG_CHARS]
    return f"{study}__{slug}__{digest}"


def _check_study_name(name: str) -> None:
    if not STUDY_NAME.match(name) or ".." in name:
        raise ConfigError(f"study.name={name}: must be a file name of letters, digits and "
                          "._=,+- (not empty, no '/' or '..'), e.g. study.name=my_campaign.")


def check_grid_size(grid: Grid, max_cases: float | None = None,
                    note: Callable[[str], None] | None = None) -> int:
    """The grid's case count, checked before any case is composed.

    A grid above ``study.max_cases`` (default :data:`MAX_CASES`) is refused unless
    ``max_cases`` (``--yes``: infinity) allows it; above :data:`ANNOUNCE_CASES`, ``note``
    is told the count and the planning estimate.

    Raises
    ------
    ConfigError
        Too many cases, or a malformed ``study.max_cases``.
    """
    n = math.prod(grid.shape)
    text = next((o.split("=", 1)[1] for o in reversed(grid.fixed)
                 if o.split("=", 1)[0].lstrip("+") == "study.max_cases"), None)
    limit = MAX_CASES
    if text not in (None, "null"):
        try:
            limit = int(text)
            if limit < 1:
                raise ValueError
        except ValueError:
            raise ConfigError(f"study.max_cases={text}: must be an integer >= 1.") from None
    if max_cases is not None:
        limit = max(limit, max_cases)
    shape = " x ".join(f"{a.name} ({a.size})" for a in grid.axes)
    estimate = n * PLAN_S_PER_CASE
    if n > limit:
        raise ConfigError(f"the grid {shape} has {n} cases, more than study.max_cases="
                          f"{limit:g} (planning alone takes ≈ {estimate / 60:.3g} min); set "
                          f"study.max_cases={n} or pass --yes to run it, or sweep fewer "
                          "values.")
    if note is not None and n > ANNOUNCE_CASES:
        note(f"planning {n} cases ({shape}), ≈ {estimate:.0f} s")
    return n


def plan_study(definition: StudyDefinition, command_overrides: Sequence[str] = (),
               multirun: bool = False, zips: dict | None = None,
               analyse: bool = True, max_cases: float | None = None,
               note: Callable[[str], None] | None = None) -> StudyPlan:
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
    max_cases : float, optional
        Allow grids up to this many cases whatever ``study.max_cases`` says (``--yes``).
    note : callable, optional
        Told the case count and planning estimate of a large grid.

    Raises
    ------
    ConfigError
        A malformed sweep, an unknown key or option, an invalid value in any case,
        a sweep without ``-m``, two cases with the same id, or cases that disagree on
        the time grid. A fault of a value the study file gave (and the command line did
        not) names the file first.
    """
    try:
        return _plan(definition, command_overrides, multirun, zips, analyse, max_cases, note)
    except ConfigError as exc:
        raise _named_for_the_file(exc, definition, command_overrides) from None


def _named_for_the_file(exc: ConfigError, definition: StudyDefinition,
                        command_overrides: Sequence[str]) -> ConfigError:
    """``exc`` prefixed with the study file when the key it names (``key=value: ...``) is
    the file's, not the command line's: ``friction=lw: unknown option`` from a study's
    grid did not say which file to fix."""
    text = str(exc)
    if not definition.source or text.startswith(definition.source):
        return exc
    key = _key(text.split(":", 1)[0]).strip()
    given_by_file = {_key(o) for o in definition.overrides} | {_key(k) for k, _ in
                                                               definition.sweeps}
    if key in given_by_file and key not in {_key(o) for o in command_overrides}:
        return type(exc)(f"{definition.source}: {text}")
    return exc


def _plan(definition: StudyDefinition, command_overrides: Sequence[str], multirun: bool,
          zips: dict | None, analyse: bool, max_cases: float | None,
          note: Callable[[str], None] | None) -> StudyPlan:
    file_sweeps = [f"{k}={v}" for k, v in definition.sweeps]
    file_fixed, file_axes = split_overrides(list(definition.overrides) + file_sweeps)
    cli_fixed, cli_axes = split_overrides(command_overrides)
    if cli_axes and not multirun:
        key = cli_axes[0][0]
        raise ConfigError(f"{key}={','.join(cli_axes[0][1])}: a sweep needs -m "
                          "(hipstudy run -m ...); a list value is written [a,b].")
    study_name = [f"study.name={definition.name}"]
    duration = os.environ.get(DURATION_ENV)
    env_fixed = [f"solver.duration_s={duration}"] if duration else []
    file_axes, file_zips = command_line_first(file_axes, definition.zips, cli_fixed, cli_axes)
    grid = build_grid(study_name + file_fixed + cli_fixed + env_fixed, file_axes + cli_axes,
                      {**file_zips, **(zips or {})})
    n = check_grid_size(grid, max_cases, note)
    # 16 bytes of id and 16 of rows a case (a dict of the ids seen and an object array of
    # str were ~195 B a case more: 195 MiB for 10^6 cases).
    ids = np.empty(n, dtype=f"S{ID_CHARS}")
    rows = np.empty((n, 2), dtype=np.int64)
    rates, stores, models, peaks = set(), set(), set(), 0
    builder = CaseBuilder(grid)
    for flat, grid_case in enumerate(grid.iter_cases()):
        # Each case is validated and gets its id without an OmegaConf config of its own
        # (see hipstudy.study.cases); the plan keeps only the id and the kept rows.
        _, facts = builder.build(grid_case)
        cid = facts.case_id
        if len(cid) != ID_CHARS or not cid.isascii():
            raise AssertionError(f"case id {cid!r}: expected {ID_CHARS} hex digits")
        ids[flat], rows[flat] = cid, facts.time_rows
        rates.add(facts.sample_rate_hz)
        models.add(facts.model)
        stores.add(facts.store)
        peaks = max(peaks, facts.n_peaks)
    _check_unique(grid, ids)
    named = physics_overrides(command_overrides)
    if named and not any(_key(o) in ("study.name", "study.store") for o in command_overrides):
        # Each distinct ad-hoc run gets its own store (resumed by the same command). The
        # name is a case override like the study's, so every case's config (printed by
        # --cfg, kept in the store) names the store the run writes; a name changes no id.
        name = ad_hoc_name(definition.name, named, grid_digest(grid, ids))
        # Last, so that it also wins over a study file's own study.name.
        grid = Grid((*grid.fixed, f"study.name='{name}'"), grid.axes)
        builder = CaseBuilder(grid)
        stores = {builder.build(grid.case(0))[1].store}
    cases = PlannedCases(builder, ids, rows, peaks)
    # The last case's composed config, as the old planner left it: cluster, name, store.
    cfg = builder.composed_config(grid.case(n - 1))
    if len(models) > 1:
        raise ConfigError(f"model={','.join(sorted(models))}: every case of a study has one "
                          "model (their results have different variables); run one study "
                          "per model and compare them with hipstudy report --compare.")
    if len(rates) > 1:
        raise ConfigError(f"solver.sample_rate_hz={sorted(rates)}: every case of a study shares "
                          "one time axis; give a single sample rate.")
    if cfg.cluster.name == "address" and OmegaConf.is_missing(cfg.cluster, "address"):
        raise ConfigError("cluster.address=???: cluster=address needs the scheduler, e.g. "
                          "cluster.address=tcp://HOST:8786.")
    _check_study_name(str(cfg.study.name))
    store = stores.pop()
    if str(store).strip() in ("", ".", "None"):
        raise ConfigError(f"study.store={'null' if store in (None, 'None') else store}: give "
                          "the store's path, e.g. study.store=results/my_study.zarr (or "
                          "study.name=NAME for results/NAME.zarr).")
    probe = compose(list(grid.case(0).overrides) + [f"solver.duration_s={PROBE_DURATION_S}"])
    return StudyPlan(definition, tuple(command_overrides), grid, cases, location(store),
                     OmegaConf.to_container(cfg.cluster, resolve=True), analyse,
                     OmegaConf.to_yaml(probe, resolve=True))


def _check_unique(grid: Grid, ids: np.ndarray) -> None:
    """Refuse two grid points with the same case id: the first case (in C order) whose id
    an earlier case has, named with that earlier case.

    Raises
    ------
    ConfigError
        Two grid points are the same case.
    """
    if len(ids) < 2:
        return
    order = np.argsort(ids, kind="stable")
    ranked = ids[order]
    repeats = order[1:][ranked[1:] == ranked[:-1]]
    if not repeats.size:
        return
    later = int(repeats.min())
    first = int(np.flatnonzero(ids[:later] == ids[later])[0])
    raise ConfigError(f"grid points {grid.case(first).labels} and {grid.case(later).labels} "
                      f"are the same case ({ids[later].decode()}); remove the duplicate "
                      "value.")


def layout_of(plan: StudyPlan, schema: dict[str, VariableSpec],
              other_sizes: dict[str, int]) -> StoreLayout:
    """The store layout of ``plan`` given the per-case schema and dim sizes of a probe case.

    ``time`` spans every case's kept window (from the earliest kept sample to the latest,
    at their true times), ``peak`` the largest ``analysis.n_peaks``; other per-case dims
    keep the probe's size.
    """
    grid_coords = {axis.name: list(axis.labels) for axis in plan.grid.axes}
    extra = {name: (axis.name, list(values)) for axis in plan.grid.axes
             for name, values in zip_coordinates(axis).items()}
    probe = OmegaConf.create(plan.probe_yaml)
    rate = float(probe.solver.sample_rate_hz)
    stride = series_stride(OmegaConf.select(probe, "study.time_series", default="full"), rate)
    rows = plan.cases.time_rows
    first = -(-int(rows[:, 0].min()) // max(stride, 1))
    sizes = {**other_sizes}
    if stride:
        sizes["time"] = -(-int(rows[:, 1].max()) // stride) - first
    else:
        schema = {name: spec for name, spec in schema.items() if "time" not in spec.dims}
    if any("peak" in spec.dims for spec in schema.values()):
        sizes["peak"] = plan.cases.max_peaks
    described = {axis.name: {"long_name": " / ".join(axis.keys) if len(axis.keys) > 1 else
                             axis.keys[0] + (" (config group)" if _is_group(axis) else "")}
                 for axis in plan.grid.axes}
    described.update({name: {"long_name": key} for axis in plan.grid.axes
                      if len(axis.keys) > 1
                      for name, key in zip(zip_coordinates(axis), axis.keys, strict=True)})
    return StoreLayout(grid_coords, extra, sizes, rate / max(stride, 1), schema,
                       time_start_row=first, coord_attrs=described,
                       series_stride=max(stride, 1))


def series_stride(time_series: object, sample_rate_hz: float) -> int:
    """Output samples per stored sample for ``study.time_series``: 1 for ``full``, 0 for
    ``none``, ``sample_rate_hz / rate`` for a rate [Hz].

    Raises
    ------
    ConfigError
        Not ``full``, ``none`` or a rate that divides ``solver.sample_rate_hz``.
    """
    if time_series in ("full", None):
        return 1
    if time_series == "none":
        return 0
    try:
        rate = float(time_series)
    except (TypeError, ValueError):
        rate = math.nan
    stride = sample_rate_hz / rate if rate > 0 else math.nan
    if not math.isfinite(stride) or stride < 1 or abs(stride - round(stride)) > 1e-9:
        raise ConfigError(f"study.time_series={time_series}: must be full, none, or a rate "
                          f"in Hz that divides solver.sample_rate_hz={sample_rate_hz:g} "
                          f"(e.g. {sample_rate_hz / 10:g}).")
    return int(round(stride))


def _is_group(axis: object) -> bool:
    return "." not in axis.keys[0] and not all(isinstance(v, float) for v in axis.labels)


def probe_schema(plan: StudyPlan) -> tuple[dict[str, VariableSpec], dict[str, int]]:
    """The tiny probe case's variables, dims and the sizes of other dims: simulated, or
    from the cache when everything that decides them is unchanged
    (:func:`~hipstudy.study.probe.cached_schema`)."""
    return cached_schema(plan.probe_yaml, plan.analyse)
