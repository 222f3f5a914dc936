"""Guards end a case as failed with its reason, and stop exactly where they say."""

import numpy as np

import hipstudy


def test_max_steps_stops_at_exactly_that_many_attempts():
    ds = hipstudy.simulate(["solver.max_steps=10", "solver.duration_s=0.01"], analyse=False)
    assert ds["status"].item() == "failed"
    assert "solver.max_steps=10" in ds["error"].item()
    # The budget of the last kernel call is cut to what is left, so not one step more.
    assert ds["accepted_steps"].item() + ds["rejected_steps"].item() == 10


def test_wall_time_limit_fails_the_case_with_its_reason():
    # 1 µs of wall time cannot cover 1 s of gait (~2e5 steps); the check runs between
    # kernel calls of at most 20 000 step attempts (~10 ms).
    ds = hipstudy.simulate(["solver.wall_time_limit_s=1e-6"], analyse=False)
    assert ds["status"].item() == "failed"
    assert "solver.wall_time_limit_s" in ds["error"].item()


def test_wall_time_limit_holds_with_the_tangent_equations():
    # The tangent-linear path runs in the same budgeted kernel calls (20 000 attempts,
    # ~30 ms with λ₁): the guard ends a 20-cycle case (~6 s with λ₁ and the monodromy
    # matrix) given 0.2 s; λ₁ and the multiplier of a failed case are NaN.
    ds = hipstudy.simulate(["solver.cycles=20", "solver.wall_time_limit_s=0.2"])
    assert ds["status"].item() == "failed"
    assert "solver.wall_time_limit_s" in ds["error"].item()
    assert np.isnan(ds["lyapunov_exponent"].item()) and np.isnan(ds["floquet_multiplier"])


def test_min_step_guard_and_nan_after_the_failure():
    # A minimum step far above what contact needs (~1e-6 s) stops the case at the first
    # step that needs to be shorter; samples after the failure stay NaN.
    ds = hipstudy.simulate(["solver.min_step_s=1e-4", "solver.duration_s=0.01"],
                           analyse=False)
    assert ds["status"].item() == "failed"
    assert "min_step_s" in ds["error"].item()
    assert ds["x"].isnull().any().item()
