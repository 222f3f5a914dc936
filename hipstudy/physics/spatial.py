r"""Physics of the spatial (3-D) hip, SPEC §10: cup orientation, cap-and-rim contact,
the three ISO 14242-1 rotations and the ISO 14242-4 microseparation spring.

Frames and signs
----------------
Pelvis frame P: x anterior, y superior, z lateral (right-handed, so this is a right hip).
The cup is fixed in P, its centre at the origin. The head centre is at the eccentricity
e ∈ R³. A load "along −y of P" in ISO 14242-1 is the force the simulator puts on the
cup (downwards onto the head); on the head it is +F ŷ, into the dome, as in SPEC §1.

Cup orientation (Murray 1993, radiographic definitions)
-------------------------------------------------------
The acetabular axis a points out of the cup mouth. Radiographic inclination α is the
angle between a, projected onto the coronal (y-z) plane, and the longitudinal axis (−y);
radiographic anteversion β is the angle between a and the coronal plane. Hence

.. math::

    a = (\sin\beta,\ -\cos\beta\cos\alpha,\ \cos\beta\sin\alpha), \qquad
    \hat P = -a = (-\sin\beta,\ \cos\beta\cos\alpha,\ -\cos\beta\sin\alpha)

for the pole (centre → dome): +y tilted medially by α and posteriorly by β. As rotations,
:math:`\hat P = R_x(-\alpha) R_z(\beta)\,\hat y`: anteversion first, about the pelvic z
(lateral) axis, then inclination about the pelvic x (anterior) axis, both fixed axes.

Contact geometry: cap and rim fillet
------------------------------------
The liner's inner surface is the sphere |x| = R_b for polar angles θ ≤ θ_c from the pole.
The edge where it meets the liner's face is a convex lip of the material; it is rounded by
a fillet of radius r_e. The fillet's tube is tangent to the inner sphere at polar angle θ_c,
and lies in the material, i.e. on the far side of the inner surface seen from the cavity:
its centre is on the sphere's outward normal at the tangent point, at distance R_b + r_e
from the centre (the circles of radii R_b and r_e touch externally, centres R_b + r_e
apart). A tube centre at R_b − r_e would be a concave fillet inside the cavity, rounding a
re-entrant corner, which is not the geometry of a rim. So SPEC §10's R_b + r_e is the right
sign. The tube-centre circle is

.. math:: p(\varphi) = (R_b + r_e)\,[\cos\theta_c \hat P + \sin\theta_c(\cos\varphi\,
          \hat w_1 + \sin\varphi\,\hat w_2)],

and its point nearest the head centre e is in e's meridian plane. For a head centre whose
direction n = e/|e| makes an angle θ > θ_c with the pole, the head meets the fillet: the
sphere-torus gap is |e − p| − (R_j + r_e), so δ = (R_j + r_e) − |e − p|, with contact
normal n = (p − e)/|p − e| (head centre → wall, as n = e/|e| in the cap; the force on the
head is −f_n n). The fillet arc runs from the tangent point to the face; for |e| ≲ c ≪ r_e
the contact stays within a few c/R_b radians of the tangent point, on the arc.

Continuity at θ = θ_c: with e = |e| u(θ_c), |e − p| = R_b + r_e − |e|, so δ_rim = |e| − c =
δ_cap and n_rim = n_cap. Both laws also have zero derivative of δ along the polar direction
there, so δ is C¹ across θ_c (only its curvature jumps, from 0 to -(R_b+r_e)|e|/(R_b+r_e-|e|)
per rad²).

The stiffness is not continuous: the conforming stiffness K_cap (R* = R_j R_b/(R_b − R_j),
metres) is larger than the rim's K_rim (below). A sharp switch would make the force jump by
K_cap/K_rim at θ_c. Physically the conforming contact patch (half-width √(R*δ), ~3.5 mm at
δ = 1 µm in a 25 mm cup, i.e. ~8°) reaches the rim before the centre of pressure does. So
K is blended over a band of head polar angles [θ_c − Δ, θ_c] by a C¹ smoothstep, from
K_cap to K_rim (Δ = 0: sharp switch). The blend is a potential, U = (2/5) K(θ) δ^{5/2}, so
the elastic force is −∇U: it has the normal part K δ^{3/2} and, inside the band only, a
small polar part −(2/5) δ^{5/2} ∇K; with c_e = 1 and no friction energy is conserved
exactly.

Rim stiffness: point law (SPEC §10 literally) and elliptic law (default)
-----------------------------------------------------------------------
*Point law* (``rim_contact="point"``): Hertz circular contact, K = (4/3) E* √R*,
R* = R_j r_e/(R_j + r_e) = 0.96 mm, the ellipticity neglected as SPEC §10 says. It is
wrong by far where it matters. At 3000 N it gives δ = 50 µm (the whole clearance),
contact radius 0.22 mm and p0 = 29.7 GPa (surface tensile (1 − 2ν) p0/3 = 4.7 GPa), far
outside small-strain Hertz and any ceramic's strength. Worse, it makes the rim a trap.
Along the meridian of the load (load line θ_L = 46.9° for α = 45°, β = 15°; θ_c = 80°),
relaxing |e| at each head polar angle θ, U(θ) = min_|e| [(2/5) K δ^{5/2} − F·e] at 3000 N
(reports/rim/rim_energy_landscape.py) has its global minimum at θ_c, 39.2 mJ below the
load-line well (the head sinks 45 µm into the soft rim and gains more load potential than
it stores), behind a 59.2 mJ hump at 77.3° in the blend band. The kernel's force is −∇U,
so a head that reaches the rim stays there through the stance and after a microseparation
relocation (tests/spatial/test_rim_trap.py). A rigid rim would not hold it: there the
contact normal is the fillet normal at θ_c, the load is γ = θ_c − θ_L = 33.1° off it, and
tan γ = 0.65 ≫ μ = 0.10-0.15, so it slides back. (Friction alone holds a head on the rim
only if γ < atan μ = 8.5°, i.e. for a load line within 8.5° of the rim, or beyond it: that
edge loading is real, the trap at γ = 33° is an artefact.)

*Elliptic law* (``rim_contact="elliptic"``, the default): Hertz elliptical contact with
both principal relative curvatures of head and fillet at the contact point. The torus is a
surface of revolution: its principal directions are the meridian and the parallel. In the
meridian the head (convex, 1/R_j) meets the convex lip (1/r_e); along the parallel the head
sits inside the ring, and the torus's normal curvature there is, by Meusnier's theorem,
sin θ_n / ρ (θ_n the polar angle of the surface normal, ρ the distance from the cup axis):

.. math::

    \kappa_m = \frac1{R_j} + \frac1{r_e}, \qquad
    \kappa_c = \frac1{R_j} - \frac{\sin(\theta_c - \varphi)}
               {(R_b + r_e)\sin\theta_c - r_e\sin(\theta_c - \varphi)}

for the fillet point whose normal is φ ≥ 0 past the tangent point (towards the face). At
the tangent point (φ = 0) the fillet shares the cap sphere's normal and parallel, so
κ_c = 1/R_j − 1/R_b = c/(R_j R_b): the cap's own conforming curvature (R_y = 12.5 m, vs
R_x = 0.96 mm; R_y/R_x = 1.3e4). (Not 1/R_j − 1/((R_b + r_e) sin θ_c): that is the
curvature of the tube-centre circle, not the surface's normal curvature.) With
A = κ_c/2 ≤ B = κ_m/2 and K(m), E(m) the complete elliptic integrals of parameter
m = e² = 1 − b²/a² (Johnson 1985, Contact Mechanics, §3.6 eqs. 3.70-3.71 and §4.2 eqs.
4.36-4.40):

.. math::

    \frac BA = \frac{E(m)/(1-m) - K(m)}{K(m) - E(m)}, \quad
    a^3 = \frac{3P\,(K - E)}{2\pi A E^* m}, \quad b = a\sqrt{1-m}, \quad
    p_0 = \frac{3P}{2\pi ab}, \quad \delta = \frac{3 P K(m)}{2\pi a E^*},

equivalently P = (4/3) E* √R_e δ^{3/2} / F₂^{3/2}, R_e = (R_x R_y)^{1/2}. The law is P ∝
δ^{3/2} exactly (self-similar), so K_rim = P/δ^{3/2} is one number per case, computed
once in Python by :func:`elliptic_hertz` (m solved by bisection in log(b/a), scipy's
ellipkm1 near m = 1; exact to round-off: the surface displacement of its pressure, by an
independent Boussinesq quadrature, matches δ − Ax² − By² to 5e-14 of δ at the rim's
ratio, tests/spatial/test_rim_law.py). The kernel is unchanged: same cap/blend/rim code,
allocation-free, with this constant K_rim; the blend keeps δ, n and the force C⁰ and the
potential C¹ across θ_c as before. The Hamrock-Brewe fits (k = 1.0339 α^0.636,
E ≈ 1.0003 + 0.5968/α, K ≈ 1.5277 + 0.6023 ln α) are fitted for α = R_y/R_x ≤ 100 (δ within
5.4 % there, measured); at α = 1.3e4 they underestimate δ by 22 %, so they are not used.

Default cup (R_b 25 mm, c 50 µm, r_e 1 mm, θ_c 80°, alumina E* = 204 GPa): K_rim =
2.81e11 N/m^1.5, 33× the point law's 8.42e9, 1/3.4 of K_cap = 9.60e11. At 3000 N: δ =
4.85 µm, a = 10.2 mm along the rim, b = 36 µm across it, p0 = 3.86 GPa. With it U(θ) has
one well, at the load line, and rises monotonically to the rim and past it; a head put on
the rim returns to the load line within 3.5 ms and is seated through the stance, and it
relocates after a 0.5 mm microseparation (tests/spatial/test_rim_trap.py).

Validity, and what the model can and cannot claim:

- Steeper cups (β 15°, θ_c 80°, 3000 N; reports/rim/rim_energy_landscape.py): the elliptic
  law leaves a shallow local well just inside θ_c (79.3-79.8°, made by the blend band's
  K gradient) for α ≥ 50°: above the load-line well by 14.4, 8.7, 3.8 mJ at α = 50, 55,
  60° with barriers 0.2, 0.7, 1.4 mJ (the point law: 51-71 mJ below, barriers 65-76 mJ).
  Dynamically a head started on the rim still returns at α ≤ 60°, and relocates after a
  0.5 mm microseparation; at α = 65° (γ = 14°; well level with the load line, barrier
  2.2 mJ) it stays on the rim. A rigid rim would hold it there only for μ > tan 14° = 0.25,
  and K_rim is a lower bound (next items), so at α ≳ 65° edge loading in this model is
  partly an artefact of the rim compliance: read it as "the head reaches the rim", not
  as "it stays there".

- K_rim is taken at the tangent point (φ = 0). On the fillet κ_c grows by
  φ cot θ_c (1 + r_e/R_b)/R_b: K is 7 % lower at φ = 2e-3 (a head over the rim at stance
  loads) and 37 % lower at φ = 0.02 (~0.5 mm separation). A state-dependent K(φ) would
  need its gradient force for energy consistency and new kernel parameters; not done.
- The meridional curvature 1/R_j + 1/r_e holds only if the patch lies on the fillet:
  b ≪ r_e φ. At 3000 N b = 36 µm, so for φ < ~0.04 the patch straddles the fillet/cap
  junction, where the gap on the cap side stays conforming: the real contact is stiffer
  than this Hertz ellipse. The elliptic K is therefore a lower bound on the rim stiffness
  (the blend band stands in for the straddling patch), and the point law, 33× softer
  still, is not a bound of anything physical.
- The ellipse is long: a/R_j ≈ 0.4 (±24° of the rim arc at 3000 N), outside Hertz's
  a ≪ R. The true gap along the ring is ∝ 1 − cos, below the quadratic one, so the real
  contact is longer and again stiffer; δ depends on a only logarithmically (a/b = 280).
- Stresses: p0 = 3.9 GPa is compressive, of the order of alumina's compressive strength
  (~4 GPa); the maximum subsurface shear ~0.3 p0 ≈ 1.2 GPa. For a circular contact the
  ring-crack tensile stress (1 − 2ν) p0/3 would be 0.62 GPa, at the 4-point flexural
  strength of medical alumina (0.50-0.63 GPa; 1.38 GPa for the alumina-zirconia
  composite); for a/b = 280 the surface tension at the contact ends is much lower, but the
  ends of the patch reach the fillet/face and the rim edge, where Hertz says nothing. So
  the model can say when and how hard the head is edge-loaded (force, duration, location,
  sliding speed on the rim), and that peak rim pressures reach the GPa range at the ISO
  peak; it cannot predict chipping or rim fracture (no edge stress concentration, no
  flaw statistics, no damage), which is the clinically observed failure of edge-loaded
  ceramics.

Rotations (ISO 14242-1)
-----------------------
Flexion/extension φ_FE (about P's z), abduction/adduction φ_AA (about the floating
anterior axis) and internal/external rotation φ_IE (about the femur's long axis), as the
Cardan sequence z-x'-y'' (Grood & Suntay / ISB joint coordinate system for the hip):

.. math:: R = R_z(\varphi_{FE})\, R_x(-\varphi_{AA})\, R_y(\varphi_{IE}).

Signs for the right hip: flexion swings the femoral shaft (−y) anteriorly (+z rotation);
abduction swings it laterally, a rotation by −φ_AA about x; internal rotation turns the
anterior face medially, +y rotation. The head's angular velocity in P, from ṘRᵀ = [ω]×:

.. math::

    \omega = \dot\varphi_{FE}\,\hat z - \dot\varphi_{AA}\,R_z\hat x
             + \dot\varphi_{IE}\,R_z R_x \hat y
           = \begin{pmatrix} -\dot\varphi_{AA}\cos\varphi_{FE}
                             - \dot\varphi_{IE}\sin\varphi_{FE}\cos\varphi_{AA} \\
                             -\dot\varphi_{AA}\sin\varphi_{FE}
                             + \dot\varphi_{IE}\cos\varphi_{FE}\cos\varphi_{AA} \\
                             \dot\varphi_{FE} - \dot\varphi_{IE}\sin\varphi_{AA}
             \end{pmatrix}.

With only flexion, ω = φ̇_FE ẑ: SPEC §1's ω about k = ẑ.

The angle curves are Fourier series in the gait phase (analytic rates, no breakpoints):
flexion is SPEC §1's θ(t) = 3.5° + 21.5° cos(2πt/T) exactly; abduction and rotation are the
digitised columns of ``data/iso14242_1.csv`` (an approximation of the standard's figure),
interpolated by a periodic cubic spline and represented by its first
:data:`ROTATION_HARMONICS` harmonics.

Microseparation (ISO 14242-4)
-----------------------------
The standard displaces the head laterally in the swing phase and lets the load relocate
it at heel strike. A lateral *force* cannot do that in this model: a head perched on the
convex rim is an unstable equilibrium (geometric stiffness −f_n/(R_j + r_e)), so a constant
force either lets it fall back or dislocates it. The model is displacement controlled: a
lateral spring of stiffness k_s pulls the head centre towards z = s (the separation), with
the spring switched on and off by a smooth window w(t) of the gait phase,

.. math:: F_z = w(t)\,k_s\,(s - e_z),

w rising by a raised cosine from 0 at ``on_phase`` to 1 at ``on_phase + ramp_phase``,
falling likewise to 0 at ``off_phase`` (before heel strike at phase 1), so F_z is C¹ in
time; the solver lands steps on the four ramp ends. The head reaches e_z ≈ s − F/k_s, F
the spring force needed to hold it on the rim against the swing load; k_s must exceed
f_n/(R_j + r_e) (~10⁴ N/m at 300 N) for stability; the default 10⁷ N/m holds the head within
~30 µm of the target.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.interpolate import CubicSpline

from hipstudy.physics.gait_tables import read_iso_table

ROTATION_HARMONICS = 8
"""Harmonics kept of the periodic spline through the digitised abduction and rotation
columns: the truncation is at most 0.11° (abduction) and 0.03° (rotation), measured in
tests/spatial/test_rotations.py, below the uncertainty of digitising a figure."""


def cup_pole(inclination_rad: float, anteversion_rad: float) -> np.ndarray:
    r"""Unit pole axis P̂ (cup centre → dome) in the pelvis frame [-].

    .. math:: \hat P = (-\sin\beta,\ \cos\beta\cos\alpha,\ -\cos\beta\sin\alpha)

    Parameters
    ----------
    inclination_rad : float
        Radiographic inclination α [rad] (Murray 1993).
    anteversion_rad : float
        Radiographic anteversion β [rad].
    """
    a, b = inclination_rad, anteversion_rad
    return np.array([-math.sin(b), math.cos(b) * math.cos(a), -math.cos(b) * math.sin(a)])


def rim_stiffness(effective_modulus_pa: float, head_radius_m: float,
                  fillet_radius_m: float) -> float:
    r"""Hertz point-contact stiffness K_rim [N/m^1.5] of the head on the rim fillet
    (the ``point`` law, SPEC §10 literally; module docstring for why it is not the default).

    .. math:: K = \tfrac43 E^* \sqrt{R^*}, \qquad R^* = \frac{R_j r_e}{R_j + r_e}

    The torus's second principal radius (~R_b sin θ_c, of the head's own sign) is
    neglected, i.e. the contact is treated as circular.
    """
    radius = head_radius_m * fillet_radius_m / (head_radius_m + fillet_radius_m)
    return 4.0 / 3.0 * effective_modulus_pa * math.sqrt(radius)


def rim_relative_curvatures(head_radius_m: float, cup_radius_m: float,
                            fillet_radius_m: float, half_opening_rad: float,
                            fillet_angle_rad: float = 0.0) -> tuple[float, float]:
    r"""Principal relative curvatures (κ_m, κ_c) [1/m] of the head on the rim fillet.

    At the fillet point whose normal is at polar angle θ_c − φ (φ = ``fillet_angle_rad``
    ≥ 0 from the tangent point with the cap sphere towards the face):

    .. math::

        \kappa_m = \frac1{R_j} + \frac1{r_e}, \qquad
        \kappa_c = \frac1{R_j} - \frac{\sin(\theta_c - \varphi)}
                   {(R_b + r_e)\sin\theta_c - r_e \sin(\theta_c - \varphi)}

    meridional (convex head on the convex lip) and circumferential (head inside the ring,
    conforming; the torus's normal curvature along its parallel by Meusnier's theorem,
    sin(normal's polar angle)/(distance from the axis)). At φ = 0, κ_c = 1/R_j − 1/R_b,
    the cap's own conforming curvature.
    """
    theta_n = half_opening_rad - fillet_angle_rad
    ring = (cup_radius_m + fillet_radius_m) * math.sin(half_opening_rad)
    axis_distance = ring - fillet_radius_m * math.sin(theta_n)
    meridional = 1.0 / head_radius_m + 1.0 / fillet_radius_m
    circumferential = 1.0 / head_radius_m - math.sin(theta_n) / axis_distance
    return meridional, circumferential


def elliptic_hertz(curvature_1: float, curvature_2: float, effective_modulus_pa: float,
                   load_n: float) -> dict:
    r"""Exact Hertz solution of an elliptical contact (Johnson 1985, §3.6 and §4.2).

    Parameters
    ----------
    curvature_1, curvature_2 : float
        Principal relative curvatures 1/R' and 1/R'' [1/m] (> 0, either order), the gap
        being h = x²/(2R') + y²/(2R'').
    effective_modulus_pa : float
        E* [Pa], 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂.
    load_n : float
        P [N].

    Returns
    -------
    dict
        ``a``, ``b`` semi-axes (a ≥ b, a along the smaller curvature) [m], ``m`` = e² =
        1 − b²/a² [-], ``p0`` peak pressure [Pa], ``delta`` approach [m], ``stiffness``
        K = P/δ^{3/2} [N/m^1.5], ``equivalent_radius`` R_e = (R'R'')^{1/2} [m] and
        ``f2`` = δ/δ_circle(R_e) [-] (Johnson's F₂), so K = (4/3) E* √R_e / F₂^{3/2}.

    Notes
    -----
    With A = κ_small/2, B = κ_large/2, K(m), E(m) the complete elliptic integrals:
    B/A = [E/(1 − m) − K] / (K − E) fixes m; then a³ = 3P(K − E)/(2π A E* m),
    b = a √(1 − m), p0 = 3P/(2π a b), δ = 3 P K/(2π a E*). Solved for b/a by bisection
    in log(b/a) with ``scipy.special.ellipkm1`` near m = 1 (ratios to 1e8 are exact
    to round-off).
    """
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipkm1

    small, large = sorted((curvature_1, curvature_2))
    if small <= 0.0:
        raise ValueError(f"elliptic Hertz needs positive relative curvatures, got "
                         f"{curvature_1}, {curvature_2}")
    ratio = large / small
    area_a = 0.5 * small

    def integrals(log_k):  # k = b/a, m = 1 - k²
        p = math.exp(2.0 * log_k)
        return ellipkm1(p), ellipe(1.0 - p), p

    def residual(log_k):
        big_k, big_e, p = integrals(log_k)
        return (big_e / p - big_k) / (big_k - big_e) - ratio

    if ratio - 1.0 < 1e-12:
        m, big_k, big_e, k_minus_e_over_m = 0.0, math.pi / 2, math.pi / 2, math.pi / 4
    else:
        log_k = brentq(residual, -40.0, -1e-9, xtol=1e-15, rtol=1e-15, maxiter=500)
        big_k, big_e, p = integrals(log_k)
        m = 1.0 - p
        k_minus_e_over_m = (big_k - big_e) / m
    a = (3.0 * load_n * k_minus_e_over_m / (2.0 * math.pi * area_a
                                            * effective_modulus_pa)) ** (1.0 / 3.0)
    b = a * math.sqrt(1.0 - m)
    p0 = 3.0 * load_n / (2.0 * math.pi * a * b)
    delta = 3.0 * load_n * big_k / (2.0 * math.pi * a * effective_modulus_pa)
    radius = 1.0 / math.sqrt(small * large)
    circle = (9.0 * load_n**2 / (16.0 * effective_modulus_pa**2 * radius)) ** (1.0 / 3.0)
    return dict(a=a, b=b, m=m, p0=p0, delta=delta, stiffness=load_n / delta**1.5,
                equivalent_radius=radius, f2=delta / circle)


def hamrock_brewe(curvature_1: float, curvature_2: float, effective_modulus_pa: float,
                  load_n: float) -> dict:
    r"""Brewe & Hamrock (1977) / Hamrock & Brewe (1983) closed-form approximation.

    R_x = 1/κ_large, R_y = 1/κ_small, α_r = R_y/R_x: k = a/b ≈ 1.0339 α_r^0.636,
    E(e) ≈ 1.0003 + 0.5968/α_r, K(e) ≈ 1.5277 + 0.6023 ln α_r, and with E' = 2E*,
    1/R = 1/R_x + 1/R_y: δ = K(e) [9/(2 E(e) R) (P/(π k E'))²]^{1/3},
    a = (6 k² E(e) P R/(π E'))^{1/3}, b = a/k. Fitted for 1 ≤ α_r ≤ 100 (their stated
    errors: a few per cent in k, below 1 % in δ); far outside that range here (α_r ~ 10⁴),
    so it is only a cross-check, not the law (tests/spatial/test_rim_law.py measures it).
    """
    small, large = sorted((curvature_1, curvature_2))
    ratio = large / small
    k = 1.0339 * ratio**0.636
    big_e = 1.0003 + 0.5968 / ratio
    big_k = 1.5277 + 0.6023 * math.log(ratio)
    modulus = 2.0 * effective_modulus_pa
    radius = 1.0 / (small + large)
    delta = big_k * (9.0 / (2.0 * big_e * radius)
                     * (load_n / (math.pi * k * modulus)) ** 2) ** (1.0 / 3.0)
    a = (6.0 * k * k * big_e * load_n * radius / (math.pi * modulus)) ** (1.0 / 3.0)
    return dict(a=a, b=a / k, delta=delta, stiffness=load_n / delta**1.5)


def rim_stiffness_elliptic(effective_modulus_pa: float, head_radius_m: float,
                           cup_radius_m: float, fillet_radius_m: float,
                           half_opening_rad: float, fillet_angle_rad: float = 0.0) -> float:
    """Hertz elliptical-contact stiffness K_rim [N/m^1.5] of the head on the fillet, at
    the fillet point φ = ``fillet_angle_rad`` (default: the tangent point with the cap);
    :func:`rim_relative_curvatures`, :func:`elliptic_hertz` (K does not depend on P)."""
    curvatures = rim_relative_curvatures(head_radius_m, cup_radius_m, fillet_radius_m,
                                         half_opening_rad, fillet_angle_rad)
    return elliptic_hertz(*curvatures, effective_modulus_pa, 1.0)["stiffness"]


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _smoothstep(s):
    """C¹ ramp 3s² − 2s³ on [0, 1] and its derivative."""
    if s <= 0.0:
        return 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0
    return s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def cup_contact(ex, ey, ez, px, py, pz, clearance, cup_radius, head_radius, cos_open,
                sin_open, fillet_radius, blend_start, blend_width, stiffness_cap,
                stiffness_rim):
    """Penetration, normal and stiffness of the head at eccentricity e against cup and rim.

    Parameters
    ----------
    ex, ey, ez : float
        Head-centre eccentricity [m].
    px, py, pz : float
        Unit pole axis.
    clearance, cup_radius, head_radius, fillet_radius : float
        c, R_b, R_j, r_e [m].
    cos_open, sin_open : float
        cos θ_c, sin θ_c of the half-opening angle.
    blend_start, blend_width : float
        θ_c − Δ and Δ [rad] of the stiffness band (Δ = 0: sharp switch at θ_c).
    stiffness_cap, stiffness_rim : float
        K_cap, K_rim [N/m^1.5].

    Returns
    -------
    tuple of float
        δ [m]; n (3) [-]; K [N/m^1.5]; g [N], the blend force on the head being
        g (P̂ − cos θ n) (0 outside the band or out of contact); the contact point's polar
        angle from the pole [rad]; 1.0 for rim contact, 0.0 for the cap.
    """
    r = math.sqrt(ex * ex + ey * ey + ez * ez)
    if r > 0.0:
        nx = ex / r
        ny = ey / r
        nz = ez / r
    else:
        nx = px
        ny = py
        nz = pz
    cos_t = nx * px + ny * py + nz * pz
    cos_t = min(1.0, max(-1.0, cos_t))
    if cos_t >= cos_open:
        delta = r - clearance
        theta = math.acos(cos_t)
        stiffness = stiffness_cap
        blend = 0.0
        if blend_width > 0.0 and theta > blend_start and delta > 0.0:
            ramp, slope = _smoothstep((theta - blend_start) / blend_width)
            stiffness = stiffness_cap + (stiffness_rim - stiffness_cap) * ramp
            sin_t = math.sqrt(max(0.0, 1.0 - cos_t * cos_t))
            if sin_t > 0.0:
                # -∇[(2/5) K(θ) δ^{5/2}] polar part: ∇θ = -(P̂ - cos θ n)/(r sin θ).
                dk = (stiffness_rim - stiffness_cap) * slope / blend_width
                blend = 0.4 * delta * delta * math.sqrt(delta) * dk / (r * sin_t)
        return delta, nx, ny, nz, stiffness, blend, theta, 0.0
    # Rim: the nearest point p of the fillet's tube-centre circle, in e's meridian plane.
    wx = ex - (ex * px + ey * py + ez * pz) * px
    wy = ey - (ex * px + ey * py + ez * pz) * py
    wz = ez - (ex * px + ey * py + ez * pz) * pz
    w = math.sqrt(wx * wx + wy * wy + wz * wz)
    if w > 0.0:
        wx /= w
        wy /= w
        wz /= w
    else:  # e on the axis beyond the mouth: every rim point is as near; take one
        wx, wy, wz = _perpendicular(px, py, pz)
    ring = cup_radius + fillet_radius
    cx = ring * (cos_open * px + sin_open * wx)
    cy = ring * (cos_open * py + sin_open * wy)
    cz = ring * (cos_open * pz + sin_open * wz)
    dx = cx - ex
    dy = cy - ey
    dz = cz - ez
    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
    nx = dx / dist
    ny = dy / dist
    nz = dz / dist
    delta = head_radius + fillet_radius - dist
    # Contact point on the fillet surface: p - r_e n.
    qx = cx - fillet_radius * nx
    qy = cy - fillet_radius * ny
    qz = cz - fillet_radius * nz
    q = math.sqrt(qx * qx + qy * qy + qz * qz)
    theta = math.acos(min(1.0, max(-1.0, (qx * px + qy * py + qz * pz) / q)))
    return delta, nx, ny, nz, stiffness_rim, 0.0, theta, 1.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _perpendicular(px, py, pz):
    """A unit vector perpendicular to the unit vector (px, py, pz)."""
    if abs(px) < 0.9:
        ux, uy, uz = 0.0, pz, -py  # (1, 0, 0) × p
    else:
        ux, uy, uz = -pz, 0.0, px  # (0, 1, 0) × p
    norm = math.sqrt(ux * ux + uy * uy + uz * uz)
    return ux / norm, uy / norm, uz / norm


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def fourier_angle(t, coefficients, row, period):
    """Angle [rad] and rate [rad/s] of one Fourier series row at time ``t`` [s].

    ``coefficients[row]`` = (a_0, a_1 ... a_K, b_1 ... b_K): φ = a_0 + Σ a_k cos kωt +
    b_k sin kωt, ω = 2π/period; the rate is its analytic derivative. The harmonics come
    from one sine/cosine pair by the angle-addition recurrence.
    """
    n = (coefficients.shape[1] - 1) // 2
    w = 2.0 * math.pi / period
    c1 = math.cos(w * t)
    s1 = math.sin(w * t)
    ck = 1.0
    sk = 0.0
    angle = coefficients[row, 0]
    rate = 0.0
    for k in range(1, n + 1):
        ck, sk = ck * c1 - sk * s1, sk * c1 + ck * s1
        a = coefficients[row, k]
        b = coefficients[row, n + k]
        angle += a * ck + b * sk
        rate += k * w * (b * ck - a * sk)
    return angle, rate


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def head_angular_velocity(t, coefficients, period):
    """Head angular velocity ω (3) [rad/s] in P from the Cardan angles (module docstring).

    ``coefficients`` rows: flexion, abduction, internal rotation (see
    :func:`fourier_angle`).
    """
    fe, fe_rate = fourier_angle(t, coefficients, 0, period)
    aa, aa_rate = fourier_angle(t, coefficients, 1, period)
    ie, ie_rate = fourier_angle(t, coefficients, 2, period)
    if aa_rate == 0.0 and ie_rate == 0.0:
        return 0.0, 0.0, fe_rate
    cf = math.cos(fe)
    sf = math.sin(fe)
    ca = math.cos(aa)
    sa = math.sin(aa)
    wx = -aa_rate * cf - ie_rate * sf * ca
    wy = -aa_rate * sf + ie_rate * cf * ca
    wz = fe_rate - ie_rate * sa
    return wx, wy, wz


def rotation_matrix(flexion_rad: float, abduction_rad: float,
                    internal_rotation_rad: float) -> np.ndarray:
    """R = R_z(φ_FE) R_x(−φ_AA) R_y(φ_IE): femur (head) frame → pelvis frame [-]."""
    def about(axis: int, angle: float) -> np.ndarray:
        c, s = math.cos(angle), math.sin(angle)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        m = np.eye(3)
        m[i, i] = m[j, j] = c
        m[i, j], m[j, i] = -s, s
        return m

    return about(2, flexion_rad) @ about(0, -abduction_rad) @ about(1, internal_rotation_rad)


def fourier_coefficients(phase: np.ndarray, angle_rad: np.ndarray,
                         harmonics: int = ROTATION_HARMONICS) -> np.ndarray:
    """(a_0, a_1..a_K, b_1..b_K) of the periodic cubic spline through one cycle of data.

    Parameters
    ----------
    phase : ndarray
        Gait phase in [0, 1], increasing, last = first + 1.
    angle_rad : ndarray
        Angle at those phases [rad], last = first.
    harmonics : int
        K, the harmonics kept.
    """
    spline = CubicSpline(phase, angle_rad, bc_type="periodic")
    n = 512
    samples = spline(phase[0] + np.arange(n) / n)
    spectrum = np.fft.rfft(samples) / n
    a = 2.0 * spectrum.real[1:harmonics + 1]
    b = -2.0 * spectrum.imag[1:harmonics + 1]
    # rfft is of phase - phase[0]; shift to absolute phase: cos k(ωt - φ0) etc.
    shift = 2.0 * np.pi * np.arange(1, harmonics + 1) * phase[0]
    a_abs = a * np.cos(shift) - b * np.sin(shift)
    b_abs = a * np.sin(shift) + b * np.cos(shift)
    return np.concatenate([[spectrum.real[0]], a_abs, b_abs])


def iso14242_1_rotations(flexion_mean_deg: float = 3.5, flexion_amplitude_deg: float = 21.5,
                         abduction_scale: float = 1.0, rotation_scale: float = 1.0,
                         harmonics: int = ROTATION_HARMONICS) -> np.ndarray:
    """Fourier coefficients (3, 2K+1) [rad] of the ISO 14242-1 angles over the phase.

    Row 0 flexion, exactly φ_m + φ_a cos(2πt/T); rows 1 and 2 abduction and internal
    rotation from the digitised table (an approximation of the standard's figure),
    multiplied by ``abduction_scale`` and ``rotation_scale`` (0: an in-plane motion).
    """
    table = read_iso_table()
    coefficients = np.zeros((3, 2 * harmonics + 1))
    coefficients[0, 0] = math.radians(flexion_mean_deg)
    coefficients[0, 1] = math.radians(flexion_amplitude_deg)
    for row, (column, scale) in enumerate(
            [("abduction_deg", abduction_scale), ("rotation_deg", rotation_scale)], start=1):
        if scale != 0.0:
            coefficients[row] = scale * fourier_coefficients(
                table["phase"], np.radians(table[column]), harmonics)
    return coefficients


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def swing_window(t, period, on_phase, off_phase, ramp_phase):
    """w(t) ∈ [0, 1]: raised-cosine on at ``on_phase``, off by ``off_phase`` (C¹) [-]."""
    if ramp_phase <= 0.0:
        return 0.0
    phase = (t / period) % 1.0
    if phase <= on_phase or phase >= off_phase:
        return 0.0
    if phase < on_phase + ramp_phase:
        return 0.5 - 0.5 * math.cos(math.pi * (phase - on_phase) / ramp_phase)
    if phase > off_phase - ramp_phase:
        return 0.5 - 0.5 * math.cos(math.pi * (off_phase - phase) / ramp_phase)
    return 1.0
