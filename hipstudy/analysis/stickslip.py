"""Stick/slip of the head in the cup: stick = in contact and sliding slower than a threshold."""

from __future__ import annotations

import numpy as np
import pandas as pd

from hipstudy.analysis._runs import run_bounds_s, true_runs


def stick_mask(
    in_contact: np.ndarray, sliding_velocity_m_s: np.ndarray, threshold_m_s: float
) -> np.ndarray:
    """Samples in stick: in contact and ``|v_t| < threshold_m_s``.

    Parameters
    ----------
    in_contact : numpy.ndarray
        Contact flag per sample (bool).
    sliding_velocity_m_s : numpy.ndarray
        Relative tangential velocity v_t of the contact points [m/s].
    threshold_m_s : float
        Stick threshold [m/s], typically the friction regularisation velocity v_eps.

    Returns
    -------
    numpy.ndarray
        Boolean stick flag per sample.
    """
    if not threshold_m_s > 0:
        raise ValueError(f"threshold_m_s must be > 0 m/s, got {threshold_m_s}.")
    return np.asarray(in_contact, dtype=bool) & (
        np.abs(np.asarray(sliding_velocity_m_s, dtype=float)) < threshold_m_s
    )


def stick_intervals(
    times_s: np.ndarray, stick: np.ndarray, gait_period_s: float = 1.0
) -> pd.DataFrame:
    """Table of the stick intervals.

    An interval of consecutive stick samples ``i..j`` starts at ``times_s[i]`` and ends at
    ``times_s[j + 1]``, the first sample no longer in stick (at ``times_s[j]`` if the
    record ends in stick), so on a uniform grid durations are sample counts x dt.

    Parameters
    ----------
    times_s : numpy.ndarray
        Sample times [s].
    stick : numpy.ndarray
        Stick flag per sample (bool), e.g. from :func:`stick_mask`.
    gait_period_s : float
        Gait period [s], for the gait phase at the start of each interval.

    Returns
    -------
    pandas.DataFrame
        Columns ``start_s``, ``end_s``, ``duration_s`` [s] and ``gait_phase_start``
        (in [0, 1)); one row per interval.
    """
    starts, stops = true_runs(stick)
    start_s, end_s = run_bounds_s(times_s, starts, stops)
    return pd.DataFrame(
        {
            "start_s": start_s,
            "end_s": end_s,
            "duration_s": end_s - start_s,
            "gait_phase_start": np.mod(start_s / gait_period_s, 1.0),
        }
    )


def stick_slip_fractions(in_contact: np.ndarray, stick: np.ndarray) -> tuple[float, float]:
    """Stick and slip fractions of the contact time (uniform sampling assumed).

    Returns
    -------
    stick_fraction, slip_fraction : float
        Fractions of in-contact samples in stick and in slip (they sum to 1); both NaN
        when the head is never in contact.
    """
    in_contact = np.asarray(in_contact, dtype=bool)
    n_contact = int(np.count_nonzero(in_contact))
    if n_contact == 0:
        return float("nan"), float("nan")
    n_stick = int(np.count_nonzero(in_contact & np.asarray(stick, dtype=bool)))
    return n_stick / n_contact, (n_contact - n_stick) / n_contact
