"""What a report reads from a study: the store checks, grid axes, the per-case table.

A study Dataset (``hipstudy.open_study``) has one dimension per swept parameter plus
``time`` and ``peak``; every per-case variable lives on the grid dimensions and a missing
or failed combination is NaN with its ``status``. This module turns that into a flat
table (one row per grid point) and picks out single cases; it plots nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from hipstudy.analysis.spectrum import DEFAULT_BAND_HZ
from hipstudy.config.identity import NON_PHYSICS_KEYS
from hipstudy.config.units import MM_TO_M
from hipstudy.errors import StoreError
from hipstudy.study.objectstore import exists, location
from hipstudy.study.query import (
    flat_config,
    grid_dims,
    line_keys,
    matching,
    open_study,
    varying_lines,
)
from hipstudy.variables import RESPONSE_CLASSES, RESULT_COLUMNS

REQUIRED_VARIABLES = ("status", "max_penetration", "dominant_frequency")
"""Variables without which a Dataset is not a hipstudy study."""

CLASSES = RESPONSE_CLASSES
"""Response classes of the analysis, in the order reports list them."""

MISSING = "missing"
"""Status of a grid point that holds no case (never run or not committed)."""

N_TABLE_PEAKS = 3
"""Number of squeak peaks listed per case in the results table."""

TABLE_COLUMNS = {column: (v.name, v.scale, v.header) for column, v in RESULT_COLUMNS.items()}
"""Numeric result columns of the results table and of ``summary.csv``: (variable, scale to
the column unit, header), from the output table :data:`hipstudy.variables.RESULT_COLUMNS`."""


def _text(value: object) -> str:
    """A string variable's value, with NaN / None / bytes normalised ('' when absent)."""
    if isinstance(value, bytes):
        return value.decode()
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return ""
    return str(value)


def open_store(path: str | Path) -> xr.Dataset:
    """Open a study store and check that it is a non-empty hipstudy study.

    Parameters
    ----------
    path : str or pathlib.Path
        A Zarr store written by ``hipstudy run``.

    Returns
    -------
    xarray.Dataset
        The study Dataset (lazy where the store is).

    Raises
    ------
    StoreError
        The path does not exist, is not a hipstudy store, or holds no case.
    """
    path = location(path)
    if not exists(path):
        raise StoreError(f"{path}: no such study store.")  # as every verb says it
    try:
        ds = open_study(path)
    except StoreError:
        raise
    except Exception as exc:
        raise StoreError(
            f"{str(path)!r} is not a hipstudy store (it cannot be opened as a study: {exc})."
        ) from exc
    check_study(ds, str(path))
    return numeric_zipped_axes(ds)


def numeric_zipped_axes(ds: xr.Dataset) -> xr.Dataset:
    """Index a zipped axis by its first numeric component, so it plots as a number.

    A zipped axis (e.g. ``friction_level`` over ``friction.dynamic`` and
    ``friction.static``) is labelled by strings like ``'0.01/0.015'``; its components are
    numeric coordinates on the same dim (``friction_level_dynamic``, ...). The first
    numeric, distinct-valued one becomes the dimension, the label stays a coordinate.
    """
    swaps = {}
    for dim in grid_axes(ds):
        if dim in ds.coords and np.issubdtype(ds[dim].dtype, np.number):
            continue
        for name, coord in ds.coords.items():
            if (name != dim and coord.dims == (dim,) and np.issubdtype(coord.dtype, np.number)
                    and np.unique(coord.values).size == coord.size):
                swaps[dim] = str(name)
                break
    if not swaps:
        return ds
    ds = ds.assign_coords({name: ds[name].load() for name in swaps.values()})
    return ds.swap_dims(swaps)


def check_study(ds: xr.Dataset, name: str) -> None:
    """Raise :class:`StoreError` unless ``ds`` is a study Dataset with at least one case."""
    absent = [v for v in REQUIRED_VARIABLES if v not in ds.variables]
    if absent:
        raise StoreError(
            f"{name!r} is not a hipstudy store: it has no {', '.join(map(repr, absent))} "
            f"variable."
        )
    status = np.vectorize(_text, otypes=[object])(np.asarray(ds["status"].values))
    if status.size == 0 or not np.isin(status, ("ok", "failed")).any():
        raise StoreError(f"Store {name!r} holds no finished or failed case yet; run the study.")


def grid_axes(ds: xr.Dataset) -> list[str]:
    """The swept parameters as a list: :func:`hipstudy.study.query.grid_dims`."""
    return list(grid_dims(ds))


def is_numeric_axis(ds: xr.Dataset, axis: str) -> bool:
    """True for an axis whose coordinate values are numbers (plotted as an x-axis)."""
    return axis in ds.coords and np.issubdtype(ds[axis].dtype, np.number)


def _scalar_values(ds: xr.Dataset, name: str, axes: Sequence[str]) -> np.ndarray:
    """A per-case variable flattened over the grid, in C order of ``axes``."""
    if name not in ds.variables:
        return np.full(int(np.prod([ds.sizes[a] for a in axes])), np.nan)
    values = ds[name].transpose(*axes).values
    return np.asarray(values).reshape(-1)


def case_table(ds: xr.Dataset) -> pd.DataFrame:
    """One row per grid point: swept values, results and status.

    Parameters
    ----------
    ds : xarray.Dataset
        A study Dataset (see :func:`open_store`).

    Returns
    -------
    pandas.DataFrame
        Columns: one per grid axis (its coordinate values), ``status`` (``ok``,
        ``failed`` or ``missing``), ``response_class`` (the analysis class, ``failed`` or
        ``missing``), ``peak_1_hz`` ... (the strongest squeak peaks [Hz]), the columns of
        :data:`TABLE_COLUMNS` (units in the names: µm, N, Hz, 1/s), ``evidence`` (the
        classifier's reason) and ``error``. Results of non-``ok`` cases are NaN.
    """
    axes = grid_axes(ds)
    if axes:
        index = pd.MultiIndex.from_product([ds[a].values for a in axes], names=axes)
        table = index.to_frame(index=False)
    else:  # a one-case store: one row, no swept columns
        table = pd.DataFrame(index=range(1))
    status = np.array([_text(s) for s in _scalar_values(ds, "status", axes)], dtype=object)
    status[~np.isin(status, ("ok", "failed"))] = MISSING
    ok = status == "ok"
    table["status"] = status
    if "case_id" in ds.variables:
        table["case_id"] = [_text(s) for s in _scalar_values(ds, "case_id", axes)]
    classes = np.array([_text(s) for s in _scalar_values(ds, "response_class", axes)], dtype=object)
    table["response_class"] = np.where(ok, classes, status)
    if "peak_frequency" in ds.variables:
        peaks = ds["peak_frequency"].transpose(*axes, "peak").values.reshape(len(table), -1)
    else:
        peaks = np.full((len(table), 0), np.nan)
    for k in range(N_TABLE_PEAKS):
        column = peaks[:, k] if k < peaks.shape[1] else np.full(len(table), np.nan)
        table[f"peak_{k + 1}_hz"] = np.where(ok, column, np.nan)
    for column, (name, scale, _) in TABLE_COLUMNS.items():
        if name not in ds.variables and "planar" not in RESULT_COLUMNS[column].models:
            continue  # a spatial model's result: no column in a planar study's table
        values = _scalar_values(ds, name, axes).astype(float) * scale
        table[column] = np.where(ok, values, np.nan)
    if "section_x" in ds.variables:
        section = ds["section_x"].transpose(*axes, "cycle").values.reshape(len(table), -1)
        table["section_x_um"] = [[float(v) for v in row[np.isfinite(row)] * 1e6] if o else []
                                 for row, o in zip(section, ok, strict=True)]
    table["evidence"] = [
        _text(s) if o else "" for s, o in
        zip(_scalar_values(ds, "classification_reason", axes), ok, strict=True)
    ]
    table["error"] = [_text(s) for s in _scalar_values(ds, "error", axes)]
    return table


def panel_cases(table: pd.DataFrame, where: str | None, limit: int,
                frame: pd.DataFrame | None = None) -> pd.DataFrame:
    """The cases that get per-case panels.

    Not :func:`hipstudy.study.query.select_cases` (the reader's filter, all matching rows
    of a study): this is the report's choice of figures, over its results table, with a
    default of a few cases spread over the grid; a ``where`` goes through the reader's
    :func:`~hipstudy.study.query.matching`, so both accept the same expressions.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`case_table`.
    where : str or None
        A pandas query, the expression language and columns of ``hipstudy query --where``
        (grid coordinates, config values and stored variables in SI units, e.g.
        ``"friction == 'dry' and max_penetration > 2e-6"``), evaluated over ``frame``;
        all matching cases are shown. ``None``: up to ``limit`` finished cases spread
        evenly over the grid (first and last included).
    limit : int
        Size of the default selection.
    frame : pandas.DataFrame, optional
        :func:`hipstudy.study.query.cases_frame` of the same study (rows in the table's
        order); needed with ``where``.

    Returns
    -------
    pandas.DataFrame
        The selected rows (only cases with stored results: status ``ok`` or ``failed``).

    Raises
    ------
    StoreError
        ``where`` is not a valid expression over the table's columns.
    """
    stored = table[table["status"] != MISSING]
    if where is not None:
        chosen = matching(frame.reset_index(drop=True), where, "--cases")
        return stored[stored.index.isin(chosen)]
    ok = stored[stored["status"] == "ok"]
    pool = ok if len(ok) else stored
    if len(pool) <= limit:
        return pool
    picks = np.unique(np.round(np.linspace(0, len(pool) - 1, limit)).astype(int))
    return pool.iloc[picks]


def case_label(row: pd.Series, axes: Sequence[str]) -> str:
    """A case's label from its swept values, e.g. ``cup_radius_mm=25, friction=dry``."""
    return ", ".join(f"{a}={format_value(row[a])}" for a in axes)


def format_value(value: object) -> str:
    """A coordinate value as text: 25.0 → ``25``, 0.05 → ``0.05``."""
    if isinstance(value, float | np.floating):
        return f"{float(value):g}"
    return _text(value)


def case_dataset(ds: xr.Dataset, row: pd.Series, axes: Sequence[str]) -> xr.Dataset:
    """The per-case Dataset of one table row (grid coordinates dropped to scalars)."""
    return ds.sel({a: row[a] for a in axes}).load()


@dataclass(frozen=True)
class CaseGeometry:
    """What the per-case panels need beyond the time series."""

    clearance_m: float
    """Radial clearance c [m]."""
    gait_period_s: float
    """Gait period T [s]."""
    band_hz: tuple[float, float] = DEFAULT_BAND_HZ
    """Audible band of the case's squeak analysis [Hz]."""
    squeak_floor_m_s2: float = 0.0
    """Smallest RMS amplitude of a squeak peak [m/s²] (0: none, as before the key)."""


def case_config(case: xr.Dataset) -> dict[str, object]:
    """The resolved config of a case as flat dotted keys (``{}`` if none is stored)."""
    text = case.attrs.get("config_yaml")
    if text is None and "config_yaml" in case.variables:
        text = _text(case["config_yaml"].values[()])
    if not text:
        return {}
    loaded = yaml.safe_load(text)
    return flat_config(loaded, lists=True) if isinstance(loaded, dict) else {}


def case_geometry(case: xr.Dataset) -> CaseGeometry:
    """Clearance, gait period and squeak band of a case: variables, attrs or resolved config.

    Raises
    ------
    StoreError
        The clearance is stored nowhere.
    """
    config = case_config(case)
    values = {}
    for name, config_key, scale, default in (
        ("clearance_m", "implant.clearance_mm", MM_TO_M, None),
        ("gait_period_s", "gait.period_s", 1.0, 1.0),
    ):
        if name in case.variables:
            values[name] = float(case[name].values)
        elif name in case.attrs:
            values[name] = float(case.attrs[name])
        elif config_key in config:
            values[name] = float(config[config_key]) * scale
        elif default is not None:
            values[name] = default
        else:
            raise StoreError(f"The store keeps no {name} for case {dict(case.coords)!r}.")
    band = config.get("analysis.band_hz")
    if isinstance(band, list) and len(band) == 2:
        values["band_hz"] = (float(band[0]), float(band[1]))
    floor = config.get("analysis.squeak_floor_m_s2")
    if isinstance(floor, int | float) and not isinstance(floor, bool):
        values["squeak_floor_m_s2"] = float(floor)
    return CaseGeometry(**values)


def fixed_parameters(ds: xr.Dataset, table: pd.DataFrame, axes: Sequence[str]) -> dict[str, str]:
    """Config keys that are the same in every stored case, as text.

    Keys that vary between cases, and keys named after a grid axis (the axis ``friction``
    hides ``friction.*``; ``cup_radius_mm`` hides ``implant.cup_radius_mm``), are left
    out. Reads the per-case resolved configs when the store has them, else the study's.
    """
    stored = table[table["status"] != MISSING]
    if "config_yaml" in ds.variables:
        texts = [_text(t) for t in _scalar_values(ds, "config_yaml", axes)[stored.index]]
        same = _same_config([t for t in texts if t])
        if same is not None:
            return _fixed(same, axes)
    configs = []
    for _, row in stored.iterrows():
        case = ds.sel({a: row[a] for a in axes})
        config = case_config(case)
        if config:
            configs.append(config)
        if "config_yaml" not in ds.variables:
            break
    if not configs:
        return {}
    first = configs[0]
    same = {k: v for k, v in first.items() if all(c.get(k) == v for c in configs[1:])}
    return _fixed(same, axes)


def _same_config(texts: Sequence[str]) -> dict[str, object] | None:
    """The flat config keys (lists kept) whose value is the same in every text, as
    ``fixed_parameters``' case-by-case comparison finds them, from the first text and the
    lines where the texts differ (:func:`~hipstudy.study.query.varying_lines`; each
    distinct line parsed once, not 10^5 YAML parses). None where that cannot say: texts
    of different line layouts, or differing lines that are not ``key: scalar``."""
    if not texts:
        return {}
    found = varying_lines(texts)
    if found is None:
        return None
    lines, columns = found
    loaded = yaml.safe_load(texts[0])
    first = flat_config(loaded, lists=True) if isinstance(loaded, dict) else {}
    keys = line_keys(lines)
    differ = set()
    for number, values in columns.items():
        key = keys.get(number)
        prefix = lines[number].split(":", 1)[0] + ":"
        distinct = set(values)
        if key not in first or not all(v.startswith(prefix) for v in distinct):
            return None
        parsed = [yaml.safe_load(v[len(prefix):]) for v in distinct]
        if any(isinstance(p, dict | list) for p in parsed):
            return None
        if any(p != first[key] for p in parsed):
            differ.add(key)
    # A value unequal to itself (NaN) is "not the same" as soon as there are two cases.
    return {k: v for k, v in first.items()
            if k not in differ and (len(texts) == 1 or v == v)}  # noqa: PLR0124


def _fixed(same: dict[str, object], axes: Sequence[str]) -> dict[str, str]:
    """``same`` config values as :func:`fixed_parameters` shows them."""
    axis_names = set(axes)
    fixed = {}
    for key, value in same.items():
        parts = key.split(".")
        if parts[0] in axis_names or parts[-1] in axis_names or parts[0] in NON_PHYSICS_KEYS:
            continue
        if value is None:
            fixed[key] = "null"
        else:
            fixed[key] = format_value(value) if not isinstance(value, list) else str(value)
    if same.get("initial.relative") is True:
        # initial.x_mm/y_mm/z_mm then hold fractions of the clearance, not millimetres.
        for key in ("initial.x_mm", "initial.y_mm", "initial.z_mm"):
            if key in fixed:
                fixed[key] += " (× the clearance: initial.relative)"
    return fixed
