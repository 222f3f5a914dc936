"""The study store: one Zarr (format 3) group per study, laid out by xarray, read with xarray.

Layout
------
- Dimensions: one per grid axis (``cup_radius_mm``, ``friction``, a zipped ``position``...),
  with its coordinate values, then ``time`` [s] (uniform, shared by every case, at the
  kept samples' true times: with ``solver.record_cycles`` it starts at the kept window;
  a case's samples sit at their own times, NaN elsewhere) and ``peak`` (squeak peaks,
  NaN-padded) for per-case arrays.
- Every variable of :func:`hipstudy.simulate`'s per-case Dataset, with the grid dims in
  front; its ``units``/``long_name`` attrs are kept. Numeric per-case attrs of that
  Dataset (head mass, stiffness, ...) become per-case float64 variables.
- Study bookkeeping per case: ``case_id`` (written when the store is created: the plan),
  ``status`` (``""`` until committed, then ``ok``/``failed``), ``config_yaml`` (resolved
  config), ``overrides`` (JSON list), ``host``, ``run_id``, ``started_at``/``finished_at``
  (ISO 8601 UTC) and ``case_wall_time`` (simulation + analysis on the worker [s]).
- Root attributes: ``hipstudy_store`` (layout version), ``study`` (definition, axes,
  overrides), ``provenance`` (hipstudy version, git commit, package versions, host,
  creation time) and ``runs`` (one record per ``hipstudy run``: times, counts, command).

Chunking and encoding
---------------------
Every array is chunked with exactly one case per chunk along the grid dims and the whole
``time``/``peak`` extent in that chunk, so each case is its own set of chunk files and
parallel writers never touch the same object (no read-modify-write, no lost writes).
Time series are stored as float32, compressed with Blosc-zstd and byte shuffle (about
0.6 of the float32 size on the default case). float32 keeps 24 significand bits, a
relative error ≤ 6e-8: ≤ 3 pm on positions within the 50 µm clearance, below the solver's
``atol_position_m`` and 16x below its ``rtol`` of 1e-6; the penetration is computed in
float64 before the cast, so its µm-scale values keep the same relative precision. Every
scalar result (maximum penetration, forces, frequencies, λ, K) is computed in float64 on
the worker from the float64 trajectory and stored as float64. Booleans are int8 with
fill -1 (reads as 0/1 floats, NaN when missing); integers are int64 with fill -1 (reads
as float, NaN when missing); strings are variable-length UTF-8.

Atomicity
---------
Zarr's local store writes each object to a temporary file and renames it into place, so
a single chunk is either absent, old or new, never partial. A case writes all its data
chunks first and its ``status`` chunk last, in a separate write: a case reads as done
only when its ``status`` is set, which happens after all its data is on disk. A kill at
any moment leaves at worst data chunks of a case whose status is still empty (or still
``failed`` from an earlier attempt); :func:`open_study` masks every case that is not
``ok`` to NaN and a rerun recomputes it.
"""

from __future__ import annotations

import asyncio
import json
import shutil
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import dask.array as da
import numpy as np
import xarray as xr
import zarr
from zarr import AsyncArray
from zarr.api import asynchronous as za
from zarr.codecs import BloscCodec
from zarr.core.sync import sync

from hipstudy.config.units import key_unit
from hipstudy.errors import StoreError

LAYOUT_VERSION = 1
"""Version of this layout, stored as the root attribute ``hipstudy_store``."""
TIME_SERIES_DTYPE = np.float32
TIME_SERIES_CODEC = BloscCodec(cname="zstd", clevel=3, shuffle="shuffle")
INT_FILL = -1
COMMIT_VARIABLE = "status"
BOOKKEEPING = {
    "case_id": "hash of the canonical resolved physics config",
    "status": "'ok' or 'failed' once the case is committed, '' before",
    "config_yaml": "resolved configuration of the case (YAML)",
    "overrides": "Hydra overrides of the case (JSON list)",
    "host": "host of the worker that ran the case",
    "run_id": "id of the hipstudy run that wrote the case",
    "started_at": "start of the case on its worker (ISO 8601, UTC)",
    "finished_at": "end of the simulation and analysis (ISO 8601, UTC)",
}
"""String bookkeeping variables and their ``long_name`` (strings carry no ``units``)."""
CASE_WALL_TIME = "case_wall_time"
PER_STUDY_ATTRS = ("hipstudy_version",)
"""Per-case Dataset attrs that are the same for the whole study (kept in provenance)."""


@dataclass(frozen=True)
class VariableSpec:
    """How one per-case variable is stored.

    Attributes
    ----------
    dims : tuple of str
        Its per-case dims (``()``, ``("time",)``, ``("peak",)``, ...).
    kind : str
        ``float``, ``int``, ``bool`` or ``str``.
    attrs : dict
        ``units``, ``long_name``, ...
    """

    dims: tuple[str, ...]
    kind: str
    attrs: dict

    def to_dict(self) -> dict:
        """Plain-data form."""
        return {"dims": list(self.dims), "kind": self.kind, "attrs": dict(self.attrs)}


def _kind(dtype: np.dtype) -> str:
    if np.issubdtype(dtype, np.bool_):
        return "bool"
    if np.issubdtype(dtype, np.integer):
        return "int"
    if np.issubdtype(dtype, np.floating):
        return "float"
    return "str"


def _plain(value: object) -> object:
    if isinstance(value, np.generic):
        return value.item()
    return value


def schema_of(ds: xr.Dataset) -> dict[str, VariableSpec]:
    """The storage schema of a per-case Dataset (its variables and numeric attrs)."""
    schema = {}
    for name, var in ds.data_vars.items():
        kind = _kind(var.dtype)
        attrs = {k: _plain(v) for k, v in var.attrs.items()
                 if not (kind == "str" and k == "units")}    # CF: strings have no units
        schema[name] = VariableSpec(tuple(var.dims), kind, attrs)
    for name, value in ds.attrs.items():
        if name in PER_STUDY_ATTRS or name in schema:
            continue
        kind = "float" if isinstance(value, int | float) and not isinstance(value, bool) \
            else "str"
        unit = key_unit(name) if kind == "float" else ""
        schema[name] = VariableSpec((), kind, {"long_name": f"per-case attribute {name}",
                                               **({"units": unit} if unit else {})})
    for name, description in BOOKKEEPING.items():
        schema[name] = VariableSpec((), "str", {"long_name": description})
    schema[CASE_WALL_TIME] = VariableSpec((), "float", {
        "units": "s", "long_name": "simulation and analysis wall time on the worker"})
    return schema


def _disk_dtype(spec: VariableSpec) -> np.dtype:
    if spec.kind == "float":
        return np.dtype(TIME_SERIES_DTYPE if "time" in spec.dims else np.float64)
    return np.dtype({"int": np.int64, "bool": np.int8, "str": object}[spec.kind])


def _fill(spec: VariableSpec) -> object:
    return {"float": np.nan, "int": INT_FILL, "bool": INT_FILL, "str": ""}[spec.kind]


def encode_values(values: np.ndarray, spec: VariableSpec) -> np.ndarray:
    """Values of one case in their on-disk dtype, NaN/None replaced by the fill value."""
    dtype = _disk_dtype(spec)
    if spec.kind == "str":
        return np.asarray(values, dtype=object).astype(str).astype(object)
    if spec.kind == "float":
        return np.asarray(values, dtype=np.float64).astype(dtype)
    as_float = np.asarray(values, dtype=np.float64)
    return np.where(np.isfinite(as_float), as_float, _fill(spec)).astype(dtype)


@dataclass(frozen=True)
class StoreLayout:
    """The shape of a store: grid coordinates, per-case extents and the variable schema.

    Attributes
    ----------
    grid_coords : dict
        Dimension name → coordinate values, in axis order.
    extra_coords : dict
        Name → (dim, values): further coordinates on grid dims (zipped keys).
    sizes : dict
        Per-case dims → length (``time``, ``peak``, ...).
    sample_rate_hz : float
        Output rate of the time series [Hz].
    schema : dict of str to VariableSpec
        Stored variables.
    coord_attrs : dict
        Coordinate name → attrs (``long_name``: the swept key, ``units``: from its name) of
        the grid and zip coordinates; :func:`coordinate_attrs` fills what is missing.
    time_start_row : int
        Row of the first stored sample on the output grid t = row / rate: the store's
        ``time`` starts at ``time_start_row / sample_rate_hz`` [s] (the kept window of
        ``solver.record_cycles`` at its true times).
    """

    grid_coords: dict
    extra_coords: dict
    sizes: dict
    sample_rate_hz: float
    schema: dict
    time_start_row: int = 0
    coord_attrs: dict = field(default_factory=dict)
    """Coordinate name → ``long_name``/``units`` (not part of :meth:`fingerprint`)."""

    @property
    def grid_dims(self) -> tuple[str, ...]:
        """The grid dimension names."""
        return tuple(self.grid_coords)

    @property
    def grid_shape(self) -> tuple[int, ...]:
        """The grid shape."""
        return tuple(len(v) for v in self.grid_coords.values())

    def fingerprint(self) -> dict:
        """What must match for a run to resume an existing store."""
        return {"grid": {k: [_plain(x) for x in v] for k, v in self.grid_coords.items()},
                "sizes": dict(self.sizes), "sample_rate_hz": self.sample_rate_hz,
                "time_start_row": self.time_start_row,
                "variables": {k: [list(s.dims), s.kind] for k, s in self.schema.items()}}


def coordinate_attrs(name: str, numeric: bool, given: Mapping | None = None) -> dict:
    """CF attrs of a grid or zip coordinate: ``long_name`` (the swept key, else the name)
    and, when numeric, ``units`` from the key's name (``cup_radius_mm`` → mm; ``1`` when the
    name carries none). Strings get no ``units``."""
    attrs = {"long_name": name, **(given or {})}
    if numeric:
        attrs.setdefault("units", key_unit(name) or "1")
    else:
        attrs.pop("units", None)
    return attrs


def _coords(layout: StoreLayout) -> dict:
    coords = {}
    named = [(dim, dim, values) for dim, values in layout.grid_coords.items()]
    named += [(name, dim, values) for name, (dim, values) in layout.extra_coords.items()]
    for name, dim, values in named:
        numeric = all(isinstance(v, int | float) for v in values)
        coords[name] = (dim, np.asarray(values, dtype=float if numeric else object),
                        coordinate_attrs(name, numeric, layout.coord_attrs.get(name)))
    if "time" in layout.sizes:
        rows = layout.time_start_row + np.arange(layout.sizes["time"])
        coords["time"] = ("time", rows / layout.sample_rate_hz,
                          {"units": "s", "long_name": "time"})
    if "peak" in layout.sizes:
        coords["peak"] = ("peak", np.arange(layout.sizes["peak"]),
                          {"units": "1", "long_name": "squeak peak rank (0: most prominent)"})
    return coords


def _template(layout: StoreLayout, case_ids: np.ndarray) -> tuple[xr.Dataset, dict]:
    grid_dims, grid_shape = layout.grid_dims, layout.grid_shape
    data, encoding = {}, {}
    for name, spec in layout.schema.items():
        dims = grid_dims + spec.dims
        shape = grid_shape + tuple(layout.sizes[d] for d in spec.dims)
        chunks = (1,) * len(grid_dims) + shape[len(grid_dims):]
        dtype = _disk_dtype(spec)
        attrs = dict(spec.attrs)
        if spec.kind == "bool":
            attrs.update(flag_values="0 1", flag_meanings="false true")
        enc: dict = {"chunks": chunks}
        if spec.kind == "str":
            values = case_ids if name == "case_id" else np.full(shape, "", dtype=object)
            data[name] = (dims, values, attrs)
        else:
            data[name] = (dims, da.zeros(shape, dtype=dtype, chunks=chunks), attrs)
            fill = _fill(spec)
            enc.update(_FillValue=dtype.type(fill), fill_value=fill)
            if "time" in spec.dims:
                enc["compressors"] = [TIME_SERIES_CODEC]
        encoding[name] = enc
    return xr.Dataset(data, coords=_coords(layout)), encoding


def is_store(path: str | Path) -> bool:
    """True if ``path`` is a hipstudy study store."""
    try:
        group = zarr.open_group(str(path), mode="r", zarr_format=3)
    except (FileNotFoundError, zarr.errors.GroupNotFoundError, ValueError, OSError):
        return False
    return "hipstudy_store" in group.attrs


def store_attrs(path: str | Path) -> dict:
    """Root attributes of a study store.

    Raises
    ------
    StoreError
        ``path`` is not a hipstudy store, or its layout version is not this one.
    """
    path = Path(path)
    if not path.exists():
        raise StoreError(f"{path}: no such study store.")
    if not is_store(path):
        raise StoreError(f"{path}: not a hipstudy study store (no Zarr v3 group with a "
                         "hipstudy_store attribute).")
    attrs = dict(zarr.open_group(str(path), mode="r", zarr_format=3).attrs)
    if attrs["hipstudy_store"] != LAYOUT_VERSION:
        raise StoreError(f"{path}: hipstudy_store layout {attrs['hipstudy_store']} is not "
                         f"supported (this hipstudy writes layout {LAYOUT_VERSION}).")
    return attrs


def create_store(path: str | Path, layout: StoreLayout, case_ids: np.ndarray,
                 attrs: Mapping) -> None:
    """Create the full-grid store: metadata, coordinates and the planned ``case_id`` s.

    Data chunks are not written (``compute=False``): they read as the fill value until a
    case is committed.
    """
    template, encoding = _template(layout, case_ids)
    template.to_zarr(str(path), mode="w-", compute=False, encoding=encoding,
                     zarr_format=3, consolidated=False)
    update_attrs(path, {**attrs, "hipstudy_store": LAYOUT_VERSION,
                        "layout": layout.fingerprint()})


def remove_store(path: str | Path) -> None:
    """Delete a hipstudy store (refuses anything that is not one)."""
    store_attrs(path)
    shutil.rmtree(path)


def update_attrs(path: str | Path, attrs: Mapping) -> None:
    """Merge ``attrs`` (JSON-compatible) into the store's root attributes, re-consolidate."""
    group = zarr.open_group(str(path), mode="r+", zarr_format=3)
    group.attrs.update(json.loads(json.dumps(dict(attrs), default=str)))
    consolidate(path)


def consolidate(path: str | Path) -> None:
    """Write the consolidated metadata (every array's metadata in the root ``zarr.json``),
    so a plain ``xr.open_zarr(store)`` opens the store in one read, without a warning.

    The metadata changes only when the store is created and when its root attrs are
    updated (both call this); cases write data chunks only, so the consolidated metadata
    stays valid while workers write in parallel.
    """
    with warnings.catch_warnings():
        # zarr-python writes consolidated metadata for format 3 (as xarray reads it) but
        # warns that it is not yet in the format 3 specification.
        warnings.filterwarnings("ignore", message="Consolidated metadata is currently not",
                                category=UserWarning)
        zarr.consolidate_metadata(str(path), zarr_format=3)


_OPEN_ARRAYS: dict[tuple[str, str], dict[str, AsyncArray]] = {}
"""Per process: store path and layout → its opened arrays (metadata read once per worker)."""


async def _open_arrays(path: str, names: Sequence[str]) -> dict[str, AsyncArray]:
    arrays = await asyncio.gather(*(za.open_array(store=path, path=name, zarr_format=3,
                                                  mode="r+") for name in names))
    return dict(zip(names, arrays, strict=True))


def _arrays(path: str | Path, layout: StoreLayout) -> dict[str, AsyncArray]:
    key = (str(Path(path).resolve()), json.dumps(layout.fingerprint(), sort_keys=True,
                                                 default=str))
    if key not in _OPEN_ARRAYS:
        _OPEN_ARRAYS[key] = sync(_open_arrays(str(path), list(layout.schema)))
    return _OPEN_ARRAYS[key]


async def _write_chunks(arrays: Mapping[str, AsyncArray], index: tuple[int, ...],
                        encoded: Mapping[str, np.ndarray]) -> None:
    await asyncio.gather(*(arrays[name].setitem(index, values)
                           for name, values in encoded.items()))


def write_case(path: str | Path, layout: StoreLayout, index: Sequence[int],
               values: Mapping[str, np.ndarray]) -> None:
    """Write one case's data chunks concurrently, then commit it by writing its ``status``.

    Parameters
    ----------
    path : str or Path
        The store.
    layout : StoreLayout
        The store's layout.
    index : sequence of int
        The case's position on the grid.
    values : mapping of str to ndarray
        Every schema variable except ``case_id``, already padded to the store's extents;
        must contain ``status``.

    Notes
    -----
    The store's metadata and encodings are xarray's (:func:`create_store`); a case only
    fills its own chunks, so it is written with zarr directly, in the on-disk dtypes
    xarray would write (:func:`encode_values`, identical bytes), every array at once
    through zarr's async API on zarr's own event loop (so it also works where a loop
    is running, e.g. a notebook). The arrays are opened once per process and layout. This is
    ~30 ms per case on the default schema (57 arrays) against ~150 ms through
    ``Dataset.to_zarr(region=...)``, which re-opens and validates the whole group on every
    call. The ``status`` chunk is written only after every data chunk is on disk.
    """
    arrays = _arrays(path, layout)
    index = tuple(int(i) for i in index)
    encoded = {name: encode_values(array, layout.schema[name]).reshape(
                   tuple(layout.sizes[d] for d in layout.schema[name].dims))
               for name, array in values.items() if name not in (COMMIT_VARIABLE, "case_id")}
    sync(_write_chunks(arrays, index, encoded))
    commit = np.asarray(str(values[COMMIT_VARIABLE]), dtype=object)
    sync(_write_chunks(arrays, index, {COMMIT_VARIABLE: commit}))


def read_case_status(path: str | Path, layout: StoreLayout,
                     index: Sequence[int]) -> tuple[str, str]:
    """The committed ``status`` and ``run_id`` of one case (``""`` when not committed)."""
    arrays = _arrays(path, layout)
    index = tuple(int(i) for i in index)

    async def read() -> list:
        return await asyncio.gather(arrays[COMMIT_VARIABLE].getitem(index),
                                    arrays["run_id"].getitem(index))

    status, run_id = sync(read())
    return str(np.asarray(status).item()), str(np.asarray(run_id).item())


def read_status(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """The ``status`` and ``case_id`` arrays over the grid (``""``: not committed)."""
    group = zarr.open_group(str(path), mode="r", zarr_format=3)
    status = np.asarray(group[COMMIT_VARIABLE][...], dtype=object)
    case_ids = np.asarray(group["case_id"][...], dtype=object)
    return status, case_ids


def open_study(path: str | Path, mask: bool = True) -> xr.Dataset:
    """Open a study store as one labelled Dataset.

    Parameters
    ----------
    path : str or Path
        The store (e.g. ``results/demo.zarr``).
    mask : bool
        Set every numeric variable of a case that is not ``ok`` (failed or missing) to
        NaN. With ``False``, failed cases keep their partial data (NaN past the failure).

    Returns
    -------
    xarray.Dataset
        Dims named after the swept parameters (with their coordinate values), plus
        ``time`` [s] and ``peak``; a ``status`` variable (``ok``, ``failed`` or
        ``missing``); lazy (dask) arrays, one chunk per case. Study provenance is in
        ``attrs``. Select with ``.sel(cup_radius_mm=25, friction="dry")``.

    Raises
    ------
    StoreError
        ``path`` is not a hipstudy store.
    """
    store_attrs(path)
    ds = xr.open_zarr(str(path), consolidated=False, zarr_format=3)
    status = np.asarray(ds[COMMIT_VARIABLE].values, dtype=object)
    status[status == ""] = "missing"
    for name in ds.data_vars:
        if ds[name].dtype.kind in "US" or ds[name].dtype == object or \
                ds[name].dtype.kind == "T":
            ds[name] = ds[name].astype(object)
    ds[COMMIT_VARIABLE] = (ds[COMMIT_VARIABLE].dims, status, ds[COMMIT_VARIABLE].attrs)
    if mask:
        ok = xr.DataArray(status == "ok", dims=ds[COMMIT_VARIABLE].dims)
        for name in ds.data_vars:
            if ds[name].dtype.kind == "f":
                ds[name] = ds[name].where(ok)
    return ds
