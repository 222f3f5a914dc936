"""A study worker simulates from a Section of its task's YAML, not from a DictConfig: the
same Dataset bit for bit, and the same refusal of a bad value."""

import pytest

import hipstudy
from hipstudy.config.resolved import config_from_yaml, config_section, resolved_yaml
from hipstudy.errors import ConfigError
from hipstudy.pipeline import simulate
from tests.test_default_digest import dataset_digest

CSV_PROFILE = "time [s],f_x [N],f_y [N],omega [rad/s]\n0,0,300,0\n0.5,0,3000,1\n1,0,300,0\n"
"""A closed one-second cycle: a gait read from a user's file (its path and bytes)."""


@pytest.mark.parametrize("overrides", [
    ["solver.duration_s=0.05"],
    ["model=spatial", "solver.duration_s=0.02"],
    ["gait=constant", "friction=coulomb", "solver.duration_s=0.05"],
    ["gait=csv", "solver.duration_s=0.05"],
])
@pytest.mark.parametrize("analyse", [True, False])
def test_a_section_simulates_the_same_dataset_as_a_dictconfig(tmp_path, overrides, analyse):
    if "gait=csv" in overrides:
        path = tmp_path / "gait.csv"
        path.write_text(CSV_PROFILE)
        overrides = [*overrides, f"gait.path={path}"]
    text = resolved_yaml(hipstudy.compose(overrides))
    from_section = simulate(config_section(text), analyse=analyse, config_yaml=text)
    from_dictconfig = simulate(config_from_yaml(text), analyse=analyse, config_yaml=text)
    assert dataset_digest(from_section) == dataset_digest(from_dictconfig)
    assert from_section.attrs == from_dictconfig.attrs


def test_a_section_without_its_yaml_records_the_same_provenance():
    text = resolved_yaml(hipstudy.compose(["solver.duration_s=0.01"]))
    assert simulate(config_section(text), analyse=False).attrs["config_yaml"] == text


def test_a_bad_value_in_a_section_is_refused_with_the_dictconfigs_message():
    text = resolved_yaml(hipstudy.compose([])).replace("rtol: 1.0e-06", "rtol: -1.0")
    assert "rtol: -1.0" in text
    with pytest.raises(ConfigError) as from_dictconfig:
        simulate(config_from_yaml(text))
    with pytest.raises(ConfigError) as from_section:
        simulate(config_section(text))
    assert str(from_section.value) == str(from_dictconfig.value)
