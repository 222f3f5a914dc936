"""Issue #12 items 10 and 11: huge grids are refused up front, outputs never land in a
store or on the wrong kind of path, a killed run's record reads as interrupted, and
``report --cases`` uses the data-only filter."""

from __future__ import annotations

import shutil
import time

import zarr

from hipstudy.cli import main
from hipstudy.study.lock import StoreLock
from tests.study.conftest import run_cli


def _one_sentence(done, start):
    assert done.returncode == 2, done.stdout + done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"hipstudy: error: {start}"), done.stderr


def test_a_million_case_grid_is_refused_at_once(tmp_path):
    start = time.monotonic()
    done = run_cli(["run", "-m", "implant.cup_radius_mm=range(16,26,0.00001)",
                    f"study.store={tmp_path / 'h.zarr'}"], tmp_path)
    assert time.monotonic() - start < 60  # was ~50 min of silent planning
    _one_sentence(done, "the grid cup_radius_mm (1000000) has 1000000 cases, more than "
                        "study.max_cases=10000 (planning alone takes ≈ 8.33 min); set "
                        "study.max_cases=1000000 or pass --yes to run it")
    assert not any(tmp_path.iterdir())


def test_study_max_cases_lowers_the_limit_and_is_checked(tmp_path):
    done = run_cli(["run", "-m", "implant.cup_radius_mm=25,20,16", "study.max_cases=2",
                    f"study.store={tmp_path / 'h.zarr'}"], tmp_path)
    _one_sentence(done, "the grid cup_radius_mm (3) has 3 cases, more than study.max_cases=2")
    bad = run_cli(["run", "study.max_cases=abc", f"study.store={tmp_path / 'h.zarr'}"],
                  tmp_path)
    _one_sentence(bad, "study.max_cases=abc: must be an integer >= 1.")
    assert not any(tmp_path.iterdir())


def test_report_out_must_be_a_directory_outside_the_stores(grid_store, tmp_path):
    a_file = tmp_path / "file.txt"
    a_file.write_text("keep")
    done = run_cli(["report", str(grid_store), "--out", str(a_file)], tmp_path)
    _one_sentence(done, f"--out {a_file}: is a file; give a directory for the report")
    assert a_file.read_text() == "keep"
    before = sorted(p.name for p in grid_store.iterdir())
    for inside in (grid_store, grid_store / "report"):
        done = run_cli(["report", str(grid_store), "--out", str(inside)], tmp_path)
        _one_sentence(done, f"--out {inside}: is inside the store {grid_store}")
    assert sorted(p.name for p in grid_store.iterdir()) == before


def test_wav_out_must_be_a_file(grid_store, tmp_path):
    done = run_cli(["wav", str(grid_store), "--case", "cup_radius_mm=25,friction=dry",
                    "--out", str(tmp_path)], tmp_path)
    _one_sentence(done, f"--out {tmp_path}: is a directory; give a file name")


def test_a_killed_runs_record_reads_as_interrupted(grid_store, tmp_path):
    store = tmp_path / "g.zarr"
    shutil.copytree(grid_store, store)
    group = zarr.open_group(str(store), mode="r+", zarr_format=3)
    runs = list(group.attrs["runs"])
    runs.append({"run_id": "killed000000", "state": "running", "started_at": "then"})
    group.attrs["runs"] = runs
    done = run_cli(["status", str(store)], tmp_path)
    assert "run killed000000 interrupted (it ended without closing its record, e.g. kill -9)" \
        in done.stdout
    with StoreLock(store):  # while a run holds the lock, running is running
        done = run_cli(["status", str(store)], tmp_path)
    assert "run killed000000 running:" in done.stdout


def test_report_cases_is_data_only(grid_store, tmp_path):
    out = tmp_path / "rep"
    done = run_cli(["report", str(grid_store), "--out", str(out), "--cases",
                    "@pd.io.common.os.system('touch pwned') == 0"], tmp_path)
    assert done.returncode == 2 and "--cases" in done.stderr
    assert not (tmp_path / "pwned").exists()


def _main_error(capsys, argv):
    """One in-process CLI call that must fail with one line: that line."""
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("hipstudy: error: "), err
    return err.removeprefix("hipstudy: error: ").rstrip("\n")


def test_wav_out_never_lands_in_a_store_or_under_a_file(grid_store, tmp_path, capsys):
    # Issue #12 census: `wav --out STORE/a.wav` wrote into the store, and `--out FILE/x`
    # was blamed on the store ("cannot read the store (FileExistsError ...)").
    before = sorted(str(p) for p in grid_store.rglob("*"))
    case = ["--case", "cup_radius_mm=25,friction=dry"]
    inside = grid_store / "a.wav"
    assert _main_error(capsys, ["wav", str(grid_store), *case, "--out", str(inside)]) == (
        f"--out {inside}: is inside the store {grid_store}; give a path outside it (a store "
        "holds only its results).")
    assert sorted(str(p) for p in grid_store.rglob("*")) == before
    a_file = tmp_path / "file.txt"
    a_file.write_text("keep")
    assert _main_error(capsys, ["wav", str(grid_store), *case, "--out", str(a_file / "x.wav")]
                       ) == (f"--out {a_file / 'x.wav'}: {a_file} is a file, not a directory; "
                             "give a file name in a directory.")
    assert a_file.read_text() == "keep"


def test_a_dim_given_twice_in_case_is_refused(grid_store, tmp_path, capsys):
    # Issue #12 census: the last value won silently.
    out = tmp_path / "a.wav"
    selector = "cup_radius_mm=25,cup_radius_mm=16,friction=dry"
    assert _main_error(capsys, ["wav", str(grid_store), "--case", selector, "--out", str(out)]
                       ) == (f"--case {selector}: cup_radius_mm is given twice; give each of "
                             "cup_radius_mm, friction once.")
    assert not out.exists()
