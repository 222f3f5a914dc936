"""Issue #12 item 6: damaged stores are found, named in one sentence and repaired.

Every ok case has a manifest (CRC32 of each variable's values, written with its data and
before its status); ``hipstudy check`` verifies it, ``--repair`` marks damaged cases for
rerun, and status/query/report/run say what is wrong in one sentence, never a traceback.

Layout 2: a case's time series are its own chunk (``series/c/<case>/0/0``); its other
values share case-major chunks with the other cases (both cases of these stores are in
chunk 0), so a damaged per-case chunk damages every case in it.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hipstudy import open_study
from hipstudy.errors import DamagedStoreError
from hipstudy.study.store import check_store
from tests.study.conftest import run_cli
from tests.study.test_run import assert_same_results

RUN = ["run", "-m", "implant.cup_radius_mm=25,16", "solver.duration_s=0.005",
       "cluster.n_workers=1", "--no-progress"]


@pytest.fixture(scope="module")
def good_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    work = tmp_path_factory.mktemp("good")
    store = work / "good.zarr"
    done = run_cli([*RUN, f"study.store={store}"], work)
    assert done.returncode == 0, done.stderr
    return store


def _copy(good_store: Path, tmp_path: Path) -> Path:
    store = tmp_path / "d.zarr"
    shutil.copytree(good_store, store)
    return store


def _one_sentence(done, code, *texts):
    assert done.returncode == code, done.stdout + done.stderr
    assert "Traceback" not in done.stderr and "Task was destroyed" not in done.stderr
    assert done.stderr.count("\n") == 1, done.stderr
    for text in texts:
        assert text in done.stderr, done.stderr


def test_a_good_store_checks_clean(good_store, tmp_path):
    done = run_cli(["check", str(good_store)], tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout == (f"{good_store}: 2 of 2 cases ok, every ok case complete and "
                           "readable (checked: manifest).\n")


def test_a_deleted_chunk_is_found_and_rerun(good_store, tmp_path):
    store = _copy(good_store, tmp_path)
    (store / "series" / "c" / "1" / "0" / "0").unlink()
    done = run_cli(["check", str(store)], tmp_path)
    assert done.returncode == 1
    assert done.stdout == (f"{store}: 1 damaged case (first at grid index [1]: series "
                           "differs from what was written (a missing or altered chunk)); "
                           f"`hipstudy check {store} --repair` marks it for rerun, then rerun "
                           "the study.\n")
    # run --repair checks first and reruns the damaged case only.
    again = run_cli([*RUN, "--repair", f"study.store={store}"], tmp_path)
    assert again.returncode == 0, again.stderr
    assert "1 damaged case marked for rerun" in again.stdout
    assert "1 ok, 0 failed, 1 skipped" in again.stdout
    assert run_cli(["check", str(store)], tmp_path).returncode == 0
    assert_same_results(open_study(store), open_study(good_store))


@pytest.mark.slow  # 3 damages x 4 CLI calls (~1 min); CI runs it with make test-slow
@pytest.mark.parametrize("target", ["max_penetration/c/0", "series/c/0/0/0",
                                    "config_yaml/c/0"])
def test_random_bytes_in_a_chunk(good_store, tmp_path, target):
    store = _copy(good_store, tmp_path)
    (store / target).write_bytes(os.urandom(200))
    name = target.split("/")[0]
    n = 1 if name == "series" else 2  # a per-case chunk holds both cases
    report = check_store(store)
    assert len(report.damaged) == n
    assert report.damaged[0][1].startswith(f"{name} is unreadable")
    if name == "max_penetration":
        query = run_cli(["query", str(store)], tmp_path)
        _one_sentence(query, 2, f"hipstudy: error: {store}: cannot read the store",
                      f"run `hipstudy check {store}`")
        report_dir = tmp_path / "rep"
        rep = run_cli(["report", str(store), "--out", str(report_dir)], tmp_path)
        _one_sentence(rep, 2, f"{store}: cannot read the store")
    repaired = run_cli(["check", str(store), "--repair"], tmp_path)
    assert repaired.returncode == 0, repaired.stderr
    marked = "1 damaged case marked for rerun; rerun the study to recompute it" if n == 1 \
        else "2 damaged cases marked for rerun; rerun the study to recompute them"
    assert repaired.stdout.startswith(f"{store}: {marked} (e.g. hipstudy run -m ")
    assert run_cli(["check", str(store)], tmp_path).returncode == 0
    ds = open_study(store)
    assert sorted(ds.status.values) == ["missing"] * n + ["ok"] * (2 - n)
    # The repaired store reads everywhere again: the bad chunk was rewritten.
    query = run_cli(["query", str(store), "--vars", "status,max_penetration,config_yaml"],
                    tmp_path)
    assert query.returncode == 0, query.stderr


def test_a_damaged_text_chunk_is_one_sentence_when_its_strings_are_read(good_store,
                                                                         tmp_path):
    # Strings are read on access (issue #15), so the damage shows where they are read: a
    # query that does not need config_yaml still answers; one that prints it, or reading
    # it in Python, is the same one sentence as a damaged numeric chunk at open.
    store = _copy(good_store, tmp_path)
    (store / "config_yaml" / "c" / "0").write_bytes(os.urandom(200))
    ds = open_study(store)
    with pytest.raises(DamagedStoreError, match=r"cannot read the store \(config_yaml: "):
        ds.config_yaml.load()
    assert run_cli(["query", str(store)], tmp_path).returncode == 0
    query = run_cli(["query", str(store), "--vars", "status,config_yaml"], tmp_path)
    _one_sentence(query, 2, f"hipstudy: error: {store}: cannot read the store (config_yaml",
                  f"run `hipstudy check {store}`")


def test_a_query_reads_only_the_variables_it_filters_and_prints(good_store):
    # The rows and values of the columns a query uses are those of the whole frame; the
    # strings it does not use (config_yaml ≈ 150 MB at 10^5 cases) stay unread.
    from hipstudy.study.query import select_cases

    where = "cup_radius_mm >= 20 and status == 'ok'"
    ds = open_study(good_store)
    used = select_cases(ds, where, ["status", "max_penetration", "case_id"])
    assert not ds.config_yaml.variable._in_memory and not ds.host.variable._in_memory
    whole = select_cases(open_study(good_store), where)
    # Columns in table order (status, the results, then the bookkeeping case_id).
    assert len(used) == 1 and list(used.columns) == ["cup_radius_mm", "status",
                                                     "max_penetration", "case_id"]
    pd.testing.assert_frame_equal(used, whole[used.columns])
    # A config column is not a stored variable: the whole frame, with config values.
    assert "friction" in select_cases(ds, where, ["status", "friction"]).columns


def test_a_bad_status_chunk(good_store, tmp_path):
    store = _copy(good_store, tmp_path)
    (store / "status" / "c" / "0").write_bytes(os.urandom(50))
    for verb in ("status", "query"):
        done = run_cli([verb, str(store)], tmp_path)
        _one_sentence(done, 2, f"hipstudy: error: {store}: damaged store: the status of 2 cases "
                      "is unreadable (first at flat index 0", f"`hipstudy check {store} "
                      "--repair`")
    report = check_store(store)
    assert [r[0] for r in report.damaged] == [(0,), (1,)]
    assert report.damaged[0][1].startswith("its status is unreadable")
    # run recomputes the cases whose status it cannot read (no --repair needed).
    again = run_cli([*RUN, f"study.store={store}"], tmp_path)
    assert again.returncode == 0, again.stderr
    assert "2 ok, 0 failed, 0 skipped" in again.stdout
    assert_same_results(open_study(store), open_study(good_store))


def _truncate_root(store):
    path = store / "zarr.json"
    path.write_text(path.read_text()[:100])


def _drop_layout(store):
    path = store / "zarr.json"
    meta = json.loads(path.read_text())
    del meta["attributes"]["layout"]
    path.write_text(json.dumps(meta))


@pytest.mark.slow  # 5 damages x 6 CLI calls (~2 min); CI runs it with make test-slow
@pytest.mark.parametrize(("damage", "what"), [
    (_truncate_root, "its root metadata (zarr.json) is unreadable"),
    (lambda s: shutil.rmtree(s / "max_penetration"), "its array max_penetration is missing"),
    (lambda s: (s / "series" / "zarr.json").write_text('{"zarr_format": 3, "node'),
     "its array series has unreadable metadata (JSONDecodeError"),
    (_drop_layout, "its root attribute layout is missing or malformed"),
    (lambda s: shutil.rmtree(s / "status"), "its array status is missing"),
])
def test_damaged_metadata_is_one_sentence_and_fresh_recreates(good_store, tmp_path, damage,
                                                              what):
    store = _copy(good_store, tmp_path)
    damage(store)
    expected = f"hipstudy: error: {store}: damaged store: {what}"
    verbs = [["check"], ["query"]]
    if damage is _truncate_root:
        verbs += [["status"], ["wav", "--case", "0", "--out", str(tmp_path / "a.wav")]]
    for verb in verbs:
        done = run_cli([verb[0], str(store), *verb[1:]], tmp_path)
        _one_sentence(done, 2, expected, "rerun the study with --fresh to recreate it.")
    with pytest.raises(DamagedStoreError):
        open_study(store)
    if damage is _truncate_root:  # the run itself says so, and --fresh recreates the store
        done = run_cli([*RUN, f"study.store={store}"], tmp_path)
        _one_sentence(done, 2, expected)
        fresh = run_cli([*RUN, "--fresh", f"study.store={store}"], tmp_path)
        assert fresh.returncode == 0, fresh.stderr
        assert "2 ok, 0 failed, 0 skipped" in fresh.stdout
        assert_same_results(open_study(store), open_study(good_store))


def test_a_half_created_store_is_recreated(good_store, tmp_path):
    # What a kill -9 (or ENOSPC) while an older hipstudy laid the store out left behind:
    # arrays without the root attributes, written last. Stores are now laid out aside and
    # renamed into place, so this cannot happen any more; an old one is recreated.
    store = _copy(good_store, tmp_path)
    path = store / "zarr.json"
    meta = json.loads(path.read_text())
    meta["attributes"] = {}
    path.write_text(json.dumps(meta))
    done = run_cli([*RUN, f"study.store={store}"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "its creation was interrupted (no result in it); recreating it." in done.stdout
    assert "2 ok, 0 failed, 0 skipped" in done.stdout
    assert not list(tmp_path.glob(".d.zarr.creating-*"))


def test_stores_are_laid_out_aside_then_renamed(tmp_path, monkeypatch):
    # A failure while laying out leaves nothing at the store path (and no temporary dir).
    from hipstudy.study import store as store_module

    def boom(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(store_module, "update_attrs", boom)
    layout = store_module.StoreLayout({"a": [1.0, 2.0]}, {}, {}, 1000.0, {
        name: store_module.VariableSpec((), "str", {}) for name in ("case_id", "status")})
    with pytest.raises(OSError):
        store_module.create_store(tmp_path / "s.zarr", layout,
                                  np.array(["x", "y"], dtype=object), {})
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("values", [
    np.random.default_rng(0).standard_normal((20, 501)).astype(np.float32),
    np.array(3.0), np.array([-0.0, 1.0]), np.asfortranarray(np.arange(12.0).reshape(3, 4)),
    np.arange(24.0).reshape(4, 6)[:, ::2], np.array([np.nan, 1.0]), np.zeros((0, 3)),
    np.array(["a", "b"], dtype=object), np.array([1, 2], dtype=np.int64),
], ids=["float32 series", "scalar", "signed zero", "Fortran order", "strided", "NaN",
        "empty", "text", "int"])
def test_manifest_crc_is_that_of_the_canonical_bytes(values):
    # The in-place CRC of a NaN-free float array (issue #15: no copies of the series
    # chunk) is the CRC of its canonical bytes, so old manifests still verify.
    import zlib

    from hipstudy.study.store import _canonical, _crc

    assert _crc(values) == f"{zlib.crc32(_canonical(values)):08x}"


def _series_codec(store: Path, case: int) -> str:
    """The Blosc compressor of a case's ``series`` chunk, read from the chunk's header."""
    from numcodecs.blosc import cbuffer_complib

    return cbuffer_complib((store / "series" / "c" / str(case) / "0" / "0").read_bytes())


def test_a_store_written_with_the_former_zstd_codec_reads_and_resumes(good_store, tmp_path):
    # Issue #15 changed the series codec from Blosc-zstd (level 3) to Blosc-LZ4. A store
    # of the former codec (rebuilt here from the good store: its series array's metadata
    # set to zstd and every chunk rewritten through zarr) must read the same values and
    # resume: the rerun case is written with the codec the store records, not the new one.
    import zarr

    from hipstudy.study.store import consolidate

    assert _series_codec(good_store, 0) == "LZ4"
    store = _copy(good_store, tmp_path)
    values = zarr.open_array(store / "series", mode="r")[:]
    meta_path = store / "series" / "zarr.json"
    meta = json.loads(meta_path.read_text())
    (blosc,) = [c for c in meta["codecs"] if c["name"] == "blosc"]
    blosc["configuration"].update(cname="zstd", clevel=3)
    meta_path.write_text(json.dumps(meta))
    zarr.open_array(store / "series", mode="r+")[:] = values
    consolidate(store)
    assert [_series_codec(store, case) for case in (0, 1)] == ["Zstd", "Zstd"]
    assert_same_results(open_study(store), open_study(good_store))

    (store / "series" / "c" / "1" / "0" / "0").unlink()
    again = run_cli([*RUN, "--repair", f"study.store={store}"], tmp_path)
    assert again.returncode == 0, again.stderr
    assert "1 ok, 0 failed, 1 skipped" in again.stdout
    assert _series_codec(store, 1) == "Zstd"
    assert run_cli(["check", str(store)], tmp_path).returncode == 0
    assert_same_results(open_study(store), open_study(good_store))
