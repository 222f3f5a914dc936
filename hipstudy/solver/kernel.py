"""The numba kernel: adaptive embedded Runge-Kutta integration of the hip model.

Everything in the step loop is compiled (``njit(nogil=True, cache=True)``) and
allocation-free: the caller owns the state, counter, stage and output arrays, and the
kernel can be called repeatedly with a step budget, so the Python driver checks the
wall-clock guard between calls (numba cannot read a clock).

Per accepted step the kernel

* rejects a step that enters contact deeper than ``onset_tolerance_m`` and retries it
  shorter (secant estimate of the onset), so the impact velocity δ̇⁻ is the penetration
  rate at the true onset (Flores & Ambrósio 2010); δ̇⁻ is held for the contact episode;
* lands on the gait profile's knots;
* writes every output sample that falls in the step by quintic Hermite interpolation of
  the position from (q, q̇, q̈) at both ends (local error O(h^6) in position, O(h^5) in
  velocity: at least the order of the 4th-order pair member), then evaluates the
  right-hand side at the sample for the accelerations and forces;
* optionally (tangent vectors passed in) integrates the tangent-linear equations on the
  same steps and stages, with the onset saltation and Gram-Schmidt renormalisation, for
  Lyapunov exponents and monodromy matrices (see :func:`advance`); with no tangent
  vectors none of that code runs and the arithmetic is that of the plain kernel, which
  ``benchmarks/c/hip_rkf45.c`` mirrors.

Compilation choices (measured by ``benchmarks/kernel.py``): ``error_model="numpy"``, so a
division does not carry a Python ZeroDivisionError check (a non-finite step is caught by
the step control anyway), and the right-hand side and the gait profile are inlined at
numba-IR level (``inline="always"``): as out-of-line calls with array arguments they cost
argument marshalling and NRT reference counting at every stage, about 1.5x per step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hipstudy.physics.contact import normal_force, normal_force_gradient
from hipstudy.physics.friction import friction_coefficient, friction_coefficient_slope
from hipstudy.physics.gait import profile_at
from hipstudy.variables import KERNEL_CHANNELS

# Indices into the float64 parameter vector.
P_STIFFNESS = 0
P_MASS = 1
P_HEAD_RADIUS = 2
P_CLEARANCE = 3
P_RESTITUTION = 4
P_IMPACT_FLOOR = 5
P_ONSET_TOL = 6
P_FRICTION_LAW = 7
P_MU_STATIC = 8
P_MU_DYNAMIC = 9
P_STRIBECK_V = 10
P_REGULARIZATION_V = 11
P_GRAVITY = 12
P_RTOL = 13
P_ATOL_POS = 14
P_ATOL_VEL = 15
P_MAX_STEP = 16
P_MIN_STEP = 17
P_SAMPLE_DT = 18
P_ERROR_EXPONENT = 19  # step-size exponent of the error estimate: Tableau.error_exponent
N_PARAMS = 20

# Indices into the float64 integrator state (resumable between calls).
S_TIME = 0
S_X = 1
S_Y = 2
S_VX = 3
S_VY = 4
S_STEP = 5
S_IMPACT_V = 6  # δ̇⁻ of the current contact episode, 0 when out of contact
S_AX = 7  # acceleration at the current point (first stage of the next step)
S_AY = 8
N_STATE = 9

# Indices into the int64 counters.
C_ACCEPTED = 0
C_REJECTED = 1
C_RHS = 2
C_IMPACTS = 3
C_NEXT_SAMPLE = 4
C_STARTED = 5
N_COUNTERS = 6

# Output channels, one column each: the kernel rows of the output table (hipstudy.variables).
CHANNELS = KERNEL_CHANNELS
N_CHANNELS = len(CHANNELS)
O_X, O_Y, O_VX, O_VY, O_AX, O_AY, O_PENETRATION, O_PENETRATION_RATE, O_NORMAL_FORCE, \
    O_FRICTION_FORCE, O_FRICTION_COEFFICIENT, O_SLIDING_VELOCITY, O_LOAD_X, O_AXIAL_LOAD, \
    O_FLEXION_RATE = (CHANNELS.index(name) for name in (
        "x", "y", "vx", "vy", "ax", "ay", "penetration", "penetration_rate", "normal_force",
        "friction_force", "friction_coefficient", "sliding_velocity", "load_x", "axial_load",
        "flexion_rate"))

# Tangent-linear extension (see :func:`advance`): a tangent vector has the components
# (x, y, vx, vy, δ̇⁻) of the extended state; a Jacobian row block is ∂(ẍ, ÿ)/∂(extended state).
N_TANGENT = 5
N_JACOBIAN = 10  # ∂ẍ/∂(x, y, vx, vy, δ̇⁻), then ∂ÿ/∂(...)
# Indices into the float64 tangent control vector.
T_NEXT_RENORM = 0  # time of the next renormalisation [s]
T_INTERVAL = 1  # renormalisation interval [s]
T_ROW = 2  # next row of the growth log
T_RENORMALISED = 3  # how many leading tangent vectors are orthonormalised (Benettin)
T_SCALE_POSITION = 4  # position scale of the tangent norm [m]
T_SCALE_VELOCITY = 5  # velocity scale of the tangent norm [m/s]
T_FORGET = 6  # at the first renormalisation from this time [s], w_δ̇⁻ of those vectors := 0
T_RTOL = 7  # relative tolerance of the tangent vectors' local error
N_TANGENT_CONTROL = 8

# Step-size controller (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4):
# h_new = h * clip(STEP_SAFETY * err**p[P_ERROR_EXPONENT], STEP_MIN_FACTOR, STEP_MAX_FACTOR).
STEP_SAFETY = 0.9
"""Safety factor on the optimal step predicted from the error estimate."""
STEP_MIN_FACTOR = 0.2
"""Smallest factor a step shrinks by after an error rejection."""
STEP_MAX_FACTOR = 5.0
"""Largest factor a step grows by after an accepted step."""
NEGLIGIBLE_ERROR = 1e-10
"""Below this error ratio the step grows by :data:`STEP_MAX_FACTOR` (err**exponent would
overflow towards inf at err = 0)."""
NONFINITE_FACTOR = 0.1
"""The step shrinks by this factor after a non-finite error estimate."""
ONSET_RETRY_MIN_FACTOR = 0.05
ONSET_RETRY_MAX_FACTOR = 0.9
"""Bounds of the factor a step that entered contact too deep is retried with."""

FIRST_STEP_S = 1e-7
"""Proposed first step [s] of a fresh state (at most ``max_step_s``); the controller
adapts it within a few attempts."""

# Time round-off tolerances: times are sums of steps, so "equal" means equal to a few ulps.
KNOT_RTOL = 1e-12
"""A profile knot within this relative distance after t counts as reached (not next)."""
START_SAMPLE_TOL_S = 1e-12
"""The start time is on the output grid if within this of a grid time [s]."""
LAND_RTOL = 1e-14
"""A step that would end within this relative distance before the next stop is stretched
to land on it (no sliver step afterwards)."""
SNAP_RTOL = 1e-15
"""A stop this close (relative) to t is snapped to instead of taking a null step."""
SAMPLE_TOL_S = 1e-13
"""A grid time up to this after the step's end is still sampled in this step [s]."""

# Status codes returned by :func:`advance`.
STATUS_DONE = 0
STATUS_BUDGET = 1
STATUS_MIN_STEP = 2
STATUS_NONFINITE = 3
STATUS_DIVERGED = 4


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def trial_impact_rate(impact_v, rate, floor):
    """δ̇⁻ [m/s] the damping of a penetrating state uses: the episode's ``impact_v``, or
    out of an episode (``impact_v`` = 0) the state's own penetration rate ``rate``, floored
    at ``floor`` [m/s] (both kernels' right-hand sides)."""
    iv = impact_v if impact_v > 0.0 else rate
    return max(iv, floor)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def right_hand_side(t, x, y, vx, vy, impact_v, p, knots, values, slopes, period, omega_sine):
    """Accelerations and contact quantities of the head at one state.

    Returns
    -------
    tuple of float
        (ẍ, ÿ [m/s^2], δ [m], δ̇ [m/s], f_n, f_t [N], μ [-], v_t [m/s], f_x, f_y [N],
        ω [rad/s]). When out of an episode (``impact_v`` = 0) a penetrating state uses its
        own penetration rate as trial δ̇⁻; all δ̇⁻ are floored.
    """
    r = math.sqrt(x * x + y * y)
    if r > 0.0:
        nx = x / r
        ny = y / r
    else:
        nx = 0.0
        ny = 1.0
    tx = -ny
    ty = nx
    delta = r - p[P_CLEARANCE]
    delta_rate = nx * vx + ny * vy
    fx, fy, omega = profile_at(t, knots, values, slopes, period, omega_sine)
    vt = tx * vx + ty * vy + p[P_HEAD_RADIUS] * omega
    fn = 0.0
    ft = 0.0
    mu = 0.0
    if delta > 0.0:
        iv = trial_impact_rate(impact_v, delta_rate, p[P_IMPACT_FLOOR])
        fn = normal_force(delta, delta_rate, iv, p[P_STIFFNESS], p[P_RESTITUTION])
        mu = friction_coefficient(
            vt, int(p[P_FRICTION_LAW]), p[P_MU_STATIC], p[P_MU_DYNAMIC], p[P_STRIBECK_V],
            p[P_REGULARIZATION_V],
        )
        ft = mu * fn
    inv_m = 1.0 / p[P_MASS]
    ax = (fx - fn * nx - ft * tx) * inv_m
    ay = (fy - fn * ny - ft * ty) * inv_m - p[P_GRAVITY]
    return ax, ay, delta, delta_rate, fn, ft, mu, vt, fx, fy, omega


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def acceleration_jacobian(x, y, vx, vy, impact_v, delta, delta_rate, fn, ft, mu, vt, p, jac,
                          row):
    """∂(ẍ, ÿ)/∂(x, y, vx, vy, δ̇⁻) at a state whose contact quantities are known.

    Writes ``jac[row, 0:5]`` = ∂ẍ/∂(x, y, vx, vy, δ̇⁻) [1/s^2, 1/s^2, 1/s, 1/s, 1/s] and
    ``jac[row, 5:10]`` the same for ÿ. ``delta`` ... ``vt`` are what
    :func:`right_hand_side` returned at this state, so the Jacobian is that of the
    right-hand side actually integrated, including its trial δ̇⁻ = max(δ̇, floor) for a
    penetrating state out of an episode (``impact_v`` = 0). With n = q/r and t = k × n:
    dn = t (t·dq)/r, dt = -n (t·dq)/r, dδ = n·dq, dδ̇ = (t·v)(t·dq)/r + n·dv and
    dv_t = -(n·v)(t·dq)/r + t·dv; f_t = μ(v_t) f_n.
    """
    if delta <= 0.0:
        for i in range(N_JACOBIAN):
            jac[row, i] = 0.0
        return
    r = delta + p[P_CLEARANCE]
    nx = x / r
    ny = y / r
    tx = -ny
    ty = nx
    floor = p[P_IMPACT_FLOOR]
    if impact_v > 0.0:
        iv = max(impact_v, floor)
        iv_follows_rate = False
        iv_is_state = impact_v > floor
    else:
        iv = max(delta_rate, floor)
        iv_follows_rate = delta_rate > floor
        iv_is_state = False
    d_delta, d_rate, d_iv = normal_force_gradient(delta, delta_rate, iv, p[P_STIFFNESS],
                                                  p[P_RESTITUTION])
    slope = fn * friction_coefficient_slope(
        vt, int(p[P_FRICTION_LAW]), p[P_MU_STATIC], p[P_MU_DYNAMIC], p[P_STRIBECK_V],
        p[P_REGULARIZATION_V])
    # dδ̇ = (t·v/r)(t·dq) + n·dv and dv_t = -(n·v/r)(t·dq) + t·dv; written out per component.
    inv_m = 1.0 / p[P_MASS]
    geo_x = (ft * nx - fn * tx) / r
    geo_y = (ft * ny - fn * ty) / r
    tv_r = (tx * vx + ty * vy) / r
    nv_r = delta_rate / r
    if iv_follows_rate:
        d_rate += d_iv
    rate_tq = d_rate * tv_r
    slip_tq = -slope * nv_r
    # x, y: dfn = d_delta n_k + d_rate tv_r t_k, dft = mu dfn + slope (-nv_r t_k)
    dfn = d_delta * nx + rate_tq * tx
    dft = mu * dfn + slip_tq * tx
    jac[row, 0] = (-nx * dfn - tx * dft + geo_x * tx) * inv_m
    jac[row, 5] = (-ny * dfn - ty * dft + geo_y * tx) * inv_m
    dfn = d_delta * ny + rate_tq * ty
    dft = mu * dfn + slip_tq * ty
    jac[row, 1] = (-nx * dfn - tx * dft + geo_x * ty) * inv_m
    jac[row, 6] = (-ny * dfn - ty * dft + geo_y * ty) * inv_m
    # vx, vy: dfn = d_rate n_k, dft = mu dfn + slope t_k
    dfn = d_rate * nx
    dft = mu * dfn + slope * tx
    jac[row, 2] = (-nx * dfn - tx * dft) * inv_m
    jac[row, 7] = (-ny * dfn - ty * dft) * inv_m
    dfn = d_rate * ny
    dft = mu * dfn + slope * ty
    jac[row, 3] = (-nx * dfn - tx * dft) * inv_m
    jac[row, 8] = (-ny * dfn - ty * dft) * inv_m
    # δ̇⁻: only through the damping, and only where it is the episode's state.
    dfn = d_iv if iv_is_state else 0.0
    dft = mu * dfn
    jac[row, 4] = (-nx * dfn - tx * dft) * inv_m
    jac[row, 9] = (-ny * dfn - ty * dft) * inv_m


@njit(cache=True, nogil=True, error_model="numpy")
def next_breakpoint(t, knots, period):
    """The first profile knot strictly after ``t`` (+inf if none)."""
    n = knots.size
    eps = KNOT_RTOL * max(1.0, abs(t))
    if period > 0.0:
        base = knots[0] + math.floor((t - knots[0]) / period) * period
        for k in range(2):
            for i in range(n):
                tb = base + k * period + (knots[i] - knots[0])
                if tb > t + eps:
                    return tb
        return math.inf
    for i in range(n):
        if knots[i] > t + eps:
            return knots[i]
    return math.inf


# Step control shared by the planar and the spatial kernel (:mod:`hipstudy.solver.
# spatial_kernel`): these helpers and :func:`begin_attempt`, :func:`judge_error`,
# :func:`judge_contact`, :func:`finish_tangent_step` and :func:`next_step` below. Inlined
# at numba-IR level; the arithmetic is written exactly as it stood in both kernels, so the
# steps (and the C mirror) stay bit-identical.


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def land_step(t, h, t_stop):
    """Stretch or shorten the step ``h`` from ``t`` to land on ``t_stop``.

    Returns ``(h, lands, snapped)``: ``lands`` when the step ends on ``t_stop`` (it ended
    within :data:`LAND_RTOL` before it, or after it); ``snapped`` when ``t_stop`` is
    already reached up to :data:`SNAP_RTOL`, the caller then sets t = t_stop and retries
    with ``h`` (returned unchanged) instead of taking a null step.
    """
    if t + h >= t_stop - LAND_RTOL * max(1.0, abs(t)):
        h_land = t_stop - t
        if h_land <= SNAP_RTOL * max(1.0, abs(t)):
            return h, True, True
        return h_land, True, False
    return h, False, False


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def step_factor(err, exponent):
    """Factor the step is multiplied by after an error ratio ``err`` (finite).

    ``STEP_SAFETY * err**exponent`` clipped below by :data:`STEP_MIN_FACTOR` after a
    rejection (err > 1), above by :data:`STEP_MAX_FACTOR` after an acceptance, and
    :data:`STEP_MAX_FACTOR` for a negligible error.
    """
    if err > 1.0:
        return max(STEP_MIN_FACTOR, STEP_SAFETY * err ** exponent)
    if err > NEGLIGIBLE_ERROR:
        return min(STEP_MAX_FACTOR, STEP_SAFETY * err ** exponent)
    return STEP_MAX_FACTOR


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def onset_retry_factor(old_delta, new_delta, onset_tol):
    """Factor a step that entered contact deeper than ``onset_tol`` [m] is retried with:
    the secant estimate of the step to half the tolerance, clipped to
    [:data:`ONSET_RETRY_MIN_FACTOR`, :data:`ONSET_RETRY_MAX_FACTOR`] (0.5 when the step
    started in contact)."""
    target = 0.5 * onset_tol
    frac = (target - old_delta) / (new_delta - old_delta) if old_delta < 0.0 else 0.5
    return min(ONSET_RETRY_MAX_FACTOR, max(ONSET_RETRY_MIN_FACTOR, frac))


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def onset_rate_at_contact(old_delta, new_delta, old_rate, new_rate):
    """δ̇ at δ = 0 of a step from ``old_delta`` < 0 to ``new_delta`` > 0 [m].

    The step ends up to onset_tolerance_m deep; under a load the rate there exceeds the
    rate at δ = 0 by ~ δ̈ δ / δ̇. Take δ̇² linear in δ across the step (exact for a
    constant normal acceleration) and evaluate it at δ = 0 (0 if that is negative).
    """
    frac = -old_delta / (new_delta - old_delta)
    onset_sq = old_rate * old_rate + frac * (new_rate * new_rate - old_rate * old_rate)
    return math.sqrt(onset_sq) if onset_sq > 0.0 else 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def _write_sample(out, row, ts, x, y, vx, vy, impact_v, p, knots, values, slopes, period,
                  omega_sine):
    """Write the output channels (``O_*`` columns) of the state at time ``ts`` to ``out[row]``."""
    ax, ay, delta, drate, fn, ft, mu, vt, fx, fy, om = right_hand_side(
        ts, x, y, vx, vy, impact_v, p, knots, values, slopes, period, omega_sine)
    out[row, O_X] = x
    out[row, O_Y] = y
    out[row, O_VX] = vx
    out[row, O_VY] = vy
    out[row, O_AX] = ax
    out[row, O_AY] = ay
    out[row, O_PENETRATION] = delta
    out[row, O_PENETRATION_RATE] = drate
    out[row, O_NORMAL_FORCE] = fn
    out[row, O_FRICTION_FORCE] = ft
    out[row, O_FRICTION_COEFFICIENT] = mu
    out[row, O_SLIDING_VELOCITY] = vt
    out[row, O_LOAD_X] = fx
    out[row, O_AXIAL_LOAD] = fy
    out[row, O_FLEXION_RATE] = om


@njit(cache=True, nogil=True, error_model="numpy")
def _hermite5(s, h, q0, v0, a0, q1, v1, a1):
    """Quintic Hermite position and velocity at fraction ``s`` of a step of length ``h``."""
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    s5 = s4 * s
    h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5
    h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5
    h2 = 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5)
    h3 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5
    h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5
    h5 = 0.5 * (s3 - 2.0 * s4 + s5)
    d0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4
    d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4
    d2 = 0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4)
    d3 = 30.0 * s2 - 60.0 * s3 + 30.0 * s4
    d4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4
    d5 = 0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4)
    q = h0 * q0 + h1 * h * v0 + h2 * h * h * a0 + h3 * q1 + h4 * h * v1 + h5 * h * h * a1
    v = (d0 * q0 + d3 * q1) / h + d1 * v0 + d4 * v1 + h * (d2 * a0 + d5 * a1)
    return q, v


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tangent_stage(s, h, tab_a, tangent, tangent_stages, jac):
    """Stage ``s`` of every tangent vector: W_s = w + h Σ a_sj L_j, L_s = (W_v, J_s W_s)."""
    for i in range(tangent.shape[0]):
        wx = tangent[i, 0]
        wy = tangent[i, 1]
        wvx = tangent[i, 2]
        wvy = tangent[i, 3]
        wd = tangent[i, 4]
        for j in range(s):
            a = tab_a[s, j] * h
            if a != 0.0:
                wx += a * tangent_stages[j, i, 0]
                wy += a * tangent_stages[j, i, 1]
                wvx += a * tangent_stages[j, i, 2]
                wvy += a * tangent_stages[j, i, 3]
        tangent_stages[s, i, 0] = wvx
        tangent_stages[s, i, 1] = wvy
        tangent_stages[s, i, 2] = (jac[s, 0] * wx + jac[s, 1] * wy + jac[s, 2] * wvx
                                   + jac[s, 3] * wvy + jac[s, 4] * wd)
        tangent_stages[s, i, 3] = (jac[s, 5] * wx + jac[s, 6] * wy + jac[s, 7] * wvx
                                   + jac[s, 8] * wvy + jac[s, 9] * wd)


# The tangent-vector arithmetic below is shared with the spatial kernel
# (:mod:`hipstudy.solver.spatial_kernel`): a tangent vector of either model has d positions,
# then d velocities, then δ̇⁻ (d = ``tangent.shape[1] // 2``: 2 planar, 3 spatial), and the
# tangent stages hold the 2d derivatives. Each sum runs in the order the planar kernel
# always used (from 0.0, component by component), so its results are bit-identical.


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tangent_error(h, tab_e, tangent, tangent_stages, control, rtol):
    """Largest embedded error estimate of a tangent vector over rtol times its norm."""
    inv_q = 1.0 / control[T_SCALE_POSITION]
    inv_v = 1.0 / control[T_SCALE_VELOCITY]
    d = tangent.shape[1] // 2
    worst = 0.0
    for i in range(tangent.shape[0]):
        size = 0.0
        error = 0.0
        for c in range(2 * d):
            inv = inv_q if c < d else inv_v
            ec = 0.0
            for s in range(tab_e.size):
                ec += tab_e[s] * h * tangent_stages[s, i, c]
            size += (tangent[i, c] * inv) ** 2
            error += (ec * inv) ** 2
        if size > 0.0:
            worst = max(worst, math.sqrt(error / size) / rtol)
    return worst


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _tangent_update(h, tab_b, tangent, tangent_stages):
    """w ← w + h Σ b_s L_s for every tangent vector (an accepted step)."""
    for i in range(tangent.shape[0]):
        for s in range(tab_b.size):
            b = tab_b[s] * h
            for c in range(tangent_stages.shape[2]):
                tangent[i, c] += b * tangent_stages[s, i, c]


@njit(cache=True, nogil=True, error_model="numpy")
def _onset_saltation(x, y, vx, vy, ax, ay, onset_rate, floor, tangent):
    """Map the tangent vectors through the saltation matrix of a contact onset.

    Event h(s) = |q| - c, ∇h = (n, 0, 0, 0), ∇h·F⁻ = δ̇ (the onset rate); reset
    g: δ̇⁻ := max(n·v, floor). F⁺ = F⁻ (f_n = 0 at δ = 0, and δ̇⁻' = 0 on both sides), so
    S = D_g + (F⁺ - D_g F⁻) ∇hᵀ / δ̇ differs from the identity only in its δ̇⁻ row:
    (D_g F⁻)_δ̇⁻ = δ̈ = (t·v)²/r + n·a, hence w_δ̇⁻ = (t·v)(t·w_q)/r + n·w_v - (δ̈/δ̇) n·w_q.
    When the floor sets δ̇⁻ its row of D_g and of D_g F⁻ vanish, so w_δ̇⁻ = 0. The state
    is the accepted step's end (up to ``onset_tolerance_m`` deep), ``onset_rate`` the
    kernel's estimate of δ̇ at δ = 0.
    """
    if onset_rate <= floor:
        forget_impact_rate(tangent)
        return
    r = math.sqrt(x * x + y * y)
    nx = x / r
    ny = y / r
    tv = -ny * vx + nx * vy
    accel = tv * tv / r + nx * ax + ny * ay
    for i in range(tangent.shape[0]):
        nq = nx * tangent[i, 0] + ny * tangent[i, 1]
        tq = -ny * tangent[i, 0] + nx * tangent[i, 1]
        tangent[i, 4] = (tv * tq / r + nx * tangent[i, 2] + ny * tangent[i, 3]
                         - accel / onset_rate * nq)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _scaled_dot(u, i, v, j, d, inv_q2, inv_v2):
    """(u_i, v_j) in the tangent norm: positions over the position scale, velocities over
    the velocity scale (``inv_*2`` the inverse squared scales); δ̇⁻ does not count."""
    dot_q = 0.0
    dot_v = 0.0
    for c in range(d):
        dot_q += u[i, c] * v[j, c]
        dot_v += u[i, d + c] * v[j, d + c]
    return dot_q * inv_q2 + dot_v * inv_v2


@njit(cache=True, nogil=True, error_model="numpy")
def _renormalise(t, tangent, control, growth):
    """Orthonormalise the leading tangent vectors (modified Gram-Schmidt), log the stretch."""
    n = int(control[T_RENORMALISED])
    row = int(control[T_ROW])
    d = tangent.shape[1] // 2
    width = tangent.shape[1]
    if t >= control[T_FORGET]:
        # Perturb (q, v) from here on, not the memory δ̇⁻ of an episode begun earlier: in an
        # episode that never ends δ̇⁻ is a constant of the motion whose direction is neutral
        # (exponent 0), which would hide the exponents of the (q, v) dynamics.
        for i in range(n):
            tangent[i, 2 * d] = 0.0
        control[T_FORGET] = math.inf
    inv_q2 = 1.0 / (control[T_SCALE_POSITION] * control[T_SCALE_POSITION])
    inv_v2 = 1.0 / (control[T_SCALE_VELOCITY] * control[T_SCALE_VELOCITY])
    for i in range(n):
        for j in range(i):
            dot = _scaled_dot(tangent, i, tangent, j, d, inv_q2, inv_v2)
            for c in range(width):
                tangent[i, c] -= dot * tangent[j, c]
        norm = math.sqrt(_scaled_dot(tangent, i, tangent, i, d, inv_q2, inv_v2))
        if row < growth.shape[0]:
            growth[row, 1 + i] = math.log(norm)
        if norm > 0.0:
            for c in range(width):
                tangent[i, c] /= norm
    if row < growth.shape[0]:
        growth[row, 0] = t
        control[T_ROW] = row + 1
    control[T_NEXT_RENORM] += control[T_INTERVAL]
    if control[T_NEXT_RENORM] <= t:
        control[T_NEXT_RENORM] = t + control[T_INTERVAL]


# Outcomes of the step-control helpers below that do not end the call (those return a
# ``STATUS_*`` code, which :func:`advance` returns).
ATTEMPT_GO = -1
"""Go on with the step attempt."""
ATTEMPT_RETRY = -2
"""The step was rejected: try again, from the top of the loop, with the returned step."""


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def forget_impact_rate(tangent):
    """Set the δ̇⁻ component (the last) of every tangent vector to 0."""
    last = tangent.shape[1] - 1
    for i in range(tangent.shape[0]):
        tangent[i, last] = 0.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def begin_attempt(t, h, t_end, attempts, step_budget, breakpoints, breakpoint_period,
                  max_step, min_step):
    """Start the next step attempt from ``t`` [s] with the proposed step ``h`` [s].

    The step is capped at ``max_step`` and lands on the next stop, ``t_end`` or the next
    breakpoint (:func:`next_breakpoint`, :func:`land_step`); a stop already reached up to
    round-off is snapped to and the attempt starts again from it (it counts as one).

    Returns
    -------
    tuple
        ``(verdict, t, h, h_natural, t_stop, lands, attempts)``: ``verdict`` is
        :data:`ATTEMPT_GO` (take the step ``h``, which ends on ``t_stop`` if ``lands``) or the
        status the call ends with: ``STATUS_DONE`` (t reached ``t_end``), ``STATUS_BUDGET``
        (``step_budget`` attempts spent) or ``STATUS_MIN_STEP``; ``h_natural`` is the step
        before it was shortened to land (see :func:`next_step`); ``attempts`` counts this one.
    """
    while True:
        if t >= t_end:
            return STATUS_DONE, t, h, h, t_end, False, attempts
        if attempts >= step_budget:
            return STATUS_BUDGET, t, h, h, t_end, False, attempts
        attempts += 1
        h = min(h, max_step)
        t_stop = min(t_end, next_breakpoint(t, breakpoints, breakpoint_period))
        h_natural = h
        h, lands, snapped = land_step(t, h, t_stop)
        if not snapped:
            break
        t = t_stop  # already there up to round-off: snap instead of taking a null step
    if h < min_step and not lands:
        return STATUS_MIN_STEP, t, h, h_natural, t_stop, lands, attempts
    return ATTEMPT_GO, t, h, h_natural, t_stop, lands, attempts


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def judge_error(err, h, exponent, min_step, tab_e, tangent, tangent_stages, control,
                counters):
    """Accept or reject a step of ``h`` [s] by its embedded error.

    ``err`` is the state's error over its tolerance; with tangent vectors their error
    (:func:`_tangent_error`, tolerance ``control[T_RTOL]``) counts too. A non-finite error
    shrinks the step by :data:`NONFINITE_FACTOR` (or ends the call at ``min_step`` [s]), an
    error above 1 by :func:`step_factor` with the controller's ``exponent``; a rejection
    is counted in ``counters``.

    Returns
    -------
    tuple
        ``(verdict, err, h)``: :data:`ATTEMPT_GO` (``err`` the combined error ratio),
        :data:`ATTEMPT_RETRY` (``h`` the shorter step) or ``STATUS_NONFINITE``.
    """
    if tangent.shape[0] > 0:
        err = max(err, _tangent_error(h, tab_e, tangent, tangent_stages, control,
                                      control[T_RTOL]))
    if not math.isfinite(err):
        if h <= min_step:
            return STATUS_NONFINITE, err, h
        counters[C_REJECTED] += 1
        return ATTEMPT_RETRY, err, h * NONFINITE_FACTOR
    if err > 1.0:
        counters[C_REJECTED] += 1
        return ATTEMPT_RETRY, err, h * step_factor(err, exponent)
    return ATTEMPT_GO, err, h


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def judge_contact(t, h, t_stop, lands, old_delta, new_delta, impact_v, onset_tol, counters,
                  max_penetration):
    """Accept or reject a step of ``h`` [s] from ``t`` [s] (error accepted) by its
    penetrations ``old_delta`` at the start, ``new_delta`` at the end [m].

    A step that enters contact (``impact_v`` = 0) deeper than ``onset_tol`` [m] is retried
    by :func:`onset_retry_factor` (a rejection, counted in ``counters``); one that ends
    deeper than ``max_penetration`` [m] has diverged. ``t_stop``, ``lands`` as
    :func:`begin_attempt` returned them.

    Returns
    -------
    tuple
        ``(verdict, h, t_new)``: :data:`ATTEMPT_GO` (accepted; ``t_new`` the step's end,
        ``t_stop`` exactly if it lands there), :data:`ATTEMPT_RETRY` (``h`` the shorter step)
        or ``STATUS_DIVERGED``.
    """
    if impact_v == 0.0 and new_delta > onset_tol:
        # Entered contact too deep: retry shorter, aiming at half the tolerance.
        counters[C_REJECTED] += 1
        return ATTEMPT_RETRY, h * onset_retry_factor(old_delta, new_delta, onset_tol), t
    if new_delta > max_penetration:
        return STATUS_DIVERGED, h, t
    return ATTEMPT_GO, h, t_stop if lands else t + h


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def finish_tangent_step(t_new, impact_v, tangent, control, growth):
    """After an accepted step to ``t_new`` [s] (and the onset saltation, if one began an
    episode): out of contact (``impact_v`` = 0) δ̇⁻ is reset, so w_δ̇⁻ = 0; renormalise if
    due (:func:`_renormalise`)."""
    if impact_v == 0.0:
        forget_impact_rate(tangent)
    if t_new >= control[T_NEXT_RENORM]:
        _renormalise(t_new, tangent, control, growth)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def next_step(h, err, exponent, lands, h_natural):
    """The step [s] proposed after an accepted step ``h`` with error ratio ``err``
    (:func:`step_factor`), at least ``h_natural`` after a step shortened to land."""
    h *= step_factor(err, exponent)
    if lands:
        h = max(h, h_natural)
    return h


@njit(cache=True, nogil=True, error_model="numpy")
def advance(t_end, step_budget, p, knots, values, slopes, period, omega_sine,
            tab_a, tab_b, tab_e, tab_c, stages, state, counters, out,
            tangent, tangent_stages, jac, control, growth):
    """Integrate from ``state`` to ``t_end`` [s] or until ``step_budget`` steps are spent.

    With tangent vectors (``tangent`` has rows) the kernel also integrates the
    tangent-linear (variational) equations w' = J(t, s) w of the extended state
    s = (x, y, vx, vy, δ̇⁻) on the reference's own accepted steps: each tangent stage uses
    the Jacobian at the reference stage state, so w is propagated by the derivative of
    the Runge-Kutta map itself. δ̇⁻ has zero derivative; at an accepted step that starts
    a contact episode each w passes through the saltation matrix of the onset
    h = |q| - c = 0 (only its δ̇⁻ row differs from the identity, because f_n = 0 at δ = 0:
    w_δ̇⁻ = dδ̇ - (δ̈/δ̇) n·w_q, or 0 when the floor sets δ̇⁻), and where the step ends out
    of contact w_δ̇⁻ = 0 (δ̇⁻ is reset to 0 and the force does not depend on it). The first
    ``control[T_RENORMALISED]`` vectors are orthonormalised (modified Gram-Schmidt in the
    norm with position and velocity scales ``control[T_SCALE_*]``; δ̇⁻ does not count) at
    the first accepted step at or after ``control[T_NEXT_RENORM]``, and the log of each
    vector's stretch is written to ``growth``; at the first of these from
    ``control[T_FORGET]`` their δ̇⁻ components are set to 0 (see :func:`_renormalise`);
    the other vectors are only propagated (a monodromy matrix).

    The tangent vectors take part in the step-size control: a step is accepted only if
    each vector's embedded error estimate is below ``control[T_RTOL]`` times its norm
    (scales as above), as CVODES does for sensitivities with ``errconS``. Without it the linearised
    map of steps chosen for the reference alone is not the tangent flow: in stick-slip
    the local growth rates reach ±1e5-1e6 1/s (the Stribeck slope and the regularised
    stick), the reference's steps sit at their stability limit, and the tangent grew at
    +100 1/s on an orbit whose section repeats to 1e-14 m. So with tangent vectors the
    steps (and samples) can differ from the plain run's within the solver tolerance; the
    plain path (no rows) is untouched.

    Parameters
    ----------
    t_end : float
        End time [s].
    step_budget : int
        Maximum number of step attempts in this call (the driver loops).
    p : ndarray (N_PARAMS,)
        Model and solver parameters, indexed by the ``P_*`` constants.
    knots, values, slopes, period, omega_sine
        The gait profile (see :func:`hipstudy.physics.gait.profile_at`).
    tab_a, tab_b, tab_e, tab_c : ndarray
        Tableau: coupling matrix, propagated weights, error weights (b - b_embedded), nodes.
    stages : ndarray (n_stages, 4)
        Work array for the stage derivatives.
    state : ndarray (N_STATE,)
        Integrator state, updated in place.
    counters : ndarray (N_COUNTERS,) of int64
        Step counters and the next output row, updated in place.
    out : ndarray (n_samples, N_CHANNELS)
        Output samples on the uniform grid ``row * p[P_SAMPLE_DT]``; may have 0 rows.
    tangent : ndarray (n_vectors, N_TANGENT)
        Tangent vectors [m, m, m/s, m/s, m/s per unit], updated in place; 0 rows: none.
    tangent_stages : ndarray (n_stages, >= n_vectors, 4)
        Work array for the tangent stage derivatives.
    jac : ndarray (n_stages, N_JACOBIAN)
        Work array for the stage Jacobians; row 0 holds the current point's (kept between
        calls).
    control : ndarray (N_TANGENT_CONTROL,)
        Renormalisation control (``T_*`` indices), updated in place.
    growth : ndarray (n_rows, 1 + n_renormalised)
        Per renormalisation: its time [s], then the log stretch of each vector [-].

    Returns
    -------
    int
        A ``STATUS_*`` code.
    """
    n_stages = tab_c.size
    n_out = out.shape[0]
    sample_dt = p[P_SAMPLE_DT]
    clearance = p[P_CLEARANCE]
    rtol, atol_q, atol_v = p[P_RTOL], p[P_ATOL_POS], p[P_ATOL_VEL]
    error_exponent = p[P_ERROR_EXPONENT]
    t = state[S_TIME]
    x = state[S_X]
    y = state[S_Y]
    vx = state[S_VX]
    vy = state[S_VY]
    h = state[S_STEP]
    impact_v = state[S_IMPACT_V]
    n_vec = tangent.shape[0]
    if counters[C_STARTED] == 0:
        ax, ay, delta0, rate0, fn0, ft0, mu0, vt0, _, _, _ = right_hand_side(
            t, x, y, vx, vy, impact_v, p, knots, values, slopes, period, omega_sine)
        counters[C_RHS] += 1
        if n_vec > 0:
            acceleration_jacobian(x, y, vx, vy, impact_v, delta0, rate0, fn0, ft0, mu0, vt0,
                                  p, jac, 0)
        state[S_AX] = ax
        state[S_AY] = ay
        counters[C_STARTED] = 1
        row = counters[C_NEXT_SAMPLE]
        if row < n_out and abs(row * sample_dt - t) <= START_SAMPLE_TOL_S:
            _write_sample(out, row, t, x, y, vx, vy, impact_v, p, knots, values, slopes,
                          period, omega_sine)
            counters[C_NEXT_SAMPLE] = row + 1
    ax = state[S_AX]
    ay = state[S_AY]
    attempts = 0
    while True:
        status, t, h, h_natural, t_stop, lands, attempts = begin_attempt(
            t, h, t_end, attempts, step_budget, knots, period, p[P_MAX_STEP], p[P_MIN_STEP])
        if status != ATTEMPT_GO:
            break
        # Stages: stage 0 is the derivative at the current point.
        stages[0, 0] = vx
        stages[0, 1] = vy
        stages[0, 2] = ax
        stages[0, 3] = ay
        if n_vec > 0:
            _tangent_stage(0, h, tab_a, tangent, tangent_stages, jac)
        for s in range(1, n_stages):
            sx = x
            sy = y
            svx = vx
            svy = vy
            for j in range(s):
                a = tab_a[s, j] * h
                if a != 0.0:
                    sx += a * stages[j, 0]
                    sy += a * stages[j, 1]
                    svx += a * stages[j, 2]
                    svy += a * stages[j, 3]
            sax, say, sdelta, srate, sfn, sft, smu, svt, _, _, _ = right_hand_side(
                t + tab_c[s] * h, sx, sy, svx, svy, impact_v, p, knots, values, slopes,
                period, omega_sine)
            if n_vec > 0:
                acceleration_jacobian(sx, sy, svx, svy, impact_v, sdelta, srate, sfn, sft,
                                      smu, svt, p, jac, s)
                _tangent_stage(s, h, tab_a, tangent, tangent_stages, jac)
            stages[s, 0] = svx
            stages[s, 1] = svy
            stages[s, 2] = sax
            stages[s, 3] = say
        counters[C_RHS] += n_stages - 1
        x_new = x
        y_new = y
        vx_new = vx
        vy_new = vy
        ex = 0.0
        ey = 0.0
        evx = 0.0
        evy = 0.0
        for s in range(n_stages):
            b = tab_b[s] * h
            e = tab_e[s] * h
            x_new += b * stages[s, 0]
            y_new += b * stages[s, 1]
            vx_new += b * stages[s, 2]
            vy_new += b * stages[s, 3]
            ex += e * stages[s, 0]
            ey += e * stages[s, 1]
            evx += e * stages[s, 2]
            evy += e * stages[s, 3]
        err = max(
            abs(ex) / (atol_q + rtol * max(abs(x), abs(x_new))),
            abs(ey) / (atol_q + rtol * max(abs(y), abs(y_new))),
            abs(evx) / (atol_v + rtol * max(abs(vx), abs(vx_new))),
            abs(evy) / (atol_v + rtol * max(abs(vy), abs(vy_new))),
        )
        status, err, h = judge_error(err, h, error_exponent, p[P_MIN_STEP], tab_e, tangent,
                                     tangent_stages, control, counters)
        if status == ATTEMPT_RETRY:
            continue
        if status != ATTEMPT_GO:
            break
        new_delta = math.sqrt(x_new * x_new + y_new * y_new) - clearance
        old_delta = math.sqrt(x * x + y * y) - clearance
        status, h, t_new = judge_contact(t, h, t_stop, lands, old_delta, new_delta, impact_v,
                                         p[P_ONSET_TOL], counters, clearance)
        if status == ATTEMPT_RETRY:
            continue
        if status != ATTEMPT_GO:
            break
        # Accepted: a new contact episode begins (δ̇⁻ at the onset) or one ends.
        old_impact_v = impact_v
        onset_rate_raw = 0.0
        if new_delta > 0.0:
            if impact_v == 0.0:
                n_r = math.sqrt(x_new * x_new + y_new * y_new)
                onset_rate = (x_new * vx_new + y_new * vy_new) / n_r
                old_r = old_delta + clearance
                if old_delta < 0.0 and old_r > 0.0:
                    # The rate at δ = 0, not at the step's end up to onset_tolerance_m deep.
                    old_rate = (x * vx + y * vy) / old_r
                    onset_rate = onset_rate_at_contact(old_delta, new_delta, old_rate,
                                                       onset_rate)
                onset_rate_raw = onset_rate
                impact_v = max(onset_rate, p[P_IMPACT_FLOOR])
                counters[C_IMPACTS] += 1
        else:
            impact_v = 0.0
        # The end of the step: (x_new, ...) is the new state, *_end its contact quantities.
        ax_new, ay_new, delta_end, rate_end, fn_end, ft_end, mu_end, vt_end, _, _, _ = (
            right_hand_side(t_new, x_new, y_new, vx_new, vy_new, impact_v, p, knots, values,
                            slopes, period, omega_sine))
        counters[C_RHS] += 1
        # Dense output on the uniform grid inside (t, t_new] (before the tangent update,
        # which it does not touch).
        row = counters[C_NEXT_SAMPLE]
        sample_iv = old_impact_v if old_impact_v > 0.0 else impact_v
        while row < n_out and row * sample_dt <= t_new + SAMPLE_TOL_S:
            ts = row * sample_dt
            sfrac = (ts - t) / h
            qx, qvx = _hermite5(sfrac, h, x, vx, ax, x_new, vx_new, ax_new)
            qy, qvy = _hermite5(sfrac, h, y, vy, ay, y_new, vy_new, ay_new)
            _write_sample(out, row, ts, qx, qy, qvx, qvy, sample_iv, p, knots, values,
                          slopes, period, omega_sine)
            counters[C_RHS] += 1
            row += 1
        counters[C_NEXT_SAMPLE] = row
        if n_vec > 0:
            _tangent_update(h, tab_b, tangent, tangent_stages)
            acceleration_jacobian(x_new, y_new, vx_new, vy_new, impact_v, delta_end, rate_end,
                                  fn_end, ft_end, mu_end, vt_end, p, jac, 0)
            if impact_v != 0.0 and old_impact_v == 0.0:
                _onset_saltation(x_new, y_new, vx_new, vy_new, ax_new, ay_new, onset_rate_raw,
                                 p[P_IMPACT_FLOOR], tangent)
            finish_tangent_step(t_new, impact_v, tangent, control, growth)
        t = t_new
        x = x_new
        y = y_new
        vx = vx_new
        vy = vy_new
        ax = ax_new
        ay = ay_new
        counters[C_ACCEPTED] += 1
        h = next_step(h, err, error_exponent, lands, h_natural)
    state[S_TIME] = t
    state[S_X] = x
    state[S_Y] = y
    state[S_VX] = vx
    state[S_VY] = vy
    state[S_STEP] = h
    state[S_IMPACT_V] = impact_v
    state[S_AX] = ax
    state[S_AY] = ay
    return status


def new_state(x: float, y: float, vx: float, vy: float, t: float = 0.0,
              first_step_s: float = FIRST_STEP_S) -> np.ndarray:
    """A fresh integrator state at (t, q, q̇), out of contact."""
    state = np.zeros(N_STATE)
    state[[S_TIME, S_X, S_Y, S_VX, S_VY, S_STEP]] = t, x, y, vx, vy, first_step_s
    return state
