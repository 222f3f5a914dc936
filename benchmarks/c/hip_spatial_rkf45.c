/*
 * Hand-written C reference of hipstudy's spatial RKF45 kernel
 * (hipstudy/solver/spatial_kernel.py, its plain path: no tangent vectors), for
 * benchmarks/spatial_kernel.py, which compiles it with gcc (the flags of
 * benchmarks/kernel.py) at run time and calls it by ctypes; tests/solver/test_c_mirror.py
 * checks that it takes the numba kernel's steps and writes its samples bit for bit.
 *
 * The same algorithm, operation for operation where it matters for round-off: the
 * Fehlberg 4(5) tableau (hard-coded, advancing with the 5th-order weights); the cap-and-rim
 * contact of hipstudy.physics.spatial.cup_contact (sphere in cap, rim torus, C1 stiffness
 * blend with its polar force); Lankarani-Nikravesh f_n with delta_dot^- held per episode;
 * Stribeck friction on the 3-D sliding velocity e_dot + omega x (R_j n); omega from the
 * Fourier series of the three ISO 14242-1 Cardan angles; the periodic cubic-Hermite load
 * profile; the ISO 14242-4 microseparation spring and its raised-cosine window; the same
 * error norm and step controller, contact-onset rejection with the secant retry, landing
 * on the breakpoints, and the quintic Hermite dense output with the right-hand side at
 * every sample. Python's min/max are written as pmin/pmax (the operand order numba
 * evaluates), Python's float % as py_mod. Array layouts and index constants are those of
 * spatial_kernel.py.
 */
#include <math.h>
#include <stdint.h>
#include "rkf45_common.h"

enum { P_STIFFNESS_CAP, P_STIFFNESS_RIM, P_MASS, P_HEAD_RADIUS, P_CUP_RADIUS, P_CLEARANCE,
       P_FILLET_RADIUS, P_COS_OPEN, P_SIN_OPEN, P_BLEND_START, P_BLEND_WIDTH, P_POLE_X,
       P_POLE_Y, P_POLE_Z, P_RESTITUTION, P_IMPACT_FLOOR, P_ONSET_TOL, P_FRICTION_LAW,
       P_MU_STATIC, P_MU_DYNAMIC, P_STRIBECK_V, P_REGULARIZATION_V, P_GRAVITY, P_RTOL,
       P_ATOL_POS, P_ATOL_VEL, P_MAX_STEP, P_MIN_STEP, P_SAMPLE_DT, P_MAX_PENETRATION,
       P_PERIOD, P_SEPARATION, P_SEPARATION_STIFFNESS, P_SEPARATION_ON, P_SEPARATION_OFF,
       P_SEPARATION_RAMP, P_BREAKPOINT_PERIOD };
enum { S_TIME = 0, S_E = 1, S_V = 4, S_STEP = 7, S_IMPACT_V = 8, S_A = 9 };
enum { C_ACCEPTED, C_REJECTED, C_RHS, C_IMPACTS, C_NEXT_SAMPLE, C_STARTED };
enum { STATUS_DONE, STATUS_BUDGET, STATUS_MIN_STEP, STATUS_NONFINITE, STATUS_DIVERGED };
#define N_CHANNELS 22
/* Step controller and time tolerances: the constants of the same names in kernel.py. */
#define ERROR_EXPONENT (-0.2)
#define STEP_SAFETY 0.9
#define STEP_MIN_FACTOR 0.2
#define STEP_MAX_FACTOR 5.0
#define NEGLIGIBLE_ERROR 1e-10
#define NONFINITE_FACTOR 0.1
#define ONSET_RETRY_MIN_FACTOR 0.05
#define ONSET_RETRY_MAX_FACTOR 0.9
#define KNOT_RTOL 1e-12
#define START_SAMPLE_TOL_S 1e-12
#define LAND_RTOL 1e-14
#define SNAP_RTOL 1e-15
#define SAMPLE_TOL_S 1e-13

typedef struct {
    const double *p, *knots, *values, *slopes, *rotations;
    int64_t n, n_coef;
    double load_period;
} Model;

typedef struct {
    double delta, nx, ny, nz, stiffness, blend, theta, rim;
} Contact;

typedef struct {
    double ax, ay, az, delta, rate, fn, ft, slip, mu, theta, rim, fy, fz, wx, wy, wz;
} Rhs;

/* Python's max(a, b) and min(a, b) as numba compiles them: b if b > a (b < a) else a. */
static inline double pmax(double a, double b) { return b > a ? b : a; }
static inline double pmin(double a, double b) { return b < a ? b : a; }

/* The load (f_x, f_y) of hipstudy.physics.gait.profile_at (its omega is not used here). */
static inline void load_at(const Model *m, double t, double *fx, double *fy) {
    const double *k = m->knots;
    int64_t n = m->n, i;
    double tau = t, s;
    if (m->load_period > 0.0) tau = k[0] + py_mod(t - k[0], m->load_period);
    if (tau <= k[0]) {
        i = 0;
        s = 0.0;
    } else if (tau >= k[n - 1]) {
        i = n - 2;
        s = 1.0;
    } else {
        int64_t lo = 0, hi = n; /* first index with k[idx] > tau (searchsorted right) */
        while (lo < hi) {
            int64_t mid = (lo + hi) / 2;
            if (k[mid] <= tau) lo = mid + 1; else hi = mid;
        }
        i = lo - 1;
        s = (tau - k[i]) / (k[i + 1] - k[i]);
    }
    double h = k[i + 1] - k[i];
    double s2 = s * s, s3 = s2 * s;
    double h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    double h10 = (s3 - 2.0 * s2 + s) * h;
    double h01 = -2.0 * s3 + 3.0 * s2;
    double h11 = (s3 - s2) * h;
    const double *v = m->values, *d = m->slopes;
    *fx = h00 * v[i] + h10 * d[i] + h01 * v[i + 1] + h11 * d[i + 1];
    *fy = h00 * v[n + i] + h10 * d[n + i] + h01 * v[n + i + 1] + h11 * d[n + i + 1];
}

/* Head angular velocity in the pelvis frame (head_angular_velocity): the three Fourier
 * rows (angle and rate, fourier_angle) from one cosine/sine pair of omega t. */
static inline void angular_velocity(const Model *m, double t, double *wx, double *wy,
                                    double *wz) {
    const double *coef = m->rotations;
    int64_t cols = m->n_coef, n = (cols - 1) / 2;
    double w = 2.0 * M_PI / m->p[P_PERIOD];
    double c1 = cos(w * t), s1 = sin(w * t);
    /* The harmonics cos k wt, sin k wt are the same for the three rows: one recurrence. */
    double angle[3] = {coef[0], coef[cols], coef[2 * cols]}, rate[3] = {0.0, 0.0, 0.0};
    double ck = 1.0, sk = 0.0;
    for (int64_t k = 1; k <= n; k++) {
        double ck_new = ck * c1 - sk * s1;
        sk = sk * c1 + ck * s1;
        ck = ck_new;
        double kw = (double)k * w;
        for (int row = 0; row < 3; row++) {
            double a = coef[row * cols + k], b = coef[row * cols + n + k];
            angle[row] += a * ck + b * sk;
            rate[row] += kw * (b * ck - a * sk);
        }
    }
    double fe = angle[0], aa = angle[1];
    double fe_rate = rate[0], aa_rate = rate[1], ie_rate = rate[2];
    if (aa_rate == 0.0 && ie_rate == 0.0) {
        *wx = 0.0;
        *wy = 0.0;
        *wz = fe_rate;
        return;
    }
    double cf = cos(fe), sf = sin(fe), ca = cos(aa), sa = sin(aa);
    *wx = -aa_rate * cf - ie_rate * sf * ca;
    *wy = -aa_rate * sf + ie_rate * cf * ca;
    *wz = fe_rate - ie_rate * sa;
}

/* ISO 14242-4 separation window (swing_window). */
static inline double swing_window(double t, double period, double on, double off,
                                  double ramp) {
    if (ramp <= 0.0) return 0.0;
    double phase = py_mod(t / period, 1.0);
    if (phase <= on || phase >= off) return 0.0;
    if (phase < on + ramp) return 0.5 - 0.5 * cos(M_PI * (phase - on) / ramp);
    if (phase > off - ramp) return 0.5 - 0.5 * cos(M_PI * (off - phase) / ramp);
    return 1.0;
}

/* Penetration, normal, stiffness, blend force, contact polar angle and rim flag of the
 * head at eccentricity e (hipstudy.physics.spatial.cup_contact). */
/* always_inline (here and on rhs): gcc then drops the outputs a stage does not use; as
 * out-of-line calls returning structs through memory they cost ~5 % per step. */
#define INLINE static inline __attribute__((always_inline))

INLINE Contact cup_contact(const double *p, double ex, double ey, double ez) {
    const double px = p[P_POLE_X], py = p[P_POLE_Y], pz = p[P_POLE_Z];
    Contact o;
    double r = sqrt(ex * ex + ey * ey + ez * ez), nx, ny, nz;
    if (r > 0.0) {
        nx = ex / r;
        ny = ey / r;
        nz = ez / r;
    } else {
        nx = px;
        ny = py;
        nz = pz;
    }
    double cos_t = pmin(1.0, pmax(-1.0, nx * px + ny * py + nz * pz));
    if (cos_t >= p[P_COS_OPEN]) { /* the cap */
        const double width = p[P_BLEND_WIDTH], start = p[P_BLEND_START];
        const double k_cap = p[P_STIFFNESS_CAP], k_rim = p[P_STIFFNESS_RIM];
        o.delta = r - p[P_CLEARANCE];
        o.theta = acos(cos_t);
        o.stiffness = k_cap;
        o.blend = 0.0;
        if (width > 0.0 && o.theta > start && o.delta > 0.0) {
            double s = (o.theta - start) / width, ramp, slope;
            if (s <= 0.0) {
                ramp = 0.0;
                slope = 0.0;
            } else if (s >= 1.0) {
                ramp = 1.0;
                slope = 0.0;
            } else {
                ramp = s * s * (3.0 - 2.0 * s);
                slope = 6.0 * s * (1.0 - s);
            }
            o.stiffness = k_cap + (k_rim - k_cap) * ramp;
            double sin_t = sqrt(pmax(0.0, 1.0 - cos_t * cos_t));
            if (sin_t > 0.0) {
                double dk = (k_rim - k_cap) * slope / width;
                o.blend = 0.4 * o.delta * o.delta * sqrt(o.delta) * dk / (r * sin_t);
            }
        }
        o.nx = nx;
        o.ny = ny;
        o.nz = nz;
        o.rim = 0.0;
        return o;
    }
    /* The rim: the nearest point of the fillet's tube-centre circle, in e's meridian. */
    double along = ex * px + ey * py + ez * pz;
    double wx = ex - along * px, wy = ey - along * py, wz = ez - along * pz;
    double w = sqrt(wx * wx + wy * wy + wz * wz);
    if (w > 0.0) {
        wx /= w;
        wy /= w;
        wz /= w;
    } else { /* e on the axis beyond the mouth: any rim point is as near (_perpendicular) */
        double ux, uy, uz;
        if (fabs(px) < 0.9) {
            ux = 0.0; uy = pz; uz = -py;
        } else {
            ux = -pz; uy = 0.0; uz = px;
        }
        double norm = sqrt(ux * ux + uy * uy + uz * uz);
        wx = ux / norm;
        wy = uy / norm;
        wz = uz / norm;
    }
    const double fillet = p[P_FILLET_RADIUS];
    const double ring = p[P_CUP_RADIUS] + fillet;
    const double co = p[P_COS_OPEN], so = p[P_SIN_OPEN];
    double cx = ring * (co * px + so * wx), cy = ring * (co * py + so * wy),
           cz = ring * (co * pz + so * wz);
    double dx = cx - ex, dy = cy - ey, dz = cz - ez;
    double dist = sqrt(dx * dx + dy * dy + dz * dz);
    o.nx = dx / dist;
    o.ny = dy / dist;
    o.nz = dz / dist;
    o.delta = p[P_HEAD_RADIUS] + fillet - dist;
    double qx = cx - fillet * o.nx, qy = cy - fillet * o.ny, qz = cz - fillet * o.nz;
    double q = sqrt(qx * qx + qy * qy + qz * qz);
    o.theta = acos(pmin(1.0, pmax(-1.0, (qx * px + qy * py + qz * pz) / q)));
    o.stiffness = p[P_STIFFNESS_RIM];
    o.blend = 0.0;
    o.rim = 1.0;
    return o;
}

INLINE Rhs rhs(const Model *m, double t, double ex, double ey, double ez, double vx, double vy,
               double vz, double impact_v) {
    const double *p = m->p;
    const double px = p[P_POLE_X], py = p[P_POLE_Y], pz = p[P_POLE_Z];
    Rhs o;
    Contact k = cup_contact(p, ex, ey, ez);
    double nx = k.nx, ny = k.ny, nz = k.nz;
    o.delta = k.delta;
    o.theta = k.theta;
    o.rim = k.rim;
    o.rate = nx * vx + ny * vy + nz * vz;
    double fx, fy;
    load_at(m, t, &fx, &fy);
    double fz = 0.0;
    if (p[P_SEPARATION_RAMP] > 0.0) {
        double window = swing_window(t, p[P_PERIOD], p[P_SEPARATION_ON], p[P_SEPARATION_OFF],
                                     p[P_SEPARATION_RAMP]);
        fz = window * p[P_SEPARATION_STIFFNESS] * (p[P_SEPARATION] - ez);
    }
    angular_velocity(m, t, &o.wx, &o.wy, &o.wz);
    double gx = fx, gy = fy, gz = fz;
    o.fn = 0.0;
    o.ft = 0.0;
    o.mu = 0.0;
    o.slip = 0.0;
    if (k.delta > 0.0) {
        double iv = impact_v > 0.0 ? impact_v : o.rate;
        iv = pmax(iv, p[P_IMPACT_FLOOR]);
        double ce = p[P_RESTITUTION];
        double damping = 0.75 * (1.0 - ce * ce) * o.rate / iv;
        double f = k.stiffness * k.delta * sqrt(k.delta) * (1.0 + damping);
        o.fn = f > 0.0 ? f : 0.0;
        /* f_b = g (P - cos(theta) n), zero outside the blend band. */
        double cos_t = nx * px + ny * py + nz * pz;
        gx += k.blend * (px - cos_t * nx) - o.fn * nx;
        gy += k.blend * (py - cos_t * ny) - o.fn * ny;
        gz += k.blend * (pz - cos_t * nz) - o.fn * nz;
        double radius = p[P_HEAD_RADIUS];
        /* Contact-point velocity e_dot + omega x (R_j n), its part tangent to the wall. */
        double cx = vx + radius * (o.wy * nz - o.wz * ny);
        double cy = vy + radius * (o.wz * nx - o.wx * nz);
        double cz = vz + radius * (o.wx * ny - o.wy * nx);
        double cn = cx * nx + cy * ny + cz * nz;
        double tx = cx - cn * nx, ty = cy - cn * ny, tz = cz - cn * nz;
        o.slip = sqrt(tx * tx + ty * ty + tz * tz);
        if (o.slip > 0.0) {
            o.mu = friction_coefficient(o.slip, (int)p[P_FRICTION_LAW], p[P_MU_STATIC],
                                        p[P_MU_DYNAMIC], p[P_STRIBECK_V],
                                        p[P_REGULARIZATION_V]);
            o.ft = o.mu * o.fn;
            double scale = o.ft / o.slip;
            gx -= scale * tx;
            gy -= scale * ty;
            gz -= scale * tz;
        }
    }
    double inv_m = 1.0 / p[P_MASS];
    o.ax = gx * inv_m;
    o.ay = gy * inv_m - p[P_GRAVITY];
    o.az = gz * inv_m;
    o.fy = fy;
    o.fz = fz;
    return o;
}

static double next_breakpoint(double t, const double *knots, int64_t n, double period) {
    double eps = KNOT_RTOL * pmax(1.0, fabs(t));
    if (period > 0.0) {
        double base = knots[0] + floor((t - knots[0]) / period) * period;
        for (int k = 0; k < 2; k++)
            for (int64_t i = 0; i < n; i++) {
                double tb = base + k * period + (knots[i] - knots[0]);
                if (tb > t + eps) return tb;
            }
        return INFINITY;
    }
    for (int64_t i = 0; i < n; i++)
        if (knots[i] > t + eps) return knots[i];
    return INFINITY;
}

static void write_sample(const Model *m, double *row, double ts, const double *y,
                         double impact_v) {
    Rhs o = rhs(m, ts, y[0], y[1], y[2], y[3], y[4], y[5], impact_v);
    double v[N_CHANNELS] = {y[0], y[1], y[2], y[3], y[4], y[5], o.ax, o.ay, o.az, o.delta,
                            o.rate, o.fn, o.ft, o.slip, o.mu, o.theta, o.rim, o.fy, o.fz,
                            o.wx, o.wy, o.wz};
    for (int c = 0; c < N_CHANNELS; c++) row[c] = v[c];
}

/* Contact penetration delta and its rate n . e_dot at a state (penetration). */
static inline void penetration(const double *p, const double *y, double *delta,
                               double *rate) {
    Contact k = cup_contact(p, y[0], y[1], y[2]);
    *delta = k.delta;
    *rate = k.nx * y[3] + k.ny * y[4] + k.nz * y[5];
}

int hip_spatial_advance(double t_end, int64_t step_budget, const double *p,
                        const double *knots, int64_t n_knots, const double *values,
                        const double *slopes, double load_period, const double *rotations,
                        int64_t n_coef, const double *breakpoints, int64_t n_breakpoints,
                        double *state, int64_t *counters, double *out, int64_t n_out) {
    const Model m = {p, knots, values, slopes, rotations, n_knots, n_coef, load_period};
    const double sample_dt = p[P_SAMPLE_DT], rtol = p[P_RTOL];
    const double atol_q = p[P_ATOL_POS], atol_v = p[P_ATOL_VEL];
    const double bp_period = p[P_BREAKPOINT_PERIOD];
    double t = state[S_TIME], h = state[S_STEP], impact_v = state[S_IMPACT_V];
    double y[6], acc[3];
    for (int i = 0; i < 6; i++) y[i] = state[S_E + i];
    if (counters[C_STARTED] == 0) {
        Rhs o = rhs(&m, t, y[0], y[1], y[2], y[3], y[4], y[5], impact_v);
        counters[C_RHS] += 1;
        state[S_A] = o.ax;
        state[S_A + 1] = o.ay;
        state[S_A + 2] = o.az;
        counters[C_STARTED] = 1;
        int64_t row = counters[C_NEXT_SAMPLE];
        if (row < n_out && fabs(row * sample_dt - t) <= START_SAMPLE_TOL_S) {
            write_sample(&m, out + row * N_CHANNELS, t, y, impact_v);
            counters[C_NEXT_SAMPLE] = row + 1;
        }
    }
    for (int i = 0; i < 3; i++) acc[i] = state[S_A + i];
    int status = STATUS_BUDGET;
    int64_t attempts = 0;
    double k[6][6], stage_y[6], new_y[6], err_y[6], sample_y[6];
    for (;;) {
        if (t >= t_end) {
            status = STATUS_DONE;
            break;
        }
        if (attempts >= step_budget) break;
        attempts++;
        h = pmin(h, p[P_MAX_STEP]);
        double t_stop = pmin(t_end, next_breakpoint(t, breakpoints, n_breakpoints, bp_period));
        double h_natural = h; /* restored after a step shortened to land on t_stop */
        int lands = 0;
        double scale_t = pmax(1.0, fabs(t));
        if (t + h >= t_stop - LAND_RTOL * scale_t) { /* land_step */
            double h_land = t_stop - t;
            if (h_land <= SNAP_RTOL * scale_t) { /* there up to round-off: snap */
                t = t_stop;
                continue;
            }
            h = h_land;
            lands = 1;
        }
        if (h < p[P_MIN_STEP] && !lands) {
            status = STATUS_MIN_STEP;
            break;
        }
        for (int i = 0; i < 3; i++) {
            k[0][i] = y[3 + i];
            k[0][3 + i] = acc[i];
        }
        /* Stage sums in the kernel's order: start from the state, add a_sj h k_j for j < s. */
        for (int s = 1; s < 6; s++) {
            for (int i = 0; i < 6; i++) stage_y[i] = y[i];
            for (int j = 0; j < s; j++) {
                double a = A[s][j] * h;
                if (a != 0.0)
                    for (int i = 0; i < 6; i++) stage_y[i] += a * k[j][i];
            }
            Rhs o = rhs(&m, t + C[s] * h, stage_y[0], stage_y[1], stage_y[2], stage_y[3],
                        stage_y[4], stage_y[5], impact_v);
            for (int i = 0; i < 3; i++) k[s][i] = stage_y[3 + i];
            k[s][3] = o.ax;
            k[s][4] = o.ay;
            k[s][5] = o.az;
        }
        counters[C_RHS] += 5;
        for (int i = 0; i < 6; i++) {
            new_y[i] = y[i];
            err_y[i] = 0.0;
        }
        for (int s = 0; s < 6; s++) {
            double b = B[s] * h, e = E[s] * h;
            for (int i = 0; i < 6; i++) {
                new_y[i] += b * k[s][i];
                err_y[i] += e * k[s][i];
            }
        }
        double err = 0.0;
        for (int i = 0; i < 6; i++) {
            double atol = i < 3 ? atol_q : atol_v;
            err = pmax(err, fabs(err_y[i]) / (atol + rtol * pmax(fabs(y[i]), fabs(new_y[i]))));
        }
        if (!isfinite(err)) {
            if (h <= p[P_MIN_STEP]) {
                status = STATUS_NONFINITE;
                break;
            }
            h *= NONFINITE_FACTOR;
            counters[C_REJECTED]++;
            continue;
        }
        if (err > 1.0) {
            h *= pmax(STEP_MIN_FACTOR, STEP_SAFETY * pow(err, ERROR_EXPONENT));
            counters[C_REJECTED]++;
            continue;
        }
        double new_delta, onset_rate, old_delta, old_rate;
        penetration(p, new_y, &new_delta, &onset_rate);
        penetration(p, y, &old_delta, &old_rate);
        if (impact_v == 0.0 && new_delta > p[P_ONSET_TOL]) {
            double target = 0.5 * p[P_ONSET_TOL];
            double frac = old_delta < 0.0 ? (target - old_delta) / (new_delta - old_delta) : 0.5;
            h *= pmin(ONSET_RETRY_MAX_FACTOR, pmax(ONSET_RETRY_MIN_FACTOR, frac));
            counters[C_REJECTED]++;
            continue;
        }
        if (new_delta > p[P_MAX_PENETRATION]) {
            status = STATUS_DIVERGED;
            break;
        }
        double t_new = lands ? t_stop : t + h;
        double old_impact_v = impact_v;
        if (new_delta > 0.0) {
            if (impact_v == 0.0) {
                if (old_delta < 0.0) {
                    /* rate^2 linear in delta across the step, evaluated at delta = 0 */
                    double frac = -old_delta / (new_delta - old_delta);
                    double onset_sq = old_rate * old_rate
                                      + frac * (onset_rate * onset_rate - old_rate * old_rate);
                    onset_rate = onset_sq > 0.0 ? sqrt(onset_sq) : 0.0;
                }
                impact_v = pmax(onset_rate, p[P_IMPACT_FLOOR]);
                counters[C_IMPACTS]++;
            }
        } else {
            impact_v = 0.0;
        }
        Rhs o = rhs(&m, t_new, new_y[0], new_y[1], new_y[2], new_y[3], new_y[4], new_y[5],
                    impact_v);
        double new_acc[3] = {o.ax, o.ay, o.az};
        counters[C_RHS]++;
        int64_t row = counters[C_NEXT_SAMPLE];
        double sample_iv = old_impact_v > 0.0 ? old_impact_v : impact_v;
        while (row < n_out && row * sample_dt <= t_new + SAMPLE_TOL_S) {
            double ts = row * sample_dt, sfrac = (ts - t) / h;
            for (int i = 0; i < 3; i++)
                hermite5(sfrac, h, y[i], y[3 + i], acc[i], new_y[i], new_y[3 + i], new_acc[i],
                         &sample_y[i], &sample_y[3 + i]);
            write_sample(&m, out + row * N_CHANNELS, ts, sample_y, sample_iv);
            counters[C_RHS]++;
            row++;
        }
        counters[C_NEXT_SAMPLE] = row;
        t = t_new;
        for (int i = 0; i < 6; i++) y[i] = new_y[i];
        for (int i = 0; i < 3; i++) acc[i] = new_acc[i];
        counters[C_ACCEPTED]++;
        h *= err > NEGLIGIBLE_ERROR ? pmin(STEP_MAX_FACTOR, STEP_SAFETY * pow(err, ERROR_EXPONENT))
                                     : STEP_MAX_FACTOR;
        if (lands) h = pmax(h, h_natural);
    }
    state[S_TIME] = t;
    state[S_STEP] = h;
    state[S_IMPACT_V] = impact_v;
    for (int i = 0; i < 6; i++) state[S_E + i] = y[i];
    for (int i = 0; i < 3; i++) state[S_A + i] = acc[i];
    return status;
}
