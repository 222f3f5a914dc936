"""The resolved-config YAML parsed by libyaml reads exactly as OmegaConf reads it."""

import pytest
import yaml
from omegaconf import DictConfig, ListConfig, OmegaConf

import hipstudy
from hipstudy.config.resolved import LOADER, config_from_yaml, load_resolved, resolved_yaml


def _typed(node):
    """The config as nested plain values with each leaf's type: ``1 == 1.0`` and
    ``True == 1`` in Python, so equal DictConfigs could still differ in a leaf's type."""
    if isinstance(node, DictConfig | dict):
        return {key: _typed(value) for key, value in node.items()}
    if isinstance(node, ListConfig | list):
        return [_typed(value) for value in node]
    return (type(node).__name__, node)


def test_the_fast_loader_is_libyamls_where_pyyaml_has_it():
    # The speed is the reason for the module: a PyYAML without libyaml falls back.
    assert LOADER.__mro__[1].__name__ == ("CParser" if yaml.__with_libyaml__ else "SafeLoader")


@pytest.mark.parametrize("overrides", [
    [], ["model=spatial"], ["friction=coulomb"], ["gait=constant", "solver.duration_s=0.25"],
    ["solver.cycles=3", "solver.rtol=1e-9", "initial.x_mm=-0.005", "implant.clearance_mm=0.08"],
])
def test_a_resolved_config_reads_back_as_omegaconf_reads_it(overrides):
    text = resolved_yaml(hipstudy.compose(overrides))
    expected = OmegaConf.create(text)
    got = config_from_yaml(text)
    assert _typed(got) == _typed(expected)
    assert resolved_yaml(got) == text


def test_scalars_follow_omegaconfs_rules_not_plain_yamls():
    # OmegaConf's loader reads 1e-5 (no dot) as a float and keeps dates as strings; plain
    # YAML 1.1 would read a string and a date. Every other YAML 1.1 scalar form too.
    text = """
a: 1e-5
b: '1e3'
c: .inf
d: 2026-12-15
e: null
f: [1, 2.5, x, -.5e+3]
g: yes
h: 0x1F
i: 1_000
j: ~
k: {m: 'on', n: 1.0}
"""
    assert _typed(load_resolved(text)) == _typed(OmegaConf.to_container(OmegaConf.create(text)))
    assert _typed(load_resolved(text))["a"] == ("float", 1e-5)
    assert _typed(load_resolved(text))["d"] == ("str", "2026-12-15")


def test_duplicate_keys_are_refused_as_omegaconf_refuses_them():
    with pytest.raises(yaml.constructor.ConstructorError, match="found duplicate key a"):
        load_resolved("a: 1\na: 2\n")


def test_an_empty_text_is_an_empty_config():
    assert config_from_yaml("") == OmegaConf.create("")


def test_a_section_answers_in_as_a_dictconfig_and_counts_the_key_as_read():
    # The pipeline asks `"model" in cfg`; a validation trace must see that key as read.
    from hipstudy.config.resolved import config_section
    from hipstudy.config.validate import Section

    text = resolved_yaml(hipstudy.compose(["model=spatial"]))
    section, dictconfig = config_section(text), config_from_yaml(text)
    for key in ("model", "solver", "absent"):
        assert (key in section) == (key in dictconfig)
    reads: set[str] = set()
    assert "rtol" in Section(load_resolved(text), reads=reads).solver
    assert reads == {"solver.rtol"}
