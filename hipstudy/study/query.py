"""Reading a study: one row per case, status counts, case selection.

Python equivalent of ``hipstudy query``::

    ds = hipstudy.open_study("results/demo.zarr")
    ds.sel(cup_radius_mm=25, friction="dry").max_penetration
    cases_frame(ds).query("friction == 'dry' and cup_radius_mm >= 16")
"""

from __future__ import annotations

import json
import re
from collections import Counter

import numpy as np
import pandas as pd
import xarray as xr

from hipstudy.errors import StoreError

PER_CASE_DIMS = ("time",)
"""Dims that make a variable a series rather than a per-case value in a table."""
CASE_ID_PATTERN = re.compile(r"^[0-9a-f]{16}$")


def grid_dims(ds: xr.Dataset) -> tuple[str, ...]:
    """The swept-parameter dims of a study Dataset (in store order)."""
    return tuple(ds.attrs["layout"]["grid"])


def table_variables(ds: xr.Dataset) -> list[str]:
    """Variables that are one value (or one short ``peak`` vector) per case."""
    dims = set(grid_dims(ds))
    return [name for name, var in ds.data_vars.items()
            if not set(var.dims) & set(PER_CASE_DIMS) and set(var.dims) - {"peak"} <= dims]


def cases_frame(ds: xr.Dataset, variables: list[str] | None = None) -> pd.DataFrame:
    """One row per case: grid coordinates, then ``variables`` (default: every table one).

    ``peak`` variables become lists (NaN padding dropped).
    """
    dims = grid_dims(ds)
    names = table_variables(ds) if variables is None else variables
    coords = list(dims) + [c for c in ds.coords if c not in dims and ds[c].dims and
                           set(ds[c].dims) <= set(dims)]
    sub = ds[names].reset_coords(drop=True).load() if names else xr.Dataset()
    rows = []
    for index in np.ndindex(*(ds.sizes[d] for d in dims)):
        at = dict(zip(dims, index, strict=True))
        row = {c: _scalar(ds[c].isel({d: at[d] for d in ds[c].dims}).values) for c in coords}
        for name in names:
            value = sub[name].isel(at).values
            row[name] = [float(v) for v in value if np.isfinite(v)] if value.ndim else \
                _scalar(value)
        rows.append(row)
    return pd.DataFrame(rows, columns=coords + names)


def _scalar(value: np.ndarray) -> object:
    item = np.asarray(value).item()
    return str(item) if isinstance(item, bytes) else item


def select_cases(ds: xr.Dataset, where: str | None) -> pd.DataFrame:
    """:func:`cases_frame` filtered by a pandas query expression.

    Raises
    ------
    StoreError
        The expression is invalid or names an unknown column.
    """
    frame = cases_frame(ds)
    if not where:
        return frame
    scalars = frame[[c for c in frame.columns
                     if not frame[c].map(lambda v: isinstance(v, list)).any()]]
    try:
        keep = scalars.query(where).index
    except Exception as exc:  # noqa: BLE001 - pandas raises many kinds for a bad expression
        known = ", ".join(scalars.columns)
        raise StoreError(f"--where {where!r}: {type(exc).__name__}: {exc}; columns are "
                         f"{known}.") from None
    return frame.loc[keep]


def status_counts(ds: xr.Dataset) -> dict[str, int]:
    """Number of cases per status (``ok``, ``failed``, ``missing``)."""
    counts = Counter(np.asarray(ds.status.values, dtype=object).reshape(-1).tolist())
    return {k: counts.get(k, 0) for k in ("ok", "failed", "missing")}


def parse_selector(ds: xr.Dataset, selector: str) -> dict[str, int]:
    """Grid position of one case from ``dim=value,dim=value`` or its 16-hex case id.

    Raises
    ------
    StoreError
        Unknown dim or value, a dim left out, or an id that is not in the store.
    """
    dims = grid_dims(ds)
    if CASE_ID_PATTERN.match(selector.strip()):
        ids = np.asarray(ds.case_id.values, dtype=object)
        hits = np.argwhere(ids == selector.strip())
        if not hits.size and not (ids.ndim == 0 and ids.item() == selector.strip()):
            raise StoreError(f"--case {selector}: no case with this id in the store.")
        return dict(zip(dims, (int(i) for i in hits[0]), strict=True)) if dims else {}
    at = {}
    for part in filter(None, (p.strip() for p in selector.split(","))):
        dim, sep, text = part.partition("=")
        if not sep or dim not in dims:
            raise StoreError(f"--case {selector}: {part!r} is not dim=value; dims are "
                             f"{', '.join(dims) or 'none (one case: use its id)'}.")
        labels = [_scalar(v) for v in ds[dim].values]
        value = _parse_label(text, labels)
        if value not in labels:
            raise StoreError(f"--case {selector}: {dim}={text} is not in the store; values "
                             f"are {', '.join(map(str, labels))}.")
        at[dim] = labels.index(value)
    missing = [d for d in dims if d not in at]
    if missing:
        raise StoreError(f"--case {selector}: give a value for {', '.join(missing)} too.")
    return at


def _parse_label(text: str, labels: list) -> object:
    if labels and all(isinstance(v, float) for v in labels):
        try:
            return float(text)
        except ValueError:
            return text
    return text.strip("'\"")


def to_json(frame: pd.DataFrame) -> str:
    """Rows as a JSON list of objects (NaN → null)."""
    records = json.loads(frame.to_json(orient="records", double_precision=15))
    return json.dumps(records, indent=2)
