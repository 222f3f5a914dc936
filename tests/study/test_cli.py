"""``hipstudy`` verbs on a finished store, and bad input: one line, exit 2, nothing written."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.io import wavfile

from hipstudy import open_study
from tests.study.conftest import TINY, run_cli


def test_query_prints_one_row_per_case(grid_store, tmp_path):
    done = run_cli(["query", str(grid_store), "--vars", "max_penetration,status",
                    "--format", "json"], tmp_path)
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout)
    assert len(rows) == 4
    assert {(r["cup_radius_mm"], r["friction"]) for r in rows} == {
        (25.0, "dry"), (25.0, "low"), (16.0, "dry"), (16.0, "low")}
    ds = open_study(grid_store)
    for row in rows:  # the JSON carries the stored float64 value to 15 digits
        stored = float(ds.max_penetration.sel(cup_radius_mm=row["cup_radius_mm"],
                                              friction=row["friction"]))
        assert row["max_penetration"] == pytest.approx(stored, rel=1e-14)
        assert row["status"] == "ok"


def test_query_where_filters_and_csv(grid_store, tmp_path):
    done = run_cli(["query", str(grid_store), "--where",
                    "friction == 'dry' and cup_radius_mm >= 16", "--vars", "n_impacts",
                    "--format", "csv"], tmp_path)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[0] == "cup_radius_mm,friction,n_impacts"
    assert len(lines) == 3 and all(",dry," in line for line in lines[1:])


def test_status_counts(grid_store, tmp_path):
    done = run_cli(["status", str(grid_store)], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "cup_radius_mm (2) x friction (2)" in done.stdout
    assert "ok 4, failed 0, missing 0" in done.stdout


def test_wav_of_one_case(grid_store, tmp_path):
    out = tmp_path / "squeak.wav"
    done = run_cli(["wav", str(grid_store), "--case", "cup_radius_mm=25,friction=dry",
                    "--out", str(out)], tmp_path)
    assert done.returncode == 0, done.stderr
    rate, pcm = wavfile.read(out)
    # write_squeak_wav loops to >= 3 s at 44.1 kHz, normalised to 0.9 of full scale.
    assert rate == 44100 and pcm.size >= 3 * 44100
    assert np.max(np.abs(pcm)) == pytest.approx(0.9 * 32767, rel=0.01)
    # The 5 ms case (251 samples at 50 kHz: 5.02 ms) is looped, and the line says so. Its
    # spectrum has no squeak peak (one 5 ms segment: the start-up impact's broadband
    # response), and the line says what the file plays then.
    line = (f"{out}: vertical head acceleration, band 300-10000 Hz, 0.00502 s of motion, "
            "looped to at least 3 s of audio")
    assert done.stdout.startswith(line + "; no squeak peak above analysis.squeak_floor_m_s2")
    # The low-friction case has one (764 Hz, 8.1e-3 m/s^2 RMS): the plain line.
    done = run_cli(["wav", str(grid_store), "--case", "cup_radius_mm=25,friction=low",
                    "--out", str(out)], tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout == line + "\n"


def test_wav_refuses_another_audio_formats_name(grid_store, tmp_path):
    # It wrote WAV bytes under a.mp3 without a word (found by a fresh-user audit).
    message = _bad(tmp_path, ["wav", str(grid_store), "--case", "cup_radius_mm=25,friction=dry",
                              "--out", "a.mp3"])
    assert message == ("hipstudy: error: --out a.mp3: hipstudy wav writes WAV audio (16-bit "
                       "PCM), not mp3; give a name ending in .wav and convert it, e.g. sox "
                       "a.wav a.mp3.\n")


def test_single_case_run_prints_the_summary(tmp_path):
    store = tmp_path / "one.zarr"
    done = run_cli(["run", "--no-progress", *TINY, f"study.store={store}"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "1 ok, 0 failed, 0 skipped" in done.stdout
    for label in ("max penetration", "peak normal force", "dominant frequency",
                  "stick / slip", "response", "steps", "wall time"):
        assert label in done.stdout
    ds = open_study(store)
    assert ds.status.item() == "ok"
    assert set(ds.sizes) == {"time", "peak", "cycle", "period", "exponent"}
    shown = float(done.stdout.split("max penetration")[1].split("µm")[0])
    assert shown == pytest.approx(float(ds.max_penetration) * 1e6, rel=1e-3)  # 4 digits


def _bad(tmp_path, args, studies=None):
    before = sorted(p.name for p in tmp_path.iterdir())
    done = run_cli(args, tmp_path, studies)
    assert done.returncode == 2, done.stdout + done.stderr
    assert done.stderr.startswith("hipstudy: error: ") and done.stderr.count("\n") == 1
    assert "Traceback" not in done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    return done.stderr


@pytest.mark.parametrize(("args", "match"), [
    (["run", "--study", "nope"], "--study nope: unknown study"),
    (["run", "-m", "implant.cup_radius_mm=25,,16"], "malformed override"),
    (["run", "-m", "implant.cup_radius_mm=25,16", "implant.nope=1,2"], "implant.nope"),
    (["run", "implant.cup_radius_mm=25,16"], "needs -m"),
    (["run", "implant.clearance_mm=30"], "implant.clearance_mm=30"),
    (["run", "--zip", "position=initial.x_mm", "-m", "initial.x_mm=0,0.01"], "zip position"),
    # A verb typed after run (was Hydra's "missing EQUAL at '<EOF>'").
    (["run", "status"], "hipstudy run status: status is a verb of its own, not an override "
                        "(key=value); did you mean hipstudy status ...?"),
])
def test_bad_run_input(tmp_path, studies_dir, args, match):
    assert match in _bad(tmp_path, [*args, "study.store=s.zarr"], studies_dir)


def test_not_a_store(tmp_path):
    (tmp_path / "plain").mkdir()
    (tmp_path / "plain" / "data.txt").write_text("not zarr")
    assert "not a hipstudy study store" in _bad(tmp_path, ["status", "plain"])
    assert "not a hipstudy study store" in _bad(
        tmp_path, ["run", "--fresh", *TINY, "study.store=plain"])


def test_conflicting_grid_is_refused(grid_store, tmp_path, studies_dir):
    before = {p: p.stat().st_mtime_ns for p in grid_store.rglob("*")}
    message = _bad(tmp_path, ["run", "-m", "implant.cup_radius_mm=25,20", "friction=dry,low",
                              *TINY, f"study.store={grid_store}"])
    assert "belongs to another grid" in message and "cup_radius_mm=[25.0, 16.0]" in message
    assert {p: p.stat().st_mtime_ns for p in grid_store.rglob("*")} == before


def test_a_misspelt_query_variable_gets_the_closest_name(grid_store, tmp_path):
    message = _bad(tmp_path, ["query", str(grid_store), "--vars", "max_penetraton"])
    assert message.startswith("hipstudy: error: --vars max_penetraton: not a per-case "
                              "variable or config column of this store (did you mean "
                              "max_penetration?); choose from ")


def test_the_summary_says_no_contact_instead_of_a_negative_penetration():
    # A case that never touched printed "max penetration -0.1 µm", "nan Hz" and "nan / nan"
    # (a 1e-9 s run; found by a fresh-user audit). Its largest penetration is its smallest
    # gap, said as such.
    from hipstudy.cli import _summary_value

    assert _summary_value("max_penetration", -1.0e-7) == "none: no contact (closest gap 0.1 µm)"
    assert _summary_value("max_penetration", 2.14e-6) == "2.14 µm"
    assert _summary_value("dominant_frequency", float("nan")) == (
        "none: no squeak peak found in analysis.band_hz")
    assert _summary_value("dominant_frequency", float("nan"), 1e-3) == (
        "none: no squeak peak in analysis.band_hz above analysis.squeak_floor_m_s2 "
        "(0.001 m/s² RMS)")


def test_wav_of_a_case_without_squeak_says_what_the_file_plays(tmp_path):
    # A frictionless case has no squeak peak above the floor; normalised to its own peak,
    # its file plays whatever is left as loud as a squeak, and the line says so. A one-case
    # store needs no --case.
    store = tmp_path / "none.zarr"
    done = run_cli(["run", "friction=none", *TINY, f"study.store={store}"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert ("dominant frequency  none: no squeak peak in analysis.band_hz above "
            "analysis.squeak_floor_m_s2 (0.001 m/s² RMS)") in done.stdout
    out = tmp_path / "none.wav"
    done = run_cli(["wav", str(store), "--out", str(out)], tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"{out}: vertical head acceleration, band 300-10000 Hz, "
                                  "0.00502 s of motion, looped to at least 3 s of audio; no "
                                  "squeak peak above analysis.squeak_floor_m_s2 (0.001 m/s² "
                                  "RMS): normalised to its own peak of ")
    assert done.stdout.endswith(" m/s², the file plays what is left (impacts, broadband "
                                "motion) as loud as a squeak\n")
    rate, pcm = wavfile.read(out)
    assert rate == 44100 and np.max(np.abs(pcm)) == pytest.approx(0.9 * 32767, rel=0.01)


def test_wav_of_a_failed_one_case_store_names_the_store(tmp_path):
    # Without --case the sentence named "--case None".
    store = tmp_path / "failed.zarr"
    done = run_cli(["run", "solver.min_step_s=1e-6", *TINY, f"study.store={store}"], tmp_path)
    assert done.returncode == 1, done.stderr
    message = _bad(tmp_path, ["wav", str(store), "--out", "a.wav"])
    assert message == (f"hipstudy: error: {store}: the case is failed, there is no squeak to "
                       "write.\n")


def test_wav_of_a_grid_store_needs_its_case(grid_store, tmp_path):
    message = _bad(tmp_path, ["wav", str(grid_store), "--out", "a.wav"])
    assert message == (f"hipstudy: error: --case is needed: {grid_store} holds 4 cases; give "
                       "cup_radius_mm=VALUE, friction=VALUE or a case id (hipstudy query "
                       f"{grid_store}).\n")


def test_wav_into_stdout_is_a_whole_wav_and_says_so_on_stderr(grid_store, tmp_path):
    # --out /dev/stdout > a.wav wrote the status line into the file after the audio
    # (an independent review found it; the RIFF header read back broken).
    import subprocess
    import sys

    from tests.study.conftest import hipstudy_env

    out = tmp_path / "piped.wav"
    with out.open("wb") as sink:
        done = subprocess.run([sys.executable, "-m", "hipstudy", "wav", str(grid_store),
                               "--case", "cup_radius_mm=25,friction=dry", "--out",
                               "/dev/stdout"], stdout=sink, stderr=subprocess.PIPE, text=True,
                              env=hipstudy_env(), timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stderr.startswith("/dev/stdout: vertical head acceleration")
    rate, pcm = wavfile.read(out)
    assert rate == 44100 and pcm.size >= 3 * 44100
