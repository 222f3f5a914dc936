"""Data-only largest Lyapunov exponent by the two-trajectory (Benettin) method."""

from __future__ import annotations

import numpy as np


def largest_lyapunov(
    advance,
    state0: np.ndarray,
    duration_per_interval: float,
    n_intervals: int,
    d0: float = 1e-8,
    n_transient: int = 0,
    distance=None,
    direction: np.ndarray | None = None,
) -> float:
    r"""Largest Lyapunov exponent by the two-trajectory (Benettin) method.

    A reference trajectory and a twin displaced by ``d0`` are advanced together; after
    each interval the separation d is measured, ``ln(d / d0)`` accumulated, and the twin
    pulled back along the separation to distance ``d0``. The first ``n_transient``
    intervals only settle the trajectory onto the attractor and the separation onto the
    most unstable direction; they are not counted.

    .. math::

        \lambda_1 \approx \frac{1}{n \, \Delta t} \sum_{k=1}^{n} \ln\frac{d_k}{d_0}

    Parameters
    ----------
    advance : callable
        ``advance(state, duration) -> new state`` (numpy arrays); for a map with
        ``duration_per_interval = 1`` it applies the map once.
    state0 : numpy.ndarray
        Initial state.
    duration_per_interval : float
        Time between renormalisations [time unit]; short enough that d stays small.
    n_intervals : int
        Intervals averaged.
    d0 : float
        Separation after each renormalisation [state units].
    n_transient : int
        Intervals run before averaging.
    distance : callable, optional
        ``distance(a, b) -> float``, a norm of ``a - b`` (homogeneous of degree 1, e.g.
        over a subset of the components); default Euclidean over all components.
    direction : numpy.ndarray, optional
        Initial displacement direction (scaled to ``d0``); default equal components.
        Components that must not be perturbed (e.g. time carried in the state) get 0.

    Returns
    -------
    float
        Average exponential growth rate [1/time unit] (per iteration for maps);
        ``-inf`` if the twin merges with the reference to machine precision.
    """
    measure = distance if distance is not None else (lambda a, b: float(np.linalg.norm(a - b)))
    reference = np.asarray(state0, dtype=float).copy()
    step = np.ones_like(reference) if direction is None else np.asarray(direction, float)
    scale = measure(reference + step, reference)
    if not scale > 0:
        raise ValueError("direction must have a non-zero distance from the reference.")
    twin = reference + step * (d0 / scale)
    total_log = 0.0
    for k in range(n_transient + n_intervals):
        reference = np.asarray(advance(reference, duration_per_interval), dtype=float)
        twin = np.asarray(advance(twin, duration_per_interval), dtype=float)
        d = measure(twin, reference)
        if not np.isfinite(d):
            raise ValueError(
                "the twin trajectory diverged; shorten duration_per_interval or reduce d0."
            )
        if d == 0.0:
            return float("-inf")
        if k >= n_transient:
            total_log += np.log(d / d0)
        twin = reference + (twin - reference) * (d0 / d)
    return total_log / (n_intervals * duration_per_interval)


