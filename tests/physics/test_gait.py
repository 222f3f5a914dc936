"""Gait profiles: the digitised ISO 14242-1 cycle, the constant profile and user CSVs."""

import math

import numpy as np
import pytest

from hipstudy.physics.gait import constant_profile, csv_profile, iso14242_1_profile, read_iso_table

PERIOD_S = 1.0
FLEXION_MEAN_DEG, FLEXION_AMPLITUDE_DEG = 3.5, 21.5


@pytest.fixture(scope="module")
def iso():
    return iso14242_1_profile(PERIOD_S, FLEXION_AMPLITUDE_DEG)


@pytest.fixture(scope="module")
def cycle(iso):
    t = np.linspace(0.0, PERIOD_S, 4001)  # step 2.5e-4: the table knots lie on it
    fx, fy, omega = iso.at(t)
    return t, fx, fy, omega


def test_iso_load_peaks_3000_n_near_12_5_and_50_percent(cycle):
    t, _, fy, _ = cycle
    first = t < 0.3
    # PCHIP puts a data extremum exactly on its knot (zero slope, monotone pieces), so the
    # maxima sit on the 12.5 % and 50 % grid points (SPEC: "near 12-13 % and ~50 %").
    assert t[first][np.argmax(fy[first])] == pytest.approx(0.125, abs=1e-12)
    assert t[~first][np.argmax(fy[~first])] == pytest.approx(0.50, abs=1e-12)
    # Shape-preserving PCHIP: no overshoot above the 3000 N table maximum (float rounding only).
    assert fy.max() == pytest.approx(3000.0, rel=1e-12)
    assert fy.max() <= 3000.0 * (1.0 + 1e-12)


def test_iso_load_valley_and_swing_phase(cycle):
    t, fx, fy, _ = cycle
    valley = (t > 0.2) & (t < 0.4)
    # "~2000 N near 30 %": the digitised valley is a knot at 0.30 with 2000 N.
    assert t[valley][np.argmin(fy[valley])] == pytest.approx(0.30, abs=1e-12)
    assert fy[valley].min() == pytest.approx(2000.0, rel=1e-12)
    # From 62 % on the table is flat at 300 N; PCHIP keeps flat data exactly flat.
    swing = t >= 0.62
    np.testing.assert_allclose(fy[swing], 300.0, rtol=1e-12)
    assert fy.min() >= 300.0 * (1.0 - 1e-12)
    assert np.all(fx == 0.0)  # axial load only


def test_iso_profile_is_periodic_and_smooth_across_the_cycle_end(iso):
    eps = 1e-7
    before = np.array(iso.at([PERIOD_S - eps])).ravel()
    after = np.array(iso.at([PERIOD_S + eps])).ravel()
    # Continuity of the load across the wrap: |Δf| <= 2 eps |f'| ≈ 2e-7 * 7500 N/s ~ 1.5e-3 N.
    assert after[1] == pytest.approx(before[1], abs=2e-3)
    # Same slope on both sides (C1): the periodic PCHIP wraps two knots around the ends, so
    # the end slopes agree; one-sided differences with h = 1e-7 s differ from f' by h|f''|/2
    # ≈ 0.06 N/s (|f''| ≈ 1.1e6 N/s² there), against slopes of up to ~4e4 N/s in the cycle.
    np.testing.assert_allclose(iso.slopes[:, 0], iso.slopes[:, -1], rtol=1e-12, atol=1e-9)
    h = 1e-7
    _, f, _ = iso.at([PERIOD_S - h, PERIOD_S, PERIOD_S + h])
    assert (f[2] - f[1]) / h == pytest.approx((f[1] - f[0]) / h, abs=1.0)
    # Exact repetition one and five periods later.
    t = np.linspace(0.0, PERIOD_S, 97)
    for shift in (PERIOD_S, 5 * PERIOD_S):
        np.testing.assert_allclose(np.array(iso.at(t + shift)), np.array(iso.at(t)),
                                   rtol=1e-9, atol=1e-9)


def test_iso_flexion_rate_is_the_analytic_derivative_of_theta(cycle):
    t, _, _, omega = cycle

    def theta_rad(time):
        return math.radians(FLEXION_MEAN_DEG) + math.radians(FLEXION_AMPLITUDE_DEG) * np.cos(
            2.0 * math.pi * time / PERIOD_S)

    h = 1e-6
    numeric = (theta_rad(t + h) - theta_rad(t - h)) / (2 * h)
    # Central difference error h²/6 |θ'''| ≈ 1e-12 rad/s; ω peaks at 2π 21.5° = 2.36 rad/s.
    np.testing.assert_allclose(omega, numeric, rtol=0, atol=1e-8)
    assert np.abs(omega).max() == pytest.approx(math.radians(21.5) * 2 * math.pi, rel=1e-6)


def test_iso_table_flexion_column_matches_the_analytic_theta():
    table = read_iso_table()
    analytic = FLEXION_MEAN_DEG + FLEXION_AMPLITUDE_DEG * np.cos(2 * math.pi * table["phase"])
    # The table is digitised to 0.01°; it spans +25° flexion to -18° extension.
    np.testing.assert_allclose(table["flexion_deg"], analytic, atol=0.006)
    assert table["flexion_deg"].max() == 25.0 and table["flexion_deg"].min() == -18.0


def test_constant_profile_holds_its_load_with_no_rotation():
    profile = constant_profile(1234.0, 56.0)
    fx, fy, omega = profile.at(np.linspace(0.0, 3.0, 31))
    # Hermite basis functions sum to 1 up to rounding (a few ulp).
    np.testing.assert_allclose(fx, 56.0, rtol=1e-14)
    np.testing.assert_allclose(fy, 1234.0, rtol=1e-14)
    assert np.all(omega == 0.0)


def test_csv_profile_converts_units_and_interpolates_through_the_rows(tmp_path):
    path = tmp_path / "profile.csv"
    path.write_text(
        "time [ms],f_x [kN],f_y [kN],omega [deg/s]\n"
        "0,0,0.3,0\n500,0.1,3,90\n1000,0,0.3,0\n"
    )
    profile = csv_profile(path)
    fx, fy, omega = profile.at([0.0, 0.5, 1.0, 1.5])
    # Interpolation passes through the rows; units ms, kN, deg/s are converted to SI.
    np.testing.assert_allclose(fx, [0.0, 100.0, 0.0, 100.0], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(fy, [300.0, 3000.0, 300.0, 3000.0], rtol=1e-12)
    np.testing.assert_allclose(omega, [0.0, math.pi / 2, 0.0, math.pi / 2], rtol=1e-12,
                               atol=1e-12)
    assert profile.period_s == pytest.approx(1.0, rel=1e-12)


def test_non_periodic_csv_holds_its_end_values(tmp_path):
    path = tmp_path / "ramp.csv"
    path.write_text("time [s],f_x [N],f_y [N],omega [rad/s]\n0,0,100,0\n1,0,200,1\n")
    profile = csv_profile(path, periodic=False)
    _, fy, omega = profile.at([-1.0, 0.0, 1.0, 5.0])
    np.testing.assert_allclose(fy, [100.0, 100.0, 200.0, 200.0], rtol=1e-12)
    np.testing.assert_allclose(omega, [0.0, 0.0, 1.0, 1.0], rtol=1e-12, atol=1e-15)
