"""Issue #12 items 8 and 9 (config family): values that gave a traceback or were silently
accepted now get one sentence naming the key, the value and what would be valid."""

from __future__ import annotations

import copy
import math

import pytest
from omegaconf import OmegaConf

from hipstudy.cli import main
from hipstudy.config import build_case, compose
from hipstudy.config.validate import (
    BOOL_KEYS,
    GAIT_RULES,
    RULES,
    SPATIAL_RULES,
    host_memory_bytes,
    validate,
)
from hipstudy.errors import ConfigError
from tests.study.conftest import run_cli

BAND = "must be [LOW, HIGH] in Hz with 0 < LOW < HIGH <= 5e+06."
ALIASED = ("the band must end at or below the Nyquist frequency, {nyquist} Hz "
           "(solver.sample_rate_hz / 2; the output is not low-pass filtered, so faster motion "
           "aliases onto lower frequencies); give solver.sample_rate_hz >= {rate} or a band "
           "that ends by {nyquist} Hz.")


NAME = ("must be a file name of letters, digits and ._=,+- (not empty, no '/' or '..'), e.g. "
        "study.name=my_campaign.")


def message(overrides):
    with pytest.raises(ConfigError) as info:
        build_case(compose(overrides))
    text = str(info.value)
    assert "\n" not in text and text.endswith(".")
    return text


@pytest.mark.parametrize(("overrides", "expected"), [
    (["~friction.law"], "friction.law: missing (removed with ~?); every case needs it, restore "
                        "it or give a value."),
    (["analysis.band_hz=abc"], f"analysis.band_hz=abc: {BAND}"),
    (["analysis.band_hz=[10000,300]"], f"analysis.band_hz=[10000, 300]: {BAND}"),
    (["analysis.band_hz=[0,1e9]"], f"analysis.band_hz=[0, 1e+09]: {BAND}"),
    (["analysis.band_hz=[300]"], f"analysis.band_hz=[300]: {BAND}"),
    (["analysis.band_hz=[30000,40000]"],
     "analysis.band_hz=[30000, 40000] with solver.sample_rate_hz=50000: "
     + ALIASED.format(nyquist=25000, rate=80000)),
    # The default squeak band at a 1 kHz output: was accepted (LOW below Nyquist) and the
    # default case's 2.15 kHz squeak was reported at 337 Hz.
    (["solver.sample_rate_hz=1000"],
     "analysis.band_hz=[300, 10000] with solver.sample_rate_hz=1000: "
     + ALIASED.format(nyquist=500, rate=20000)),
    (["material.youngs_modulus_gpa=1e300"],
     "material.youngs_modulus_gpa=1e+300: must be in (0, 10000]."),
    (["material.density_kg_m3=1e300"], "material.density_kg_m3=1e+300: must be in (0, 1e+06]."),
    (["material.density_kg_m3=${oc.env:NOPE}"],
     "material.density_kg_m3: its interpolation cannot be resolved (Environment variable "
     "'NOPE' not found); give a plain value or a ${...} that resolves."),
    (["implant.cup_radius_mm=${implant.cup_radius_mm}"],
     "implant.cup_radius_mm: its interpolation cannot be resolved (Recursive interpolation "
     "detected); give a plain value or a ${...} that resolves."),
    (["initial.relative=abc"], "initial.relative=abc: must be true or false."),
    (["analysis.lyapunov=maybe"], "analysis.lyapunov=maybe: must be true or false."),
    (["solver.min_step_s=1e-3", "solver.max_step_s=1e-5"],
     "solver.min_step_s=0.001: must be <= solver.max_step_s (1e-05)."),
    (["gait.period_s=1e-12"], "gait.period_s=1e-12: must be in [0.001, 10000]."),
    (["initial.x_mm=abc"], "initial.x_mm=abc: must be a finite number."),
    (["initial.vx_m_s=inf"], "initial.vx_m_s=inf: must be in [-100, 100]."),
    # Issue #12 leftovers: absurd-but-positive counts and sizes have an upper bound.
    (["solver.max_steps=1e30"], "solver.max_steps=1e+30: must be in [1, 1e+12]."),
    (["solver.cycles=10000000"], "solver.cycles=10000000: must be in [1, 1e+06]."),
    (["solver.record_cycles=1e30"], "solver.record_cycles=1e+30: must be in [1, 1e+06]."),
    (["solver.sample_rate_hz=1e30"], "solver.sample_rate_hz=1e+30: must be in [100, 1e+07]."),
    (["analysis.lyapunov_interval_s=1e-300"],
     "analysis.lyapunov_interval_s=1e-300: must be in [1e-06, 1]."),
    (["analysis.lyapunov_interval_s=1e30"],
     "analysis.lyapunov_interval_s=1e+30: must be in [1e-06, 1]."),
    (["analysis.lyapunov_batches=1e30"], "analysis.lyapunov_batches=1e+30: must be in [2, 1000]."),
])
def test_bad_values_are_one_sentence(overrides, expected):
    assert message(overrides) == expected


@pytest.mark.skipif(host_memory_bytes() is None, reason="host memory unknown")
@pytest.mark.parametrize(("override", "start"), [
    ("solver.duration_s=1e6", "solver.duration_s=1000000.0: one case would hold 5e+10 samples"),
    ("solver.cycles=1000000", "solver.cycles=1000000: one case would hold 5e+10 samples"),
])
def test_a_case_too_large_for_memory_is_refused_up_front(override, start):
    text = message([override])
    assert text.startswith(start) and "more than half this host's memory" in text
    assert "or lower solver.sample_rate_hz." in text


@pytest.fixture(scope="module")
def composed(tmp_path_factory):
    """The default config and a csv-gait one, composed once (the loops below set values)."""
    profile = tmp_path_factory.mktemp("gait") / "profile.csv"
    profile.write_text("time [s],f_x [N],f_y [N],omega [rad/s]\n0,0,300,0\n1,0,300,0\n")
    return {"default": compose([]), "csv": compose(["gait=csv", f"gait.path={profile}"]),
            "spatial": compose(["model=spatial"]), "constant": compose(["gait=constant"])}


def refusal(cfg, key, value):
    """The message of validating ``cfg`` with ``key`` set to ``value``."""
    cfg = copy.deepcopy(cfg)
    OmegaConf.update(cfg, key, value)
    with pytest.raises(ConfigError) as info:
        validate(cfg)
    return str(info.value)


@pytest.mark.parametrize("rule", [*RULES, *SPATIAL_RULES], ids=lambda rule: rule.key)
def test_every_numeric_key_refuses_nan_inf_and_values_above_its_bound(composed, rule):
    cfg = composed["spatial" if rule in SPATIAL_RULES else "default"]
    finite = ("a finite number" if rule.describe() == "finite" else
              f"an integer {rule.describe()}" if rule.integer else rule.describe())
    for value in (math.nan, math.inf, -math.inf):
        assert refusal(cfg, rule.key, value) == (
            f"{rule.key}={value}: must be {finite}.")
    if rule.high is not None:
        above = int(rule.high * 10) if rule.integer else rule.high * 10
        assert refusal(cfg, rule.key, above) == (
            f"{rule.key}={above}: must be {rule.describe()}.")


@pytest.mark.parametrize("rule", GAIT_RULES, ids=lambda rule: rule.key)
def test_every_gait_key_refuses_nan_inf_and_absurd_values(composed, rule):
    # Issue #12 census: gait.flexion_amplitude_deg=1e30 ran (a meaningless case) and
    # gait.load_scale=1e30 failed in the solver ("step size fell below solver.min_step_s").
    cfg = composed["constant" if rule.key in ("gait.load_n", "gait.load_x_n") else "default"]
    for value in (math.nan, math.inf, -1e30, 1e30):
        assert refusal(cfg, rule.key, value) == f"{rule.key}={value}: must be {rule.describe()}."


@pytest.mark.parametrize("key", BOOL_KEYS)
def test_bool_keys_refuse_numbers(composed, key):
    cfg = composed["csv" if key.startswith("gait.") else "default"]  # gait.periodic: csv only
    for value in (1, 0, 2.5, math.nan):
        assert refusal(cfg, key, value) == f"{key}={value}: must be true or false."


@pytest.mark.skipif(not 2**30 < (host_memory_bytes() or 0) < 250 * 2**30,
                    reason="host memory unknown or above 250 GiB")
def test_a_lyapunov_growth_table_too_large_for_memory_is_refused_up_front():
    # 100 Hz output keeps the samples small (1e6 rows, ~0.4 GiB); 1e10 renormalisations of
    # 2 float64 each (~149 GiB) do not fit.
    text = message(["solver.duration_s=1e4", "solver.sample_rate_hz=100",
                    "analysis.band_hz=[10,40]", "analysis.lyapunov_interval_s=1e-6"])
    assert text.startswith("analysis.lyapunov_interval_s=1e-06: one case would keep 1e+10 "
                           "renormalisations (≈ 149 GiB)")
    assert text.endswith("simulate less time or set analysis.lyapunov=false.")


@pytest.mark.parametrize(("overrides", "expected"), [
    (["initial.vx_m_s=1e30"], "initial.vx_m_s=1e+30: must be in [-100, 100]."),
    (["friction.static=1e30"], "friction.static=1e+30: must be in [0, 10]."),
    (["friction.stribeck_velocity_m_s=1e30"],
     "friction.stribeck_velocity_m_s=1e+30: must be in (0, 10]."),
    (["implant.head_mass_kg=1e30"], "implant.head_mass_kg=1e+30: must be in (0, 100]."),
    (["solver.max_step_s=10"], "solver.max_step_s=10: must be in (0, 1]."),
    (["model=spatial", "initial.vz_m_s=-1e30"], "initial.vz_m_s=-1e+30: must be in [-100, 100]."),
    (["model=spatial", "implant.rim_radius_mm=1e30"],
     "implant.rim_radius_mm=1e+30: must be in (0, 100]."),
])
def test_absurd_finite_physical_values_are_refused(overrides, expected):
    # Before: initial.vx_m_s=1e30 and friction.static=1e30 ran and failed with "step size
    # fell below solver.min_step_s", a solver symptom instead of the input's name and range.
    assert message(overrides) == expected


def test_good_values_still_pass():
    for overrides in ([], ["analysis.band_hz=[100,5000]"], ["analysis.band_hz=[300,20000]"],
                      ["gait.period_s=0.01"], ["initial.relative=true"],
                      ["analysis.lyapunov=false"], ["solver.duration_s=10"]):
        build_case(compose(overrides))


@pytest.mark.parametrize(("override", "text"), [
    ("~friction.law", "friction.law: missing"),
    ("implant.cup_radius_mm=${oc.env:NOPE_HIPSTUDY}", "implant.cup_radius_mm: its "
                                                      "interpolation cannot be resolved"),
    ("analysis.band_hz=abc", "analysis.band_hz=abc: must be [LOW, HIGH]"),
    ("cluster.n_workers=abc", "cluster.n_workers=abc: must be an integer in [1, "),
    ("cluster.allowed_failures=abc",
     "cluster.allowed_failures=abc: must be an integer in [0, 1000]"),
    ("solver.cycles=1000000", "solver.cycles=1000000: one case would hold"),
])
def test_cli_one_line_no_store(tmp_path, override, text):
    store = tmp_path / "s.zarr"
    done = run_cli(["run", "--no-progress", "solver.duration_s=0.005", override,
                    f"study.store={store}"] if "cycles" not in override else
                   ["run", "--no-progress", override, f"study.store={store}"], tmp_path)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"hipstudy: error: {text}"), done.stderr
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(("argv", "expected"), [
    # Issue #12 census (benchmarks/bad_inputs.py): each was a traceback, a catch-all
    # "unexpected ..." sentence, a message without the key, or argparse's usage block.
    (["run", "friction="], "friction=: no option given; valid options are coulomb, dry, low, "
                           "none."),
    (["run", "-m", "implant.cup_radius_mm=range(16,26,0)"],
     "implant.cup_radius_mm=range(16,26,0): not a valid sweep (range() arg 3 must not be "
     "zero); e.g. range(16,26,2) for 16, 18, ..., 24."),
    (["run", "-m", "implant.cup_radius_mm=[1,"], "implant.cup_radius_mm=[1,: malformed "
                                                 "override (no viable alternative at input"),
    (["run", "study.max_cases="], "study.max_cases=: must be an integer >= 1."),
    # Issue #12 item 9: an empty study.name wrote results/.zarr, ../../x outside results/.
    (["run", "study.name="], f"study.name=: {NAME}"),
    (["run", "study.name=../../x"], f"study.name=../../x: {NAME}"),
    (["run", "study.name=a/b"], f"study.name=a/b: {NAME}"),
    (["run", "study.store="], "study.store=: give the store's path, e.g. "
                              "study.store=results/my_study.zarr"),
    (["run", "study.name=x\ny"], "study.name=x\\ny: malformed override"),  # \n: one line
    (["run", "--cfg", "some"], "argument --cfg: invalid choice: 'some' (choose from 'job', "
                               "'all'); see hipstudy run --help."),
    (["query"], "the following arguments are required: store; see hipstudy query --help."),
    (["frobnicate"], "argument VERB: invalid choice: 'frobnicate'"),
    (["run", "--bogus"], "unrecognized arguments: --bogus; see hipstudy --help."),
])
def test_cli_input_errors_are_one_line(capsys, tmp_path, monkeypatch, argv, expected):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's errors exit from inside main()
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"hipstudy: error: {expected}"), err
    assert not any(tmp_path.iterdir())
