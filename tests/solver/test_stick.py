"""Stick and slip under a constant load with a tangential component and ω = 0."""

import math

import numpy as np
import pytest

from tests.solver.cases import run_case

LOAD_N = 1000.0
# Start exactly at the dome wall, at rest: the head creeps into contact with no bounce, so
# the normal force (and the friction it can carry) is there from the first instants.
STICK_CASE = ["friction=dry", "gait=constant", f"gait.load_n={LOAD_N}", "initial.x_mm=0",
              "initial.y_mm=0.05", "solver.duration_s=0.02"]


def test_tangential_load_below_static_friction_sticks():
    tangential_n = 50.0  # a third of μ_s f_n ≈ 150 N
    ds, case = run_case(STICK_CASE + [f"gait.load_x_n={tangential_n}"])
    v_eps = case.regularization_velocity_m_s
    sliding = np.abs(ds["sliding_velocity"].values)
    assert np.all(ds["in_contact"].values[1:])
    assert np.all(ds["flexion_rate"].values == 0.0)
    # Stuck: |v_t| never reaches the regularisation velocity (measured max 0.34 v_ε).
    assert sliding.max() < v_eps
    # A regularised law cannot hold v_t = 0: it creeps where μ_s tanh(v/v_ε) f_n carries the
    # tangential load (v ≪ v_s, so the Stribeck factor is μ_s to 1e-3), at
    # v = v_ε artanh(F_t / (μ_s f_n)) = 0.348 v_ε. The creep turns the contact normal by
    # x/c, which lowers the tangential load a little: 5 % tolerance (measured -2 %).
    normal_n = LOAD_N - case.head_mass_kg * case.gravity_m_s2
    creep = v_eps * math.atanh(tangential_n / (case.friction_static * normal_n))
    assert sliding.max() == pytest.approx(creep, rel=0.05)
    # The head ends near the frictionless equilibrium, where the load is normal to the wall:
    # x = (c + δ) sin(atan(F_x/F_y)) ≈ 2.5 µm; it moved, but at creep speed.
    assert ds["x"].values[-1] < 3e-6


def test_tangential_load_above_static_friction_slides():
    tangential_n = 200.0  # > μ_s f_n ≈ 150 N
    ds, case = run_case(STICK_CASE + [f"gait.load_x_n={tangential_n}"])
    sliding = np.abs(ds["sliding_velocity"].values)
    # Friction saturates (|v_t| ≫ v_ε: μ is at its sliding value) and the head slides along
    # the wall until the load turns normal to it: measured peak 42 v_ε; 10 v_ε asserted.
    assert sliding.max() > 10.0 * case.regularization_velocity_m_s
    assert np.all(ds["in_contact"].values[1:])
