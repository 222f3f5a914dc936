"""Lyapunov exponents and Floquet multipliers from the kernel's tangent-linear equations.

Checks against exponents known independently: free flight (0, with its finite-time
value), the static Hertz equilibrium under a constant load (the real parts of the
eigenvalues of its Jacobian, from a plain-numpy right-hand side), and a periodic orbit
of the ISO gait (|μ_max| against the contraction of the stroboscopic section measured on
the trajectory and against a monodromy matrix from finite differences).
"""

import numpy as np
import pytest

import hipstudy
from hipstudy.config import build_case
from hipstudy.solver import kernel as k
from hipstudy.solver.dataset import lyapunov_settings
from hipstudy.solver.integrate import (
    LYAPUNOV_VELOCITY_SCALE_HZ,
    LyapunovSettings,
    Stepper,
    integrate,
)
from tests.solver.cases import finite_difference_map


def _case(overrides):
    return build_case(hipstudy.compose(list(overrides)))


def test_free_flight_exponent_is_zero():
    # Gravity only, no contact (the free-flight test's launch: r stays < 12 µm ≪ c).
    case = _case(["friction=none", "gait=constant", "gait.load_n=0", "initial.x_mm=0",
                  "initial.y_mm=0", "initial.vx_m_s=0.005", "initial.vy_m_s=0.01",
                  "solver.duration_s=0.002"])
    run = integrate(case, lyapunov=LyapunovSettings(interval_s=2e-4, transient_fraction=0.5))
    # J = 0 in flight, so w_q(t) = w_q(0) + w_v(0) t and the Runge-Kutta map is exact for it:
    # the estimate is [ln N(t_b) - ln N(t_a)] / (t_b - t_a), N the tangent norm, over the
    # renormalisations t_a (the last at or before the transient end) and t_b (the last).
    # It tends to 0 as ln(t)/t; here, with the velocity scale c 2π 1 kHz, it is ~ 600 1/s.
    scale_q = case.clearance_m
    scale_v = scale_q * 2 * np.pi * LYAPUNOV_VELOCITY_SCALE_HZ
    w_q, w_v = 0.5 * np.array([scale_q, scale_q]), 0.5 * np.array([scale_v, -scale_v])

    def norm(t):
        return np.linalg.norm(np.concatenate([(w_q + w_v * t) / scale_q, w_v / scale_v]))

    times = run.renormalisation_times_s
    t_a = times[times <= 0.5 * case.duration_s * (1 + 1e-12)][-1]
    t_b = times[-1]
    expected = (np.log(norm(t_b)) - np.log(norm(t_a))) / (t_b - t_a)
    # Exact up to rounding of the summed logs (~1e-15 each, 10 of them, over 1 ms).
    assert run.lyapunov_exponent_per_s == pytest.approx(expected, rel=1e-9)
    # The finite-time bound: at most ln(N(t_b)/N(t_a)) <= ln(t_b/t_a) + ln 2 over t_b - t_a.
    assert 0 < run.lyapunov_exponent_per_s <= (np.log(t_b / t_a) + np.log(2)) / (t_b - t_a)


def _static_jacobian(case, impact_v):
    """Finite-difference Jacobian of a plain-numpy, frictionless RHS at the static state."""
    load = 3000.0
    m, c, stiff = case.head_mass_kg, case.clearance_m, case.stiffness
    beta = 0.75 * (1 - case.restitution**2)

    def rhs(s):
        q, v = s[:2], s[2:]
        r = np.hypot(*q)
        n = q / r
        delta = r - c
        force = stiff * delta**1.5 * (1 + beta * (n @ v) / impact_v) if delta > 0 else 0.0
        return np.concatenate([v, (np.array([0.0, load]) - force * n) / m
                               - np.array([0.0, case.gravity_m_s2])])

    delta_static = ((load - m * case.gravity_m_s2) / stiff) ** (2 / 3)
    s0 = np.array([0.0, c + delta_static, 0.0, 0.0])
    steps = np.array([1e-3 * delta_static] * 2 + [1e-6] * 2)
    jac = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = steps[j]
        jac[:, j] = (rhs(s0 + e) - rhs(s0 - e)) / (2 * steps[j])
    return jac


def test_frictionless_equilibrium_exponents_are_the_jacobian_eigenvalues():
    case = _case(["friction=none", "gait=constant", "gait.load_n=3000",
                  "solver.duration_s=0.03"])
    run = integrate(case, lyapunov=LyapunovSettings(interval_s=1e-4, exponents=4,
                                                    transient_fraction=0.2))
    eigenvalues = np.linalg.eigvals(_static_jacobian(case, run.state[k.S_IMPACT_V]))
    expected = np.sort(eigenvalues.real)[::-1]
    # QR order need not be descending over a finite time (two pairs of equal exponents).
    measured = np.sort(run.lyapunov_exponents_per_s)[::-1]
    # The tangential pendulum mode is undamped (frictionless, δ̇ = 0 along it): λ₁ = λ₂ = 0;
    # the radial mode is an underdamped pair with real part -17 142 1/s.
    assert abs(expected[0]) < 1e-6 * abs(expected[-1])
    # Finite time: the pendulum's tangent vectors turn on an ellipse whose axes in the
    # tangent norm differ by ω_t / (2π 1 kHz) ~ 2.4, so |λ| <= ln(2.4) / 24 ms ~ 36 1/s;
    # measured ±28.0 1/s.
    assert np.all(np.abs(measured[:2]) < 36.0)
    # The radial pair (Lankarani-Nikravesh damping), measured -17 006 and -17 194 1/s
    # (0.8 % and 0.3 %; they split over a finite time as the pendulum pair does, by about
    # the same ±30 1/s... plus the residual transient); their sum to 0.3 %.
    np.testing.assert_allclose(measured[2:], expected[2:], rtol=0.02)
    assert measured[2:].sum() == pytest.approx(expected[2:].sum(), rel=0.01)


OSCILLATING = ["friction=low", "friction.static=3e-5", "friction.dynamic=2e-5",
               "initial=top_offset", "solver.cycles=12", "solver.rtol=1e-8",
               "solver.atol_position_m=1e-14", "solver.atol_velocity_m_s=1e-10"]
"""A case whose transient decays over many gait cycles: friction 1/5 of `low` leaves the
tangential pendulum mode lightly damped (|μ_max| ≈ 0.5 per cycle), and the offset start
excites it (section steps from 5e-6 m down to 3e-9 m, far above the ~1e-13 m repeat of a
settled section). Tolerances 100x tighter than the defaults: at the defaults the plain
integrator damps this mode by 0.65 per cycle, not 0.50 (its finite differences give 0.648
at every perturbation from 1e-10 to 1e-8 m): RKF45's propagated 4th-order solution is
slightly anti-dissipative on the imaginary axis (|R(iy)|² = 1 + 0.0053 y^6 + ...), and a
mode this lightly damped shows it. The run with tangent vectors takes the tighter steps
their tolerance asks (|μ_max| = 0.5019 there at both tolerances)."""


@pytest.fixture(scope="module")
def oscillating():
    case = _case(OSCILLATING)
    return case, integrate(case, lyapunov=LyapunovSettings(0.005, floquet_cycles=1),
                           section_cycles=12)


def _scaled(case, states):
    scale_v = case.clearance_m * 2 * np.pi * LYAPUNOV_VELOCITY_SCALE_HZ
    return states / np.array([case.clearance_m] * 2 + [scale_v] * 2)


def test_floquet_multiplier_is_the_section_contraction(oscillating):
    case, run = oscillating
    mu = run.floquet_multiplier(1)
    steps = np.diff(run.section, axis=0)  # s_{n+1} - s_n: the distance to s* contracts alike
    size = np.linalg.norm(_scaled(case, steps), axis=1)
    linear = size < 1e-6 / case.clearance_m * 1e-1  # < 0.1 µm: the linear regime
    n = np.flatnonzero(linear)
    slope = np.polyfit(n, np.log(size[n]), 1)[0]
    # The dominant multipliers are a complex pair (a rotation of ~90° per cycle), so |Δ_n|
    # wobbles about the geometric decay: a fit over the 6 linear cycles measured 0.507
    # against |μ_max| = 0.502 (1.0 %); 5 % is asked.
    assert np.exp(slope) == pytest.approx(mu, rel=0.05)
    # Sharper: the monodromy matrix predicts each section step from the one before.
    m = run.monodromy[-1][:4, :4]
    predicted = steps[n[:-1]] @ m.T
    error = np.linalg.norm(_scaled(case, predicted - steps[n[:-1] + 1]), axis=1)
    # Measured: 0.7 % falling to 3e-5 as the steps shrink from 1e-7 m (nonlinearity).
    assert np.all(error <= 0.02 * size[n[:-1] + 1])
    # And Benettin's λ₁ agrees with ln|μ_max| / T within its confidence interval.
    lam, half = run.lyapunov_exponent_per_s, run.lyapunov_ci_halfwidth_per_s
    assert abs(lam - np.log(mu) / case.gait.period_s) <= half


def test_monodromy_matches_finite_differences(oscillating):
    case, run = oscillating
    period = case.gait.period_s
    # 1 nm and 10 µm/s: the response after a cycle (|μ| ~ 0.5) is ~5e-10 m, three orders
    # above the ~1e-13 m at which a settled section repeats, and ~2e-3 of the static
    # penetration (~0.5 µm at the 300 N swing load), where the Hertz force is linear to
    # ~1e-3. Measured |μ| = 0.5096, 0.5072 and 0.5053 at 1e-9, 1e-10 and 1e-8 m (1.5 %
    # spread: the perturbed runs take their own steps) against 0.5018.
    perturbation = np.array([1e-9, 1e-9, 1e-5, 1e-5])
    fd = finite_difference_map(lambda: Stepper(case, 0), [k.S_X, k.S_Y, k.S_VX, k.S_VY],
                               11 * period, 12 * period, perturbation)
    tangent = run.monodromy[-1][:4, :4]
    mu_fd = np.max(np.abs(np.linalg.eigvals(fd)))
    assert mu_fd == pytest.approx(run.floquet_multiplier(1), rel=0.03)
    # Entry by entry in the tangent norm's units, against the largest entry: measured 1.5 %.
    scale = np.diag(_scaled(case, np.ones(4)))
    deviation = np.abs(scale @ (fd - tangent) @ np.linalg.inv(scale)).max()
    largest = np.abs(scale @ tangent @ np.linalg.inv(scale)).max()
    assert deviation <= 0.03 * largest


@pytest.mark.slow
def test_friction_map_point_is_a_stable_periodic_orbit():
    # Issue #11: c = 0.02 mm, μ_d/μ_s = 0.3/0.45 over 20 cycles. The two-trajectory method
    # read +69 1/s here while the section repeats to 1e-14 m. Measured: λ₁ = -11.39 ± 0.58
    # 1/s (19 one-cycle batches), |μ_max| = 1.14e-5, ln|μ_max|/T = -11.39 1/s.
    cfg = hipstudy.compose(["implant.cup_radius_mm=25", "initial=top_relative",
                            "friction=dry", "friction.dynamic=0.3", "friction.static=0.45",
                            "implant.clearance_mm=0.02", "solver.cycles=20"])
    run = integrate(build_case(cfg), lyapunov=lyapunov_settings(cfg), section_cycles=20)
    lam, half = run.lyapunov_exponent_per_s, run.lyapunov_ci_halfwidth_per_s
    assert lam + half < 0.0
    # Both are averages of the same tangent maps once the transient has gone (the orbit
    # is periodic from the second cycle on): within the interval.
    assert abs(lam - run.floquet_exponent_per_s(1)) <= half
    # The section repeats to the solver's precision after the first cycle (measured 5.5e-14 m).
    assert np.abs(np.diff(run.section[1:, :2], axis=0)).max() < 1e-13
