"""A filter (``query --where``, ``report --cases``) is data: it never runs code (issue #12)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from hipstudy.errors import StoreError
from hipstudy.study.query import matching

FRAME = pd.DataFrame({"friction": ["dry", "low", "dry"], "cup_radius_mm": [25.0, 25.0, 16.0],
                      "max_penetration": [2.1e-6, 2.0e-6, 1.9e-6]})


@pytest.mark.parametrize(("where", "rows"), [
    ("friction == 'dry'", [0, 2]),
    ("friction == 'dry' and cup_radius_mm >= 16", [0, 2]),
    ("friction in ['low'] or max_penetration * 1e6 < 1.95", [1, 2]),
    ("not (cup_radius_mm == 25)", [2]),
    ("(friction == 'dry') & ~(cup_radius_mm < 20)", [0]),
])
def test_data_filters_select_rows(where: str, rows: list[int]) -> None:
    assert list(matching(FRAME, where, "--where")) == rows


@pytest.mark.parametrize(("where", "said"), [
    ("@pd.io.common.os.system('touch pwned') == 0", "syntax error"),
    ("@scalars.to_csv('written.csv') == 0", "syntax error"),
    ("friction.__class__ == 1", "Attribute is not allowed"),
    ("__import__('os').system('touch pwned') == 0", "Call is not allowed"),
    ("friction[0] == 'd'", "Subscript is not allowed"),
    ("(lambda: 1)() == 1", "not allowed"),
    ("nope > 1", "no column 'nope'"),
    ("friction ==", "syntax error"),
])
def test_code_in_a_filter_is_refused_before_anything_runs(where: str, said: str,
                                                          tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch
                                                          ) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(StoreError, match="not a valid selection") as info:
        matching(FRAME, where, "--where")
    assert said in str(info.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("where", ["1" + " + 1" * 5000,
                                   "cup_radius_mm == 1 or " * 100 + "cup_radius_mm == 2"])
def test_a_huge_filter_is_refused_as_a_filter(where: str) -> None:
    # Issue #12 census: 5001 terms hit a RecursionError in Python's parser, which the CLI
    # reported as "cannot read the store (RecursionError ...)".
    with pytest.raises(StoreError) as info:
        matching(FRAME, where, "--where")
    assert str(info.value) == (f"--where {where[:40]!r}...: is {len(where)} characters long; "
                               "a filter has at most 2000 (select with fewer terms, e.g. "
                               "cup_radius_mm in [16, 20, 25]).")


@pytest.mark.parametrize(("where", "said"), [
    # A misspelt column gets the closest names (difflib, cutoff 0.75); an unquoted text
    # value, the reminder to quote it (found by a fresh-user audit).
    ("fricton == 'dry'", "no column 'fricton' (did you mean friction?); columns are "),
    ("friction == dry", "no column 'dry' (a text value is quoted: == 'dry'); columns are "),
    # Only a name tested for equality with a column reads as a text value.
    ("cup_radius_mm > radius", "no column 'radius'; columns are "),
    # Python reports offset 0 for an expression cut short; it said "at column 0".
    ("cup_radius_mm >", "(syntax error at its end)"),
    ("(friction == 'dry'", "(syntax error at column 1: '(' was never closed)"),
    # A number compared with text showed pandas' "Invalid comparison between
    # dtype=float64 and str"; the columns named say what they hold.
    ("cup_radius_mm > '20'", "it compares values of different kinds (cup_radius_mm holds "
     "numbers, e.g. 25.0); a number is written bare"),
    ("friction > 1 and cup_radius_mm > 0", "(friction holds text, e.g. 'dry'; cup_radius_mm "
     "holds numbers, e.g. 25.0)"),
    # Other TypeErrors keep their own words (a list was needed, not a kind).
    ("cup_radius_mm in 20", "is not a valid selection (TypeError: "),
])
def test_a_filter_mistake_gets_a_hint(where: str, said: str) -> None:
    with pytest.raises(StoreError) as info:
        matching(FRAME, where, "--where")
    assert said in str(info.value)
