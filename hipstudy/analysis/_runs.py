"""Runs of consecutive True samples in a boolean series (shared by contact and stick/slip)."""

from __future__ import annotations

import numpy as np


def true_runs(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and stop indices of the runs of True in ``mask``.

    Returns
    -------
    starts, stops : numpy.ndarray
        Integer arrays; run ``k`` covers ``mask[starts[k]:stops[k]]`` (stop exclusive).
    """
    flags = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    edges = np.flatnonzero(flags[1:] != flags[:-1])
    return edges[0::2], edges[1::2]


def run_bounds_s(
    times_s: np.ndarray, starts: np.ndarray, stops: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Start and end times [s] of runs: a run ends at the first sample after it.

    A run that reaches the last sample ends at the last sample time.
    """
    times_s = np.asarray(times_s, dtype=float)
    end_index = np.minimum(stops, times_s.size - 1)
    return times_s[starts], times_s[end_index]
