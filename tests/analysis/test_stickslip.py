"""Stick/slip mask, intervals and fractions on arrays with known answers."""

import numpy as np
import pytest

from hipstudy.analysis.stickslip import stick_intervals, stick_mask, stick_slip_fractions


def test_stick_needs_contact_and_slow_sliding():
    in_contact = np.array([True, True, True, False, False, True])
    velocity = np.array([0.0, -0.5e-3, 2e-3, 0.0, 1.0, -1e-4])
    # |v| < 1e-3 m/s in contact: samples 0, 1, 5; sample 3 is slow but out of contact.
    expected = np.array([True, True, False, False, False, True])
    np.testing.assert_array_equal(stick_mask(in_contact, velocity, 1e-3), expected)


def test_stick_threshold_must_be_positive():
    with pytest.raises(ValueError, match="threshold_m_s"):
        stick_mask(np.ones(2, bool), np.zeros(2), 0.0)


def test_intervals_with_known_bounds_and_gait_phase():
    dt = 0.1
    times = np.arange(30) * dt
    stick = np.zeros(30, dtype=bool)
    stick[2:5] = True  # 0.2 s .. 0.5 s
    stick[12:13] = True  # one sample: 1.2 s .. 1.3 s
    stick[27:] = True  # runs to the end: 2.7 s .. 2.9 s (last sample)
    table = stick_intervals(times, stick, gait_period_s=1.0)
    assert list(table.columns) == ["start_s", "end_s", "duration_s", "gait_phase_start"]
    # Exact sample times; the comparisons allow only float rounding of k * 0.1.
    np.testing.assert_allclose(table["start_s"], [0.2, 1.2, 2.7], atol=1e-12)
    np.testing.assert_allclose(table["end_s"], [0.5, 1.3, 2.9], atol=1e-12)
    np.testing.assert_allclose(table["duration_s"], [0.3, 0.1, 0.2], atol=1e-12)
    np.testing.assert_allclose(table["gait_phase_start"], [0.2, 0.2, 0.7], atol=1e-12)


def test_no_stick_gives_an_empty_table():
    table = stick_intervals(np.arange(5.0), np.zeros(5, dtype=bool))
    assert len(table) == 0
    assert "duration_s" in table.columns


def test_fractions_of_contact_time():
    in_contact = np.array([True, True, True, True, False, False, False, False])
    stick = np.array([True, False, False, False, False, False, False, False])
    # 1 of 4 contact samples in stick; samples out of contact do not count.
    assert stick_slip_fractions(in_contact, stick) == (0.25, 0.75)


def test_fractions_without_contact_are_nan():
    stick_fraction, slip_fraction = stick_slip_fractions(np.zeros(4, bool), np.zeros(4, bool))
    # Undefined without contact time; NaN without a divide warning.
    assert np.isnan(stick_fraction) and np.isnan(slip_fraction)
