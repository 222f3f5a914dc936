"""Reference dynamical systems of the classifier validation suite (SPEC section 4).

Maps are iterated directly; flows are integrated by a fixed-step classical RK4 compiled
with numba (steps are small fractions of the fastest time scale, so the trajectories are
converged to far below what the classification can see). Each generator discards a
transient before sampling. Flow series are cached (``cached_flow_series``) so the suite
fixture and the tests that need the same trajectory integrate it once.
"""

from functools import lru_cache

import numpy as np
from numba import njit


def logistic(r, n, n_transient=1000, x0=0.3):
    """Logistic map x -> r x (1 - x), n samples after the transient."""
    x = x0
    out = np.empty(n)
    for k in range(n_transient + n):
        x = r * x * (1.0 - x)
        if k >= n_transient:
            out[k - n_transient] = x
    return out


def henon(n, a=1.4, b=0.3, n_transient=1000):
    """x component of the Hénon map (x, y) -> (1 - a x^2 + y, b x)."""
    x, y = 0.1, 0.1
    out = np.empty(n)
    for k in range(n_transient + n):
        x, y = 1.0 - a * x * x + y, b * x
        if k >= n_transient:
            out[k - n_transient] = x
    return out


def quasi_periodic(n):
    """cos n + cos(sqrt(2) n), n = 0..n-1."""
    k = np.arange(n, dtype=float)
    return np.cos(k) + np.cos(np.sqrt(2.0) * k)


@njit(cache=True)
def _ueda(t, s, params):
    damping, amplitude, omega = params[0], params[1], params[2]
    return np.array([s[1], -damping * s[1] - s[0] ** 3 + amplitude * np.cos(omega * t)])


@njit(cache=True)
def _van_der_pol(t, s, params):
    mu, amplitude, omega = params[0], params[1], params[2]
    return np.array([s[1], mu * (1.0 - s[0] ** 2) * s[1] - s[0] + amplitude * np.cos(omega * t)])


@njit(cache=True)
def _lorenz(t, s, params):
    sigma, rho, beta = params[0], params[1], params[2]
    return np.array([sigma * (s[1] - s[0]), s[0] * (rho - s[2]) - s[1], s[0] * s[1] - beta * s[2]])


@njit(cache=True)
def _brusselator(t, s, params):
    a, b = params[0], params[1]
    return np.array([a - (b + 1.0) * s[0] + s[0] ** 2 * s[1], b * s[0] - s[0] ** 2 * s[1]])


RHS = {
    "ueda": _ueda,
    "van_der_pol": _van_der_pol,
    "lorenz": _lorenz,
    "brusselator": _brusselator,
}


@njit(cache=True)
def _rk4(rhs, t0, s0, params, h, n_steps):
    """n_steps classical RK4 steps of size h from (t0, s0); returns the final state."""
    s = s0.copy()
    t = t0
    for i in range(n_steps):
        k1 = rhs(t, s, params)
        k2 = rhs(t + 0.5 * h, s + 0.5 * h * k1, params)
        k3 = rhs(t + 0.5 * h, s + 0.5 * h * k2, params)
        k4 = rhs(t + h, s + h * k3, params)
        s = s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        t = t0 + (i + 1) * h
    return s


@njit(cache=True)
def _rk4_sampled(rhs, s0, params, h, steps_per_sample, n_samples, n_transient_samples):
    """First component every steps_per_sample steps, after a transient, and the end state."""
    s = s0.copy()
    out = np.empty(n_samples)
    t = 0.0
    for k in range(n_transient_samples + n_samples):
        s = _rk4(rhs, t, s, params, h, steps_per_sample)
        t = (k + 1) * steps_per_sample * h
        if k >= n_transient_samples:
            out[k - n_transient_samples] = s[0]
    return out


def flow_series(system, params, s0, dt, n_samples, t_transient, steps_per_sample):
    """First state component of a flow sampled every dt after discarding t_transient."""
    h = dt / steps_per_sample
    n_transient = int(round(t_transient / dt))
    return _rk4_sampled(
        RHS[system],
        np.asarray(s0, float),
        np.asarray(params, float),
        h,
        steps_per_sample,
        n_samples,
        n_transient,
    )


@lru_cache(maxsize=32)
def cached_flow_series(system, params, s0, dt, n_samples, t_transient, steps_per_sample):
    """:func:`flow_series` for hashable (tuple) arguments, integrated once per process; the
    returned array is read-only because it is shared."""
    x = flow_series(system, params, s0, dt, n_samples, t_transient, steps_per_sample)
    x.flags.writeable = False
    return x


def flow_advance(system, params, h):
    """advance(state, duration) for a flow; the state carries time as its last entry."""
    rhs, p = RHS[system], np.asarray(params, float)

    def advance(state, duration):
        n_steps = int(round(duration / h))
        end = _rk4(rhs, state[-1], state[:-1], p, h, n_steps)
        return np.append(end, state[-1] + n_steps * h)

    return advance
