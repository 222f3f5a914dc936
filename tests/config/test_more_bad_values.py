"""Issue #12 items 8 and 9 (config family): values that gave a traceback or were silently
accepted now get one sentence naming the key, the value and what would be valid."""

from __future__ import annotations

import pytest

from hipstudy.config import build_case, compose
from hipstudy.config.validate import host_memory_bytes
from hipstudy.errors import ConfigError
from tests.study.conftest import run_cli

BAND = ("must be [LOW, HIGH] in Hz with 0 < LOW < HIGH <= 5e+06 and LOW below the Nyquist "
        "frequency (25000, solver.sample_rate_hz / 2).")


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
    (["analysis.band_hz=[30000,40000]"], f"analysis.band_hz=[30000, 40000]: {BAND}"),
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
    (["gait.period_s=1e-12"], "gait.period_s=1e-12: must be >= 0.001."),
    (["initial.x_mm=abc"], "initial.x_mm=abc: must be a finite number."),
    (["initial.vx_m_s=inf"], "initial.vx_m_s=inf: must be a finite number."),
])
def test_bad_values_are_one_sentence(overrides, expected):
    assert message(overrides) == expected


@pytest.mark.skipif(host_memory_bytes() is None, reason="host memory unknown")
@pytest.mark.parametrize(("override", "start"), [
    ("solver.duration_s=1e6", "solver.duration_s=1000000.0: one case would hold 5e+10 samples"),
    ("solver.cycles=1000000000", "solver.cycles=1000000000: one case would hold 5e+13 samples"),
])
def test_a_case_too_large_for_memory_is_refused_up_front(override, start):
    text = message([override])
    assert text.startswith(start) and "more than half this host's memory" in text
    assert "or lower solver.sample_rate_hz." in text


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
    ("cluster.n_workers=abc", "cluster.n_workers=abc: must be an integer >= 1"),
    ("cluster.allowed_failures=abc", "cluster.allowed_failures=abc: must be an integer >= 0"),
    ("solver.cycles=1000000000", "solver.cycles=1000000000: one case would hold"),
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
