"""The solver's per-case Dataset: its channels are contiguous rows holding the kernel's
samples unchanged (issue #15: a strided channel cost every consumer a cache-unfriendly
pass, ~7 ms per one-cycle case in the store's float32 cast alone)."""

from __future__ import annotations

import numpy as np
import pytest

import hipstudy
from hipstudy.solver.dataset import TRANSPOSE_BLOCK_ROWS, channel_rows
from hipstudy.variables import KERNEL_CHANNELS


@pytest.mark.parametrize("n", [0, 1, TRANSPOSE_BLOCK_ROWS - 1, TRANSPOSE_BLOCK_ROWS,
                               3 * TRANSPOSE_BLOCK_ROWS + 7])
def test_channel_rows_is_the_exact_transpose(n):
    # Every length around the block size, the last block partial: a copy, so bit-equal.
    samples = np.random.default_rng(n).standard_normal((n, 15))
    samples[::3, 2] = np.nan
    rows = channel_rows(samples)
    assert rows.shape == (15, n) and rows.flags.c_contiguous
    np.testing.assert_array_equal(rows, samples.T)


def test_dataset_channels_are_contiguous_rows_of_the_samples():
    from hipstudy.config import build_case
    from hipstudy.solver.dataset import trajectory_dataset
    from hipstudy.solver.integrate import integrate
    from hipstudy.solver.tableaux import TABLEAUX

    cfg = hipstudy.compose(["solver.duration_s=0.01"])
    case = build_case(cfg)
    run = integrate(case, TABLEAUX[cfg.solver.method])
    ds = trajectory_dataset(case, run)
    for column, name in enumerate(KERNEL_CHANNELS):
        values = ds[name].values
        assert values.flags.c_contiguous, name
        np.testing.assert_array_equal(values, run.samples[:, column], err_msg=name)
    penetration = run.samples[:, KERNEL_CHANNELS.index("penetration")]
    np.testing.assert_array_equal(ds["in_contact"].values, penetration > 0.0)


def test_simulate_takes_the_callers_resolved_yaml_as_it_is():
    # A study task carries its case's resolved YAML (tests/study/test_plan_stream.py: equal
    # to OmegaConf.to_yaml(cfg, resolve=True) of the composed case); simulate then puts it
    # in the attrs instead of dumping the config again, and nothing else changes.
    from hipstudy.config.resolved import resolved_yaml

    cfg = hipstudy.compose(["solver.duration_s=0.005"])
    dumped = hipstudy.simulate(cfg, analyse=False)
    assert dumped.attrs["config_yaml"] == resolved_yaml(cfg)
    given = hipstudy.simulate(cfg, analyse=False, config_yaml=resolved_yaml(cfg))
    names = [n for n in dumped.variables if n != "wall_time"]
    assert given.attrs == dumped.attrs
    for name in names:
        np.testing.assert_array_equal(given[name].values, dumped[name].values, err_msg=name)
    marked = hipstudy.simulate(cfg, analyse=False, config_yaml="given: 1\n")
    assert marked.attrs["config_yaml"] == "given: 1\n"
