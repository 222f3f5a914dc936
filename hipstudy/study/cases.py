"""The resolved config of every case of a grid as a plain dict, without OmegaConf per case.

Composing a case with Hydra and OmegaConf costs milliseconds (a deep copy of the config,
``OmegaConf.update``, ``to_container``); a study of 10^5 cases spent most of its planning
there. A :class:`CaseBuilder` composes each distinct set of *structural* overrides (config
group choices such as ``friction=low`` or ``model=spatial``, ``~key``, packages) once, with
the fixed value overrides, resolves it once, and builds a case's config by setting its swept
*values* (``implant.cup_radius_mm=20``) on a copy of the resolved dict: only the dicts on
the path to each set key are copied. The result equals ``OmegaConf.to_container(
Composer()(overrides), resolve=True, throw_on_missing=False)`` (a test checks it on mixed
grids), so the case's validation, id and YAML are those of the composed config.

A case falls back to the composed config (the old path, milliseconds) when a value cannot be
set on the plain dict exactly as ``OmegaConf.update`` would: a key the config lacks (the
composed path raises the unknown-key error), a dict value or a dict in the config (OmegaConf
merges them), a value with an interpolation, or an interpolation of the config that may read
a swept key.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass

import yaml
from omegaconf import DictConfig, OmegaConf
from omegaconf._utils import get_omega_conf_dumper

from hipstudy.config.case import output_rows, recorded_rows, solver_settings
from hipstudy.config.compose import Composer
from hipstudy.config.identity import (
    INPUT_FILE_KEYS,
    NON_PHYSICS_KEYS,
    NON_PHYSICS_SUBKEYS,
    canonical_container,
    canonical_json,
    digest_of,
    file_digest,
    normalise,
    text_digest,
)
from hipstudy.config.validate import (
    Section,
    gait_period,
    run_checks,
    trace_checks,
    validate,
    validate_resolved,
)
from hipstudy.study.grid import Grid, GridCase

Path_ = tuple[str, ...]
"""A dotted config key split at its dots."""


@dataclass(frozen=True)
class CaseFacts:
    """What planning keeps of one case (a few dozen bytes; the config is rebuilt on demand).

    Attributes
    ----------
    case_id : str
        16 hex digits (:func:`~hipstudy.config.identity.case_id`).
    time_rows : tuple of int
        First and stop row of the output grid t = row / rate that the case keeps.
    sample_rate_hz : float
        ``solver.sample_rate_hz`` [Hz].
    model : str
        ``model.name`` (``planar`` when absent).
    store : str
        ``study.store``.
    n_peaks : int
        ``analysis.n_peaks``.
    """

    case_id: str
    time_rows: tuple[int, int]
    sample_rate_hz: float
    model: str
    store: str
    n_peaks: int


def config_yaml(resolved: dict) -> str:
    """``OmegaConf.to_yaml(cfg, resolve=True)`` of the config whose resolved container is
    ``resolved`` (the same dump call on the same container)."""
    return yaml.dump(resolved, default_flow_style=False, allow_unicode=True, sort_keys=False,
                     Dumper=get_omega_conf_dumper())


def _interpolations(cfg: DictConfig) -> list[str]:
    """The text of every interpolation in ``cfg`` (unresolved)."""
    found = []

    def walk(node: object) -> None:
        if OmegaConf.is_interpolation(node):
            found.append(str(node._value()))   # noqa: SLF001 (the unresolved text)
        elif OmegaConf.is_dict(node):
            for key in node:
                walk(node._get_node(key))   # noqa: SLF001 (no resolving)
        elif OmegaConf.is_list(node):
            for i in range(len(node)):
                walk(node._get_node(i))   # noqa: SLF001

    walk(cfg)
    return found


def _is_plain(value: object) -> bool:
    """A value OmegaConf stores as it is: a scalar, or a list of them, no interpolation."""
    if isinstance(value, list):
        return all(_is_plain(v) and not isinstance(v, list) for v in value)
    if isinstance(value, str):
        return "${" not in value
    return value is None or isinstance(value, bool | int | float)


def _overlay(base: dict, values: Sequence[tuple[Path_, object]],
             any_leaf: bool = False) -> dict | None:
    """``base`` with each (path, value) set, copying only the dicts on the paths; None if a
    path is not a leaf of ``base`` that OmegaConf would simply replace (the composed path
    decides then); ``any_leaf``: any existing leaf may take any value (id templates)."""
    out = dict(base)
    copied: dict[Path_, dict] = {(): out}
    for path, value in values:
        node = out
        for depth, part in enumerate(path[:-1], 1):
            child = node.get(part)
            if not isinstance(child, dict):
                return None
            if path[:depth] not in copied:
                child = copied[path[:depth]] = dict(child)
                node[part] = child
            node = child
        old = node.get(path[-1], {})
        if isinstance(old, dict) or (isinstance(old, list) and not isinstance(value, list)
                                     and not any_leaf):
            return None    # absent, a merge, or a list node given a scalar: OmegaConf's call
        node[path[-1]] = list(value) if isinstance(value, list) else value
    return out


class _InvalidBaseError(Exception):
    """A check fails on a case's base config."""


@dataclass(frozen=True)
class _Built:
    """A case's resolved config built on its base: the base's structural overrides, the
    (path, value) pairs set, and the checks to rerun (None: a check fails on the base)."""

    plain: dict
    structural: tuple[str, ...]
    values: tuple[tuple[Path_, object], ...]
    rerun: tuple[int, ...] | None


def _canonical_leaf(path: Path_) -> bool:
    """True if the canonical config holds the value at ``path`` as it is (normalised):
    not an execution key, a non-physics name, ``model`` or an input file."""
    return (path[0] not in NON_PHYSICS_KEYS and path[0] != "model"
            and path[:2] not in NON_PHYSICS_SUBKEYS and path[:2] not in INPUT_FILE_KEYS)


def _depends(path: str, read: str) -> bool:
    """True if setting dotted ``path`` can change the value read at dotted ``read``."""
    return path == read or path.startswith(read + ".") or read.startswith(path + ".")


class CaseBuilder:
    """Resolved configs, validation and ids of a grid's cases (see the module docstring).

    Parameters
    ----------
    grid : Grid
        The study grid (fixed overrides and axes).
    """

    def __init__(self, grid: Grid) -> None:
        self.grid = grid
        self._composer = Composer()
        self._fixed = len(grid.fixed)
        swept = {k.lstrip("+~").split("@")[0] for a in grid.axes for k in a.keys}
        self._swept_names = {key.rsplit(".", 1)[-1] for key in swept}
        self._values: dict[str, tuple[Path_, object] | None] = {}
        self._bases: dict[tuple[str, ...], dict | None] = {}
        self._traces: dict[tuple[str, ...], list[tuple[bool, frozenset[str]]]] = {}
        self._reruns: dict[tuple, tuple[int, ...] | None] = {}
        self._rows: dict[tuple, tuple[tuple[int, int], float]] = {}
        self._canonical: dict[tuple[str, ...], dict] = {}
        self._templates: dict[tuple, tuple[list[str], list[int]]] = {}
        self._texts: dict[tuple[str, str], str] = {}
        self._periods: dict[str, float] = {}
        self._digests: dict[str, str] = {}
        self.composed = 0
        """Cases that took the composed path (a fallback; see the module docstring)."""

    def _value(self, text: str) -> tuple[Path_, object] | None:
        """(path, value) of a plain value override, or None for a structural one."""
        if text not in self._values:
            parsed = self._composer.value_override(text)
            self._values[text] = None if parsed is None else (tuple(parsed[0].split(".")),
                                                              parsed[1])
        return self._values[text]

    def _base(self, structural: tuple[str, ...]) -> dict | None:
        """The resolved config of the fixed overrides plus ``structural``; None if an
        interpolation in it may read a swept key (or does not resolve)."""
        if structural not in self._bases:
            cfg = self._composer(list(self.grid.fixed) + list(structural), validated=False)
            texts = _interpolations(cfg)
            if any(name in text for text in texts for name in self._swept_names):
                self._bases[structural] = None
            else:
                try:
                    self._bases[structural] = OmegaConf.to_container(
                        cfg, resolve=True, throw_on_missing=False)
                except Exception:  # noqa: BLE001 - the composed path reports it
                    self._bases[structural] = None
        return self._bases[structural]

    def _plain(self, case: GridCase) -> _Built | None:
        """The case's resolved config built on its base; None if the composed path must
        build it."""
        structural, values = [], []
        for text in case.overrides[self._fixed:]:
            value = self._value(text)
            if value is None:
                structural.append(text)
            elif not _is_plain(value[1]):
                return None
            else:
                values.append(value)
        key = tuple(structural)
        base = self._base(key)
        plain = None if base is None else _overlay(base, values)
        if plain is None:
            return None
        return _Built(plain, key, tuple(values),
                      self._rerun(key, base, tuple(path for path, _ in values)))

    def _rerun(self, structural: tuple[str, ...], base: dict,
               paths: tuple[Path_, ...]) -> tuple[int, ...] | None:
        """The validation checks that read one of ``paths`` (the others pass or fail as on
        the base); None if one of the others fails on the base."""
        key = (structural, paths)
        if key not in self._reruns:
            if structural not in self._traces:
                self._traces[structural] = trace_checks(base, self._gait_period)
            dotted = [".".join(path) for path in paths]
            rerun, failed = [], False
            for i, (passed, reads) in enumerate(self._traces[structural]):
                if any(_depends(path, read) for path in dotted for read in reads):
                    rerun.append(i)
                elif not passed:
                    failed = True
            self._reruns[key] = None if failed else tuple(rerun)
        return self._reruns[key]

    def resolved(self, case: GridCase, validated: bool = True) -> dict:
        """The resolved config of ``case`` (``OmegaConf.to_container(cfg, resolve=True,
        throw_on_missing=False)`` of its composed config), validated. It shares the dicts
        its values do not change with its base: read it, do not modify it.

        Validation reruns on the case only the checks that read a key its values set
        (:func:`~hipstudy.config.validate.trace_checks` of its base); if one fails, the
        full validation reports the first invalid key, as for the composed config.

        Raises
        ------
        ConfigError
            The message :func:`~hipstudy.config.validate.validate` gives the composed
            config (or its composition).
        """
        return self.build(case, validated, facts=False)[0]

    def build(self, case: GridCase, validated: bool = True,
              facts: bool = True) -> tuple[dict, CaseFacts | None]:
        """The resolved config of ``case`` (see :meth:`resolved`) and its
        :class:`CaseFacts` (None unless ``facts``)."""
        built = self._plain(case)
        if built is None:
            self.composed += 1
            cfg = self._composer(case.overrides, validated=False)
            if validated:
                validate(cfg)
            plain = OmegaConf.to_container(cfg, resolve=True, throw_on_missing=False)
            return plain, self.facts(plain) if facts else None
        if validated:
            try:
                if built.rerun is None:
                    raise _InvalidBaseError
                run_checks(built.plain, built.rerun, self._gait_period)
            except Exception:  # noqa: BLE001 - the full validation names the first key
                validate_resolved(built.plain, self._gait_period)
        return built.plain, self._facts(built) if facts else None

    def _facts(self, built: _Built) -> CaseFacts:
        """:meth:`facts` of a case built on its base, from what its values change."""
        timing = (built.structural, tuple((path, repr(value)) for path, value in built.values
                                          if path[0] in ("solver", "gait")))
        if timing not in self._rows:
            self._rows[timing] = self._time_rows(built.plain)
        plain = built.plain
        return CaseFacts(self._case_id(built), *self._rows[timing],
                         str(plain.get("model", {}).get("name", "planar")),
                         str(plain["study"]["store"]), int(plain["analysis"]["n_peaks"]))

    def _case_id(self, built: _Built) -> str:
        """The case id: the canonical JSON of its base with the canonical values' JSON put
        in (the text :func:`~hipstudy.config.identity.case_id` hashes for the composed
        case), unless a value sets a key that canonicalisation drops or rewrites."""
        if not all(_canonical_leaf(path) for path, _ in built.values):
            return digest_of(canonical_container(built.plain, self._digest))
        key = (built.structural, tuple(path for path, _ in built.values))
        if key not in self._templates:
            self._templates[key] = self._template(*key)
        pieces, order = self._templates[key]
        parts = [pieces[0]]
        for slot, i in enumerate(order):
            parts += [self._json(built.values[i][1]), pieces[slot + 1]]
        return text_digest("".join(parts))

    def _template(self, structural: tuple[str, ...], paths: tuple[Path_, ...],
                  ) -> tuple[list[str], list[int]]:
        """The canonical JSON of a base with a marker at each of ``paths``, cut at the
        markers: (the text pieces, which path fills each gap in text order)."""
        if structural not in self._canonical:
            self._canonical[structural] = canonical_container(self._bases[structural],
                                                              self._digest)
        markers = [f"\x00hipstudy-value-{i}\x00" for i in range(len(paths))]
        text = canonical_json(_overlay(self._canonical[structural],
                                       list(zip(paths, markers, strict=True)), any_leaf=True))
        quoted = [canonical_json(marker) for marker in markers]
        order = sorted(range(len(paths)), key=lambda i: text.index(quoted[i]))
        pieces = []
        for i in order:
            head, text = text.split(quoted[i], 1)
            pieces.append(head)
        return pieces + [text], order

    def _json(self, value: object) -> str:
        """The canonical JSON of a swept value (memoised: a few values per axis)."""
        key = (type(value).__name__, repr(value))
        if key not in self._texts:
            self._texts[key] = canonical_json(normalise(value))
        return self._texts[key]

    def _time_rows(self, resolved: dict) -> tuple[tuple[int, int], float]:
        """The kept rows (first, stop) and ``solver.sample_rate_hz`` [Hz] of a case."""
        period = self._gait_period(Section(resolved["gait"], "gait."))
        settings = solver_settings(Section(resolved), period)
        rate = settings["sample_rate_hz"]
        rows = recorded_rows(output_rows(settings["duration_s"], rate),
                             settings["record_cycles"], period, rate)
        return (rows.start, rows.stop), rate

    def composed_config(self, case: GridCase) -> DictConfig:
        """The composed (unvalidated) OmegaConf config of ``case``, the slow way."""
        return self._composer(case.overrides, validated=False)

    def _gait_period(self, gait: Section) -> float:
        """:func:`~hipstudy.config.validate.gait_period`, a CSV profile read once."""
        if gait.name != "csv" or gait.is_missing("path"):
            return gait_period(gait)
        key = json.dumps(gait.data, sort_keys=True, default=str)
        if key not in self._periods:
            self._periods[key] = gait_period(gait)
        return self._periods[key]

    def _digest(self, path: str) -> str:
        if path not in self._digests:
            self._digests[path] = file_digest(path)
        return self._digests[path]

    def facts(self, resolved: dict) -> CaseFacts:
        """Id, kept rows, rate, model, store and peak count of a validated case."""
        rows, rate = self._time_rows(resolved)
        return CaseFacts(digest_of(canonical_container(resolved, self._digest)), rows, rate,
                         str(resolved.get("model", {}).get("name", "planar")),
                         str(resolved["study"]["store"]), int(resolved["analysis"]["n_peaks"]))
