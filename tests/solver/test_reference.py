"""An independent reference: the model of SPEC §1 written again in plain Python and
integrated by scipy's solve_ivp (DOP853, rtol 1e-12), compared with the kernel's samples.

Nothing of the kernel is called: the equations, the ISO load (periodic PCHIP of the shipped
table), the analytic flexion rate and the contact-episode rule are written out here. The
impact velocity δ̇⁻ is integrator state: the reference integrates free flight up to an event
at δ = 0, stores δ̇⁻ = max(δ̇, floor) there, integrates the contact episode with it up to
the event δ = 0 going out, and so on.
"""

import math
from dataclasses import dataclass
from importlib import resources

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator

from tests.solver.cases import run_case, tightened


@dataclass(frozen=True)
class Model:
    """The default case's parameters, from SPEC §1 (not from hipstudy's Case)."""

    cup_radius_m: float = 25e-3
    clearance_m: float = 0.05e-3
    youngs_pa: float = 380e9
    poisson: float = 0.26
    density: float = 3980.0
    restitution: float = 0.9
    impact_floor_m_s: float = 1e-4
    gravity: float = 9.81
    mu_static: float = 0.15
    mu_dynamic: float = 0.10
    v_stribeck: float = 0.01
    v_regularization: float = 0.001
    flexion_amplitude_deg: float = 21.5
    period_s: float = 1.0
    iso_load: bool = True  # False: no external load
    initial: tuple = (0.0, 0.0499e-3, 0.0, 0.0)

    @property
    def head_radius_m(self):
        return self.cup_radius_m - self.clearance_m

    @property
    def stiffness(self):
        modulus = self.youngs_pa / (2.0 * (1.0 - self.poisson**2))
        radius = self.head_radius_m * self.cup_radius_m / self.clearance_m
        return 4.0 / 3.0 * modulus * math.sqrt(radius)

    @property
    def mass(self):
        return self.density * 4.0 / 3.0 * math.pi * self.head_radius_m**3


def iso_axial_load():
    """Periodic PCHIP of the shipped ISO table: two knots wrapped around each end."""
    text = resources.files("hipstudy.physics").joinpath("data", "iso14242_1.csv").read_text()
    rows = [r for r in text.splitlines() if r and not r.startswith("#")][1:]
    phase, load = np.array([[float(v) for v in r.split(",")[:2]] for r in rows]).T
    knots = np.concatenate([phase[-3:-1] - 1.0, phase, phase[1:3] + 1.0])
    return PchipInterpolator(knots, np.concatenate([load[-3:-1], load, load[1:3]]))


def forces(model, load, t, state, impact_v):
    """(ẍ, ÿ, δ, f_n) of SPEC §1 at one state, δ̇⁻ = impact_v (0: no contact force)."""
    x, y, vx, vy = state
    r = math.hypot(x, y)
    nx, ny = (x / r, y / r) if r > 0.0 else (0.0, 1.0)  # n is arbitrary at the centre
    tx, ty = -ny, nx
    delta = r - model.clearance_m
    rate = nx * vx + ny * vy
    omega = -math.radians(model.flexion_amplitude_deg) * 2 * math.pi / model.period_s * math.sin(
        2 * math.pi * t / model.period_s)
    vt = tx * vx + ty * vy + model.head_radius_m * omega
    fn = ft = 0.0
    if delta > 0.0 and impact_v > 0.0:
        damping = 0.75 * (1 - model.restitution**2) * rate / impact_v
        fn = max(model.stiffness * delta**1.5 * (1 + damping), 0.0)
        mu = (model.mu_dynamic + (model.mu_static - model.mu_dynamic)
              * math.exp(-(vt / model.v_stribeck) ** 2)) * math.tanh(vt / model.v_regularization)
        ft = mu * fn
    fy = float(load(t % model.period_s))
    ax = (-fn * nx - ft * tx) / model.mass
    ay = (fy - fn * ny - ft * ty) / model.mass - model.gravity
    return ax, ay, delta, fn


def reference(model, duration_s):
    """Episodes [(t0, t1, dense solution, δ̇⁻)] of the reference integration."""
    load = iso_axial_load() if model.iso_load else (lambda _: 0.0)
    t, state, impact_v, episodes = 0.0, np.array(model.initial, float), 0.0, []
    while t < duration_s:
        def rhs(tt, s, iv=impact_v):
            ax, ay, _, _ = forces(model, load, tt, s, iv)
            return [s[2], s[3], ax, ay]

        def wall(_, s):
            return math.hypot(s[0], s[1]) - model.clearance_m

        wall.terminal = True
        wall.direction = 1.0 if impact_v == 0.0 else -1.0
        sol = solve_ivp(rhs, (t, duration_s), state, method="DOP853", rtol=1e-12,
                        atol=[1e-17, 1e-17, 1e-13, 1e-13], events=wall, dense_output=True)
        episodes.append((t, sol.t[-1], sol.sol, impact_v))
        t, state = sol.t[-1], sol.y[:, -1]
        if sol.status == 1:  # onset or separation
            rate = (state[0] * state[2] + state[1] * state[3]) / math.hypot(*state[:2])
            impact_v = max(rate, model.impact_floor_m_s) if impact_v == 0.0 else 0.0
    return load, episodes


SCENARIOS = {
    # The default case: contact onset (t ≈ 13 µs after a 0.1 µm fall under 300 N), then the
    # damped impact transient into sustained contact, with dry friction and rotation.
    "gait onset": (Model(), [], 1),
    # No load: thrown sideways at 5 cm/s, the head bounces off the wall 7 times in 20 ms with
    # dry friction; each episode opens and closes on the δ = 0 events.
    "oblique impacts": (
        Model(flexion_amplitude_deg=0.0, iso_load=False, initial=(0.0, 1e-6, 0.05, 0.0)),
        ["gait=constant", "gait.load_n=0", "initial.x_mm=0", "initial.y_mm=0.001",
         "initial.vx_m_s=0.05"],
        7,
    ),
}
DURATION_S = {"gait onset": 0.01, "oblique impacts": 0.02}


@pytest.fixture(scope="module", params=list(SCENARIOS))
def scenario(request):
    """(name, overrides, impacts, times, reference x, y, δ, f_n on the 50 kHz grid)."""
    model, overrides, impacts = SCENARIOS[request.param]
    duration = DURATION_S[request.param]
    load, episodes = reference(model, duration)
    times = np.arange(int(round(duration * 50_000.0)) + 1) / 50_000.0
    out = np.empty((times.size, 4))
    for i, t in enumerate(times):
        _, _, dense, impact_v = next(e for e in episodes if e[0] <= t <= e[1])
        state = dense(t)
        _, _, delta, fn = forces(model, load, t, state, impact_v)
        out[i] = state[0], state[1], delta, fn
    assert sum(1 for e in episodes if e[3] > 0.0) == impacts
    overrides = [*overrides, f"solver.duration_s={duration}"]
    return request.param, overrides, impacts, times, out


def errors(ds, ref, clearance=0.05e-3):
    """Largest deviations: positions over c, penetration and force over their maxima."""
    return {
        "x / c": np.abs(ds["x"].values - ref[:, 0]).max() / clearance,
        "y / c": np.abs(ds["y"].values - ref[:, 1]).max() / clearance,
        "penetration / max": np.abs(ds["penetration"].values - ref[:, 2]).max() / ref[:, 2].max(),
        "normal force / max": (np.abs(ds["normal_force"].values - ref[:, 3]).max()
                               / ref[:, 3].max()),
    }


# Asserted bounds per scenario and tolerance factor. The reference's own error is ~1e-12;
# what is left is the kernel's global error. Measured (default / 1000x tighter):
#   gait onset       x,y ≤ 6e-8 / 2e-10; δ 4e-6 / 4e-9; f_n 6e-6 / 7e-9
#   oblique impacts  x,y ≤ 9e-5 / 1e-7;  δ 5e-3 / 9e-6; f_n 4e-3 / 9e-6
# Short impacts (60 µs, 3 samples each) turn a 3 nm position error after several frictional
# impacts into a large sampled-δ error, so there δ and f_n are held to the tight run only.
# The errors fall ~1000x with the tolerance: the kernel converges to the reference, i.e.
# both integrate the same equations with the same episode rule.
BOUNDS = {
    ("gait onset", 1.0): {"x / c": 1e-6, "y / c": 1e-6, "penetration / max": 1e-4,
                          "normal force / max": 1e-4},
    ("gait onset", 1000.0): {"x / c": 1e-8, "y / c": 1e-8, "penetration / max": 1e-7,
                             "normal force / max": 1e-7},
    ("oblique impacts", 1.0): {"x / c": 1e-3, "y / c": 1e-3},
    ("oblique impacts", 1000.0): {"x / c": 1e-6, "y / c": 1e-6, "penetration / max": 1e-4,
                                  "normal force / max": 1e-4},
}


@pytest.mark.parametrize("factor", [1.0, 1000.0], ids=["default", "tolerance/1000"])
def test_kernel_agrees_with_the_scipy_reference(scenario, factor):
    name, overrides, impacts, times, ref = scenario
    ds, _ = run_case([*overrides, *tightened(factor)])
    np.testing.assert_allclose(ds["time"].values, times, rtol=0, atol=1e-15)
    assert ds["n_impacts"].item() == impacts
    measured = errors(ds, ref)
    for key, bound in BOUNDS[(name, factor)].items():
        assert measured[key] < bound, (key, measured[key])
