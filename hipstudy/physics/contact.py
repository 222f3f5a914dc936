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
