"""Issue #12 item 2: the store lock never follows a symlink and belongs to the resolved
store, so a symlinked store name cannot take a second lock on the same store."""

from __future__ import annotations

import os

import pytest

from hipstudy.errors import StoreError
from hipstudy.study.lock import StoreLock, lock_path
from tests.study.conftest import TINY, run_cli


def test_a_symlinked_lock_file_is_refused_and_its_target_untouched(tmp_path):
    victim = tmp_path / "precious.txt"
    victim.write_text("do not truncate me\n")
    store = tmp_path / "results" / "x.zarr"
    store.parent.mkdir()
    os.symlink(victim, lock_path(store))
    done = run_cli(["run", "--no-progress", *TINY, f"study.store={store}"], tmp_path)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"hipstudy: error: {lock_path(store)}: cannot open the "
                                  "store's lock file")
    assert "not a symlink" in done.stderr
    assert victim.read_text() == "do not truncate me\n"
    assert not store.exists()


def test_a_dangling_symlink_lock_creates_nothing(tmp_path):
    store = tmp_path / "x.zarr"
    os.symlink(tmp_path / "elsewhere", lock_path(store))
    with pytest.raises(StoreError, match="cannot open the store's lock file"):
        StoreLock(store).__enter__()
    assert not (tmp_path / "elsewhere").exists()


def test_a_lock_file_that_is_a_directory_is_refused(tmp_path):
    store = tmp_path / "x.zarr"
    lock_path(store).mkdir()
    with pytest.raises(StoreError, match="lock file"):
        StoreLock(store).__enter__()


def test_a_symlink_to_a_locked_store_shares_its_lock(tmp_path):
    real = tmp_path / "x.zarr"
    real.mkdir()
    link = tmp_path / "y.zarr"
    os.symlink(real, link)
    assert lock_path(link) == lock_path(real)
    with StoreLock(real), pytest.raises(StoreError, match="in use by another hipstudy run"):
        StoreLock(link).__enter__()
    # Spelt another way (a ./ and a .. in the path): the same lock too.
    other = tmp_path / "sub" / ".." / "x.zarr"
    (tmp_path / "sub").mkdir()
    with StoreLock(link), pytest.raises(StoreError, match="in use"):
        StoreLock(other).__enter__()
