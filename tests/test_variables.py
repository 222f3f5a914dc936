"""The output table (hipstudy.variables) is the contract: Dataset, store, report agree, for
both models."""

from __future__ import annotations

import numpy as np
import pytest

import hipstudy
from hipstudy.report.content import DISPLAY_COLUMNS, SPATIAL_DISPLAY_COLUMNS
from hipstudy.report.data import case_table
from hipstudy.solver import spatial_kernel as sk
from hipstudy.study.query import open_study
from hipstudy.variables import (
    BOOKKEEPING,
    OPTIONAL,
    RESULT_COLUMNS,
    SPATIAL_CHANNELS,
    VARIABLES,
    outputs_of,
)
from tests.study.conftest import TINY, run_cli

KIND = {"float64": "f", "int64": "i", "bool": "b", "str": "U"}
MODEL_OVERRIDES = {"planar": [], "spatial": ["model=spatial"]}


@pytest.fixture(scope="module", params=sorted(MODEL_OVERRIDES))
def case(request):
    return hipstudy.simulate([*MODEL_OVERRIDES[request.param], "solver.duration_s=0.01"])


def model_of(ds) -> str:
    return ds.attrs.get("model", "planar")


def test_the_dataset_has_exactly_the_tables_variables(case):
    model = model_of(case)
    assert [str(n) for n in case.data_vars] == [v.name for v in outputs_of(model)]
    for spec in outputs_of(model):
        var = case[spec.name]
        assert var.dims == spec.dims, spec.name
        assert var.dtype.kind == KIND[spec.dtype], spec.name
        assert {a: var.attrs[a] for a in ("units", "long_name") if a in var.attrs} == \
            spec.attrs, spec.name


def test_the_kernel_writes_the_table_columns(case):
    # Each kernel channel is the column named after it: the load is the axial load f_y
    # (3000 N peak of ISO 14242-1 ramping up from its start value), not a horizontal or
    # lateral one; the penetration is |e| - c of the position columns (the head starts
    # in the cap, far from the rim), to the round-off of |e| (~1e-20 m).
    spatial = model_of(case) == "spatial"
    other = case["load_z"] if spatial else case["load_x"]
    assert float(case["axial_load"][0]) > abs(float(other[0]))
    position = [case[c].values for c in (("x", "y", "z") if spatial else ("x", "y"))]
    radius = np.sqrt(sum(p * p for p in position))
    np.testing.assert_allclose(case["penetration"].values, radius - case.attrs["clearance_m"],
                               rtol=0, atol=1e-15)
    if spatial:
        # Every spatial time series from the table is a spatial-kernel channel, each once.
        assert set(SPATIAL_CHANNELS.values()) <= set(sk.CHANNELS)
        assert len(set(SPATIAL_CHANNELS.values())) == len(SPATIAL_CHANNELS)
        series = {v.name for v in outputs_of("spatial")
                  if v.source in ("kernel", "spatial_kernel")}
        assert set(SPATIAL_CHANNELS) == series


@pytest.mark.parametrize("model", sorted(MODEL_OVERRIDES))
def test_the_store_and_the_report_read_the_table(tmp_path, model):
    store = tmp_path / "one.zarr"
    done = run_cli(["run", "--no-progress", *MODEL_OVERRIDES[model], *TINY,
                    f"study.store={store}"], tmp_path)
    assert done.returncode == 0, done.stderr
    ds = open_study(store)
    for spec in outputs_of(model):
        if (spec.name in OPTIONAL and spec.name not in ds) or spec.name in BOOKKEEPING:
            continue  # the store's bookkeeping (status) describes itself, checked below
        dims = ds[spec.name].dims
        assert dims[len(dims) - len(spec.dims):] == spec.dims  # grid dims (none) in front
        assert {a: ds[spec.name].attrs[a] for a in ("units", "long_name")
                if a in ds[spec.name].attrs} == spec.attrs, spec.name
    for name, long_name in BOOKKEEPING.items():
        assert ds[name].attrs == {"long_name": long_name}
    table = case_table(ds)
    columns = {c: v for c, v in RESULT_COLUMNS.items() if model in v.models}
    assert set(columns) <= set(table.columns)
    # A column of the other model's outputs only is not in this model's table.
    assert not {c for c, v in RESULT_COLUMNS.items() if model not in v.models} & \
        set(table.columns)
    row = table.iloc[0]
    shown = {**DISPLAY_COLUMNS, **(SPATIAL_DISPLAY_COLUMNS if model == "spatial" else {})}
    for column, spec in columns.items():
        assert row[column] == pytest.approx(float(ds[spec.name]) * spec.scale, nan_ok=True)
        if column in shown:
            assert shown[column] == (spec.header, spec.fmt)
    if model == "spatial":
        assert set(SPATIAL_DISPLAY_COLUMNS) <= set(columns)
    assert VARIABLES["max_penetration"].header == "max penetration [µm]"
    assert "max penetration" in done.stdout and "µm" in done.stdout
