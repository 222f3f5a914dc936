/* Shared by the planar and the spatial C versions (hip_rkf45.c, hip_spatial_rkf45.c):
   Python's float modulo, the friction law, the quintic Hermite dense output and the
   Fehlberg 4(5) tableau, written as the numba kernels have them (hipstudy/solver/kernel.py,
   hipstudy/physics/friction.py, hipstudy/solver/tableaux.py). */
#ifndef HIP_RKF45_COMMON_H
#define HIP_RKF45_COMMON_H

#include <math.h>

/* Python's float modulo (result has the sign of the divisor). */
static inline double py_mod(double a, double b) {
    double r = fmod(a, b);
    if (r != 0.0 && ((r < 0.0) != (b < 0.0))) r += b;
    return r;
}

static inline double friction_coefficient(double v, int law, double mu_s, double mu_d,
                                          double v_s, double v_eps) {
    if (law == 0) return 0.0;
    double direction = tanh(v / v_eps);
    if (law == 1) return mu_d * direction;
    double ratio = v / v_s;
    return (mu_d + (mu_s - mu_d) * exp(-ratio * ratio)) * direction;
}

static inline void hermite5(double s, double h, double q0, double v0, double a0, double q1,
                            double v1, double a1, double *q, double *v) {
    double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
    double h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5;
    double h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
    double h2 = 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5);
    double h3 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
    double h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
    double h5 = 0.5 * (s3 - 2.0 * s4 + s5);
    double d0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4;
    double d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4;
    double d2 = 0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4);
    double d3 = 30.0 * s2 - 60.0 * s3 + 30.0 * s4;
    double d4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4;
    double d5 = 0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4);
    *q = h0 * q0 + h1 * h * v0 + h2 * h * h * a0 + h3 * q1 + h4 * h * v1 + h5 * h * h * a1;
    *v = (d0 * q0 + d3 * q1) / h + d1 * v0 + d4 * v1 + h * (d2 * a0 + d5 * a1);
}

/* Fehlberg 4(5): nodes, coupling, 5th-order weights, error weights b - b_embedded. */
static const double A[6][5] = {
    {0.0, 0.0, 0.0, 0.0, 0.0},
    {1.0 / 4, 0.0, 0.0, 0.0, 0.0},
    {3.0 / 32, 9.0 / 32, 0.0, 0.0, 0.0},
    {1932.0 / 2197, -7200.0 / 2197, 7296.0 / 2197, 0.0, 0.0},
    {439.0 / 216, -8.0, 3680.0 / 513, -845.0 / 4104, 0.0},
    {-8.0 / 27, 2.0, -3544.0 / 2565, 1859.0 / 4104, -11.0 / 40},
};
static const double C[6] = {0.0, 1.0 / 4, 3.0 / 8, 12.0 / 13, 1.0, 1.0 / 2};
static const double B[6] = {16.0 / 135, 0.0, 6656.0 / 12825, 28561.0 / 56430, -9.0 / 50,
                            2.0 / 55};
static const double E[6] = {16.0 / 135 - 25.0 / 216, 0.0, 6656.0 / 12825 - 1408.0 / 2565,
                            28561.0 / 56430 - 2197.0 / 4104, -9.0 / 50 - -1.0 / 5, 2.0 / 55};

#endif
