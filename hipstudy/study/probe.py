"""The probe case's schema (which variables a case has), cached by all that decides it.

Before it lays out a store, the driver needs every per-case variable, its dims and the
sizes of the dims other than ``time`` and ``peak``. They come from simulating a tiny probe
case (:data:`~hipstudy.study.preload.PROBE_DURATION_S` of case 0), which costs the driver
the import of the kernels and analysis (numba, scipy.signal) and loading every compiled
kernel: about 3 CPU-s of a one-case run's 10 here, and the workers load them again anyway.

The schema is a pure function of the probe's resolved config, the bytes of the input
files it names (:data:`~hipstudy.config.identity.INPUT_FILE_KEYS`), whether it is
analysed, the bytes of every file of the hipstudy package and the versions of the
packages that build the Dataset. :func:`probe_key` hashes all of these, so a cached
schema is served only to a probe that would compute the same one: an edited source
file, gait CSV or package upgrade is a new key. The cache sits beside numba's
(:func:`~hipstudy.study.preload.local_numba_cache`), one small JSON file per key, written
atomically.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
from importlib import metadata
from pathlib import Path

from hipstudy.config.identity import canonical_container, canonical_json
from hipstudy.config.resolved import config_from_yaml, load_resolved
from hipstudy.files import written_whole
from hipstudy.study.preload import local_numba_cache
from hipstudy.study.store import VariableSpec, schema_of

SCHEMA_PACKAGES = ("numpy", "scipy", "numba", "xarray", "pandas")
"""Packages whose versions take part in the key (they build the probe's Dataset)."""
CACHE_FOLDER = "probe-schemas"
"""Sub-folder of the numba cache folder that holds the cached schemas."""
MAX_CACHED = 256
"""Schemas kept in the cache folder (~12 kB each); beyond it the least recently used go.
Every edit of the package is a new key, so without a bound a development checkout
gathered 1,084 stale files (13 MB)."""
PACKAGE_ROOT = Path(__file__).resolve().parents[1]
"""The hipstudy package folder (source checkout or installed wheel alike)."""


@functools.cache
def package_digest(root: Path = PACKAGE_ROOT) -> str:
    """SHA-256 (hex) of every file under ``root`` (paths and bytes, sorted; compiled
    bytecode left out): a changed line anywhere in the package is a new digest."""
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if path.is_dir() or "__pycache__" in path.parts or path.suffix in (".pyc", ".pyo"):
            continue
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def probe_key(probe_yaml: str, analyse: bool) -> str:
    """The cache key of a probe's schema: SHA-256 (hex) of its config text, its input
    files' contents, ``analyse``, :func:`package_digest` and :data:`SCHEMA_PACKAGES`'
    versions."""
    resolved = load_resolved(probe_yaml)
    versions = {}
    for name in SCHEMA_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = ""
    identity = {"probe_yaml": probe_yaml, "physics": canonical_container(resolved),
                "analyse": bool(analyse), "hipstudy": package_digest(), "packages": versions}
    return hashlib.sha256(canonical_json(identity).encode()).hexdigest()


def simulate_schema(probe_yaml: str, analyse: bool
                    ) -> tuple[dict[str, VariableSpec], dict[str, int]]:
    """Simulate the probe; its schema and the sizes of its dims other than time and peak."""
    from hipstudy.pipeline import simulate

    ds = simulate(config_from_yaml(probe_yaml), analyse=analyse)
    other = {d: int(n) for d, n in ds.sizes.items() if d not in ("time", "peak")}
    return schema_of(ds), other


def _encode(schema: dict[str, VariableSpec], other: dict[str, int]) -> str:
    # In the Dataset's order: the time series' order is the store's channel order.
    return json.dumps({"schema": {name: spec.to_dict() for name, spec in schema.items()},
                       "other_sizes": other})


def _same(a: tuple[dict, dict], b: tuple[dict, dict]) -> bool:
    """Equal, and in the same order (dict equality ignores the order)."""
    return all(list(x.items()) == list(y.items()) for x, y in zip(a, b, strict=True))


def _decode(text: str) -> tuple[dict[str, VariableSpec], dict[str, int]]:
    data = json.loads(text)
    schema = {name: VariableSpec(tuple(spec["dims"]), spec["kind"], spec["attrs"])
              for name, spec in data["schema"].items()}
    return schema, {d: int(n) for d, n in data["other_sizes"].items()}


def cached_schema(probe_yaml: str, analyse: bool
                  ) -> tuple[dict[str, VariableSpec], dict[str, int]]:
    """:func:`simulate_schema`, served from the cache when :func:`probe_key` matches.

    A missing or unreadable cache file means simulating; the result is stored only if it
    survives the JSON round trip unchanged, order included, so what is served equals what
    was computed: the order of the time series is the order of the store's channels.
    """
    folder = local_numba_cache() / CACHE_FOLDER
    path = folder / f"{probe_key(probe_yaml, analyse)}.json"
    try:
        served = _decode(path.read_text())
        with contextlib.suppress(OSError):
            os.utime(path)  # recently used: kept by the pruning below
        return served
    except (OSError, ValueError, KeyError, TypeError):
        pass
    schema, other = simulate_schema(probe_yaml, analyse)
    text = _encode(schema, other)
    if not _same(_decode(text), (schema, other)):
        return schema, other
    _write_atomically(folder, path, text)
    return schema, other


def _write_atomically(folder: Path, path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename (readers see the
    whole file or none); a read-only or full cache folder only costs the next run the
    probe."""
    with contextlib.suppress(OSError):
        folder.mkdir(parents=True, exist_ok=True)
        with written_whole(path) as partial:
            partial.write_text(text)
    _prune(folder)


def _prune(folder: Path, keep: int = MAX_CACHED) -> None:
    """Remove all but the ``keep`` most recently used schemas (modification time, which a
    read refreshes). Several processes may prune at once: a file already gone is fine, and
    a schema removed under a reader is only simulated again."""
    with contextlib.suppress(OSError):
        files = []
        for entry in os.scandir(folder):
            if entry.name.endswith(".json"):
                with contextlib.suppress(OSError):
                    files.append((entry.stat().st_mtime_ns, entry.path))
        for _, stale in sorted(files, reverse=True)[keep:]:
            with contextlib.suppress(OSError):
                os.unlink(stale)
