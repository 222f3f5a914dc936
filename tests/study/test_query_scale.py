"""The fast config reader (issue #15): the lines where cases' YAML texts differ, and config
columns, must be exactly what splitting every text and parsing it whole give."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from hipstudy.study.query import (
    _config_columns,
    _parse,
    _rows_to_columns,
    matching,
    varying_lines,
)

BASE = ["study:", "  name: bench", "implant:", "  cup_radius_mm: 14.0",
        "  clearance_mm: 0.05", "friction:", "  name: dry", "  dynamic: 0.1",
        "analysis:", "  band_hz:", "  - 500", "  - 10000", "  flag: true"]


def _texts(changes: list[dict[int, str]]) -> list[str]:
    out = []
    for change in changes:
        lines = list(BASE)
        for number, line in change.items():
            lines[number] = line
        out.append("\n".join(lines))
    return out


def _by_split(texts: list[str]) -> tuple[list[str], dict[int, list[str]]] | None:
    """The reference: every text split into lines, compared line by line."""
    split = [t.split("\n") for t in texts]
    if len({len(s) for s in split}) != 1:
        return None
    differ = sorted({n for s in split for n, line in enumerate(s) if line != split[0][n]})
    return split[0], {n: [s[n] for s in split] for n in differ}


@pytest.mark.parametrize("changes", [
    [{}],                                                    # one text
    [{}, {}],                                                # identical texts
    [{3: "  cup_radius_mm: 16.0"}, {3: "  cup_radius_mm: 18.0", 7: "  dynamic: 0.2"}],
    [{0: "study: x"}, {12: "  flag: false"}, {0: "study: y", 12: "  flag: false"}],  # ends
    [{3: "  cup_radius_mm: 14.0"}, {3: "  cup_radius_mm: 1"}, {4: "  clearance_mm: 0.1"}],
    [{10: "  - 400"}, {}],                                   # a list item differs
])
def test_varying_lines_are_those_of_splitting_every_text(changes):
    texts = _texts(changes)
    assert varying_lines(texts) == _by_split(texts)


def test_a_text_with_another_number_of_lines_has_no_common_layout():
    texts = _texts([{}, {}]) + ["\n".join([*BASE, "extra: 1"])]
    assert varying_lines(texts) is None and _by_split(texts) is None


def test_every_permutation_of_three_changed_lines_is_found():
    # Lines 3, 4 and 7 changed in every order across texts: the matching restarts each
    # time it meets a new varying line and must still find each one's value in each text.
    lines = {3: "  cup_radius_mm: 20.0", 4: "  clearance_mm: 0.02", 7: "  dynamic: 0.3"}
    for order in itertools.permutations(lines):
        changes = [{}] + [{n: lines[n] for n in order[:k]} for k in range(1, 4)]
        texts = _texts(changes)
        assert varying_lines(texts) == _by_split(texts)


@pytest.mark.parametrize("changes", [
    [{3: "  cup_radius_mm: 16.0"}, {3: "  cup_radius_mm: 18"}, {7: "  dynamic: 0.2"}],
    [{12: "  flag: false"}, {}],
    [{10: "  - 400"}, {}],       # not a key: scalar line: parsed whole, same columns
])
def test_config_columns_are_those_of_parsing_every_text(changes):
    texts = np.asarray([*_texts(changes), ""], dtype=object)   # and a case without config
    fast = pd.DataFrame(_config_columns(texts))
    whole = pd.DataFrame(_rows_to_columns([_parse(t) for t in texts]))
    pd.testing.assert_frame_equal(fast, whole)
    assert list(fast.dtypes) == list(whole.dtypes)


def test_matching_skips_list_columns_and_keeps_string_ones():
    frame = pd.DataFrame({"a": [1.0, 2.0, 3.0], "peaks": [[1.0], [], [2.0, 3.0]],
                          "name": ["x", "y", "x"], "mixed": ["x", None, 1.5]})
    assert matching(frame, "name == 'x' and a > 1", "--where").tolist() == [2]
    assert matching(frame, "mixed == 1.5", "--where").tolist() == [2]
    with pytest.raises(Exception, match="no column 'peaks'"):
        matching(frame, "peaks == 1", "--where")
