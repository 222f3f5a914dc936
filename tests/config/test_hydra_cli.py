"""The command line as a Hydra user expects it: --cfg, --help listing groups and keys,
did-you-mean, refused +key, user config directories, --study FILE, shell completion."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from hipstudy.cli import build_parser, main
from hipstudy.completion import candidates, script

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _no_user_dirs(monkeypatch):
    # --config-dir writes HIPSTUDY_CONFIG_PATH (for workers); restore it after each test.
    monkeypatch.setenv("HIPSTUDY_CONFIG_PATH", "")
    monkeypatch.delenv("HIPSTUDY_DURATION_S", raising=False)


@pytest.fixture
def user_dir(tmp_path) -> Path:
    """A user config directory with a new implant, gait and study."""
    (tmp_path / "implant").mkdir()
    (tmp_path / "implant" / "delta_36mm.yaml").write_text(
        "cup_radius_mm: 18.0\nclearance_mm: 0.05\nhead_mass_kg: null\n")
    (tmp_path / "gait").mkdir()
    (tmp_path / "gait" / "my_lab.yaml").write_text(
        "name: constant\nperiod_s: 1.0\nload_n: 2000.0\nload_x_n: 0.0\n")
    (tmp_path / "studies").mkdir()
    (tmp_path / "studies" / "my_campaign.yaml").write_text(
        "description: mine\noverrides:\n  - implant=delta_36mm\n  - solver.duration_s=0.005\n"
        "grid:\n  gait: my_lab,iso14242_1\n")
    return tmp_path


def _run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def _documents(text: str) -> list[dict]:
    return [d for d in yaml.safe_load_all(text) if d]


def test_cfg_job_prints_the_resolved_config_and_runs_nothing(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = _run(capsys, "run", "--cfg", "job", "implant.cup_radius_mm=20", "friction=low")
    assert code == 0
    cfg = _documents(out)[0]
    assert cfg["implant"]["cup_radius_mm"] == 20.0 and cfg["friction"]["name"] == "low"
    assert out.startswith("# store: results/default__")
    # The printed config names the store the run writes, not the default it replaced.
    assert cfg["study"]["store"] == out.splitlines()[0].removeprefix("# store: ")
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize(("argv", "expected"), [
    # A single value for a key the study sweeps: that value only (was: silently ignored,
    # the store named for 20 mm held 25 and 16 mm).
    (["implant.cup_radius_mm=20"], {(20.0, "dry"), (20.0, "low")}),
    # A sweep of it: the command line's values instead of the study's (was: "swept twice").
    (["-m", "implant.cup_radius_mm=20,14"],
     {(20.0, "dry"), (20.0, "low"), (14.0, "dry"), (14.0, "low")}),
    (["friction=low"], {(25.0, "low"), (16.0, "low")}),
])
def test_the_command_line_wins_over_the_studys_sweep(capsys, tmp_path, monkeypatch, argv,
                                                     expected):
    monkeypatch.chdir(tmp_path)
    code, out, err = _run(capsys, "run", "--study", "demo", "--cfg", "all", *argv)
    assert code == 0, err
    cases = _documents(out)
    assert {(c["implant"]["cup_radius_mm"], c["friction"]["name"]) for c in cases} == expected
    assert len(cases) == len(expected)


def test_a_key_the_command_line_sets_leaves_the_studys_zip(capsys, tmp_path, monkeypatch):
    # The study zips x and y (three positions); fixing x on the command line leaves y's
    # three values, with x at the given value in each.
    (tmp_path / "positions.yaml").write_text(
        "description: zipped\noverrides: [solver.duration_s=0.01]\n"
        "grid:\n  initial.x_mm: 0,0.01,0.02\n  initial.y_mm: 0,0.01,-0.01\n"
        "zip:\n  position: [initial.x_mm, initial.y_mm]\n")
    monkeypatch.chdir(tmp_path)
    code, out, err = _run(capsys, "run", "--study", "positions.yaml", "--cfg", "all",
                          "initial.x_mm=0.005")
    assert code == 0, err
    assert [(c["initial"]["x_mm"], c["initial"]["y_mm"]) for c in _documents(out)] == [
        (0.005, 0.0), (0.005, 0.01), (0.005, -0.01)]
    # Swept again, a zipped key stays zipped: its new values pair with y's (a product of
    # 3 x 3 before the review), and must be as many.
    code, out, err = _run(capsys, "run", "--study", "positions.yaml", "--cfg", "all", "-m",
                          "initial.x_mm=0.001,0.002,0.003")
    assert code == 0, err
    assert [(c["initial"]["x_mm"], c["initial"]["y_mm"]) for c in _documents(out)] == [
        (0.001, 0.0), (0.002, 0.01), (0.003, -0.01)]
    code, _, err = _run(capsys, "run", "--study", "positions.yaml", "--cfg", "all", "-m",
                        "initial.x_mm=0.001,0.002")
    assert code == 2 and "zipped sweeps need equal lengths" in err


def test_cfg_all_prints_every_case_of_the_grid(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = _run(capsys, "run", "-m", "--cfg", "all", "implant.cup_radius_mm=25,20",
                        "friction=dry,low")
    assert code == 0
    cases = _documents(out)
    assert len(cases) == 4
    assert {(c["implant"]["cup_radius_mm"], c["friction"]["name"]) for c in cases} == {
        (25.0, "dry"), (25.0, "low"), (20.0, "dry"), (20.0, "low")}
    code, out, _ = _run(capsys, "run", "-m", "--cfg", "job", "friction=dry,low")
    assert len(_documents(out)) == 1 and "--cfg all prints every case" in out


def test_run_help_lists_groups_options_keys_with_units(capsys):
    with pytest.raises(SystemExit) as done:
        main(["run", "--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert "--cfg {job,all}" in out and "--config-dir DIR" in out
    lines = out.splitlines()
    friction = next(line for line in lines if line.strip().startswith("friction "))
    assert friction.split()[1:] == ["coulomb,", "dry*,", "low,", "none"]
    radius = next(line for line in lines if line.split()[:1] == ["implant.cup_radius_mm"])
    assert radius.split() == ["implant.cup_radius_mm", "25.0", "[mm]"]
    assert any(line.split()[:1] == ["solver.duration_s"] and "[s]" in line for line in lines)
    assert "implant_size" in out


@pytest.mark.parametrize(("override", "suggestion"), [
    ("implant.cup_radus_mm=20", "did you mean implant.cup_radius_mm"),
    ("frictoin.dynamic=0.1", "did you mean friction.dynamic"),
    ("solver.duraton_s=0.1", "did you mean solver.duration_s"),
])
def test_unknown_key_suggests_the_closest(capsys, override, suggestion):
    code, _, err = _run(capsys, "run", "--cfg", "job", override)
    assert code == 2
    assert err.startswith(f"hipstudy: error: {override}: unknown config key; {suggestion}?")


def test_unknown_option_suggests_the_closest(capsys):
    code, _, err = _run(capsys, "run", "--cfg", "job", "friction=dri")
    assert code == 2 and "Did you mean friction=dry?" in err


@pytest.mark.parametrize(("override", "message"), [
    ("+foo=1", "+foo=1: hipstudy reads no key foo"),
    ("++foo=1", "++foo=1: hipstudy reads no key foo"),
    ("+implant.cup_radius_mm=20", "implant.cup_radius_mm is already in the config; write "
                                  "implant.cup_radius_mm=20."),
])
def test_plus_key_is_refused(capsys, override, message):
    code, _, err = _run(capsys, "run", "--cfg", "job", override)
    assert code == 2 and message in err


def test_force_add_of_an_existing_key_is_a_change(capsys):
    code, out, _ = _run(capsys, "run", "--cfg", "job", "++implant.cup_radius_mm=20")
    assert code == 0 and _documents(out)[0]["implant"]["cup_radius_mm"] == 20.0


@pytest.mark.parametrize("how", ["--config-dir", "HIPSTUDY_CONFIG_PATH"])
def test_user_config_dir_adds_options_and_studies(capsys, monkeypatch, user_dir, how):
    args = ["--config-dir", str(user_dir)] if how == "--config-dir" else []
    if how == "HIPSTUDY_CONFIG_PATH":
        monkeypatch.setenv("HIPSTUDY_CONFIG_PATH", str(user_dir))
    code, out, err = _run(capsys, "run", *args, "--study", "my_campaign", "--cfg", "all")
    assert code == 0, err
    cases = _documents(out)
    assert [c["gait"]["name"] for c in cases] == ["constant", "iso14242_1"]
    assert cases[0]["gait"]["load_n"] == 2000.0
    assert {c["implant"]["cup_radius_mm"] for c in cases} == {18.0}
    assert out.startswith("# store: results/my_campaign.zarr")
    code, out, _ = _run(capsys, "run", *args, "gait=my_lab", "implant=delta_36mm", "--cfg", "job")
    assert code == 0 and _documents(out)[0]["gait"]["load_n"] == 2000.0


def test_user_option_may_not_shadow_a_builtin(capsys, user_dir):
    (user_dir / "implant" / "default.yaml").write_text("cup_radius_mm: 1.0\n")
    code, _, err = _run(capsys, "run", "--config-dir", str(user_dir), "--cfg", "job")
    assert code == 2 and "implant=default is a built-in option; give yours another name" in err


def test_study_path_is_accepted(capsys, user_dir):
    path = user_dir / "studies" / "my_campaign.yaml"
    path.write_text(path.read_text().replace("implant=delta_36mm", "implant.cup_radius_mm=20")
                    .replace("my_lab,", "constant,"))
    code, out, err = _run(capsys, "run", "--study", str(path), "--cfg", "all")
    assert code == 0, err
    assert [c["gait"]["name"] for c in _documents(out)] == ["constant", "iso14242_1"]
    code, out, err = _run(capsys, "run", "--study", str(REPO / "studies" / "demo.yaml"),
                          "--cfg", "job")
    assert code == 0 and out.startswith("# store: results/demo.zarr")
    code, _, err = _run(capsys, "run", "--study", "nowhere/mine.yaml", "--cfg", "job")
    assert code == 2 and "--study nowhere/mine.yaml: no such study file." in err


@pytest.mark.parametrize(("line", "expected"), [
    ("hipstudy r", ["report", "run"]),
    ("hipstudy run --c", ["--cfg", "--config-dir"]),
    ("hipstudy run --cfg ", ["all", "job"]),
    ("hipstudy run friction=d", ["dry"]),                 # bash completes after the '='
    ("hipstudy run -m friction=dry,l", ["dry,low"]),
    ("hipstudy run implant.c", ["implant.clearance_mm=", "implant.cup_radius_mm="]),
    ("hipstudy run --study implant_", ["implant_size"]),
    ("hipstudy completion ", ["bash", "zsh"]),
])
def test_completion_candidates(line, expected):
    assert candidates(line, build_parser()) == expected


def test_completion_offers_groups_and_keys_of_user_dirs(user_dir):
    line = f"hipstudy run --config-dir {user_dir} gait=m"
    assert candidates(line, build_parser()) == ["my_lab"]


def test_completion_script_and_python_m(tmp_path):
    assert "complete -o default -F _hipstudy_complete hipstudy" in script("bash")
    assert script("zsh").startswith("# hipstudy completion (zsh)") and "bashcompinit" in \
        script("zsh")
    done = subprocess.run([sys.executable, "-m", "hipstudy", "completion", "bash"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60,
                          env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(REPO)})
    assert done.returncode == 0 and done.stdout == script("bash")
    bash = subprocess.run(["bash", "-n"], input=done.stdout, capture_output=True, text=True)
    assert bash.returncode == 0, bash.stderr


def test_a_bad_value_from_a_study_file_names_the_file(capsys, tmp_path, monkeypatch):
    # "friction=lw: unknown option" did not say which file to fix; a user config dir's
    # study was named "studies/bad.yaml", like a built-in one (found by a fresh-user audit).
    monkeypatch.chdir(tmp_path)
    (tmp_path / "studies").mkdir()
    bad = tmp_path / "studies" / "bad.yaml"
    bad.write_text("description: x\noverrides: [solver.duration_s=0.01]\n"
                   "grid:\n  friction: dry,lw\n")
    code, _, err = _run(capsys, "run", "--config-dir", str(tmp_path), "--study", "bad",
                        "--cfg", "job")
    assert code == 2
    assert err.startswith(f"hipstudy: error: {bad}: friction=lw: unknown option; ")
    # The same key given on the command line is the command line's fault, not the file's.
    code, _, err = _run(capsys, "run", "--config-dir", str(tmp_path), "--study", "bad",
                        "--cfg", "job", "friction=lx")
    assert err.startswith("hipstudy: error: friction=lx: unknown option; ")


@pytest.mark.parametrize("given", ["./x.zarr", "x.zarr/", "x.zarr"])
def test_cfg_leaves_a_given_store_alone_however_it_is_spelt(capsys, tmp_path, monkeypatch,
                                                            given):
    # ./x.zarr and x.zarr/ name the store x.zarr; the config keeps the spelling given.
    monkeypatch.chdir(tmp_path)
    code, out, _ = _run(capsys, "run", "--cfg", "job", f"study.store={given}", "friction=low")
    assert code == 0
    assert out.startswith("# store: x.zarr\n")
    assert _documents(out)[0]["study"]["store"] == given
