"""Contact statistics on arrays with known answers."""

import numpy as np
import pytest

from hipstudy.analysis.contact import contact_statistics


def test_statistics_with_initial_contact_and_two_more_impacts():
    times = np.arange(10) * 0.01
    in_contact = np.array([1, 1, 0, 0, 1, 1, 1, 0, 1, 0], dtype=bool)
    penetration = np.where(in_contact, 1e-6, -1e-6)
    penetration[5] = 3e-6
    force = np.where(in_contact, 100.0, 0.0)
    force[5] = 500.0
    stats = contact_statistics(times, penetration, force, in_contact)
    assert stats["max_penetration_m"] == 3e-6
    assert stats["peak_normal_force_n"] == 500.0
    assert stats["contact_fraction"] == pytest.approx(0.6, abs=1e-15)
    # Onsets at samples 0 (initial contact counts), 4 and 8.
    assert stats["n_impacts"] == 3
    # Episodes 0-2, 4-7, 8-9 (each ends at the first sample out of contact): 0.02, 0.03 and
    # 0.01 s; the mean is 0.02 s up to float rounding of the sample times.
    assert stats["mean_contact_duration_s"] == pytest.approx(0.02, abs=1e-12)


def test_statistics_without_contact():
    times = np.arange(5) * 0.1
    stats = contact_statistics(times, np.full(5, -2e-6), np.zeros(5), np.zeros(5, bool))
    # The smallest gap is reported as a negative penetration; no episodes, NaN duration.
    assert stats["max_penetration_m"] == -2e-6
    assert stats["n_impacts"] == 0
    assert stats["contact_fraction"] == 0.0
    assert np.isnan(stats["mean_contact_duration_s"])
