/*
 * Hand-written C reference of hipstudy's RKF45 kernel (hipstudy/solver/kernel.py), for
 * benchmarks/kernel.py, which compiles it with gcc -O3 at run time and calls it by ctypes.
 *
 * The same algorithm, operation for operation where it matters for round-off: the
 * Fehlberg 4(5) tableau (hard-coded, advancing with the 5th-order weights), the
 * Lankarani-Nikravesh contact with delta_dot^- held per contact episode, Stribeck friction,
 * the periodic cubic-Hermite gait profile with analytic flexion rate, the same error norm
 * and step controller, contact-onset rejection with the secant retry, landing on the
 * profile knots, and the same quintic Hermite dense output with the right-hand side at
 * every sample. Array layouts and index constants are those of kernel.py.
 */
#include <math.h>
#include <stdint.h>
#include "rkf45_common.h"

enum { P_STIFFNESS, P_MASS, P_HEAD_RADIUS, P_CLEARANCE, P_RESTITUTION, P_IMPACT_FLOOR,
       P_ONSET_TOL, P_FRICTION_LAW, P_MU_STATIC, P_MU_DYNAMIC, P_STRIBECK_V,
       P_REGULARIZATION_V, P_GRAVITY, P_RTOL, P_ATOL_POS, P_ATOL_VEL, P_MAX_STEP,
       P_MIN_STEP, P_SAMPLE_DT, P_ERROR_EXPONENT };
enum { S_TIME, S_X, S_Y, S_VX, S_VY, S_STEP, S_IMPACT_V, S_AX, S_AY };
enum { C_ACCEPTED, C_REJECTED, C_RHS, C_IMPACTS, C_NEXT_SAMPLE, C_STARTED };
enum { STATUS_DONE, STATUS_BUDGET, STATUS_MIN_STEP, STATUS_NONFINITE, STATUS_DIVERGED };
#define N_CHANNELS 15
/* Step controller and time tolerances: the constants of the same names in kernel.py. */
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
    const double *p, *knots, *values, *slopes;
    int64_t n;
    double period, omega_sine;
} Model;

typedef struct {
    double ax, ay, delta, delta_rate, fn, ft, mu, vt, fx, fy, omega;
} Rhs;

static inline void profile_at(const Model *m, double t, double *fx, double *fy, double *om) {
    const double *k = m->knots;
    int64_t n = m->n, i;
    double tau = t, s;
    if (m->period > 0.0) tau = k[0] + py_mod(t - k[0], m->period);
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
    *om = h00 * v[2 * n + i] + h10 * d[2 * n + i] + h01 * v[2 * n + i + 1]
          + h11 * d[2 * n + i + 1];
    if (m->omega_sine != 0.0 && m->period > 0.0)
        *om += m->omega_sine * sin(2.0 * M_PI * t / m->period);
}

/* always_inline: gcc 12 -O3 kept rhs out of line (four call sites), returning its struct
 * through memory and computing the outputs a stage does not use: 658 against 508 ns per
 * step inlined (CPU time, default case 0.2 s, no output; benchmarks/spatial_kernel.py). */
static inline __attribute__((always_inline)) Rhs rhs(const Model *m, double t, double x,
                                                     double y, double vx, double vy,
                                                     double impact_v) {
    const double *p = m->p;
    Rhs o;
    double r = sqrt(x * x + y * y), nx, ny;
    if (r > 0.0) {
        nx = x / r;
        ny = y / r;
    } else {
        nx = 0.0;
        ny = 1.0;
    }
    double tx = -ny, ty = nx;
    o.delta = r - p[P_CLEARANCE];
    o.delta_rate = nx * vx + ny * vy;
    profile_at(m, t, &o.fx, &o.fy, &o.omega);
    o.vt = tx * vx + ty * vy + p[P_HEAD_RADIUS] * o.omega;
    o.fn = 0.0;
    o.ft = 0.0;
    o.mu = 0.0;
    if (o.delta > 0.0) {
        double iv = impact_v > 0.0 ? impact_v : o.delta_rate;
        iv = fmax(iv, p[P_IMPACT_FLOOR]);
        double ce = p[P_RESTITUTION];
        double damping = 0.75 * (1.0 - ce * ce) * o.delta_rate / iv;
        double f = p[P_STIFFNESS] * o.delta * sqrt(o.delta) * (1.0 + damping);
        o.fn = f > 0.0 ? f : 0.0;
        o.mu = friction_coefficient(o.vt, (int)p[P_FRICTION_LAW], p[P_MU_STATIC],
                                    p[P_MU_DYNAMIC], p[P_STRIBECK_V], p[P_REGULARIZATION_V]);
        o.ft = o.mu * o.fn;
    }
    double inv_m = 1.0 / p[P_MASS];
    o.ax = (o.fx - o.fn * nx - o.ft * tx) * inv_m;
    o.ay = (o.fy - o.fn * ny - o.ft * ty) * inv_m - p[P_GRAVITY];
    return o;
}

static double next_breakpoint(double t, const double *knots, int64_t n, double period) {
    double eps = KNOT_RTOL * fmax(1.0, fabs(t));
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

static void write_sample(const Model *m, double *row, double ts, double x, double y, double vx,
                         double vy, double impact_v) {
    Rhs o = rhs(m, ts, x, y, vx, vy, impact_v);
    double v[N_CHANNELS] = {x, y, vx, vy, o.ax, o.ay, o.delta, o.delta_rate, o.fn, o.ft, o.mu,
                            o.vt, o.fx, o.fy, o.omega};
    for (int c = 0; c < N_CHANNELS; c++) row[c] = v[c];
}

int hip_advance(double t_end, int64_t step_budget, const double *p, const double *knots,
                int64_t n_knots, const double *values, const double *slopes, double period,
                double omega_sine, double *state, int64_t *counters, double *out,
                int64_t n_out) {
    const Model m = {p, knots, values, slopes, n_knots, period, omega_sine};
    const double sample_dt = p[P_SAMPLE_DT], clearance = p[P_CLEARANCE], rtol = p[P_RTOL];
    const double atol_q = p[P_ATOL_POS], atol_v = p[P_ATOL_VEL];
    const double error_exponent = p[P_ERROR_EXPONENT]; /* -1/5 for Fehlberg 4(5) */
    double t = state[S_TIME], x = state[S_X], y = state[S_Y], vx = state[S_VX],
           vy = state[S_VY], h = state[S_STEP], impact_v = state[S_IMPACT_V];
    if (counters[C_STARTED] == 0) {
        Rhs o = rhs(&m, t, x, y, vx, vy, impact_v);
        counters[C_RHS] += 1;
        state[S_AX] = o.ax;
        state[S_AY] = o.ay;
        counters[C_STARTED] = 1;
        int64_t row = counters[C_NEXT_SAMPLE];
        if (row < n_out && fabs(row * sample_dt - t) <= START_SAMPLE_TOL_S) {
            write_sample(&m, out + row * N_CHANNELS, t, x, y, vx, vy, impact_v);
            counters[C_NEXT_SAMPLE] = row + 1;
        }
    }
    double ax = state[S_AX], ay = state[S_AY];
    int status = STATUS_BUDGET;
    int64_t attempts = 0;
    double k[6][4];
    for (;;) {
        if (t >= t_end) {
            status = STATUS_DONE;
            break;
        }
        if (attempts >= step_budget) break;
        attempts++;
        h = fmin(h, p[P_MAX_STEP]);
        double t_stop = fmin(t_end, next_breakpoint(t, knots, n_knots, period));
        int lands = 0;
        double h_natural = h; /* restored after a step shortened to land on t_stop */
        if (t + h >= t_stop - LAND_RTOL * fmax(1.0, fabs(t))) {
            h = t_stop - t;
            lands = 1;
            if (h <= SNAP_RTOL * fmax(1.0, fabs(t))) { /* there up to round-off: snap */
                t = t_stop;
                h = h_natural;
                continue;
            }
        }
        if (h < p[P_MIN_STEP] && !lands) {
            status = STATUS_MIN_STEP;
            break;
        }
        k[0][0] = vx; k[0][1] = vy; k[0][2] = ax; k[0][3] = ay;
        /* Stage sums in the kernel's order: start from the state, add a_sj h k_j for j < s. */
        for (int s = 1; s < 6; s++) {
            double sx = x, sy = y, svx = vx, svy = vy;
            for (int j = 0; j < s; j++) {
                double aj = A[s][j] * h;
                sx += aj * k[j][0];
                sy += aj * k[j][1];
                svx += aj * k[j][2];
                svy += aj * k[j][3];
            }
            Rhs o = rhs(&m, t + C[s] * h, sx, sy, svx, svy, impact_v);
            k[s][0] = svx; k[s][1] = svy; k[s][2] = o.ax; k[s][3] = o.ay;
        }
        counters[C_RHS] += 5;
        double x_new = x, y_new = y, vx_new = vx, vy_new = vy;
        double ex = 0.0, ey = 0.0, evx = 0.0, evy = 0.0;
        for (int s = 0; s < 6; s++) {
            double b = B[s] * h, e = E[s] * h;
            x_new += b * k[s][0];
            y_new += b * k[s][1];
            vx_new += b * k[s][2];
            vy_new += b * k[s][3];
            ex += e * k[s][0];
            ey += e * k[s][1];
            evx += e * k[s][2];
            evy += e * k[s][3];
        }
        double err = fmax(fmax(fabs(ex) / (atol_q + rtol * fmax(fabs(x), fabs(x_new))),
                               fabs(ey) / (atol_q + rtol * fmax(fabs(y), fabs(y_new)))),
                          fmax(fabs(evx) / (atol_v + rtol * fmax(fabs(vx), fabs(vx_new))),
                               fabs(evy) / (atol_v + rtol * fmax(fabs(vy), fabs(vy_new)))));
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
            h *= fmax(STEP_MIN_FACTOR, STEP_SAFETY * pow(err, error_exponent));
            counters[C_REJECTED]++;
            continue;
        }
        double new_delta = sqrt(x_new * x_new + y_new * y_new) - clearance;
        double old_delta = sqrt(x * x + y * y) - clearance;
        if (impact_v == 0.0 && new_delta > p[P_ONSET_TOL]) {
            double target = 0.5 * p[P_ONSET_TOL];
            double frac = old_delta < 0.0 ? (target - old_delta) / (new_delta - old_delta) : 0.5;
            h *= fmin(ONSET_RETRY_MAX_FACTOR, fmax(ONSET_RETRY_MIN_FACTOR, frac));
            counters[C_REJECTED]++;
            continue;
        }
        if (new_delta > clearance) {
            status = STATUS_DIVERGED;
            break;
        }
        double t_new = lands ? t_stop : t + h;
        double old_impact_v = impact_v;
        if (new_delta > 0.0) {
            if (impact_v == 0.0) {
                double n_r = sqrt(x_new * x_new + y_new * y_new);
                double onset_rate = (x_new * vx_new + y_new * vy_new) / n_r;
                double old_r = old_delta + clearance;
                if (old_delta < 0.0 && old_r > 0.0) {
                    /* rate^2 linear in delta across the step, evaluated at delta = 0 */
                    double old_rate = (x * vx + y * vy) / old_r;
                    double frac = -old_delta / (new_delta - old_delta);
                    double onset_sq = old_rate * old_rate
                                      + frac * (onset_rate * onset_rate - old_rate * old_rate);
                    onset_rate = onset_sq > 0.0 ? sqrt(onset_sq) : 0.0;
                }
                impact_v = fmax(onset_rate, p[P_IMPACT_FLOOR]);
                counters[C_IMPACTS]++;
            }
        } else {
            impact_v = 0.0;
        }
        Rhs o = rhs(&m, t_new, x_new, y_new, vx_new, vy_new, impact_v);
        double ax_new = o.ax, ay_new = o.ay;
        counters[C_RHS]++;
        int64_t row = counters[C_NEXT_SAMPLE];
        double sample_iv = old_impact_v > 0.0 ? old_impact_v : impact_v;
        while (row < n_out && row * sample_dt <= t_new + SAMPLE_TOL_S) {
            double ts = row * sample_dt, sfrac = (ts - t) / h, qx, qvx, qy, qvy;
            hermite5(sfrac, h, x, vx, ax, x_new, vx_new, ax_new, &qx, &qvx);
            hermite5(sfrac, h, y, vy, ay, y_new, vy_new, ay_new, &qy, &qvy);
            write_sample(&m, out + row * N_CHANNELS, ts, qx, qy, qvx, qvy, sample_iv);
            counters[C_RHS]++;
            row++;
        }
        counters[C_NEXT_SAMPLE] = row;
        t = t_new;
        x = x_new; y = y_new; vx = vx_new; vy = vy_new; ax = ax_new; ay = ay_new;
        counters[C_ACCEPTED]++;
        h *= err > NEGLIGIBLE_ERROR ? fmin(STEP_MAX_FACTOR, STEP_SAFETY * pow(err, error_exponent))
                                     : STEP_MAX_FACTOR;
        if (lands) h = fmax(h, h_natural);
    }
    state[S_TIME] = t; state[S_X] = x; state[S_Y] = y; state[S_VX] = vx; state[S_VY] = vy;
    state[S_STEP] = h; state[S_IMPACT_V] = impact_v; state[S_AX] = ax; state[S_AY] = ay;
    return status;
}
