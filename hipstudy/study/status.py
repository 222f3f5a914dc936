"""What ``hipstudy status`` reads: a store's status counts and failures, through zarr alone.

A status needs the ``status`` array, the ``error`` of the failed cases and the grid
coordinates, not a labelled Dataset: reading them with zarr (no xarray, pandas or dask,
whose imports alone took 0.8 s of a 10^5-case ``hipstudy status``) keeps the command
near the interpreter's start-up time. The store's checks are :func:`open_study`'s: a
damaged root, ``status`` or ``case_id`` is the same one sentence.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import zarr

from hipstudy.study.objectstore import location, zarr_store
from hipstudy.study.store import (
    COMMIT_VARIABLE,
    _brief,
    _check_arrays,
    _read_chunked,
    damaged,
    store_attrs,
)

STATUSES = ("ok", "failed", "missing")
"""The statuses counted, in the order ``hipstudy status`` prints them."""


@dataclass(frozen=True)
class StudyStatus:
    """A store's status at a glance.

    Attributes
    ----------
    attrs : dict
        The store's root attributes (``study``, ``provenance``, ``runs``, ``layout``).
    sizes : dict of str to int
        Grid dims in store order → their lengths (empty for a one-case store).
    counts : dict of str to int
        Cases per status of :data:`STATUSES` (``missing``: not committed).
    failed : list of (dict, str)
        Each failed case's grid coordinate values ({dim: value}) and its ``error``, in C
        order over the grid.
    """

    attrs: dict
    sizes: dict
    counts: dict
    failed: list


def study_status(path: str | Path) -> StudyStatus:
    """Read the status of the store at ``path`` (see :class:`StudyStatus`).

    Raises
    ------
    StoreError
        ``path`` is not a hipstudy store.
    DamagedStoreError
        Its root metadata, ``status``, ``case_id`` or ``error`` array is unreadable.
    """
    path = location(path)
    attrs = store_attrs(path)
    has_error = "error" in attrs["layout"]["variables"]
    _check_arrays(path, [COMMIT_VARIABLE, "case_id"] + ["error"] * has_error)
    try:
        group = zarr.open_group(zarr_store(path), mode="r", zarr_format=3)
        status_array = group[COMMIT_VARIABLE]
    except Exception as exc:  # noqa: BLE001
        raise damaged(path, f"its status or case_id array is unreadable ({_brief(exc)})",
                      whole=True) from None
    # read_status's checks and sentence, without reading the 10^5 case ids.
    status, bad = _read_chunked(status_array, "", status_array.ndim)
    if bad:
        first = min(bad)
        raise damaged(path, f"the status of {len(bad)} case{'s' * (len(bad) != 1)} is "
                      f"unreadable (first at flat index {first}: {bad[first]})")
    status = np.asarray(status, dtype=object)
    status[status == ""] = "missing"
    flat = status.reshape(-1)
    counts = Counter(flat.tolist())
    try:
        dims = tuple(status_array.metadata.dimension_names or ())
        failed_at = np.flatnonzero(flat == "failed")
        failed = []
        if failed_at.size:
            errors = np.asarray(group["error"][...], dtype=object).reshape(-1) if has_error \
                else np.full(flat.size, "", dtype=object)
            coords = {d: np.asarray(group[d][...]).tolist() if d in group else
                      list(range(status.shape[k])) for k, d in enumerate(dims)}
            for at in failed_at.tolist():
                index = np.unravel_index(at, status.shape) if dims else ()
                failed.append(({d: coords[d][int(i)] for d, i in zip(dims, index, strict=True)},
                               errors[at]))
    except Exception as exc:  # noqa: BLE001 - an unreadable chunk, whatever the codec says
        raise damaged(path, f"its error or grid coordinates are unreadable ({_brief(exc)})"
                      ) from None
    return StudyStatus(attrs=attrs, sizes=dict(zip(dims, status.shape, strict=True)),
                       counts={k: counts.get(k, 0) for k in STATUSES}, failed=failed)
