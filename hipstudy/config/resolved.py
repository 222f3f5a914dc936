"""A resolved config to YAML and back: the provenance text of a case and its task.

A study task carries its case's resolved config as YAML, and a worker parses it back for
every case. ``OmegaConf.create(text)`` parses with PyYAML's pure-Python scanner and
builds a new loader class (regular expressions compiled) on every call: 6 ms of a default
case's 15 ms. :func:`config_from_yaml` parses the same text with libyaml's C parser under
OmegaConf's own loader rules (its float syntax, no timestamps, duplicate keys refused),
then builds the same :class:`~omegaconf.DictConfig` from the mapping (1 ms + 4.3 ms;
``tests/config/test_resolved.py`` checks that both give equal configs).
"""

from __future__ import annotations

from typing import Any

import yaml
from omegaconf import DictConfig, OmegaConf
from omegaconf._utils import get_yaml_loader

from hipstudy.config.validate import Section

_OMEGACONF_LOADER = get_yaml_loader()
"""OmegaConf's loader class (PyYAML's ``SafeLoader`` with OmegaConf's resolvers and
constructors), built once."""

if yaml.__with_libyaml__:

    from yaml.cyaml import CParser

    class _ResolvedYamlLoader(CParser, _OMEGACONF_LOADER):  # type: ignore[misc, valid-type]
        """libyaml's parser with the constructors and resolvers of OmegaConf's loader
        (found on the class after ``CParser`` in the MRO)."""

        def __init__(self, stream: str) -> None:
            CParser.__init__(self, stream)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)

    LOADER: type = _ResolvedYamlLoader
else:  # pragma: no cover - PyYAML built without libyaml
    LOADER = _OMEGACONF_LOADER
"""The loader :func:`load_resolved` uses: libyaml's parser where PyYAML has it."""


def load_resolved(text: str) -> dict[str, Any]:
    """The mapping of a resolved config's YAML, as OmegaConf would read it.

    Parameters
    ----------
    text : str
        YAML of a resolved config (:func:`resolved_yaml`): no interpolations are left.

    Returns
    -------
    dict
        The config as plain containers (``{}`` for an empty text).
    """
    loaded = yaml.load(text, Loader=LOADER)  # noqa: S506 - OmegaConf's safe loader rules
    return {} if loaded is None else loaded


def config_from_yaml(text: str) -> DictConfig:
    """``OmegaConf.create(text)`` for a resolved config's YAML, parsed by libyaml.

    Parameters
    ----------
    text : str
        YAML of a resolved config (:func:`resolved_yaml`).

    Returns
    -------
    DictConfig
        The config, equal to ``OmegaConf.create(text)``.
    """
    return OmegaConf.create(load_resolved(text))


def config_section(text: str) -> Section:
    """A resolved config's YAML as a :class:`~hipstudy.config.validate.Section`: read as a
    ``DictConfig`` is (``cfg.solver.rtol``, ``cfg.gait.get(...)``, ``"model" in cfg``)
    without building one.

    What a study worker simulates from: :func:`hipstudy.pipeline.simulate` and every step
    under it take either, and ``OmegaConf.create`` of the mapping (4.3 ms of a default
    case's 5.3 ms of :func:`config_from_yaml`) and the validation's
    ``OmegaConf.to_container`` (~1.5 ms) are skipped. ``tests/study/test_worker_config.py``
    checks that both give the same Dataset bit for bit.
    """
    return Section(load_resolved(text))


def resolved_yaml(cfg: DictConfig | Section) -> str:
    """The resolved config as YAML (provenance)."""
    if isinstance(cfg, Section):
        cfg = OmegaConf.create(cfg.data)
    return OmegaConf.to_yaml(cfg, resolve=True)
