"""Energy: elastic contact (c_e = 1), no friction, no load → ½mv² + m g y + (2/5)Kδ^{5/2}
is conserved over many impacts, to the solver's tolerance."""

import numpy as np

from tests.solver.cases import run_case, tightened

DURATION_S = 0.2  # ~60 impacts: the head falls c = 50 µm from the centre and bounces around
BOUNCE = [
    "friction=none", "gait=constant", "gait.load_n=0", "contact.restitution=1.0",
    "initial.x_mm=0", "initial.y_mm=0", "initial.vx_m_s=0.003", f"solver.duration_s={DURATION_S}",
]


def energy_drift(overrides):
    """(max |E - E0| / E_impact, n_impacts, bound) of one run; see the test for the bound."""
    ds, case = run_case(BOUNCE + list(overrides))
    m, g, k = case.head_mass_kg, case.gravity_m_s2, case.stiffness
    delta = np.clip(ds["penetration"].values, 0.0, None)
    energy = (0.5 * m * (ds["vx"].values ** 2 + ds["vy"].values ** 2) + m * g * ds["y"].values
              + 0.4 * k * delta**2.5)
    # Energy scale: the kinetic energy at an impact at the bottom, E0 - m g (-c).
    impact_energy = energy[0] + m * g * case.clearance_m
    contact_steps = ds["accepted_steps"].item() - DURATION_S / case.max_step_s
    bound = 2.0 * case.rtol * contact_steps
    return np.abs(energy - energy[0]).max() / impact_energy, ds["n_impacts"].item(), bound


def test_energy_is_conserved_over_many_impacts_to_the_tolerance():
    drift, impacts, bound = energy_drift([])
    assert impacts >= 50
    # Bound: free flight (constant acceleration) is integrated exactly, so only steps in or
    # near contact commit error; their count is at most accepted_steps - duration/max_step_s
    # (the free-flight steps run at max_step_s). In each, the controller holds the relative
    # velocity error below rtol (atol_velocity 1e-8 < rtol |v| ≈ 3e-8), i.e. a relative
    # kinetic-energy error ≤ 2 rtol, and the errors add at worst (E is conserved by the exact
    # flow, so E_N - E_0 telescopes into the per-step errors). With ~1500 such steps the bound
    # is 3e-3 of the impact energy; measured 3.6e-4.
    assert drift < bound
    assert bound < 5e-3  # and the bound is itself small: ~60 impacts lose < 0.5 %


def test_energy_drift_shrinks_with_the_tolerance():
    # A modelling leak (damping left on at c_e = 1, a potential that is not the integral of
    # the force) would not shrink with the tolerance; truncation error does, ~∝ tolerance.
    default, _, _ = energy_drift([])
    tight, _, bound = energy_drift(tightened(10.0))
    assert tight < default / 5.0  # measured 13x smaller
    assert tight < bound
