"""Bad input (SPEC §9): one clear ConfigError sentence naming the key, the value and what
would be valid; the CLI turns it into one line on stderr, a non-zero exit, no store."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import hipstudy
from hipstudy.config import build_case, compose
from hipstudy.errors import ConfigError, ProfileError

REPO = Path(__file__).resolve().parents[2]


def config_error(overrides):
    """The message of the ConfigError that composing and building ``overrides`` raises."""
    with pytest.raises(ConfigError) as info:
        build_case(compose(overrides))
    message = str(info.value)
    assert "\n" not in message and message.endswith(".")  # one sentence
    return message


@pytest.mark.parametrize(("overrides", "expected"), [
    (["implant.clearance_mm=-1"],
     "implant.clearance_mm=-1: must be > 0 and < implant.cup_radius_mm (25)."),
    (["implant.clearance_mm=0"],
     "implant.clearance_mm=0: must be > 0 and < implant.cup_radius_mm (25)."),
    (["implant.clearance_mm=25"],
     "implant.clearance_mm=25: must be > 0 and < implant.cup_radius_mm (25)."),
    (["implant.cup_radius_mm=14", "implant.clearance_mm=20"],
     "implant.clearance_mm=20: must be > 0 and < implant.cup_radius_mm (14)."),
    (["friction.static=-0.1"], "friction.static=-0.1: must be in [0, 10]."),
    (["friction.dynamic=-0.1"], "friction.dynamic=-0.1: must be in [0, 10]."),
    (["friction.static=0.05"], "friction.static=0.05 with friction.dynamic=0.1: the static "
     "coefficient must be >= the dynamic one (the Stribeck curve falls from static to "
     "dynamic); raise friction.static or lower friction.dynamic."),
    (["friction.dynamic=1.5"], "friction.static=0.15 with friction.dynamic=1.5: the static "
     "coefficient must be >= the dynamic one (the Stribeck curve falls from static to "
     "dynamic); raise friction.static or lower friction.dynamic."),
    (["contact.restitution=1.5"], "contact.restitution=1.5: must be in (0, 1]."),
    (["implant.cup_radius_mm=abc"], "implant.cup_radius_mm=abc: must be a number in (0, 1000]."),
])
def test_out_of_range_values_name_key_value_and_range(overrides, expected):
    assert config_error(overrides) == expected


@pytest.mark.parametrize(("overrides", "value", "limit", "radius"), [
    (["initial.y_mm=0.06"], "(0, 0.06) mm", "radius <= 0.05 (implant.clearance_mm)", "0.06"),
    (["initial.x_mm=0.04", "initial.y_mm=0.04"], "(0.04, 0.04) mm",
     "radius <= 0.05 (implant.clearance_mm)", "0.0565685"),
    # The same absolute position is fine in a larger clearance...
    (["implant.clearance_mm=0.02"], "(0, 0.0499) mm", "radius <= 0.02 (implant.clearance_mm)",
     "0.0499"),
    # ...and relative positions are fractions of c.
    (["initial=top_relative", "initial.y_mm=1.2"], "(0, 1.2) c", "radius <= 1", "1.2"),
    (["initial=top_relative", "initial.x_mm=0.8", "initial.y_mm=0.8"], "(0.8, 0.8) c",
     "radius <= 1", "1.13137"),
])
def test_initial_position_outside_the_clearance(overrides, value, limit, radius):
    message = config_error(overrides)
    assert message.startswith(f"initial.x_mm, initial.y_mm={value}:")
    assert limit in message and message.endswith(f"it is at {radius}.")


def test_relative_initial_position_follows_a_clearance_sweep():
    # top_relative (0, 0.998 c) stays inside whatever the clearance: no error, and in SI.
    for clearance_mm in (0.1, 0.05, 0.02):
        case = build_case(compose(["initial=top_relative",
                                   f"implant.clearance_mm={clearance_mm}"]))
        assert case.initial_state[1] == pytest.approx(0.998 * clearance_mm * 1e-3, rel=1e-12)


@pytest.mark.parametrize(("overrides", "expected"), [
    (["friction=wet"], "friction=wet: unknown option; valid options are coulomb, dry, low, none."),
    (["gait=walk"], "gait=walk: unknown option; valid options are constant, csv, iso14242_1."),
    (["initial=bottom"], "initial=bottom: unknown option; valid options are centre_low, side, "
                         "top, top_offset, top_relative."),
])
def test_unknown_group_option_lists_the_valid_ones(overrides, expected):
    assert config_error(overrides) == expected


@pytest.mark.parametrize("override", ["implant.cup_radius=25", "nonsense=3"])
def test_unknown_key_is_named_with_its_value(override):
    message = config_error([override])
    assert message.startswith(f"{override}: unknown config key;")


def test_csv_gait_without_a_path():
    assert config_error(["gait=csv"]) == (
        "gait.path=???: gait=csv needs gait.path=FILE.csv (a CSV profile).")


GOOD_HEADER = "time [s],f_x [N],f_y [N],omega [rad/s]"
CSV_CASES = {
    "missing column": (
        "time [s],f_y [N],omega [rad/s]\n0,300,0\n0.5,3000,1\n1,300,0\n",
        "missing column(s) f_x; the header must name 'time [s]', 'f_x [N]', 'f_y [N]' and "
        "'omega [rad/s]'."),
    "NaN": (
        f"{GOOD_HEADER}\n0,0,300,0\n0.5,0,nan,1\n1,0,300,0\n",
        "column f_y has NaN/inf at line 3."),
    "non-monotonic time": (
        f"{GOOD_HEADER}\n0,0,300,0\n0.5,0,3000,1\n0.4,0,2000,1\n1,0,300,0\n",
        "time must increase strictly; it does not at data line 4."),
    "missing unit": (
        "time,f_x [N],f_y [N],omega [rad/s]\n0,0,300,0\n0.5,0,3000,1\n1,0,300,0\n",
        "column 'time' needs a unit in brackets, one of [s, ms]."),
    "unknown unit": (
        "time [s],f_x [lbf],f_y [N],omega [rad/s]\n0,0,300,0\n0.5,0,3000,1\n1,0,300,0\n",
        "column 'f_x [lbf]' needs a unit in brackets, one of ["),
    "not a number": (
        f"{GOOD_HEADER}\n0,0,300,0\n0.5,0,heavy,1\n1,0,300,0\n",
        "a value is not a number (could not convert string to float: 'heavy') at data "
        "line 3."),
    "open cycle": (
        f"{GOOD_HEADER}\n0,0,300,0\n0.5,0,3000,1\n1,0,400,0\n",
        "with gait.periodic=true the last row must repeat the first (one closed cycle); set "
        "gait.periodic=false to hold the end values instead."),
}


@pytest.mark.parametrize("name", list(CSV_CASES))
def test_malformed_csv_profile(tmp_path, name):
    text, reason = CSV_CASES[name]
    path = tmp_path / "profile.csv"
    path.write_text(text)
    # The user's path to the error: simulate() builds the case before integrating anything.
    with pytest.raises(ProfileError) as info:
        hipstudy.simulate(["gait=csv", f"gait.path={path}"], analyse=False)
    assert str(info.value).startswith(f"gait.path={path}: {reason}")


def test_missing_csv_file(tmp_path):
    path = tmp_path / "absent.csv"
    assert config_error(["gait=csv", f"gait.path={path}"]) == (
        f"gait.path={path}: no such file; give the path of a CSV profile.")


def test_valid_csv_profile_is_accepted(tmp_path):
    path = tmp_path / "profile.csv"
    path.write_text(f"{GOOD_HEADER}\n0,0,300,0\n0.5,0,3000,1\n1,0,300,0\n")
    case = build_case(compose(["gait=csv", f"gait.path={path}"]))
    # The table spans 1 s, so its period is 1 s; the default run is solver.cycles = 5 of it.
    assert case.gait.name == "csv" and case.gait.period_s == pytest.approx(1.0)
    assert case.duration_s == pytest.approx(5.0)


@pytest.mark.parametrize("override", ["implant.clearance_mm=-1", "friction=wet",
                                      "initial.y_mm=0.06"])
def test_cli_bad_input_exits_non_zero_with_one_line_and_writes_nothing(tmp_path, override):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO),
                                                       os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, "-m", "hipstudy.cli", "run", override],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode != 0
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    key, value = override.split("=")
    assert key in lines[0] and value in lines[0]
    assert list(tmp_path.iterdir()) == []  # no results/, no store


def _readme_error_examples() -> list[tuple[str, str]]:
    """(command, printed line) of each ``$ hipstudy ...`` example of the README whose next
    line is what it prints on stderr (``hipstudy: error: ...``)."""
    lines = (REPO / "README.md").read_text(encoding="utf-8").splitlines()
    return [(line[2:], after) for line, after in zip(lines, lines[1:], strict=False)
            if line.startswith("$ hipstudy ") and after.startswith("hipstudy: error: ")]


def test_readme_error_examples_print_as_shown(tmp_path, monkeypatch, capsys):
    # Issue #12 item 11: the README's error example omitted the "error:" the tool prints.
    from hipstudy.cli import main

    examples = _readme_error_examples()
    assert len(examples) >= 2  # the clearance example and the spatial-key one
    monkeypatch.chdir(tmp_path)
    for command, printed in examples:
        assert main(command.split()[1:]) == 2
        assert capsys.readouterr().err == printed + "\n", command
    assert not any(tmp_path.iterdir())
