"""Floquet multipliers of the spatial model from its tangent-linear monodromy (the planar
driver's :class:`~hipstudy.solver.integrate.Monodromy` on the 7-component extended state
(e, ė, δ̇⁻)), checked by three other methods: (a) the planar kernel's monodromy (analytic
Jacobian and saltation) on the in-plane case of tests/spatial/test_planar_limit.py, (b) a
monodromy from finite differences and the contraction of the stroboscopic section on a damped
periodic 3-D orbit, as tests/solver/test_lyapunov.py does for the planar model, and finite
differences across the 3-D contact onset (its saltation row), (c) Benettin's
λ₁ on that orbit."""

import numpy as np
import pytest

import hipstudy
from hipstudy.config import build_case
from hipstudy.config.spatial_case import build_spatial_case
from hipstudy.solver import spatial_kernel as sk
from hipstudy.solver.dataset import lyapunov_settings
from hipstudy.solver.integrate import LYAPUNOV_VELOCITY_SCALE_HZ, integrate
from hipstudy.solver.spatial_integrate import SpatialStepper, integrate_spatial
from tests.solver.cases import finite_difference_map

IN_PLANE = ["model=spatial", "implant.coverage_deg=180", "implant.inclination_deg=0",
            "implant.anteversion_deg=0", "gait.abduction_scale=0", "gait.rotation_scale=0"]
"""Flexion only, θ_c = 90°, pole +y, no lateral load: the planar model's inputs."""
PLANAR_COMPONENTS = [0, 1, 3, 4, 6]
"""(x, y, vx, vy, δ̇⁻) in the spatial extended state (e, ė, δ̇⁻)."""


def tangent_scales(clearance_m: float, n_positions: int, n_velocities: int) -> np.ndarray:
    """The tangent norm's units: positions in c, velocities (and δ̇⁻) in c·2π·1 kHz."""
    velocity = clearance_m * 2 * np.pi * LYAPUNOV_VELOCITY_SCALE_HZ
    return np.array([clearance_m] * n_positions + [velocity] * n_velocities)


def in_units(matrix: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """A tangent map in the tangent norm's units (dimensionless entries)."""
    return matrix * scales[None, :] / scales[:, None]


def test_in_plane_case_has_the_planar_monodromy():
    """One gait cycle (the 10x faster gait of :data:`PERIODIC`) from the start, whose contact
    onset at t ≈ 0 is in it, so the δ̇⁻ row is the onset's saltation: the plane z = 0 is
    invariant and the 3-D kernel does the planar arithmetic there, so the spatial
    monodromy's in-plane block must be the planar kernel's, with z, vz decoupled by the
    z → −z symmetry."""
    overrides = ["gait.period_s=0.1", "solver.cycles=1"]
    cfg = hipstudy.compose(overrides)
    planar = integrate(build_case(cfg), lyapunov=lyapunov_settings(cfg))
    cfg = hipstudy.compose(overrides + IN_PLANE)
    spatial = integrate_spatial(build_spatial_case(cfg), lyapunov=lyapunov_settings(cfg))
    assert spatial.status == "ok" and planar.status == "ok"
    assert list(spatial.monodromy_onsets) == list(planar.monodromy_onsets) == [1]
    mu_planar, mu_spatial = planar.floquet_multiplier(1), spatial.floquet_multiplier(1)
    # The two tangent runs differ by the Jacobian (analytic vs central differences, <= 1.3e-7
    # relative, tests/spatial/test_tangent.py) and by the steps their tangent error control
    # picks (7 vectors in the spatial run, 5 in the planar one: 17 030 vs 16 982 accepted
    # steps), which move the reference trajectory within the solver's rtol. Measured
    # |μ_max| 0.1313218 vs 0.1313220 (1.5e-6 relative; 1.0e-5 at lyapunov_rtol 1e-6). The
    # planar |μ_max| itself moves by 1.4e-4 from lyapunov_rtol 1e-4 to 1e-6: 1e-3 asked.
    assert mu_spatial == pytest.approx(mu_planar, rel=1e-3)
    scales = tangent_scales(cfg.implant.clearance_mm * 1e-3, 3, 4)
    spatial_map = in_units(spatial.monodromy[-1], scales)
    planar_map = in_units(planar.monodromy[-1], scales[PLANAR_COMPONENTS])
    block = spatial_map[np.ix_(PLANAR_COMPONENTS, PLANAR_COMPONENTS)]
    # Entry by entry against the largest entry (the onset's δ̇⁻ row, 12.06 in these units):
    # measured 1.7e-6; the (x, y, vx, vy) block alone against its own largest entry
    # (0.878): measured 2.4e-5 (2.0e-4 at lyapunov_rtol 1e-6), both within the same 1e-3.
    assert np.abs(block - planar_map).max() <= 1e-3 * np.abs(planar_map).max()
    inner = np.abs(planar_map[:4, :4]).max()
    assert np.abs(block[:4, :4] - planar_map[:4, :4]).max() <= 1e-3 * inner
    # z → −z maps the in-plane trajectory onto itself, and the central differences of a
    # z-symmetric right-hand side at z = 0 cancel exactly: measured coupling 0.0.
    out_of_plane = [2, 5]
    assert np.all(spatial_map[np.ix_(out_of_plane, PLANAR_COMPONENTS)] == 0.0)
    assert np.all(spatial_map[np.ix_(PLANAR_COMPONENTS, out_of_plane)] == 0.0)
    # So the full 7 x 7 map has the in-plane block's |μ_max| (the out-of-plane pendulum is
    # damped by the dry friction's transverse stiffness: |μ| 9e-66 and 9e-50 measured).
    block_mu = np.max(np.abs(np.linalg.eigvals(spatial.monodromy[-1][np.ix_(
        PLANAR_COMPONENTS, PLANAR_COMPONENTS)])))
    assert mu_spatial == pytest.approx(block_mu, rel=1e-12)


PERIODIC = ["model=spatial", "gait.period_s=0.1", "solver.cycles=10", "solver.rtol=1e-8",
            "solver.atol_position_m=1e-14", "solver.atol_velocity_m_s=1e-10",
            "analysis.floquet_cycles=2"]
"""The default spatial case (cup α 45°, β 15°, θ_c 80°, the three ISO rotations, dry
friction) on a 10x faster gait: its transient decays to a periodic 3-D orbit in the cap
(in contact throughout after the first onset) with |μ_max| ≈ 0.24 per cycle, a complex
pair, so the section's steps shrink from 1.5e-6 m to 2e-11 m over 10 cycles, far above
the ~1e-14 m repeat at these tolerances. Tolerances 100x tighter than the defaults: at
the defaults a finite-difference monodromy read |μ| 0.5 % high at every perturbation from
1e-10 to 1e-8 m (the perturbed runs take their own steps at rtol 1e-6); here it agrees
to 1e-4 (the tangent's |μ| moved by 2e-4 from the default tolerances)."""


@pytest.fixture(scope="module")
def periodic():
    cfg = hipstudy.compose(PERIODIC)
    case = build_spatial_case(cfg)
    run = integrate_spatial(case, lyapunov=lyapunov_settings(cfg), section_cycles=10)
    assert run.status == "ok"
    return case, run


def test_floquet_multiplier_is_the_section_contraction(periodic):
    case, run = periodic
    mu = run.floquet_multiplier(1)
    assert run.monodromy_onsets.sum() == 0  # no onset in the kept cycles: the 6 x 6 block
    scales = tangent_scales(case.clearance_m, 3, 3)
    steps = np.diff(run.section, axis=0)  # s_{n+1} − s_n: the distance to s* contracts alike
    size = np.linalg.norm(steps / scales, axis=1)
    n = np.arange(size.size)
    slope = np.polyfit(n, np.log(size), 1)[0]
    # The complex pair turns the steps by ~58° a cycle, so |Δ_n| wobbles about the geometric
    # decay (ratios 0.20 ... 0.29): a fit over the 9 steps measured 0.9 % above |μ_max| =
    # 0.24340 (a fit from the second step on: 0.014 %); 5 % asked for the wobble.
    assert np.exp(slope) == pytest.approx(mu, rel=0.05)
    # Sharper: the monodromy matrix predicts each section step from the one before.
    m = run.monodromy[-1][:6, :6]
    error = np.linalg.norm((steps[:-1] @ m.T - steps[1:]) / scales, axis=1)
    # Measured: 6e-3 of the step for the first (1.5e-6 m: the contact's nonlinearity),
    # 1.3e-3 for the second, 3e-5 ... 2.2e-4 once below 1e-8 m.
    assert np.all(error <= 0.02 * size[1:])


def test_monodromy_matches_finite_differences(periodic):
    case, run = periodic
    period = case.gait.period_s
    # 1 nm and 10 µm/s: the response after a cycle (|μ| ~ 0.24) is ~2e-10 m, four orders
    # above the ~1e-14 m integration noise, and ~1e-3 of the penetration (~0.5-2 µm), where
    # the Hertz force is linear to ~1e-3. Measured |μ| at 1e-11, 1e-10, 1e-9 and 1e-8 m:
    # 0.243427, 0.243423, 0.243420, 0.243415 against the tangent's 0.243398 (9e-5).
    perturbation = np.array([1e-9] * 3 + [1e-5] * 3)
    fd = finite_difference_map(lambda: SpatialStepper(case, 0), list(range(sk.S_E, sk.S_E + 6)),
                               9 * period, 10 * period, perturbation)
    tangent = run.monodromy[-1][:6, :6]
    mu_fd = np.max(np.abs(np.linalg.eigvals(fd)))
    assert mu_fd == pytest.approx(run.floquet_multiplier(1), rel=1e-3)
    # Entry by entry in the tangent norm's units, against the largest entry: measured 8e-5.
    scales = tangent_scales(case.clearance_m, 3, 3)
    deviation = np.abs(in_units(fd - tangent, scales)).max()
    assert deviation <= 1e-3 * np.abs(in_units(tangent, scales)).max()


def test_onset_saltation_matches_finite_differences():
    """The first cycle of :data:`PERIODIC`'s case, whose contact onset (the head starts 0.1 µm
    from the wall, the cup tilted 45°/15°) is in it: the tangent map from t = 0 (out of
    contact, so only the (e, ė) columns act) to T, rows (e, ė) and the δ̇⁻ the onset set
    (its saltation row), against finite differences of the same runs."""
    cfg = hipstudy.compose([o for o in PERIODIC if o.split("=")[0] not in
                            ("solver.cycles", "analysis.floquet_cycles")] + ["solver.cycles=1"])
    case = build_spatial_case(cfg)
    run = integrate_spatial(case, lyapunov=lyapunov_settings(cfg))
    assert list(run.monodromy_onsets) == [1]
    positions_velocities = list(range(sk.S_E, sk.S_E + 6))
    # 0.1 nm and 1 µm/s: 1e-3 of the 0.1 µm approach. Measured deviations (below) 1.6e-4
    # and 2.3e-4; 1.3e-3 and 2.5e-3 at 1 nm (the onset's timing is nonlinear in the gap),
    # 3.5e-4 and 2e-4 at 0.01 nm (the perturbed runs' own steps): 2e-3 asked.
    fd = finite_difference_map(lambda: SpatialStepper(case, 0), positions_velocities, 0.0,
                               case.gait.period_s, np.array([1e-10] * 3 + [1e-6] * 3),
                               read=positions_velocities + [sk.S_IMPACT_V])
    scales = tangent_scales(case.clearance_m, 3, 4)
    fd = fd * scales[None, :6] / scales[:, None]
    tangent = in_units(run.monodromy[-1], scales)[:, :6]
    # Against each block's largest entry: (e, ė) 0.38, the δ̇⁻ row 12.06 (its ∂/∂e_y).
    assert np.abs(fd[:6] - tangent[:6]).max() <= 2e-3 * np.abs(tangent[:6]).max()
    assert np.abs(fd[6] - tangent[6]).max() <= 2e-3 * np.abs(tangent[6]).max()


def test_floquet_exponent_is_the_lyapunov_exponent(periodic):
    """On a periodic orbit λ₁ = ln|μ_max| / T (SPEC §4 check (a)); Benettin's λ₁ averages
    the tangent maps of cycles 2-10, which approach the last one's as the orbit settles.
    Measured: λ₁ = −14.21 ± 1.29 1/s (9 one-cycle batches), ln|μ_max|/T = −14.13 1/s."""
    _, run = periodic
    lam, half = run.lyapunov_exponent_per_s, run.lyapunov_ci_halfwidth_per_s
    assert lam + half < 0.0
    assert abs(lam - run.floquet_exponent_per_s(1)) <= half
    # p = 2: on a periodic orbit the two last cycles' maps are one map, so |μ| over both is
    # the square of one cycle's; measured: the maps differ by 1.2e-6 of the largest entry
    # (the orbit still settling, and each map's integration error), |μ|(2) by 1.3e-6 from
    # |μ|(1)²; 1e-3 asked, 10x the tangent rtol.
    assert run.floquet_multiplier(2) == pytest.approx(run.floquet_multiplier(1) ** 2,
                                                      rel=1e-3)
