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

Chunking and encoding (layout 2)
-------------------------------
Two kinds of array, written by two kinds of writer:

- ``series``: every per-case time series (the variables on ``time``), stacked along a
  ``channel`` dim (its coordinate names them: ``x``, ``y``, ..., ``in_contact``), chunked
  one case per chunk (one case × every channel × the whole ``time``): a case's time series
  are one file, written by the worker that ran it (it never leaves the worker).
  :func:`open_study` exposes each channel again as its own lazy variable.
- every other per-case variable (results without ``time``, ``peak``/``cycle`` arrays,
  the bookkeeping, ``status`` and ``_digest``): chunked case-major, :func:`scalar_chunks`
  (about :data:`CASES_PER_CHUNK` cases per chunk along the last grid dims), written only
  by the driver (:class:`CaseWriter`), the single writer of these arrays, in batches.

Why: layout 1 gave every variable of every case its own chunk (52 files per case on the
default schema); a query read every scalar as its own one-case chunk through one dask
task each, so its cost grew with cases × variables (70 s for 1,025 cases). Now a query
reads a scalar variable in ``n_cases / CASES_PER_CHUNK`` chunk reads with numpy, a case
costs about one file (its ``series`` chunk) plus ``n_variables / CASES_PER_CHUNK``, and
the big time series are still written in parallel by the workers. Zarr sharding would
cut files too, but a shard holding many cases must be written by one writer, and the
scalars of a case would still be spread over one shard per variable; Icechunk would add
a dependency and a transaction log for what two writer roles and atomic renames give.

``store.time_series`` chooses what the ``series`` array holds: ``full`` (every output
sample), a rate [Hz] dividing the output rate (every k-th sample: decimated), or
``none`` (no ``series`` array and no ``time`` dim: scalars only).

Time series are stored as float32, compressed with Blosc-LZ4 (level 5) and byte shuffle
(:data:`TIME_SERIES_CODEC`: 0.546 of the float32 size on the default one-cycle case).
float32 keeps 24 significand bits, a relative error ≤ 6e-8: ≤ 3 pm on positions within
the 50 µm clearance, below the solver's ``atol_position_m`` and 16x below its ``rtol`` of
1e-6; the penetration is computed in
float64 before the cast, so its µm-scale values keep the same relative precision.
Boolean channels are 0/1 (NaN when missing). Every scalar result (maximum penetration,
forces, frequencies, λ, K) is computed in float64 on the worker from the float64
trajectory and stored as float64. Booleans are int8 with fill -1 (reads as 0/1 floats,
NaN when missing); integers are int64 with fill -1 (reads as float, NaN when missing);
strings are variable-length UTF-8.

Atomicity
---------
Zarr's local store writes each object to a temporary file and renames it into place, so
a single chunk is either absent, old or new, never partial; on object storage
(``s3://``, :mod:`hipstudy.study.objectstore`) each object is one PUT, which is atomic
too. A worker writes its case's
``series`` chunk, then returns the case's other values (and the CRC32 of its series) to
the driver. The driver buffers them and flushes the buffer every few hundred ms (at most
:data:`FLUSH_S`): it rewrites each touched chunk of every data array (read, set the
cases, write: it is the only writer of these arrays, so no write is lost), then, in a
separate write, the ``status`` chunks. A case reads as done only when its ``status`` is
set, which happens after all its data is on disk. A kill -9 of the driver loses only the
cases not yet flushed (in flight: at most :data:`FLUSH_S` of results); a killed worker
loses the cases of its task, which dask reruns. :func:`open_study` masks every case that
is not ``ok`` to NaN and a rerun recomputes it.
"""

from __future__ import annotations

import asyncio
import json
import os
import shutil
import time
import uuid
import warnings
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import zarr
from zarr import AsyncArray
from zarr.api import asynchronous as za
from zarr.codecs import BloscCodec
from zarr.core.sync import sync

from hipstudy.config.units import key_unit
from hipstudy.errors import DamagedStoreError, StoreError
from hipstudy.study import objectstore
from hipstudy.study.objectstore import Location, is_remote, location, zarr_store
from hipstudy.variables import ANALYSIS_TEXTS, BOOKKEEPING
from hipstudy.variables import CASE_WALL_TIME as WALL_TIME_OUTPUT

if TYPE_CHECKING:  # imported where used: `hipstudy status` reads a store without it
    import xarray as xr

CASE_WALL_TIME = WALL_TIME_OUTPUT.name
LAYOUT_VERSION = 2
"""Version of this layout, stored as the root attribute ``hipstudy_store``."""
SERIES = "series"
"""The array of every time series of every case (dims: grid, ``channel``, ``time``)."""
CHANNEL = "channel"
CASES_PER_CHUNK = 8192
"""Cases per chunk of the numeric per-case arrays: 64 kB for a float64 scalar, 1.3 MB for
a 20-entry ``cycle`` array; 10^5 cases are 13 chunks."""
TEXT_CASES_PER_CHUNK = 1024
"""Cases per chunk of the string arrays: ~1.5 MB of ``config_yaml`` (1.5 kB per case),
which the driver re-encodes each time it flushes cases into that chunk."""
FLUSH_S = 2.0
"""The driver flushes gathered cases at least this often [s] (the most a kill -9 loses)."""
FLUSH_SHARE = 0.1
"""...and no more often than keeps its write time at this share of the run."""
TIME_SERIES_DTYPE = np.float32
TIME_SERIES_CODEC = BloscCodec(cname="lz4", clevel=5, shuffle="shuffle")
"""The ``series`` array's compressor. Measured on the default one-cycle case's chunk (17
channels x 50 001 float32 samples, 3.4 MB; benchmarks/analysis_stages.py --codecs): LZ4
level 5 compresses it in ~7 ms to 0.546 of its size, zstd level 3 (layout 2 until issue
#15) in ~34 ms to 0.521, zstd 1 in ~18 ms to 0.541; LZ4 also decodes ~4x faster. So 5 %
more bytes for a write that is no longer most of a case's overhead. It is recorded in
each store's array metadata: a store written with zstd reads and resumes with zstd."""
INT_FILL = -1
COMMIT_VARIABLE = "status"
DIGEST = "_digest"
"""Per-case manifest array (not a result): JSON {variable: CRC32 of its case values},
written with the case's data, before its ``status``; ``hipstudy check`` verifies it."""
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
    schema[CASE_WALL_TIME] = VariableSpec((), "float", WALL_TIME_OUTPUT.attrs)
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
        Row of the first stored sample on the stored grid t = row / rate: the store's
        ``time`` starts at ``time_start_row / sample_rate_hz`` [s] (the kept window of
        ``solver.record_cycles`` at its true times).
    series_stride : int
        Output samples per stored sample (``study.time_series`` decimation; 1: full):
        ``sample_rate_hz`` is the output rate over it.
    """

    grid_coords: dict
    extra_coords: dict
    sizes: dict
    sample_rate_hz: float
    schema: dict
    time_start_row: int = 0
    coord_attrs: dict = field(default_factory=dict)
    series_stride: int = 1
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
                "time_start_row": self.time_start_row, "series_stride": self.series_stride,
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


def is_series(spec: VariableSpec) -> bool:
    """True if the variable is a time series (a channel of the ``series`` array)."""
    return "time" in spec.dims


def channels(layout: StoreLayout) -> list[str]:
    """The time-series variables, in ``channel`` order."""
    return [name for name, spec in layout.schema.items() if is_series(spec)]


def scalar_chunks(grid_shape: Sequence[int], per_chunk: int = CASES_PER_CHUNK
                  ) -> tuple[int, ...]:
    """Chunk shape over the grid dims of the per-case arrays: the last dims whole (C order,
    so cases run in a row share chunks) until about ``per_chunk`` cases."""
    chunks, room = [], per_chunk
    for size in reversed(grid_shape):
        chunk = max(1, min(int(size), room))
        chunks.append(chunk)
        room = max(1, room // chunk)
    return tuple(reversed(chunks))


def _template(layout: StoreLayout, case_ids: np.ndarray) -> tuple[xr.Dataset, dict]:
    import dask.array as da  # here: a store reader (``hipstudy status``) does not need it
    import xarray as xr
    grid_dims, grid_shape = layout.grid_dims, layout.grid_shape
    case_chunks = scalar_chunks(grid_shape)
    text_chunks = scalar_chunks(grid_shape, TEXT_CASES_PER_CHUNK)
    data, encoding = {}, {}
    for name, spec in layout.schema.items():
        if is_series(spec):
            continue
        dims = grid_dims + spec.dims
        extents = tuple(layout.sizes[d] for d in spec.dims)
        shape = grid_shape + extents
        dtype = _disk_dtype(spec)
        attrs = dict(spec.attrs)
        if spec.kind == "bool":
            attrs.update(flag_values="0 1", flag_meanings="false true")
        enc: dict = {"chunks": (text_chunks if spec.kind == "str" else case_chunks) + extents}
        if spec.kind == "str":
            values = case_ids if name == "case_id" else np.full(shape, "", dtype=object)
            data[name] = (dims, values, attrs)
        else:
            data[name] = (dims, da.zeros(shape, dtype=dtype, chunks=enc["chunks"]), attrs)
            fill = _fill(spec)
            enc.update(_FillValue=dtype.type(fill), fill_value=fill)
        encoding[name] = enc
    data[DIGEST] = (grid_dims, np.full(grid_shape, "", dtype=object),
                    {"long_name": "per-case manifest of the written values (JSON)"})
    encoding[DIGEST] = {"chunks": text_chunks}
    names = channels(layout)
    coords = _coords(layout)
    if names:
        shape = grid_shape + (len(names), layout.sizes["time"])
        chunks = (1,) * len(grid_dims) + shape[len(grid_dims):]
        data[SERIES] = (grid_dims + (CHANNEL, "time"),
                        da.zeros(shape, dtype=TIME_SERIES_DTYPE, chunks=chunks),
                        {"long_name": "time series of a case, one per channel (units: the "
                                      "channel_attrs of each)",
                         "channel_attrs": {n: _series_attrs(layout.schema[n]) for n in names}})
        encoding[SERIES] = {"chunks": chunks, "compressors": [TIME_SERIES_CODEC],
                            "_FillValue": TIME_SERIES_DTYPE(np.nan), "fill_value": np.nan}
        coords[CHANNEL] = (CHANNEL, np.asarray(names, dtype=object),
                           {"long_name": "time-series variable"})
    return xr.Dataset(data, coords=coords), encoding


def _series_attrs(spec: VariableSpec) -> dict:
    attrs = dict(spec.attrs)
    if spec.kind == "bool":
        attrs.update(flag_values="0 1", flag_meanings="false true")
    return attrs


def _brief(exc: BaseException) -> str:
    lines = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {lines[0][:160]}" if lines else type(exc).__name__


def damaged(path: str | Path, what: str, whole: bool = False) -> DamagedStoreError:
    """The one sentence for a damaged store: what is wrong and how to repair it."""
    if whole:
        return DamagedStoreError(f"{path}: damaged store: {what}; its results cannot be "
                                 "located, rerun the study with --fresh to recreate it.")
    return DamagedStoreError(f"{path}: damaged store: {what}; run `hipstudy check {path} "
                             "--repair` to mark the damaged cases for rerun, then rerun the "
                             "study.")


def is_store(path: str | Path) -> bool:
    """True if ``path`` is a hipstudy study store."""
    path = location(path)
    try:
        group = zarr.open_group(zarr_store(path), mode="r", zarr_format=3)
        return "hipstudy_store" in group.attrs
    except (FileNotFoundError, zarr.errors.GroupNotFoundError, ValueError, OSError):
        if looks_like_store(path):  # its root metadata is damaged, not another file
            raise damaged(path, "its root metadata (zarr.json) is unreadable",
                          whole=True) from None
        return False


def store_attrs(path: str | Path) -> dict:
    """Root attributes of a study store.

    Raises
    ------
    StoreError
        ``path`` is not a hipstudy store, or its layout version is not this one.
    """
    path = location(path)
    if not objectstore.exists(path):
        raise StoreError(f"{path}: no such study store.")
    if not is_store(path):
        raise StoreError(f"{path}: not a hipstudy study store (no Zarr v3 group with a "
                         "hipstudy_store attribute).")
    try:
        attrs = dict(zarr.open_group(zarr_store(path), mode="r", zarr_format=3).attrs)
    except Exception as exc:  # noqa: BLE001 - any unreadable metadata is a damaged store
        raise damaged(path, f"its root metadata (zarr.json) is unreadable ({_brief(exc)})",
                      whole=True) from None
    if attrs["hipstudy_store"] != LAYOUT_VERSION:
        raise StoreError(f"{path}: hipstudy_store layout {attrs['hipstudy_store']} is not "
                         f"supported (this hipstudy reads and writes layout {LAYOUT_VERSION}); "
                         "rerun the study with --fresh to recreate it.")
    for key, kind in (("layout", dict), ("study", dict)):
        if not isinstance(attrs.get(key), kind):
            raise damaged(path, f"its root attribute {key} is missing or malformed",
                          whole=True)
    return attrs


def create_store(path: str | Path, layout: StoreLayout, case_ids: np.ndarray,
                 attrs: Mapping) -> None:
    """Create the full-grid store: metadata, coordinates and the planned ``case_id`` s.

    Data chunks are not written (``compute=False``): they read as the fill value until a
    case is committed.
    """
    path = location(path)
    bad = [n for n, spec in layout.schema.items() if is_series(spec) and spec.dims != ("time",)]
    if bad:
        raise StoreError(f"{bad[0]} has dims {layout.schema[bad[0]].dims}: a store holds "
                         "time series on (time,) only.")
    template, encoding = _template(layout, case_ids)
    if is_remote(path):
        # No rename on object storage: laid out in place, root attributes last, so an
        # interrupted creation reads as half-created (is_half_created) and is redone.
        template.to_zarr(zarr_store(path), mode="w-", compute=False, encoding=encoding,
                         zarr_format=3, consolidated=False)
        update_attrs(path, {**attrs, "hipstudy_store": LAYOUT_VERSION,
                            "layout": layout.fingerprint()})
        return
    # Laid out beside the store and renamed into place: a kill -9 or a full disk while it
    # is laid out leaves no half-created store at ``path`` (the next run starts over).
    for stale in path.parent.glob(f".{path.name}.creating-*"):
        shutil.rmtree(stale, ignore_errors=True)
    building = path.with_name(f".{path.name}.creating-{uuid.uuid4().hex[:8]}")
    try:
        template.to_zarr(str(building), mode="w-", compute=False, encoding=encoding,
                         zarr_format=3, consolidated=False)
        update_attrs(building, {**attrs, "hipstudy_store": LAYOUT_VERSION,
                                "layout": layout.fingerprint()})
        os.rename(building, path)
    finally:
        shutil.rmtree(building, ignore_errors=True)


def looks_like_store(path: str | Path) -> bool:
    """True if ``path`` is a hipstudy store, possibly damaged or half-created: a directory
    whose root is a Zarr node (or was being laid out as one) holding the ``case_id`` and
    ``status`` arrays of a study."""
    path = location(path)
    if is_remote(path):
        return objectstore.has_key(path, "case_id/zarr.json") and \
            objectstore.has_key(path, f"{COMMIT_VARIABLE}/zarr.json")
    return path.is_dir() and (path / "case_id" / "zarr.json").is_file() and (
        path / COMMIT_VARIABLE / "zarr.json").is_file()


def is_half_created(path: str | Path) -> bool:
    """True if ``path`` is a store whose creation was interrupted: its arrays are laid out
    but its root attributes (written last, before any case runs) are not, so it holds no
    result. (Stores are now laid out aside and renamed into place; older ones were not.)"""
    path = location(path)
    if not looks_like_store(path):
        return False
    try:
        root = objectstore.read_json(path, "zarr.json") if is_remote(path) else \
            json.loads((Path(path) / "zarr.json").read_text())
        attrs = root.get("attributes", {})
    except (OSError, ValueError, AttributeError):
        return False
    return "hipstudy_store" not in attrs


def remove_store(path: str | Path) -> None:
    """Delete a hipstudy store, even a damaged one (refuses anything that is not one)."""
    path = location(path)
    if not looks_like_store(path):
        store_attrs(path)
    if is_remote(path):
        objectstore.remove(path)
        _forget(path)
        return
    shutil.rmtree(path)


def update_attrs(path: str | Path, attrs: Mapping) -> None:
    """Merge ``attrs`` (JSON-compatible) into the store's root attributes, re-consolidate.

    On object storage a store that is already consolidated is not consolidated again:
    updating the root attributes keeps its consolidated metadata (the arrays' metadata
    never changes after creation), and consolidating reads every array's metadata, two
    requests per array."""
    group = zarr.open_group(zarr_store(path), mode="r+", zarr_format=3)
    group.attrs.update(json.loads(json.dumps(dict(attrs), default=str)))
    if not (is_remote(path) and group.metadata.consolidated_metadata is not None):
        consolidate(path)


CONSOLIDATED_WARNING = "Consolidated metadata is currently not"
"""How zarr-python's warning begins that consolidated metadata, which it writes for format 3
(as xarray reads it), is not yet in the format 3 specification: expected, never shown.
The CLI filters it for the whole process too (:func:`hipstudy.cli.main`): zarr warns from
its IO thread, so a Ctrl-C that ends :func:`consolidate`'s wait early would let it out."""


def consolidate(path: str | Path) -> None:
    """Write the consolidated metadata (every array's metadata in the root ``zarr.json``),
    so a plain ``xr.open_zarr(store)`` opens the store in one read, without a warning.

    The metadata changes only when the store is created and when its root attrs are
    updated (both call this); cases write data chunks only, so the consolidated metadata
    stays valid while workers write in parallel.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=CONSOLIDATED_WARNING, category=UserWarning)
        zarr.consolidate_metadata(zarr_store(path), zarr_format=3)


def stored_arrays(variables: Mapping[str, Sequence]) -> list[str]:
    """The arrays of a store from its layout's ``variables`` ({name: [dims, kind]}): every
    variable without ``time``, the manifest, and ``series`` if any variable has ``time``."""
    names = [name for name, (dims, _) in variables.items() if "time" not in dims]
    series = [SERIES] if any("time" in dims for dims, _ in variables.values()) else []
    return [*names, DIGEST, *series]


_OPEN_ARRAYS: dict[tuple[str, str], dict[str, AsyncArray]] = {}
"""Per process: store path and layout → its opened arrays (metadata read once per worker)."""


async def _open_arrays(path: Location, names: Sequence[str]) -> dict[str, AsyncArray]:
    path = location(path)
    store = zarr_store(path)
    if is_remote(path):
        # From the consolidated metadata: one request, not two per array.
        group = await za.open_group(store=store, mode="r+", zarr_format=3,
                                    use_consolidated=True)
        arrays = await asyncio.gather(*(group.getitem(name) for name in names))
        return _series_written_whole(dict(zip(names, arrays, strict=True)))
    arrays = await asyncio.gather(*(za.open_array(store=store, path=name, zarr_format=3,
                                                  mode="r+") for name in names))
    return _series_written_whole(dict(zip(names, arrays, strict=True)))


def _series_written_whole(arrays: dict[str, AsyncArray]) -> dict[str, AsyncArray]:
    """``arrays`` with ``series`` set to write every chunk, all-NaN ones included.

    zarr otherwise compares each chunk with the fill value before writing it, a pass over
    a case's 3.4 MB (1.8 of its 12 ms write). Only a failed case's series is all NaN, and
    its chunk reads the same either way (fill value or NaN written)."""
    if SERIES in arrays:
        arrays[SERIES] = arrays[SERIES].with_config({"write_empty_chunks": True})
    return arrays


def _arrays(path: str | Path, layout: StoreLayout) -> dict[str, AsyncArray]:
    path = location(path)
    where = str(path) if is_remote(path) else str(Path(path).resolve())
    key = (where, json.dumps(layout.fingerprint(), sort_keys=True, default=str))
    if key not in _OPEN_ARRAYS:
        names = stored_arrays({n: [s.dims, s.kind] for n, s in layout.schema.items()})
        _OPEN_ARRAYS[key] = sync(_open_arrays(path, names))
    return _OPEN_ARRAYS[key]


def _forget(path: Location) -> None:
    """Drop the opened arrays of a deleted store (a store recreated at the same URL)."""
    for key in [k for k in _OPEN_ARRAYS if k[0] == str(path)]:
        del _OPEN_ARRAYS[key]


def _canonical(values: np.ndarray) -> bytes:
    """Bytes of one case's values that survive the round trip through the store (NaN in
    any bit pattern, and a chunk of fill values that zarr never wrote, read alike)."""
    values = np.asarray(values)
    if values.dtype == object or values.dtype.kind in "USOT":
        return json.dumps([str(v) for v in values.reshape(-1)]).encode()
    if values.dtype.kind == "f":
        nan = np.isnan(values)
        return np.where(nan, 0, values).astype(values.dtype).tobytes() + nan.tobytes()
    return np.ascontiguousarray(values).tobytes()


def _crc(values: np.ndarray) -> str:
    """CRC32 of :func:`_canonical` ``values``; a float array without NaN is checksummed in
    place (its canonical bytes are its own, then the all-False NaN mask), without copies."""
    values = np.asarray(values)
    if values.dtype.kind == "f":
        nan = np.isnan(values)
        if not nan.any():
            crc = zlib.crc32(np.ascontiguousarray(values).reshape(-1).view(np.uint8))
            return f"{zlib.crc32(bytes(nan.size), crc):08x}"
    return f"{zlib.crc32(_canonical(values)):08x}"


def case_digest(encoded: Mapping[str, np.ndarray]) -> str:
    """The manifest of one case: JSON {variable: CRC32 of its on-disk values}."""
    return json.dumps({name: _crc(values) for name, values in sorted(encoded.items())},
                      sort_keys=True)


def encode_series(layout: StoreLayout, values: Mapping[str, np.ndarray]) -> np.ndarray:
    """One case's time series as its ``series`` chunk: (channel, time) float32, NaN where
    missing; booleans 0/1."""
    names = channels(layout)
    out = np.empty((len(names), layout.sizes.get("time", 0)), dtype=TIME_SERIES_DTYPE)
    for row, name in enumerate(names):
        if name in values:
            value = np.asarray(values[name])
            out[row] = value if value.dtype.kind == "f" else value.astype(np.float64)
        else:
            out[row] = np.nan
    return out


def write_series(path: str | Path, layout: StoreLayout, index: Sequence[int],
                 values: Mapping[str, np.ndarray]) -> dict:
    """On a worker: write one case's ``series`` chunk and return the case's record for
    the driver (:class:`CaseWriter`).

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

    Returns
    -------
    dict
        ``index``, ``status`` and ``values``: the case's other variables in their on-disk
        dtypes (:func:`encode_values`, the bytes xarray would write) with the manifest
        (:data:`DIGEST`, CRC32 of every variable including ``series``).

    Notes
    -----
    The store's metadata and encodings are xarray's (:func:`create_store`); a worker only
    fills its case's ``series`` chunk, through zarr's async API on zarr's own event loop
    (so it also works where a loop is running, e.g. a notebook). The arrays are opened
    once per process and layout.
    """
    index = tuple(int(i) for i in index)
    encoded = {name: encode_values(array, layout.schema[name]).reshape(
                   tuple(layout.sizes[d] for d in layout.schema[name].dims))
               for name, array in values.items()
               if name not in (COMMIT_VARIABLE, "case_id") and not is_series(layout.schema[name])}
    crcs = dict(encoded)
    if channels(layout):
        series = encode_series(layout, values)
        # As the chunk's own shape, so zarr writes it as it is instead of copying it into
        # a chunk of fill values first (~0.5 ms of the write).
        whole_chunk = tuple(slice(i, i + 1) for i in index)
        sync(_arrays(path, layout)[SERIES].setitem(
            whole_chunk, series.reshape((1,) * len(index) + series.shape)))
        crcs[SERIES] = series
    encoded[DIGEST] = np.asarray(case_digest(crcs), dtype=object)
    return {"index": index, "status": str(values[COMMIT_VARIABLE]), "values": encoded}


def case_record(layout: StoreLayout, index: Sequence[int],
                values: Mapping[str, np.ndarray]) -> dict:
    """The record of a case whose time series are not written (a failed case the driver
    records itself): like :func:`write_series`'s, its manifest without ``series``."""
    index = tuple(int(i) for i in index)
    encoded = {name: encode_values(array, layout.schema[name]).reshape(
                   tuple(layout.sizes[d] for d in layout.schema[name].dims))
               for name, array in values.items()
               if name not in (COMMIT_VARIABLE, "case_id") and not is_series(layout.schema[name])}
    encoded[DIGEST] = np.asarray(case_digest(encoded), dtype=object)
    return {"index": index, "status": str(values[COMMIT_VARIABLE]), "values": encoded}


def _fill_block(array: AsyncArray, shape: tuple[int, ...]) -> np.ndarray:
    if array.dtype == object or array.dtype.kind in "OUST":
        return np.full(shape, "", dtype=object)
    fill = array.metadata.fill_value
    return np.full(shape, np.nan if fill is None else fill, dtype=array.dtype)


async def _rewrite(array: AsyncArray, region: tuple[slice, ...], items: list,
                   cache: dict | None) -> None:
    """Set ``items`` ((grid index, value) pairs) in the chunk ``region`` of ``array`` and
    write it whole: the chunk as ``cache`` holds it (the single writer's last write), else
    as read (fill values if unreadable)."""
    key = (array.path, tuple(r.start for r in region))
    block = cache.get(key) if cache is not None else None
    if block is None:
        shape = tuple(r.stop - r.start for r in region) + tuple(array.shape[len(region):])
        try:
            block = np.array(await array.getitem(region), dtype=object
                             if array.dtype == object or array.dtype.kind in "OUST" else None)
            block = block.reshape(shape)
        except Exception:  # noqa: BLE001 - a damaged chunk is rewritten from its fill values
            block = _fill_block(array, shape)
    for index, value in items:
        block[tuple(i - r.start for i, r in zip(index, region, strict=True))] = value
    if cache is not None:
        cache[key] = block
    await array.setitem(region, block)


async def _write_column(array: AsyncArray, column: Mapping[tuple, object],
                        cache: dict | None) -> set:
    """Write ``column`` ({grid index: value}) into ``array``, chunk by chunk, concurrently;
    the cache keys of the chunks written."""
    ngrid = len(next(iter(column)))
    shape = array.shape[:ngrid]
    chunks = array.chunks[:ngrid]
    groups: dict[tuple, list] = {}
    for index, value in column.items():
        key = tuple(i // c for i, c in zip(index, chunks, strict=True))
        groups.setdefault(key, []).append((index, value))
    regions = {key: tuple(slice(k * c, min((k + 1) * c, n))
                          for k, c, n in zip(key, chunks, shape, strict=True)) for key in groups}
    await asyncio.gather(*(_rewrite(array, regions[key], items, cache)
                           for key, items in groups.items()))
    return {(array.path, tuple(r.start for r in region)) for region in regions.values()}


def write_records(arrays: Mapping[str, AsyncArray], records: Sequence[dict],
                  cache: dict | None = None) -> None:
    """Write case records (:func:`write_series`) into the per-case arrays: every data
    array's touched chunks concurrently, then, in a separate write, their ``status``.

    ``cache`` ({(array, chunk start): block}) keeps the chunks last written, so a single
    writer that flushes into the same chunks again neither reads nor decodes them; it
    keeps only the chunks of this write (memory: one chunk per array, mostly)."""
    if not records:
        return
    columns: dict[str, dict] = {}
    for record in records:
        for name, value in record["values"].items():
            columns.setdefault(name, {})[tuple(record["index"])] = value

    async def data() -> list[set]:
        return await asyncio.gather(*(_write_column(arrays[name], column, cache)
                                      for name, column in columns.items()))

    written = set().union(*sync(data()))
    status = {tuple(r["index"]): np.asarray(r["status"], dtype=object) for r in records}
    written |= sync(_write_column(arrays[COMMIT_VARIABLE], status, cache))
    if cache is not None:
        for key in [k for k in cache if k not in written]:
            del cache[key]


class CaseWriter:
    """The driver's single writer of the per-case arrays: it gathers the records workers
    return and flushes them in batches (see the module's Atomicity section).

    Parameters
    ----------
    path : str or Path
        The store.
    layout : StoreLayout
        Its layout.
    guard : callable, optional
        Called before each flush; raises if this run may no longer write the store (its
        lock lost: :meth:`~hipstudy.study.lease.S3Lease.check`).

    Notes
    -----
    What it remembers of the cases it flushed (for :meth:`done`) is one int32 per grid
    point, allocated up front: a code into the few distinct (status, run_id) pairs it
    has written. Its memory does not grow with the cases written (4 MB for 10^6 cases;
    a dict of (status, run_id) per case held ~190 B a case (tracemalloc), ~190 MB at
    10^6).
    """

    def __init__(self, path: str | Path, layout: StoreLayout,
                 guard: Callable[[], None] = lambda: None):
        self.path = location(path)
        self.layout = layout
        self.guard = guard
        self.pending: dict[tuple, dict] = {}
        self._shape = layout.grid_shape
        self._codes = np.zeros(max(1, int(np.prod(self._shape))), dtype=np.int32)
        self._pairs: dict[tuple[str, str], int] = {("", ""): 0}
        self._pair_list: list[tuple[str, str]] = [("", "")]
        self.write_s = 0.0
        self._last = time.monotonic()
        self._cost = 0.0
        self._chunks: dict = {}

    def add(self, record: dict) -> None:
        """Buffer one case's record (a later record of the same case replaces it)."""
        self.pending[tuple(record["index"])] = record

    def done(self, index: Sequence[int]) -> tuple[str, str]:
        """(status, run_id) of a case this writer holds, flushed or not (``""`` if none)."""
        record = self.pending.get(tuple(index))
        if record is not None:
            return record["status"], str(record["values"].get("run_id", ""))
        return self._pair_list[int(self._codes[self._flat(index)])]

    def _flat(self, index: Sequence[int]) -> int:
        return int(np.ravel_multi_index(tuple(int(i) for i in index), self._shape)) \
            if self._shape else 0

    def due(self) -> bool:
        """True if records wait and the last flush is :data:`FLUSH_S` old, or older than
        its own cost over :data:`FLUSH_SHARE` (cheap flushes go out sooner)."""
        waited = time.monotonic() - self._last
        return bool(self.pending) and waited >= min(FLUSH_S, self._cost / FLUSH_SHARE)

    def flush(self) -> None:
        """Write every buffered record, data first, ``status`` last."""
        if not self.pending:
            return
        self.guard()
        start = time.perf_counter()
        records = list(self.pending.values())
        write_records(_arrays(self.path, self.layout), records, self._chunks)
        for record in records:
            pair = (record["status"], str(record["values"].get("run_id", "")))
            code = self._pairs.get(pair)
            if code is None:
                code = self._pairs[pair] = len(self._pair_list)
                self._pair_list.append(pair)
            self._codes[self._flat(record["index"])] = code
        self.pending.clear()
        self._cost = time.perf_counter() - start
        self.write_s += self._cost
        self._last = time.monotonic()


def _read_chunked(array: zarr.Array, fill: object, ngrid: int) -> tuple[np.ndarray, dict]:
    """Every case of a per-case array (its first ``ngrid`` dims are the grid's), read at
    once or, if that fails, chunk by chunk; cases of unreadable chunks are ``fill`` and
    listed ({flat grid index: reason})."""
    text = array.dtype == object or array.dtype.kind in "OUST"
    try:
        values = np.asarray(array[...], dtype=object if text else None)
        return values, {}
    except Exception:  # noqa: BLE001 - find the bad chunks one by one
        pass
    out = np.full(array.shape, fill, dtype=object if text else array.dtype)
    bad = {}
    grid = array.shape[:ngrid]
    chunks = array.chunks[:ngrid]
    for key in np.ndindex(*(-(-n // c) for n, c in zip(grid, chunks, strict=True))):
        region = tuple(slice(k * c, min((k + 1) * c, n))
                       for k, c, n in zip(key, chunks, grid, strict=True))
        try:
            out[region] = np.asarray(array[region], dtype=object if text else None)
        except Exception as exc:  # noqa: BLE001 - a damaged chunk, whatever the codec says
            flats = np.ravel_multi_index(np.meshgrid(*(np.arange(r.start, r.stop)
                                                      for r in region), indexing="ij"),
                                         grid) if grid else np.zeros(1, dtype=int)
            bad.update(dict.fromkeys(np.asarray(flats).reshape(-1).tolist(), _brief(exc)))
    return out, bad


def read_status(path: str | Path, damaged_ok: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The ``status`` and ``case_id`` arrays over the grid (``""``: not committed).

    With ``damaged_ok``, a case whose status chunk cannot be read reads as ``""`` (so a
    run recomputes it); otherwise that is a :class:`~hipstudy.errors.DamagedStoreError`.
    """
    try:
        group = zarr.open_group(zarr_store(path), mode="r", zarr_format=3)
        status_array, id_array = group[COMMIT_VARIABLE], group["case_id"]
    except Exception as exc:  # noqa: BLE001
        raise damaged(path, f"its status or case_id array is unreadable ({_brief(exc)})",
                      whole=True) from None
    try:
        case_ids = np.asarray(id_array[...], dtype=object)
    except Exception as exc:  # noqa: BLE001
        raise damaged(path, f"its planned case ids are unreadable ({_brief(exc)})",
                      whole=True) from None
    status, bad = _read_chunked(status_array, "", status_array.ndim)
    if bad and not damaged_ok:
        first = min(bad)
        raise damaged(path, f"the status of {len(bad)} case{'s' * (len(bad) != 1)} is "
                      f"unreadable (first at flat index {first}: {bad[first]})")
    return status, case_ids


def _readable(var: xr.DataArray) -> bool:
    try:
        var.load()
    except Exception:  # noqa: BLE001
        return False
    return True


def _is_text(var: xr.DataArray) -> bool:
    return var.dtype == object or var.dtype.kind in "UST"


def cannot_read(path: str | Path, name: str, exc: BaseException) -> DamagedStoreError:
    return DamagedStoreError(
        f"{path}: cannot read the store ({name}: {_brief(exc)}); run `hipstudy check "
        f"{path}` to find the damaged cases and `hipstudy check {path} --repair` to mark "
        "them for rerun.")


def open_study(path: str | Path, mask: bool = True,
               variables: Sequence[str] | None = None) -> xr.Dataset:
    """Open a study store as one labelled Dataset.

    Parameters
    ----------
    path : str or Path
        The store (e.g. ``results/demo.zarr``).
    mask : bool
        Set every numeric variable of a case that is not ``ok`` (failed or missing) to
        NaN, and its response class and classification reason to ``""``. With ``False``,
        failed cases keep their partial data (NaN past the failure) and the analysis of
        it.
    variables : sequence of str, optional
        Only these variables (and ``status``); default: every one.

    Returns
    -------
    xarray.Dataset
        Dims named after the swept parameters (with their coordinate values), plus
        ``time`` [s] and ``peak``; a ``status`` variable (``ok``, ``failed`` or
        ``missing``). Numeric per-case values are read (numpy, a few chunk reads per
        variable); strings (Python ``str``, dtype object) are read on access, only the
        chunks indexed; and each time series (``x``, ``y``, ...,
        channels of the stored ``series``) is a lazy dask array, one chunk per case.
        Study provenance is in ``attrs``. Select with ``.sel(cup_radius_mm=25,
        friction="dry")``.

    Raises
    ------
    StoreError
        ``path`` is not a hipstudy store.
    """
    import xarray as xr

    from hipstudy.study.texts import lazy_text

    path = location(path)
    attrs = store_attrs(path)
    stored = attrs["layout"]["variables"]
    _check_arrays(path, stored_arrays(stored))
    status, _ = read_status(path)
    try:
        ds = xr.open_zarr(zarr_store(path), consolidated=True, chunks=None, zarr_format=3,
                          drop_variables=[DIGEST, SERIES, CHANNEL])
    except Exception as exc:  # noqa: BLE001 - a missing or unreadable array
        raise damaged(path, f"an array's metadata is missing or unreadable ({_brief(exc)})",
                      whole=True) from None
    if variables is not None:
        ds = ds[[n for n in ds.data_vars if n in {*variables, COMMIT_VARIABLE}]]
    status[status == ""] = "missing"
    grid_dims = ds[COMMIT_VARIABLE].dims
    ds[COMMIT_VARIABLE] = (grid_dims, status, ds[COMMIT_VARIABLE].attrs)
    ok = xr.DataArray(status == "ok", dims=grid_dims)
    texts = [n for n in ds.data_vars if n != COMMIT_VARIABLE and _is_text(ds[n])]
    numbers = [n for n in ds.data_vars if n != COMMIT_VARIABLE and n not in texts]
    try:
        # One Dataset-wide load, mask and cast: per variable, each assignment would merge
        # (align, copy) the whole Dataset again.
        values = ds[numbers].reset_coords(drop=True).load()
    except Exception as exc:  # noqa: BLE001 - a damaged chunk, whatever the codec says
        name = next((n for n in numbers if not _readable(ds[n])), "a variable")
        raise cannot_read(path, name, exc) from None
    # A masked failed case's analysis texts are blank like its NaN numbers: the
    # "unresolved" of a trajectory cut short is no verdict.
    ds = ds.assign({**(values.where(ok) if mask else values).data_vars,
                    **{n: lazy_text(path, n, ds[n].variable,
                                    status == "ok" if mask and n in ANALYSIS_TEXTS and
                                    ds[n].dims == grid_dims else None) for n in texts}})
    series = [n for n, (dims, _) in stored.items() if "time" in dims]
    if series and (variables is None or set(variables) & set(series)):
        ds = ds.assign(_series_channels(path, grid_dims, status == "ok" if mask else None))
    order = [n for n in stored if n in ds.data_vars]
    return ds[order + [n for n in ds.data_vars if n not in order]]


def _channel(block: np.ndarray, ok: np.ndarray | None, row: int) -> np.ndarray:
    values = block[..., row, :]
    return values if ok is None else np.where(ok[..., 0], values, np.float32(np.nan))


def _series_channels(path: str | Path, grid_dims: tuple[str, ...],
                     ok: np.ndarray | None) -> dict[str, xr.DataArray]:
    """Each channel of the ``series`` array as its own lazy variable on (grid, ``time``),
    one dask chunk per case (NaN where ``ok`` is False, when given).

    Built with one blockwise layer per channel (``map_blocks``): a graph of constant size
    whatever the number of cases (indexing the dask array instead costs O(cases) per
    channel). Reading a channel decodes each case's whole chunk (every channel)."""
    import dask.array as da
    import xarray as xr

    array = zarr.open_array(zarr_store(path), path=SERIES, mode="r", zarr_format=3)
    data = da.from_zarr(array)
    ngrid = len(grid_dims)
    mask = None if ok is None else da.from_array(ok.reshape(ok.shape + (1, 1)),
                                                 chunks=(1,) * (ngrid + 2))
    names = [str(n) for n in zarr.open_array(zarr_store(path), path=CHANNEL, mode="r",
                                             zarr_format=3)[...]]
    channel_attrs = dict(array.attrs).get("channel_attrs", {})
    chunks = data.chunks[:ngrid] + (data.chunks[ngrid + 1],)
    out = {}
    for row, name in enumerate(names):
        args = (data,) if mask is None else (data, mask)
        channel = da.map_blocks(
            (lambda b, r=row: _channel(b, None, r)) if mask is None else
            (lambda b, m, r=row: _channel(b, m, r)), *args, drop_axis=ngrid,
            dtype=TIME_SERIES_DTYPE, chunks=chunks, name=f"{SERIES}-{name}-{data.name}")
        out[name] = xr.DataArray(channel, dims=(*grid_dims, "time"),
                                 attrs=dict(channel_attrs.get(name, {})))
    return out


@dataclass
class CheckReport:
    """What :func:`check_store` found.

    Attributes
    ----------
    store : Path
        The store.
    n_cases, n_ok : int
        Cases of the grid, and those committed ``ok``.
    damaged : list of (tuple, str)
        Grid index and reason of every case to rerun (an ``ok`` case whose data is
        missing, unreadable or differs from its manifest, or a case whose status is
        unreadable).
    verified : str
        ``manifest``: each ok case's values against their CRC32s.
    """

    store: Path
    n_cases: int = 0
    n_ok: int = 0
    damaged: list = None
    verified: str = "manifest"

    def sentence(self) -> str:
        """The one-sentence verdict."""
        if not self.damaged:
            return (f"{self.store}: {self.n_ok} of {self.n_cases} cases ok, every ok case "
                    f"complete and readable (checked: {self.verified}).")
        index, reason = self.damaged[0]
        n = len(self.damaged)
        return (f"{self.store}: {n} damaged case{'s' * (n != 1)} (first at grid index "
                f"{list(index)}: {reason}); `hipstudy check {self.store} --repair` marks "
                f"{'them' if n != 1 else 'it'} for rerun, then rerun the study.")


def _check_arrays(path: str | Path, names: Sequence[str]) -> None:
    """Open every array's metadata one by one (a DamagedStoreError naming the first that is
    missing or unreadable), before xarray opens them all at once."""
    for name in names:
        try:
            zarr.open_array(store=zarr_store(path), path=name, mode="r", zarr_format=3)
        except Exception as exc:  # noqa: BLE001
            what = "is missing" if isinstance(exc, FileNotFoundError | KeyError) or \
                "not found" in str(exc).lower() else f"has unreadable metadata ({_brief(exc)})"
            raise damaged(path, f"its array {name} {what}", whole=True) from None


def check_store(path: str | Path) -> CheckReport:
    """Verify that every ``ok`` case of a store is complete and readable: each variable's
    values (and its ``series`` chunk) against the CRC32s of its manifest.

    Raises
    ------
    DamagedStoreError
        The store's own metadata (root attributes, an array) is unreadable: nothing can
        be verified, the study must be rerun with ``--fresh``.
    """
    path = location(path)
    attrs = store_attrs(path)
    names = stored_arrays(attrs["layout"]["variables"])
    _check_arrays(path, names)
    try:
        group = zarr.open_group(zarr_store(path), mode="r", zarr_format=3)
        arrays = {name: group[name] for name in names}
    except Exception as exc:  # noqa: BLE001
        raise damaged(path, f"an array's metadata is missing or unreadable ({_brief(exc)})",
                      whole=True) from None
    ngrid = arrays[COMMIT_VARIABLE].ndim
    status, bad_status = _read_chunked(arrays[COMMIT_VARIABLE], "", ngrid)
    shape = status.shape
    report = CheckReport(path, int(status.size), 0, [], "manifest")
    indexes = list(np.ndindex(*shape))
    for flat, reason in bad_status.items():
        report.damaged.append((indexes[flat], f"its status is unreadable ({reason})"))
    ok = [flat for flat, index in enumerate(indexes) if status[index] == "ok"]
    report.n_ok = len(ok)
    values, bad = {}, {}
    for name, array in arrays.items():
        if name not in (COMMIT_VARIABLE, "case_id", SERIES) and ok:
            values[name], bad[name] = _read_chunked(array, None, ngrid)
    for flat in ok:
        reason = _check_case(arrays.get(SERIES), values, bad, indexes[flat], flat)
        if reason:
            report.damaged.append((indexes[flat], reason))
    report.damaged.sort(key=lambda item: item[0])
    return report


def _check_case(series: zarr.Array | None, values: Mapping[str, np.ndarray],
                bad: Mapping[str, dict], index: tuple[int, ...], flat: int) -> str:
    """Why the ``ok`` case at ``index`` is damaged ("" if it is not)."""
    for name in values:
        if flat in bad[name]:
            return f"{name} is unreadable ({bad[name][flat]})"
    try:
        manifest = json.loads(str(values[DIGEST][index]) or "{}")
    except ValueError as exc:
        return f"its manifest is unreadable ({_brief(exc)})"
    if not manifest:
        return "it has no manifest (committed without its data)"
    for name, crc in sorted(manifest.items()):
        if name == SERIES and series is not None:
            try:
                case = np.asarray(series[index])
            except Exception as exc:  # noqa: BLE001
                return f"{name} is unreadable ({_brief(exc)})"
        elif name in values:
            case = values[name][index]
        else:
            return f"{name} is missing"
        if _crc(case) != crc:
            return f"{name} differs from what was written (a missing or altered chunk)"
    return ""


def repair_store(path: str | Path, report: CheckReport, layout: StoreLayout | None = None
                 ) -> int:
    """Mark the damaged cases of ``report`` for rerun: their ``series`` chunks and their
    values in every per-case chunk are rewritten with fill values (an unreadable chunk is
    rewritten whole, so nothing unreadable is left), their status cleared last. Returns the
    number of cases marked."""
    path = location(path)
    attrs = store_attrs(path)
    names = [n for n in stored_arrays(attrs["layout"]["variables"]) if n != "case_id"]
    arrays = sync(_open_arrays(path, names + [COMMIT_VARIABLE]))
    records = []
    for index, _ in report.damaged:
        index = tuple(int(i) for i in index)
        if SERIES in arrays:
            series = arrays[SERIES]
            sync(series.setitem(index, _fill_block(series, series.shape[len(index):])))
        records.append({"index": index, "status": "", "values": {
            name: _fill_block(arrays[name], arrays[name].shape[len(index):])
            for name in names if name not in (SERIES, COMMIT_VARIABLE)}})
    write_records(arrays, records)
    return len(report.damaged)
