"""A zipped axis is plotted against its first numeric component."""

import numpy as np
import xarray as xr

from hipstudy.report.data import grid_axes, numeric_zipped_axes


def test_zipped_axis_is_indexed_by_its_numeric_component():
    level = ["0.01/0.015", "0.1/0.15", "0.3/0.45"]
    ds = xr.Dataset(
        {"status": (("friction_level", "clearance_mm"), np.full((3, 2), "ok"))},
        coords={"friction_level": level, "clearance_mm": [0.05, 0.02],
                "friction_level_dynamic": ("friction_level", [0.01, 0.1, 0.3]),
                "friction_level_static": ("friction_level", [0.015, 0.15, 0.45])},
    )
    out = numeric_zipped_axes(ds)
    assert grid_axes(out) == ["friction_level_dynamic", "clearance_mm"]
    np.testing.assert_array_equal(out["friction_level_dynamic"].values, [0.01, 0.1, 0.3])
    # The string label stays, as a coordinate along the new dimension.
    assert list(out["friction_level"].values) == level
    # A grid whose axes are already numeric or plain categories is left alone.
    plain = ds.drop_vars(["friction_level_dynamic", "friction_level_static"])
    assert grid_axes(numeric_zipped_axes(plain)) == ["friction_level", "clearance_mm"]
