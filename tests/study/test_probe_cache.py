"""The probe schema cache (hipstudy.study.probe): it serves exactly what simulating the
probe computes, and only to a probe whose inputs (config, input file bytes, analysis,
package source, library versions) are the same."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from hipstudy.config import compose
from hipstudy.study import probe

PROBE = ["solver.duration_s=0.002"]


@pytest.fixture
def cache_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty cache folder for this test (numba's stays where the suite put it: the
    probe's kernels are loaded from there, only the schema files land here)."""
    folder = tmp_path / "cache"
    monkeypatch.setattr(probe, "local_numba_cache", lambda: folder)
    return folder


def _yaml(overrides: list[str]) -> str:
    return OmegaConf.to_yaml(compose(overrides), resolve=True)


def test_a_cached_schema_equals_the_simulated_one(cache_dir: Path) -> None:
    probe_yaml = _yaml(PROBE)
    fresh = probe.simulate_schema(probe_yaml, True)
    first = probe.cached_schema(probe_yaml, True)        # computed, then written
    files = list((cache_dir / probe.CACHE_FOLDER).glob("*.json"))
    assert [f.stem for f in files] == [probe.probe_key(probe_yaml, True)]
    served = probe.cached_schema(probe_yaml, True)       # read back
    # Exact equality, order included (the time series' order is the store's channel
    # order): dims, kinds and every attribute value survive the JSON round trip.
    for got in (first, served):
        assert [list(part.items()) for part in got] == [list(part.items()) for part in fresh]
    assert len(fresh[0]) > 20 and "max_penetration" in fresh[0]


def test_a_damaged_cache_file_is_recomputed(cache_dir: Path) -> None:
    probe_yaml = _yaml(PROBE)
    expected = probe.cached_schema(probe_yaml, True)
    path = cache_dir / probe.CACHE_FOLDER / f"{probe.probe_key(probe_yaml, True)}.json"
    path.write_text('{"schema": {"max_penetration": {"dims"')   # a torn write
    assert probe._same(probe.cached_schema(probe_yaml, True), expected)
    assert probe._same(probe._decode(path.read_text()), expected)   # rewritten whole


def test_the_key_covers_config_analysis_and_input_file_bytes(tmp_path: Path) -> None:
    table = tmp_path / "gait.csv"
    table.write_text("time [s],f_x [N],f_y [N],omega [rad/s]\n0,0,1000,0\n0.5,0,2000,1\n"
                     "1,0,1000,0\n")
    csv = _yaml(PROBE + ["gait=csv", f"gait.path={table}"])
    keys = {probe.probe_key(_yaml(PROBE), True), probe.probe_key(_yaml(PROBE), False),
            probe.probe_key(_yaml(PROBE + ["friction.static=0.2"]), True),
            probe.probe_key(csv, True)}
    assert len(keys) == 4
    before = probe.probe_key(csv, True)
    table.write_text(table.read_text().replace("2000", "2500"))   # same path, new bytes
    assert probe.probe_key(csv, True) != before
    assert probe.probe_key(_yaml(PROBE), True) == probe.probe_key(_yaml(PROBE), True)


def test_the_package_digest_changes_with_any_source_byte_not_with_bytecode(
        tmp_path: Path) -> None:
    copy = tmp_path / "hipstudy"
    shutil.copytree(probe.PACKAGE_ROOT, copy, ignore=shutil.ignore_patterns("__pycache__"))
    original = probe.package_digest(copy)
    (copy / "study" / "__pycache__").mkdir(exist_ok=True)
    (copy / "study" / "__pycache__" / "probe.cpython-311.pyc").write_bytes(b"\0\1")
    assert probe.package_digest.__wrapped__(copy) == original
    source = copy / "physics" / "contact.py"
    source.write_text(source.read_text() + "\n# an edited line\n")
    assert probe.package_digest.__wrapped__(copy) != original


def test_a_store_whose_channels_are_in_another_order_is_refused() -> None:
    """A resumed store's series channels are positions in one array: a plan whose series
    come in another order would write each case's values under another variable's name
    (a cached schema in sorted order did, until the cache kept the Dataset's order)."""
    import json

    from hipstudy.study import plan_study
    from hipstudy.study.definition import StudyDefinition
    from hipstudy.study.plan import layout_of, probe_schema
    from hipstudy.study.runner import _describe_conflict
    from hipstudy.study.store import channels, is_series

    plan = plan_study(StudyDefinition("order"), ["solver.duration_s=0.002"])
    schema, other = probe_schema(plan)
    layout = layout_of(plan, schema, other)
    stored = {"layout": json.loads(json.dumps(layout.fingerprint()))}   # as in zarr attrs
    assert _describe_conflict(stored, layout, plan, plan.case_ids()) is None
    series = [name for name, spec in schema.items() if is_series(spec)]
    swapped = dict(schema)
    swapped[series[0]], swapped[series[1]] = schema[series[1]], schema[series[0]]
    swapped = {(series[1] if n == series[0] else series[0] if n == series[1] else n):
               spec for n, spec in swapped.items()}
    other_order = layout_of(plan, swapped, other)
    assert channels(other_order)[:2] == [series[1], series[0]]
    conflict = _describe_conflict(stored, other_order, plan, plan.case_ids())
    assert conflict is not None and "another channel order" in conflict


def test_the_cache_keeps_the_most_recently_used_schemas(cache_dir: Path) -> None:
    # Every package edit is a new key: unbounded, a development checkout gathered 1,084
    # stale files. Beyond MAX_CACHED the least recently used (mtime, refreshed on a read)
    # go; the one just served stays.
    import os

    folder = cache_dir / probe.CACHE_FOLDER
    folder.mkdir(parents=True)
    for k in range(6):
        (folder / f"old{k}.json").write_text("{}")
        os.utime(folder / f"old{k}.json", ns=(k * 10**9, k * 10**9))  # old0 the oldest
    (folder / "notes.txt").write_text("not a schema")
    probe._prune(folder, keep=4)
    assert sorted(p.name for p in folder.iterdir()) == [
        "notes.txt", "old2.json", "old3.json", "old4.json", "old5.json"]
    probe_yaml = _yaml(PROBE)
    probe.cached_schema(probe_yaml, True)               # written, then pruned to 256
    key = f"{probe.probe_key(probe_yaml, True)}.json"
    os.utime(folder / key, ns=(0, 0))                   # as if long unused
    probe.cached_schema(probe_yaml, True)               # a read refreshes it
    probe._prune(folder, keep=1)
    assert [p.name for p in folder.glob("*.json")] == [key]
