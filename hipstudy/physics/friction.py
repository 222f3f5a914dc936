"""Modified Coulomb friction laws μ(v), selected by ``friction.law``.

==========  ==========================================================================
law         μ(v)
==========  ==========================================================================
stribeck    [μ_d + (μ_s - μ_d) exp(-(|v|/v_s)^2)] tanh(v / v_ε)   (default)
coulomb     μ_d tanh(v / v_ε)
none        0
==========  ==========================================================================

v is the sliding velocity of the contact points [m/s], v_s the Stribeck velocity and
v_ε the regularisation velocity that replaces the sign function (below |v| ≈ v_ε the
contact behaves as stuck). The friction force on the head is μ(v_t) f_n along -t.
"""

import math

from numba import njit

from hipstudy.physics.options import FRICTION_LAWS

__all__ = ["FRICTION_LAWS"]


@njit(cache=True, nogil=True, error_model="numpy")
def friction_coefficient(sliding_velocity_m_s: float, law: int, static: float, dynamic: float,
                         stribeck_velocity_m_s: float,
                         regularization_velocity_m_s: float) -> float:
    """Signed friction coefficient μ(v) [-] of law code ``law`` (see module docstring)."""
    if law == 0:
        return 0.0
    direction = math.tanh(sliding_velocity_m_s / regularization_velocity_m_s)
    if law == 1:
        return dynamic * direction
    ratio = sliding_velocity_m_s / stribeck_velocity_m_s
    return (dynamic + (static - dynamic) * math.exp(-ratio * ratio)) * direction


@njit(cache=True, nogil=True, error_model="numpy")
def friction_coefficient_slope(sliding_velocity_m_s: float, law: int, static: float, dynamic: float,
                               stribeck_velocity_m_s: float,
                               regularization_velocity_m_s: float) -> float:
    r"""dμ/dv [s/m] of :func:`friction_coefficient`, for the tangent-linear equations.

    For ``stribeck``, with g(v) = μ_d + (μ_s - μ_d) exp(-(v/v_s)²):

    .. math::

        \mu'(v) = g'(v)\tanh(v/v_\varepsilon)
                  + g(v)\,\mathrm{sech}^2(v/v_\varepsilon)/v_\varepsilon,
        \qquad g'(v) = -2 (\mu_s - \mu_d)\, v/v_s^2\, e^{-(v/v_s)^2}.
    """
    if law == 0:
        return 0.0
    direction = math.tanh(sliding_velocity_m_s / regularization_velocity_m_s)
    sech2 = (1.0 - direction * direction) / regularization_velocity_m_s
    if law == 1:
        return dynamic * sech2
    ratio = sliding_velocity_m_s / stribeck_velocity_m_s
    bump = (static - dynamic) * math.exp(-ratio * ratio)
    return (-2.0 * bump * ratio / stribeck_velocity_m_s * direction
            + (dynamic + bump) * sech2)
