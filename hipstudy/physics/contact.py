"""Lankarani-Nikravesh normal contact law, as a scalar function the kernel inlines."""

import math

from numba import njit


@njit(cache=True, nogil=True, error_model="numpy")
def normal_force(
    penetration_m: float,
    penetration_rate_m_s: float,
    impact_velocity_m_s: float,
    stiffness: float,
    restitution: float,
) -> float:
    r"""Normal contact force f_n [N] on the head (acting along -n), clipped at 0.

    .. math::

        f_n = K \delta^{3/2}\left[1 + \frac{3(1-c_e^2)}{4}
              \frac{\dot\delta}{\dot\delta^{-}}\right], \qquad \delta > 0

    Parameters
    ----------
    penetration_m : float
        Penetration δ = r - c [m]; no force when δ <= 0.
    penetration_rate_m_s : float
        Penetration rate δ̇ = n·q̇ [m/s].
    impact_velocity_m_s : float
        δ̇⁻, the penetration rate at the onset of the contact episode [m/s], already
        floored by the caller (> 0).
    stiffness : float
        Generalised stiffness K [N/m^1.5].
    restitution : float
        Coefficient of restitution c_e [-].

    References
    ----------
    Lankarani & Nikravesh (1990), J. Mech. Des. 112, 369-376.
    """
    if penetration_m <= 0.0:
        return 0.0
    damping = 0.75 * (1.0 - restitution * restitution) * penetration_rate_m_s / impact_velocity_m_s
    force = stiffness * penetration_m * math.sqrt(penetration_m) * (1.0 + damping)
    return force if force > 0.0 else 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def normal_force_gradient(
    penetration_m: float,
    penetration_rate_m_s: float,
    impact_velocity_m_s: float,
    stiffness: float,
    restitution: float,
) -> tuple[float, float, float]:
    r"""Partial derivatives of :func:`normal_force` for the tangent-linear equations.

    .. math::

        \frac{\partial f_n}{\partial\delta}
            = \tfrac32 K \delta^{1/2}(1 + \beta\dot\delta/\dot\delta^-),
        \quad \frac{\partial f_n}{\partial\dot\delta} = K\delta^{3/2}\beta/\dot\delta^-,
        \quad \frac{\partial f_n}{\partial\dot\delta^-}
            = -K\delta^{3/2}\beta\dot\delta/(\dot\delta^-)^2,

    with β = 3(1 - c_e²)/4; all zero where the force is 0 (δ <= 0 or clipped).

    Returns
    -------
    tuple of float
        (∂f_n/∂δ [N/m], ∂f_n/∂δ̇ [N s/m], ∂f_n/∂δ̇⁻ [N s/m]); arguments as in
        :func:`normal_force`.
    """
    if penetration_m <= 0.0:
        return 0.0, 0.0, 0.0
    beta = 0.75 * (1.0 - restitution * restitution)
    damping = beta * penetration_rate_m_s / impact_velocity_m_s
    if 1.0 + damping <= 0.0:
        return 0.0, 0.0, 0.0
    root = math.sqrt(penetration_m)
    elastic = stiffness * penetration_m * root
    return (1.5 * stiffness * root * (1.0 + damping), elastic * beta / impact_velocity_m_s,
            -elastic * damping / impact_velocity_m_s)
