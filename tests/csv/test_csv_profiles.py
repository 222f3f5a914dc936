"""Issue #12 items 8 and 9 (CSV family): odd but valid gait CSVs are read, bad ones are
refused in one sentence naming the file."""

from __future__ import annotations

import pytest

from hipstudy.config import build_case, compose
from hipstudy.errors import ProfileError
from hipstudy.physics.gait import csv_profile

HEADER = "time [s],f_x [N],f_y [N],omega [rad/s]"
ROWS = "0,0,100,0\n0.5,0,200,1\n1,0,100,0\n"


@pytest.mark.parametrize("content", [
    b"\xef\xbb\xbf" + f"{HEADER}\n{ROWS}".encode(),                       # UTF-8 BOM (Excel)
    ('"time [s]","f_x [N]","f_y [N]","omega [rad/s]"\n' + ROWS).encode(),  # quoted header
    (HEADER.replace(",", ", ") + "\n" + ROWS.replace(",", ", ")).encode(),  # blanks
    f"{HEADER}\r\n{ROWS}".replace("\n", "\r\n").encode(),                  # CRLF
    f"{HEADER}\n{ROWS}".replace("0,0,100,0\n0.5", "-1,0,100,0\n-0.5").replace(
        "\n1,", "\n0,").encode(),                                       # starts at t < 0
])
def test_odd_but_valid_csvs_are_read(tmp_path, content):
    path = tmp_path / "p.csv"
    path.write_bytes(content)
    profile = csv_profile(path)
    assert profile.period_s == 1.0
    assert profile.values[1].tolist() == [100.0, 200.0, 100.0]


@pytest.mark.parametrize(("content", "expected"), [
    ("time [s],f_x [N],f_y [N],f_y [N],omega [rad/s]\n0,0,100,1,0\n1,0,100,1,0\n",
     "column 'f_y [N]' repeats column f_y; give each of time, f_x, f_y and omega once."),
    (HEADER + "\n# \xe9t\xe9\n" + ROWS,
     "not UTF-8 text (byte 0xe9 at offset 41); save the CSV as UTF-8."),
    ("\0\1\2binary" * 20, "a binary file, not a CSV text; give a CSV of time, f_x, f_y, omega "
                          "with units in the header."),
    # Issue #12 census: a short or long row was "a value is not a number (setting an array
    # element with a sequence. The requested array has an inhomogeneous shape ...)".
    (HEADER + "\n0,0,100,0\n0.5,0\n1,0,100,0\n",
     "data line 3 has 2 values; every row must have 4, one per header column."),
    (HEADER + "\n0,0,100,0\n0.5,0,200,1,9\n1,0,100,0\n",
     "data line 3 has 5 values; every row must have 4, one per header column."),
    # ...and absurd forces or speeds ran (1e300 N overflowed the store's cast).
    (HEADER + "\n0,0,1e300,0\n0.5,0,1e300,1\n1,0,1e300,0\n",
     "column f_y is 1e+300 N at line 2; it must be within ±100000 N."),
    (HEADER.replace("[N]", "[kN]") + "\n0,0,1,0\n0.5,200,1,1\n1,0,1,0\n",
     "column f_x is 200000 N at line 3; it must be within ±100000 N."),
    (HEADER + "\n0,0,300,0\n0.5,0,300,1e30\n1,0,300,0\n",
     "column omega is 1e+30 rad/s at line 3; it must be within ±1000 rad/s."),
    (HEADER + "\n0,0,100,0\n0.5e-12,0,200,1\n1e-12,0,100,0\n",
     "the profile spans 1e-12 s; a gait cycle must span at least 0.001 s (is the time column "
     "in the unit its header says?)."),
])
def test_bad_csvs_are_one_sentence(tmp_path, content, expected):
    path = tmp_path / "p.csv"
    path.write_bytes(content.encode("latin-1"))
    with pytest.raises(ProfileError) as info:
        build_case(compose(["gait=csv", f"gait.path={path}"]))
    assert str(info.value) == f"gait.path={path}: {expected}"
