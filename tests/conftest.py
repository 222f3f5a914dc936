"""Setup shared by every test process (each pytest-xdist worker imports this first).

One numba cache for the whole suite. The CLI commands, drivers and dask workers that the
tests start compile into :func:`hipstudy.study.preload.local_numba_cache` (a per-host
folder on local disk). This points the tests' own process there too, before any test
module imports a kernel: without it, the in-process tests compiled every kernel into the
default cache beside the source, and the first CLI commands compiled them again into the
local one (a cold cache costs about 50 CPU-s for the planar and spatial kernels). The
subprocesses inherit ``NUMBA_CACHE_DIR`` from this process. A ``NUMBA_CACHE_DIR`` set by
the user is kept.
"""

from hipstudy.study.preload import local_numba_cache

local_numba_cache()
