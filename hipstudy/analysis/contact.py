"""Contact statistics of a case: penetration, force, contact fraction and impacts."""

from __future__ import annotations

import numpy as np

from hipstudy.analysis._runs import run_bounds_s, true_runs


def contact_statistics(
    times_s: np.ndarray,
    penetration_m: np.ndarray,
    normal_force_n: np.ndarray,
    in_contact: np.ndarray,
) -> dict[str, float | int]:
    """Summary statistics of the head-cup contact over a record.

    Parameters
    ----------
    times_s : numpy.ndarray
        Sample times [s] (uniform, as the solver writes them).
    penetration_m : numpy.ndarray
        Penetration δ [m] (negative = gap).
    normal_force_n : numpy.ndarray
        Normal contact force [N].
    in_contact : numpy.ndarray
        Contact flag per sample (bool).

    Returns
    -------
    dict
        ``max_penetration_m`` [m] (negative if never in contact: the smallest gap),
        ``peak_normal_force_n`` [N], ``contact_fraction`` (fraction of samples in
        contact), ``n_impacts`` (contact onsets: False -> True transitions, an initial
        contact counting as one) and ``mean_contact_duration_s`` [s] (an episode ends at
        the first sample out of contact; NaN without contact).
    """
    contact = np.asarray(in_contact, dtype=bool)
    if contact.size == 0:
        raise ValueError("contact_statistics needs at least one sample.")
    starts, stops = true_runs(contact)
    start_s, end_s = run_bounds_s(times_s, starts, stops)
    n_impacts = int(starts.size)
    return {
        "max_penetration_m": float(np.max(penetration_m)),
        "peak_normal_force_n": float(np.max(normal_force_n)),
        "contact_fraction": float(np.count_nonzero(contact) / contact.size),
        "n_impacts": n_impacts,
        "mean_contact_duration_s": (float(np.mean(end_s - start_s)) if n_impacts else float("nan")),
    }
