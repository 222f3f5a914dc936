"""Phase-portrait and clearance-trajectory data (no plotting)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class ClearanceTrajectory(NamedTuple):
    """Head-centre trajectory in units of the radial clearance, and the clearance circle."""

    x: np.ndarray
    """Horizontal head-centre position x / c [-]."""
    y: np.ndarray
    """Vertical head-centre position y / c [-]."""
    circle_x: np.ndarray
    """Clearance circle, horizontal coordinate (unit radius) [-]."""
    circle_y: np.ndarray
    """Clearance circle, vertical coordinate (unit radius) [-]."""


def phase_portraits(
    penetration_rate: np.ndarray,
    penetration_accel: np.ndarray,
    vy: np.ndarray,
    ay: np.ndarray,
    vx: np.ndarray,
    ax: np.ndarray,
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Phase-portrait pairs (rate [m/s], acceleration [m/s^2]) for the three observables.

    Returns
    -------
    dict
        ``"penetration"``: (δ̇, δ̈), ``"vertical"``: (ẏ, ÿ), ``"horizontal"``: (ẋ, ẍ),
        each a pair of float arrays of equal length.
    """
    pairs = {
        "penetration": (penetration_rate, penetration_accel),
        "vertical": (vy, ay),
        "horizontal": (vx, ax),
    }
    out = {}
    for name, (rate, accel) in pairs.items():
        rate, accel = np.asarray(rate, dtype=float), np.asarray(accel, dtype=float)
        if rate.shape != accel.shape:
            raise ValueError(
                f"{name} portrait: rate and acceleration shapes differ, "
                f"{rate.shape} vs {accel.shape}."
            )
        out[name] = (rate, accel)
    return out


def trajectory_in_clearance(
    x_m: np.ndarray, y_m: np.ndarray, clearance_m: float, n_circle: int = 361
) -> ClearanceTrajectory:
    """Head-centre trajectory normalised by the radial clearance c, with the unit circle.

    Points with ``x**2 + y**2 > 1`` are in contact (penetration > 0).

    Parameters
    ----------
    x_m, y_m : numpy.ndarray
        Head-centre position relative to the cup centre [m].
    clearance_m : float
        Radial clearance c = R_b - R_j [m].
    n_circle : int
        Number of points on the (closed) clearance circle.
    """
    if not clearance_m > 0:
        raise ValueError(f"clearance_m must be > 0 m, got {clearance_m}.")
    angle = np.linspace(0.0, 2.0 * np.pi, n_circle)
    return ClearanceTrajectory(
        np.asarray(x_m, dtype=float) / clearance_m,
        np.asarray(y_m, dtype=float) / clearance_m,
        np.cos(angle),
        np.sin(angle),
    )
