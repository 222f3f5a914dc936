"""model=spatial from the config to the Dataset: keys, validation, outputs, identity."""

from __future__ import annotations

import numpy as np
import pytest

import hipstudy
from hipstudy.config import case_id, compose
from hipstudy.config.spatial_case import build_spatial_case, spatial_case
from hipstudy.errors import ConfigError
from hipstudy.variables import outputs_of

KIND = {"float64": "f", "int64": "i", "bool": "b", "str": "U"}
PLANAR_DEFAULT_ID = "dd9a054df53334fc"
"""The default case's id before the ``model`` group existed (commit 39ad1ee), with the
``analysis.lyapunov_rtol`` of then (1e-4; the default since add5569 is 1e-5) and no squeak
floor (``analysis.squeak_floor_m_s2``, added later: at 0 it is left out of the id)."""
OLD_DEFAULTS = ["analysis.lyapunov_rtol=1e-4", "analysis.squeak_floor_m_s2=0"]


@pytest.fixture(scope="module")
def steep():
    """A steep cup pushed laterally in the swing phase: the head reaches the rim."""
    return hipstudy.simulate(["model=spatial", "implant.inclination_deg=60",
                              "gait.microseparation_mm=0.5", "solver.cycles=1",
                              "solver.record_cycles=null"])


def test_planar_case_ids_do_not_change_with_the_model_group():
    assert case_id(compose(OLD_DEFAULTS)) == PLANAR_DEFAULT_ID
    assert case_id(compose(["model=planar", *OLD_DEFAULTS])) == PLANAR_DEFAULT_ID
    assert case_id(compose(["model=spatial", *OLD_DEFAULTS])) != PLANAR_DEFAULT_ID
    # A default that changes a result changes the id: a store of 1e-4 is not resumed, nor
    # one without a squeak floor.
    assert case_id(compose([])) != PLANAR_DEFAULT_ID
    assert case_id(compose(OLD_DEFAULTS[:1])) != PLANAR_DEFAULT_ID


def test_a_built_case_carries_the_id_of_its_config():
    # build_case and build_spatial_case hash the container validate() resolved; the id
    # must be case_id(cfg)'s, which the planner and the store use (a CSV gait adds its
    # file's SHA-256 in both).
    from hipstudy.config import build_case

    for overrides in ([], ["friction=coulomb", "implant.clearance_mm=0.08"]):
        assert build_case(compose(overrides)).case_id == case_id(compose(overrides))
    spatial = compose(["model=spatial", "implant.inclination_deg=50"])
    assert build_spatial_case(spatial).case_id == case_id(spatial)
    assert build_case(compose(OLD_DEFAULTS)).case_id == PLANAR_DEFAULT_ID


def test_the_config_builds_the_same_case_as_the_phase_1_builder():
    cfg = compose(["model=spatial", "implant.inclination_deg=50", "gait.microseparation_mm=1",
                   "solver.duration_s=1", "initial.x_mm=0", "initial.y_mm=0.0499"])
    built = build_spatial_case(cfg)
    reference = spatial_case(inclination_deg=50, separation_mm=1.0,
                             initial_position_m=(0.0, 0.0499e-3, 0.0))
    for name in ("cup_radius_m", "clearance_m", "fillet_radius_m", "half_opening_rad",
                 "inclination_rad", "anteversion_rad", "rim_transition_rad", "head_mass_kg",
                 "stiffness_cap", "stiffness_rim", "friction_static", "friction_dynamic",
                 "separation_m", "separation_stiffness_n_m", "separation_on_phase",
                 "separation_off_phase", "separation_ramp_phase", "duration_s",
                 "max_penetration_m"):
        assert getattr(built, name) == pytest.approx(getattr(reference, name), rel=1e-12), name
    assert built.initial_position_m == pytest.approx(reference.initial_position_m, abs=1e-18)
    np.testing.assert_allclose(built.rotations_rad, reference.rotations_rad, atol=1e-15)


@pytest.mark.parametrize(("override", "message"), [
    ("implant.inclination_deg=95", "implant.inclination_deg=95: must be in [0, 90]."),
    ("implant.coverage_deg=0", "implant.coverage_deg=0: must be in (0, 180]."),
    ("implant.rim_radius_mm=-1", "implant.rim_radius_mm=-1: must be in (0, 100]."),
    ("implant.rim_blend_deg=80", "implant.rim_blend_deg=80: must be >= 0 and < "
                                 "implant.coverage_deg / 2 (80)."),
    ("gait.microseparation_mm=-0.5", "gait.microseparation_mm=-0.5: must be in [0, 5]."),
    ("gait.microseparation_off_phase=0.5", "gait.microseparation_off_phase=0.5: must be > "
                                           "gait.microseparation_on_phase (0.62) and <= 1."),
    ("initial.z_mm=0.05", "initial.x_mm, initial.y_mm, initial.z_mm=(0, 0.0499, 0.05) mm: "
                          "the head centre must lie inside the clearance sphere, radius <= "
                          "0.05 (implant.clearance_mm); it is at 0.07064."),
    ("gait=constant", "gait=constant: must be iso14242_1 under model=spatial (it needs the "
                      "three ISO 14242-1 rotations)."),
])
def test_bad_spatial_values_are_one_sentence(override, message):
    with pytest.raises(ConfigError) as err:
        compose(["model=spatial", override])
    assert str(err.value) == message


def test_a_spatial_key_without_model_spatial_says_so():
    with pytest.raises(ConfigError, match=r"^implant.inclination_deg=50: a key of the spatial "
                                          r"model; add model=spatial"):
        compose(["implant.inclination_deg=50"])


def test_the_dataset_has_exactly_the_spatial_rows(steep):
    assert [str(n) for n in steep.data_vars] == [v.name for v in outputs_of("spatial")]
    for spec in outputs_of("spatial"):
        assert steep[spec.name].dims == spec.dims, spec.name
        assert steep[spec.name].dtype.kind == KIND[spec.dtype], spec.name
    assert str(steep["status"].values) == "ok"


def test_rim_statistics_agree_with_the_time_series(steep):
    rim = steep["rim_contact"].values
    polar = steep["contact_polar_angle"].values
    assert rim.any()  # the 0.5 mm swing-phase pull takes the head past theta_c = 80 deg
    assert float(steep["rim_contact_fraction"]) == pytest.approx(rim.mean())
    # rim contact is exactly contact beyond the blend-band start (theta_c - 5 deg)
    assert np.all(polar[rim] > 80.0 - 1e-9)
    assert float(steep["peak_rim_force"]) == pytest.approx(
        steep["normal_force"].values[rim].max())
    assert float(steep["max_contact_polar_angle"]) >= 80.0
    longest = float(steep["rim_contact_duration"])
    assert 0.0 < longest <= rim.sum() / 50_000.0 + 1e-12
    # λ₁ (one vector: the spectrum is λ₁ alone) and the Floquet multiplier of the (one)
    # cycle from the spatial kernel's tangent-linear equations (tests/spatial/
    # test_floquet.py checks their values), written as in a planar Dataset, and what the
    # classifier read: its reason quotes the Dataset's λ₁ ± interval; ln|μ_max|/T and the
    # p = 1 entry are the same number.
    lam = float(steep["lyapunov_exponent"])
    halfwidth = float(steep["lyapunov_ci_halfwidth"])
    assert steep["lyapunov_spectrum"].values.tolist() == [lam]
    assert halfwidth > 0.0
    reason = str(steep["classification_reason"].values)
    assert f"λ₁ = {lam:.3g} ± {halfwidth:.2g} 1/s" in reason
    mu = float(steep["floquet_multiplier"])
    assert mu > 0.0
    assert float(steep["floquet_exponent"]) == pytest.approx(
        np.log(mu) / steep.attrs["gait_period_s"], rel=1e-12)
    assert steep["floquet_multiplier_of_period"].values.tolist() == [mu]
    assert "Floquet" not in reason


def test_a_study_mixing_the_models_is_refused_before_anything_runs():
    from hipstudy.study import plan_study
    from hipstudy.study.definition import default_study

    with pytest.raises(ConfigError) as err:
        plan_study(default_study(), ["model=planar,spatial"], multirun=True)
    assert str(err.value) == ("model=planar,spatial: every case of a study has one model "
                              "(their results have different variables); run one study per "
                              "model and compare them with hipstudy report --compare.")
