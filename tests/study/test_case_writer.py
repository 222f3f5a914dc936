"""The driver's single writer of the per-case arrays (:class:`CaseWriter`): what it
remembers of the cases it flushed, and that this does not grow with the cases written."""

from __future__ import annotations

import numpy as np

from hipstudy.study.store import (
    CaseWriter,
    StoreLayout,
    VariableSpec,
    case_record,
    create_store,
    read_status,
)
from hipstudy.variables import BOOKKEEPING

SHAPE = (3, 4)


def _layout() -> StoreLayout:
    schema = {"max_penetration": VariableSpec((), "float", {"units": "m"}),
              **{name: VariableSpec((), "str", {}) for name in BOOKKEEPING}}
    return StoreLayout({"a": [1.0, 2.0, 3.0], "b": [10.0, 20.0, 30.0, 40.0]}, {}, {}, 1.0,
                       schema)


def _record(layout: StoreLayout, index: tuple[int, int], status: str, run_id: str) -> dict:
    return case_record(layout, index, {
        "max_penetration": np.asarray(1e-6 * (1 + index[0] * 10 + index[1])),
        "status": np.asarray(status, dtype=object), "run_id": np.asarray(run_id, dtype=object)})


def _new_store(tmp_path) -> tuple[StoreLayout, object, CaseWriter]:
    """An empty store of the SHAPE grid and a writer for it."""
    layout = _layout()
    path = tmp_path / "s.zarr"
    ids = np.asarray([f"{i:016x}" for i in range(12)], dtype=object).reshape(SHAPE)
    create_store(path, layout, ids, {"study": {"name": "t"}, "provenance": {}, "runs": []})
    return layout, path, CaseWriter(path, layout)


def test_done_tells_pending_flushed_and_unknown_cases_apart(tmp_path):
    layout, path, writer = _new_store(tmp_path)
    writer.add(_record(layout, (0, 1), "ok", "run-a"))
    writer.add(_record(layout, (2, 3), "failed", "run-b"))
    assert writer.done((0, 1)) == ("ok", "run-a")  # pending: from the buffer
    writer.flush()
    writer.add(_record(layout, (1, 0), "ok", "run-b"))
    assert writer.done((0, 1)) == ("ok", "run-a")  # flushed: from the codes
    assert writer.done((2, 3)) == ("failed", "run-b")
    assert writer.done((1, 0)) == ("ok", "run-b")
    assert writer.done((1, 1)) == ("", "")  # never written
    writer.flush()
    writer.add(_record(layout, (0, 1), "failed", "run-c"))  # a later record replaces it
    writer.flush()
    assert writer.done((0, 1)) == ("failed", "run-c")
    # What it remembers agrees with the store, read back by the readers' path.
    status, _ = read_status(path)
    expected = np.full(SHAPE, "", dtype=object)
    expected[0, 1], expected[2, 3], expected[1, 0] = "failed", "failed", "ok"
    assert status.tolist() == expected.tolist()
    # Four distinct (status, run_id) pairs written and the empty one: its only growth.
    assert len(writer._pair_list) == 5


def test_its_memory_of_flushed_cases_is_allocated_up_front(tmp_path):
    layout, path, writer = _new_store(tmp_path)
    before = (writer._codes.nbytes, id(writer._codes))
    for index in np.ndindex(*SHAPE):
        writer.add(_record(layout, index, "ok", "run-a"))
        writer.flush()
    # One int32 per grid point, the same array: 4 bytes a case, not a dict entry each.
    assert (writer._codes.nbytes, id(writer._codes)) == before == (4 * 12, before[1])
    assert all(writer.done(i) == ("ok", "run-a") for i in np.ndindex(*SHAPE))
