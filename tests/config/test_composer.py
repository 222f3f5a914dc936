"""The fast Composer gives exactly what Hydra's compose gives, and the same errors."""

import shutil

import pytest
from omegaconf import OmegaConf

from hipstudy.config import Composer, case_id, compose, config_dir
from hipstudy.errors import ConfigError

OVERRIDES = [
    [],
    ["implant.cup_radius_mm=20"],
    ["friction=low", "friction.static=0.3"],
    ["friction.static=0.3", "friction=low"],  # a value before its group: Hydra applies it last
    ["initial=top_relative", "implant.clearance_mm=0.02"],
    ["analysis.band_hz=[100,5000]", "implant.head_mass_kg=null"],
    ["gait=constant", "gait.load_n=1000", "gait.load_x_n=50"],
    ["study.name=x", "initial.relative=true", "initial.y_mm=0.5"],
]


@pytest.mark.parametrize("overrides", OVERRIDES)
def test_composer_equals_hydra_compose(overrides):
    composer = Composer()
    fast, hydra = composer(overrides), compose(overrides)
    assert OmegaConf.to_container(fast) == OmegaConf.to_container(hydra)
    assert case_id(fast) == case_id(hydra)


def test_composer_caches_but_does_not_share_configs():
    composer = Composer()
    a = composer(["implant.cup_radius_mm=20"])
    b = composer(["implant.cup_radius_mm=16"])
    assert (a.implant.cup_radius_mm, b.implant.cup_radius_mm) == (20, 16)


@pytest.mark.parametrize("bad", [["implant.foo=1"], ["implant.clearance_mm=-1"],
                                 ["friction=foo"]])
def test_composer_errors_match_compose(bad):
    with pytest.raises(ConfigError) as hydra:
        compose(bad)
    with pytest.raises(ConfigError) as fast:
        Composer()(bad)
    assert str(fast.value) == str(hydra.value)


def test_the_composition_cache_sees_edited_config_files(tmp_path, monkeypatch):
    # Compositions are cached per process (hydra_compose_cached); the key holds every config
    # file's mtime and size, so an edited option is composed anew, and each call gets its
    # own copy.
    conf = tmp_path / "conf"
    shutil.copytree(config_dir(), conf)
    monkeypatch.setenv("HIPSTUDY_CONF", str(conf))
    first = compose(["implant=default"], validated=False)
    assert first.implant.cup_radius_mm == 25.0
    first.implant.cup_radius_mm = 1.0  # a caller's change does not reach the cache
    assert compose(["implant=default"], validated=False).implant.cup_radius_mm == 25.0
    path = conf / "implant" / "default.yaml"
    path.write_text(path.read_text().replace("cup_radius_mm: 25.0", "cup_radius_mm: 18.25"))
    assert compose(["implant=default"], validated=False).implant.cup_radius_mm == 18.25
