"""The numba kernel of the spatial hip (SPEC §10): adaptive embedded Runge-Kutta for the
head centre's three translations, e and ė in the pelvis frame.

It follows the planar kernel (:mod:`hipstudy.solver.kernel`) step for step, with the same
choices and for the same reasons, and calls its step control (``begin_attempt``,
``judge_error``, ``judge_contact``, ``next_step``, the tangent-vector arithmetic) rather
than repeating it: compiled ``njit(nogil=True, cache=True)``, no allocation (the caller
owns state, counters, stage, work and output arrays), resumable with a step budget so the
Python driver checks the wall clock between calls; contact-onset rejection
(a step entering contact deeper than ``onset_tolerance_m`` is retried shorter, the onset
rate δ̇⁻ taken at δ = 0 with δ̇² linear in δ across the step, then held for the episode);
steps land on breakpoints (the load profile's knots and the microseparation window's ramp
ends); samples on the uniform grid by quintic Hermite interpolation of each coordinate from
(e, ė, ë) at both step ends, accelerations and forces from the right-hand side at the
sample. Optionally (tangent vectors passed in) it integrates the tangent-linear equations
on the same steps and stages, as the planar kernel does (its tangent error control,
renormalisation and growth log are shared), with the Jacobian-vector products taken as
central directional differences of this right-hand side (:func:`_acceleration_difference`)
and the contact onset's saltation (:func:`_onset_saltation`); with no tangent vectors
none of that runs and the arithmetic is that of the plain kernel.

The right-hand side (SPEC §10): m ë = F(t) − f_n n + f_b − μ(|v_t|) f_n v̂_t − m g ŷ, with
δ, n, K and the stiffness-blend force f_b from :func:`hipstudy.physics.spatial.cup_contact`,
the Lankarani-Nikravesh f_n of :func:`hipstudy.physics.contact.normal_force`, the sliding
velocity v_t the tangential part of ė + ω × (R_j n), ω from the Cardan angle rates, and the
load F = (f_x, f_y, 0) of the gait profile plus the microseparation spring along z.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hipstudy.physics.contact import normal_force
from hipstudy.physics.friction import friction_coefficient
from hipstudy.physics.gait import profile_at
from hipstudy.physics.spatial import cup_contact, head_angular_velocity, swing_window

# The counters and status codes are the planar kernel's, so one driver loop
# (:func:`hipstudy.solver.integrate.run_guarded`) serves both kernels.
from hipstudy.solver.kernel import (  # noqa: F401 (re-exported: sk.C_*, sk.STATUS_*)
    ATTEMPT_GO,
    ATTEMPT_RETRY,
    C_ACCEPTED,
    C_IMPACTS,
    C_NEXT_SAMPLE,
    C_REJECTED,
    C_RHS,
    C_STARTED,
    FIRST_STEP_S,
    N_COUNTERS,
    SAMPLE_TOL_S,
    START_SAMPLE_TOL_S,
    STATUS_BUDGET,
    STATUS_DIVERGED,
    STATUS_DONE,
    STATUS_MIN_STEP,
    STATUS_NONFINITE,
    T_SCALE_POSITION,
    T_SCALE_VELOCITY,
    _hermite5,
    _tangent_update,
    begin_attempt,
    finish_tangent_step,
    forget_impact_rate,
    judge_contact,
    judge_error,
    next_step,
    onset_rate_at_contact,
    trial_impact_rate,
)

# Indices into the float64 parameter vector.
P_STIFFNESS_CAP = 0
P_STIFFNESS_RIM = 1
P_MASS = 2
P_HEAD_RADIUS = 3
P_CUP_RADIUS = 4
P_CLEARANCE = 5
P_FILLET_RADIUS = 6
P_COS_OPEN = 7
P_SIN_OPEN = 8
P_BLEND_START = 9
P_BLEND_WIDTH = 10
P_POLE_X = 11
P_POLE_Y = 12
P_POLE_Z = 13
P_RESTITUTION = 14
P_IMPACT_FLOOR = 15
P_ONSET_TOL = 16
P_FRICTION_LAW = 17
P_MU_STATIC = 18
P_MU_DYNAMIC = 19
P_STRIBECK_V = 20
P_REGULARIZATION_V = 21
P_GRAVITY = 22
P_RTOL = 23
P_ATOL_POS = 24
P_ATOL_VEL = 25
P_MAX_STEP = 26
P_MIN_STEP = 27
P_SAMPLE_DT = 28
P_MAX_PENETRATION = 29
P_PERIOD = 30
P_SEPARATION = 31
P_SEPARATION_STIFFNESS = 32
P_SEPARATION_ON = 33
P_SEPARATION_OFF = 34
P_SEPARATION_RAMP = 35
P_BREAKPOINT_PERIOD = 36  # 0: the breakpoints do not repeat
P_ERROR_EXPONENT = 37  # step-size exponent of the error estimate: Tableau.error_exponent
N_PARAMS = 38

# Indices into the float64 integrator state (resumable between calls).
S_TIME = 0  # as the planar kernel's (the shared driver reads it)
S_E = 1  # e_x, e_y, e_z at 1, 2, 3
S_V = 4  # ė at 4, 5, 6
S_STEP = 7
S_IMPACT_V = 8  # δ̇⁻ of the current contact episode, 0 when out of contact
S_A = 9  # ë at the current point, 9, 10, 11
N_STATE = 12

# Tangent-linear extension: a tangent vector has the components (e (3), ė (3), δ̇⁻) of the
# extended state [m, m/s, m/s per unit]; the control vector is the planar kernel's (T_*).
N_TANGENT = 7

DIRECTIONAL_STEP = 1e-6
"""Size η of the central directional differences (:func:`_acceleration_difference`) in
the tangent norm (positions over the position scale, velocities over the velocity scale)."""

CHANNELS = (
    "ex", "ey", "ez", "vx", "vy", "vz", "ax", "ay", "az", "penetration", "penetration_rate",
    "normal_force", "friction_force", "sliding_velocity", "friction_coefficient",
    "contact_polar_angle", "rim_contact", "load_y", "load_z", "omega_x", "omega_y",
    "omega_z",
)
N_CHANNELS = len(CHANNELS)
# Units and names of the Dataset variables these become: hipstudy.variables (SPATIAL_CHANNELS).


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def penetration(y, p):
    """δ [m] and δ̇ = n·ė [m/s] at the state y = (e, ė) (cap or rim, see
    :func:`hipstudy.physics.spatial.cup_contact`)."""
    delta, nx, ny, nz, _, _, _, _ = cup_contact(
        y[0], y[1], y[2], p[P_POLE_X], p[P_POLE_Y], p[P_POLE_Z], p[P_CLEARANCE],
        p[P_CUP_RADIUS], p[P_HEAD_RADIUS], p[P_COS_OPEN], p[P_SIN_OPEN], p[P_FILLET_RADIUS],
        p[P_BLEND_START], p[P_BLEND_WIDTH], p[P_STIFFNESS_CAP], p[P_STIFFNESS_RIM])
    return delta, nx * y[3] + ny * y[4] + nz * y[5]


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def right_hand_side(t, ex, ey, ez, vx, vy, vz, impact_v, p, knots, values, slopes,
                    load_period, omega_sine, rotations):
    """Acceleration of the head and the contact quantities at one state.

    Returns
    -------
    tuple of float
        ë (3) [m/s^2], δ [m], δ̇ [m/s], f_n [N], |f_t| [N], |v_t| [m/s], μ [-], contact
        polar angle [rad], rim flag, f_y, f_z [N], ω (3) [rad/s]. Out of an episode
        (``impact_v`` = 0) a penetrating state uses its own δ̇ as trial δ̇⁻; δ̇⁻ is floored.
    """
    px = p[P_POLE_X]
    py = p[P_POLE_Y]
    pz = p[P_POLE_Z]
    delta, nx, ny, nz, stiffness, blend, theta, rim = cup_contact(
        ex, ey, ez, px, py, pz, p[P_CLEARANCE], p[P_CUP_RADIUS], p[P_HEAD_RADIUS],
        p[P_COS_OPEN], p[P_SIN_OPEN], p[P_FILLET_RADIUS], p[P_BLEND_START], p[P_BLEND_WIDTH],
        p[P_STIFFNESS_CAP], p[P_STIFFNESS_RIM])
    rate = nx * vx + ny * vy + nz * vz
    fx, fy, _ = profile_at(t, knots, values, slopes, load_period, omega_sine)
    period = p[P_PERIOD]
    fz = 0.0
    if p[P_SEPARATION_RAMP] > 0.0:
        window = swing_window(t, period, p[P_SEPARATION_ON], p[P_SEPARATION_OFF],
                              p[P_SEPARATION_RAMP])
        fz = window * p[P_SEPARATION_STIFFNESS] * (p[P_SEPARATION] - ez)
    wx, wy, wz = head_angular_velocity(t, rotations, period)
    gx = fx
    gy = fy
    gz = fz
    fn = 0.0
    ft = 0.0
    mu = 0.0
    slip = 0.0
    if delta > 0.0:
        iv = trial_impact_rate(impact_v, rate, p[P_IMPACT_FLOOR])
        fn = normal_force(delta, rate, iv, stiffness, p[P_RESTITUTION])
        # f_b = g (P̂ - cos θ n) with cos θ = n·P̂ (zero outside the blend band).
        cos_t = nx * px + ny * py + nz * pz
        gx += blend * (px - cos_t * nx) - fn * nx
        gy += blend * (py - cos_t * ny) - fn * ny
        gz += blend * (pz - cos_t * nz) - fn * nz
        radius = p[P_HEAD_RADIUS]
        # Contact-point velocity ė + ω × (R_j n), its part tangent to the wall.
        cx = vx + radius * (wy * nz - wz * ny)
        cy = vy + radius * (wz * nx - wx * nz)
        cz = vz + radius * (wx * ny - wy * nx)
        cn = cx * nx + cy * ny + cz * nz
        tx = cx - cn * nx
        ty = cy - cn * ny
        tz = cz - cn * nz
        slip = math.sqrt(tx * tx + ty * ty + tz * tz)
        if slip > 0.0:
            mu = friction_coefficient(
                slip, int(p[P_FRICTION_LAW]), p[P_MU_STATIC], p[P_MU_DYNAMIC],
                p[P_STRIBECK_V], p[P_REGULARIZATION_V])
            ft = mu * fn
            scale = ft / slip
            gx -= scale * tx
            gy -= scale * ty
            gz -= scale * tz
    inv_m = 1.0 / p[P_MASS]
    ax = gx * inv_m
    ay = gy * inv_m - p[P_GRAVITY]
    az = gz * inv_m
    return ax, ay, az, delta, rate, fn, ft, slip, mu, theta, rim, fy, fz, wx, wy, wz


@njit(cache=True, nogil=True, error_model="numpy")
def _write_sample(out, row, ts, y, impact_v, p, knots, values, slopes, load_period,
                  omega_sine, rotations):
    (ax, ay, az, delta, rate, fn, ft, slip, mu, theta, rim, fy, fz, wx, wy,
     wz) = right_hand_side(ts, y[0], y[1], y[2], y[3], y[4], y[5], impact_v, p, knots,
                           values, slopes, load_period, omega_sine, rotations)
    for i in range(6):
        out[row, i] = y[i]
    out[row, 6] = ax
    out[row, 7] = ay
    out[row, 8] = az
    out[row, 9] = delta
    out[row, 10] = rate
    out[row, 11] = fn
    out[row, 12] = ft
    out[row, 13] = slip
    out[row, 14] = mu
    out[row, 15] = theta
    out[row, 16] = rim
    out[row, 17] = fy
    out[row, 18] = fz
    out[row, 19] = wx
    out[row, 20] = wy
    out[row, 21] = wz


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _difference_step(w, n_components, control):
    """ε such that ε w has size :data:`DIRECTIONAL_STEP` in the tangent norm (0 if w = 0).

    The first 3 components are positions (over ``control[T_SCALE_POSITION]``), the next
    ``n_components - 3`` velocities (over ``control[T_SCALE_VELOCITY]``).
    """
    inv_q = 1.0 / control[T_SCALE_POSITION]
    inv_v = 1.0 / control[T_SCALE_VELOCITY]
    size = 0.0
    for c in range(n_components):
        size += (w[c] * (inv_q if c < 3 else inv_v)) ** 2
    return DIRECTIONAL_STEP / math.sqrt(size) if size > 0.0 else 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def _acceleration(t, ex, ey, ez, vx, vy, vz, impact_v, p, knots, values, slopes, load_period,
                  omega_sine, rotations):
    """ë (3) [m/s^2] of :func:`right_hand_side`, out of line: the directional differences
    call it, so the right-hand side is compiled once more, not once per difference (inlined
    twice it made the kernel's cold compile 3.5x longer)."""
    ax, ay, az, _, _, _, _, _, _, _, _, _, _, _, _, _ = right_hand_side(
        t, ex, ey, ez, vx, vy, vz, impact_v, p, knots, values, slopes, load_period,
        omega_sine, rotations)
    return ax, ay, az


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _acceleration_difference(t, y, impact_v, w, control, p, knots, values, slopes,
                             load_period, omega_sine, rotations):
    """J·w: the derivative of ë along the extended-state direction w = (e, ė, δ̇⁻).

    Central difference (ë(s + εw) − ë(s − εw)) / (2ε) of :func:`right_hand_side` at time
    ``t``, with ε w of size η = :data:`DIRECTIONAL_STEP` in the tangent norm (positions in
    units of the position scale c, velocities in units of c·2π·1 kHz): up to 5e-11 m and
    3e-7 m/s for the default cup. δ̇⁻ is perturbed only inside an episode (``impact_v`` >
    0; out of one the force does not depend on it and w_δ̇⁻ = 0).

    Errors relative to |J·w|. Truncation: (εw)² |d³ë/dε³| / (6 |dë/dε|). For Hertz
    f ∝ δ^{3/2} that is (εw)²/(24 δ²): 3e-11 at the ISO peak (δ ≈ 2 µm), 1e-8 at
    δ = 0.1 µm, 1e-4 at δ = 1 nm (only the first nanometres of an episode, where f_n is
    below 1e-4 N); for the friction tanh(v/v_ε), (ε w_v)²/(3 v_ε²) ≈ 3e-8 at
    v_ε = 1 mm/s. The switches of the model (cap/rim at θ_c, where δ is C¹ and only its
    curvature jumps; the ends of the C¹ stiffness blend; the onset δ = 0, where f_n is C¹)
    give an O(1) error only for states within εw of them, which a step's stages meet with
    probability ~ εw / (the distance the head moves in a step). Round-off: in the cap
    δ = |e| − c carries ~1e-20 m, the load ~1e-16 of itself, together < 1e-9; on the rim
    δ = R_j + r_e − |e − p| is the difference of millimetre lengths, ~1e-17 m, i.e.
    1e-17 m / (εw) = 2e-7. η = 1e-6 balances that against the truncation (η = 1e-7 was
    measured 1e-5 off on the rim). ``tests/spatial/test_tangent.py`` measures J·w against
    the planar kernel's analytic Jacobian (in-plane states) and Richardson-extrapolated
    differences (3-D states in the cap, the blend band and on the rim).
    """
    eps = _difference_step(w, N_TANGENT, control)
    if eps == 0.0:
        return 0.0, 0.0, 0.0
    iv_step = eps * w[6] if impact_v > 0.0 else 0.0
    apx, apy, apz = _acceleration(
        t, y[0] + eps * w[0], y[1] + eps * w[1], y[2] + eps * w[2], y[3] + eps * w[3],
        y[4] + eps * w[4], y[5] + eps * w[5], impact_v + iv_step, p, knots, values, slopes,
        load_period, omega_sine, rotations)
    amx, amy, amz = _acceleration(
        t, y[0] - eps * w[0], y[1] - eps * w[1], y[2] - eps * w[2], y[3] - eps * w[3],
        y[4] - eps * w[4], y[5] - eps * w[5], impact_v - iv_step, p, knots, values, slopes,
        load_period, omega_sine, rotations)
    inv = 0.5 / eps
    return (apx - amx) * inv, (apy - amy) * inv, (apz - amz) * inv


@njit(cache=True, nogil=True, error_model="numpy")
def _tangent_stage(s, h, t_s, stage_y, impact_v, tab_a, tangent, tangent_stages, w, control,
                   p, knots, values, slopes, load_period, omega_sine, rotations):
    """Stage ``s`` of every tangent vector at the reference stage (``t_s``, ``stage_y``):
    W_s = w + h Σ_j a_sj L_j (in the work row ``w``), L_s = (W_s,ė, J_s W_s)."""
    for i in range(tangent.shape[0]):
        for c in range(N_TANGENT):
            w[c] = tangent[i, c]
        for j in range(s):
            a = tab_a[s, j] * h
            if a != 0.0:
                for c in range(6):
                    w[c] += a * tangent_stages[j, i, c]
        dax, day, daz = _acceleration_difference(t_s, stage_y, impact_v, w, control, p,
                                                 knots, values, slopes, load_period,
                                                 omega_sine, rotations)
        for c in range(3):
            tangent_stages[s, i, c] = w[3 + c]
        tangent_stages[s, i, 3] = dax
        tangent_stages[s, i, 4] = day
        tangent_stages[s, i, 5] = daz


@njit(cache=True, nogil=True, error_model="numpy")
def _contact_normal(ex, ey, ez, p):
    """The contact normal n (3) at eccentricity e (cap or rim, :func:`cup_contact`)."""
    _, nx, ny, nz, _, _, _, _ = cup_contact(
        ex, ey, ez, p[P_POLE_X], p[P_POLE_Y], p[P_POLE_Z], p[P_CLEARANCE], p[P_CUP_RADIUS],
        p[P_HEAD_RADIUS], p[P_COS_OPEN], p[P_SIN_OPEN], p[P_FILLET_RADIUS],
        p[P_BLEND_START], p[P_BLEND_WIDTH], p[P_STIFFNESS_CAP], p[P_STIFFNESS_RIM])
    return nx, ny, nz


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _rate_difference(y, w, control, p):
    """Derivative of δ̇ = n(e)·ė along w = (e, ė) by a central difference (step as in
    :func:`_acceleration_difference`), and n·w_e (n the contact normal at e)."""
    eps = _difference_step(w, 6, control)
    nx, ny, nz = _contact_normal(y[0], y[1], y[2], p)
    if eps == 0.0:
        return 0.0, 0.0
    px, py, pz = _contact_normal(y[0] + eps * w[0], y[1] + eps * w[1], y[2] + eps * w[2], p)
    mx, my, mz = _contact_normal(y[0] - eps * w[0], y[1] - eps * w[1], y[2] - eps * w[2], p)
    plus = px * (y[3] + eps * w[3]) + py * (y[4] + eps * w[4]) + pz * (y[5] + eps * w[5])
    minus = mx * (y[3] - eps * w[3]) + my * (y[4] - eps * w[4]) + mz * (y[5] - eps * w[5])
    return (plus - minus) * (0.5 / eps), nx * w[0] + ny * w[1] + nz * w[2]


@njit(cache=True, nogil=True, error_model="numpy")
def _onset_saltation(y, ax, ay, az, onset_rate, p, control, tangent, w):
    """Map the tangent vectors through the saltation matrix of a contact onset.

    As in the planar kernel (:func:`hipstudy.solver.kernel._onset_saltation`): event
    h(s) = δ(e) = 0 with ∇h = (n, 0, 0) in the cap and on the rim (∂δ/∂e = n for
    δ = |e| − c and, the nearest ring point being stationary, for
    δ = R_j + r_e − |e − p|), ∇h·F⁻ = δ̇ = ``onset_rate`` (the kernel's estimate at δ = 0);
    reset δ̇⁻ := max(n·ė, floor); F⁺ = F⁻ (f_n and the blend force vanish at δ = 0). Only
    the δ̇⁻ row of S differs from the identity: w_δ̇⁻ = Dδ̇·w − (δ̈/δ̇) n·w_e with
    δ̈ = Dδ̇·(ė, ë), Dδ̇ by :func:`_rate_difference`; w_δ̇⁻ = 0 when the floor sets δ̇⁻.
    ``y`` is the accepted step's end, (ax, ay, az) its ë; ``w`` a work row.
    """
    if onset_rate <= p[P_IMPACT_FLOOR]:
        forget_impact_rate(tangent)
        return
    for c in range(3):
        w[c] = y[3 + c]
    w[3] = ax
    w[4] = ay
    w[5] = az
    accel, _ = _rate_difference(y, w, control, p)
    for i in range(tangent.shape[0]):
        rate, nq = _rate_difference(y, tangent[i], control, p)
        tangent[i, 6] = rate - accel / onset_rate * nq


@njit(cache=True, nogil=True, error_model="numpy")
def advance(t_end, step_budget, p, knots, values, slopes, load_period, omega_sine,
            rotations, breakpoints, tab_a, tab_b, tab_e, tab_c, stages, work, state,
            counters, out, tangent, tangent_stages, tangent_work, control, growth):
    """Integrate from ``state`` to ``t_end`` [s] or until ``step_budget`` step attempts.

    With tangent vectors (``tangent`` has rows) it also integrates the tangent-linear
    equations w' = J(t, s) w of the extended state s = (e, ė, δ̇⁻) on the reference's own
    steps and stages, exactly as :func:`hipstudy.solver.kernel.advance` does (see there:
    the tangent vectors' embedded error in the step control, the onset saltation, w_δ̇⁻ = 0
    out of contact, modified Gram-Schmidt renormalisation of the first
    ``control[T_RENORMALISED]`` vectors at the first accepted step at or after
    ``control[T_NEXT_RENORM]`` with the log stretch written to ``growth``), except that
    each stage's J·W is a central directional difference of the right-hand side
    (:func:`_acceleration_difference`: 2 evaluations per vector and stage, not counted in
    ``counters[C_RHS]``, which counts the reference trajectory's).

    Parameters
    ----------
    t_end : float
        End time [s].
    step_budget : int
        Maximum step attempts in this call (the driver loops).
    p : ndarray (N_PARAMS,)
        Model and solver parameters (``P_*``).
    knots, values, slopes, load_period, omega_sine
        The load profile (:func:`hipstudy.physics.gait.profile_at`); its ω is not used.
    rotations : ndarray (3, 2K+1)
        Fourier coefficients of flexion, abduction, internal rotation [rad]
        (:func:`hipstudy.physics.spatial.iso14242_1_rotations`), period ``p[P_PERIOD]``.
    breakpoints : ndarray
        Sorted times [s] the steps land on, repeated with ``p[P_BREAKPOINT_PERIOD]``.
    tab_a, tab_b, tab_e, tab_c : ndarray
        Tableau: coupling matrix, weights, error weights (b - b_embedded), nodes.
    stages : ndarray (n_stages, 6)
        Stage derivatives (work).
    work : ndarray (4, 6)
        Work rows: stage state, new state, error, sample state.
    state : ndarray (N_STATE,)
        Integrator state, updated in place.
    counters : ndarray (N_COUNTERS,) of int64
        Counters and the next output row, updated in place.
    out : ndarray (n_samples, N_CHANNELS)
        Samples on the grid ``row * p[P_SAMPLE_DT]``.
    tangent, tangent_stages, control, growth
        As for :func:`hipstudy.solver.kernel.advance` (the planar kernel's ``T_*`` control
        indices), with N_TANGENT = 7 components (e, ė, δ̇⁻) [m, m/s, m/s per unit] and 6
        stage derivatives.
    tangent_work : ndarray (N_TANGENT,)
        Work row (a tangent stage vector).

    Returns
    -------
    int
        A ``STATUS_*`` code (the planar kernel's).
    """
    n_stages = tab_c.size
    n_out = out.shape[0]
    sample_dt = p[P_SAMPLE_DT]
    rtol, atol_q, atol_v = p[P_RTOL], p[P_ATOL_POS], p[P_ATOL_VEL]
    bp_period = p[P_BREAKPOINT_PERIOD]
    t, h, impact_v = state[S_TIME], state[S_STEP], state[S_IMPACT_V]
    y = state[S_E:S_E + 6]  # a view: e then ė, updated in place on acceptance
    acc = state[S_A:S_A + 3]
    stage_y = work[0]
    new_y = work[1]
    err_y = work[2]
    sample_y = work[3]
    n_vec = tangent.shape[0]
    if counters[C_STARTED] == 0:
        ax, ay, az, _, _, _, _, _, _, _, _, _, _, _, _, _ = right_hand_side(
            t, y[0], y[1], y[2], y[3], y[4], y[5], impact_v, p, knots, values, slopes,
            load_period, omega_sine, rotations)
        counters[C_RHS] += 1
        acc[0] = ax
        acc[1] = ay
        acc[2] = az
        counters[C_STARTED] = 1
        row = counters[C_NEXT_SAMPLE]
        if row < n_out and abs(row * sample_dt - t) <= START_SAMPLE_TOL_S:
            _write_sample(out, row, t, y, impact_v, p, knots, values, slopes, load_period,
                          omega_sine, rotations)
            counters[C_NEXT_SAMPLE] = row + 1
    attempts = 0
    while True:
        status, t, h, h_natural, t_stop, lands, attempts = begin_attempt(
            t, h, t_end, attempts, step_budget, breakpoints, bp_period, p[P_MAX_STEP],
            p[P_MIN_STEP])
        if status != ATTEMPT_GO:
            break
        for i in range(3):
            stages[0, i] = y[3 + i]
            stages[0, 3 + i] = acc[i]
        if n_vec > 0:
            _tangent_stage(0, h, t, y, impact_v, tab_a, tangent, tangent_stages, tangent_work,
                           control, p, knots, values, slopes, load_period, omega_sine,
                           rotations)
        for s in range(1, n_stages):
            for i in range(6):
                stage_y[i] = y[i]
            for j in range(s):
                a = tab_a[s, j] * h
                if a != 0.0:
                    for i in range(6):
                        stage_y[i] += a * stages[j, i]
            sax, say, saz, _, _, _, _, _, _, _, _, _, _, _, _, _ = right_hand_side(
                t + tab_c[s] * h, stage_y[0], stage_y[1], stage_y[2], stage_y[3],
                stage_y[4], stage_y[5], impact_v, p, knots, values, slopes, load_period,
                omega_sine, rotations)
            if n_vec > 0:
                _tangent_stage(s, h, t + tab_c[s] * h, stage_y, impact_v, tab_a, tangent,
                               tangent_stages, tangent_work, control, p, knots, values,
                               slopes, load_period, omega_sine, rotations)
            for i in range(3):
                stages[s, i] = stage_y[3 + i]
            stages[s, 3] = sax
            stages[s, 4] = say
            stages[s, 5] = saz
        counters[C_RHS] += n_stages - 1
        for i in range(6):
            new_y[i] = y[i]
            err_y[i] = 0.0
        for s in range(n_stages):
            b = tab_b[s] * h
            e = tab_e[s] * h
            for i in range(6):
                new_y[i] += b * stages[s, i]
                err_y[i] += e * stages[s, i]
        err = 0.0
        for i in range(6):
            atol = atol_q if i < 3 else atol_v
            err = max(err, abs(err_y[i]) / (atol + rtol * max(abs(y[i]), abs(new_y[i]))))
        status, err, h = judge_error(err, h, p[P_ERROR_EXPONENT], p[P_MIN_STEP], tab_e, tangent,
                                     tangent_stages, control, counters)
        if status == ATTEMPT_RETRY:
            continue
        if status != ATTEMPT_GO:
            break
        new_delta, onset_rate = penetration(new_y, p)
        old_delta, old_rate = penetration(y, p)
        status, h, t_new = judge_contact(t, h, t_stop, lands, old_delta, new_delta, impact_v,
                                         p[P_ONSET_TOL], counters, p[P_MAX_PENETRATION])
        if status == ATTEMPT_RETRY:
            continue
        if status != ATTEMPT_GO:
            break
        old_impact_v = impact_v
        if new_delta > 0.0:
            if impact_v == 0.0:
                if old_delta < 0.0:
                    # δ̇² linear in δ across the step, evaluated at δ = 0 (planar kernel).
                    onset_rate = onset_rate_at_contact(old_delta, new_delta, old_rate,
                                                       onset_rate)
                impact_v = max(onset_rate, p[P_IMPACT_FLOOR])
                counters[C_IMPACTS] += 1
        else:
            impact_v = 0.0
        nax, nay, naz, _, _, _, _, _, _, _, _, _, _, _, _, _ = right_hand_side(
            t_new, new_y[0], new_y[1], new_y[2], new_y[3], new_y[4], new_y[5], impact_v, p,
            knots, values, slopes, load_period, omega_sine, rotations)
        counters[C_RHS] += 1
        if n_vec > 0:
            _tangent_update(h, tab_b, tangent, tangent_stages)
            if impact_v != 0.0 and old_impact_v == 0.0:
                # onset_rate: the estimate of δ̇ at δ = 0, before the floor.
                _onset_saltation(new_y, nax, nay, naz, onset_rate, p, control, tangent,
                                 tangent_work)
            finish_tangent_step(t_new, impact_v, tangent, control, growth)
        row = counters[C_NEXT_SAMPLE]
        sample_iv = old_impact_v if old_impact_v > 0.0 else impact_v
        while row < n_out and row * sample_dt <= t_new + SAMPLE_TOL_S:
            ts = row * sample_dt
            sfrac = (ts - t) / h
            for i in range(3):
                a1 = nax if i == 0 else (nay if i == 1 else naz)
                q, v = _hermite5(sfrac, h, y[i], y[3 + i], acc[i], new_y[i], new_y[3 + i], a1)
                sample_y[i] = q
                sample_y[3 + i] = v
            _write_sample(out, row, ts, sample_y, sample_iv, p, knots, values, slopes,
                          load_period, omega_sine, rotations)
            counters[C_RHS] += 1
            row += 1
        counters[C_NEXT_SAMPLE] = row
        t = t_new
        for i in range(6):
            y[i] = new_y[i]
        acc[0] = nax
        acc[1] = nay
        acc[2] = naz
        counters[C_ACCEPTED] += 1
        h = next_step(h, err, p[P_ERROR_EXPONENT], lands, h_natural)
    state[S_TIME] = t
    state[S_STEP] = h
    state[S_IMPACT_V] = impact_v
    return status


def new_state(position_m, velocity_m_s, t: float = 0.0, first_step_s: float = FIRST_STEP_S
              ) -> np.ndarray:
    """A fresh integrator state at (t, e, ė), out of contact."""
    state = np.zeros(N_STATE)
    state[S_TIME] = t
    state[S_E:S_E + 3] = position_m
    state[S_V:S_V + 3] = velocity_m_s
    state[S_STEP] = first_step_s
    return state
