"""A store's string variables, read when their values are needed.

Decoding the 13 string arrays of a 10^5-case store (``config_yaml`` alone ≈ 150 MB of
text) took ≈ 1.5 s of every :func:`~hipstudy.study.store.open_study`, though most callers
(a query, a report) read few of them. Its own module, imported by ``open_study``: it
imports xarray, which ``hipstudy status`` does not need; a module-level class pickles.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from xarray.backends import BackendArray
from xarray.core import indexing


class TextArray(BackendArray):
    """A stored string variable as Python ``str`` objects (dtype object), read through
    the lazily indexed variable ``open_zarr`` gives (only the chunks indexed)."""

    def __init__(self, path: str | Path, name: str, var: xr.Variable,
                 keep: np.ndarray | None = None) -> None:
        self.path, self.name, self.var, self.keep = path, name, var, keep
        self.shape, self.dtype = var.shape, np.dtype(object)

    def _raw(self, key: tuple) -> np.ndarray:
        from hipstudy.study.store import cannot_read

        try:
            values = np.asarray(self.var[key].values).astype(object)
        except Exception as exc:  # noqa: BLE001 - a damaged chunk, whatever the codec says
            raise cannot_read(self.path, self.name, exc) from None
        if self.keep is not None:
            values = np.where(self.keep[key], values, "").astype(object)
        return values

    def __getitem__(self, key: indexing.ExplicitIndexer) -> np.ndarray:
        return indexing.explicit_indexing_adapter(key, self.shape,
                                                  indexing.IndexingSupport.BASIC, self._raw)


def lazy_text(path: str | Path, name: str, var: xr.Variable,
              keep: np.ndarray | None = None) -> xr.Variable:
    """``var`` (a string variable of the store at ``path``, lazily indexed) as a variable
    of Python ``str`` objects read on access and then kept by that variable (xarray's
    copies, e.g. a transpose, do not share what it kept: they read again); an unreadable
    chunk raises the one-sentence :class:`~hipstudy.errors.DamagedStoreError`
    ``open_study`` raises for a numeric one. ``keep`` (booleans of ``var``'s shape): the
    values where it is False read as ``""``."""
    data = indexing.MemoryCachedArray(indexing.LazilyIndexedArray(
        TextArray(path, name, var, keep)))
    return xr.Variable(var.dims, data, var.attrs, var.encoding)
