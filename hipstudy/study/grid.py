"""Grid expansion: Hydra sweep overrides → named axes → the list of cases of a study.

A study is a set of fixed overrides plus *axes*. Each axis comes from one Hydra sweep
override, parsed by Hydra's own :class:`OverridesParser` (``a=1,2``, ``range(...)``,
``choice(...)``, config-group choices ``friction=dry,low``). Axes combine as a Cartesian
product, except *zipped* axes: sweeps whose values belong together (an initial position
is one (x, y) pair) are listed under one name and advance together along one dimension.

Dimension names come from :func:`parameter_names` (``implant.cup_radius_mm`` →
``cup_radius_mm``, ``friction.dynamic`` → ``friction_dynamic``). A zipped group is one
dimension named by the user; its coordinate labels are the values joined by ``/`` and each
key also gets its own coordinate on it.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from hipstudy.config.identity import NON_PHYSICS_KEYS
from hipstudy.errors import ConfigError

if TYPE_CHECKING:
    from hydra.core.override_parser.types import Override

# Hydra is imported by the functions that parse overrides: a store reader (``hipstudy
# status``, ``query``) uses :func:`parameter_names` only and does not pay for it.

EXECUTION_PREFIXES = NON_PHYSICS_KEYS
"""Keys that choose where and how a study runs; they cannot be swept."""
NAME_PATTERN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class Axis:
    """One dimension of a study grid.

    Attributes
    ----------
    name : str
        Dimension name in the store (e.g. ``cup_radius_mm``).
    keys : tuple of str
        The override keys that advance along it (one, or several when zipped).
    values : tuple of tuple of str
        ``values[i][j]``: override value string of ``keys[j]`` at position ``i``.
    labels : tuple
        Coordinate values: numbers (float) when every value is numeric, else strings.
    """

    name: str
    keys: tuple[str, ...]
    values: tuple[tuple[str, ...], ...]
    labels: tuple

    @property
    def size(self) -> int:
        """Number of positions along the axis."""
        return len(self.values)

    def to_dict(self) -> dict:
        """Plain-data form (stored in the study's provenance)."""
        return {"name": self.name, "keys": list(self.keys),
                "values": [list(v) for v in self.values], "labels": list(self.labels)}


@dataclass(frozen=True)
class GridCase:
    """One point of the grid: its position, coordinate labels and complete overrides."""

    index: tuple[int, ...]
    labels: dict
    overrides: tuple[str, ...]


@dataclass(frozen=True)
class Grid:
    """Fixed overrides plus axes; :meth:`cases` expands it (Cartesian product of axes)."""

    fixed: tuple[str, ...] = ()
    axes: tuple[Axis, ...] = field(default_factory=tuple)

    @property
    def dims(self) -> tuple[str, ...]:
        """Dimension names, in order."""
        return tuple(axis.name for axis in self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (one entry per axis)."""
        return tuple(axis.size for axis in self.axes)

    def cases(self) -> list[GridCase]:
        """Every case, in C order over the axes (see :meth:`iter_cases` for many)."""
        return list(self.iter_cases())

    def iter_cases(self) -> Iterator[GridCase]:
        """Every case, in C order over the axes, one at a time."""
        for index in itertools.product(*(range(a.size) for a in self.axes)):
            yield self._case(tuple(index))

    def case(self, flat: int) -> GridCase:
        """The case at C-order position ``flat`` (0 ≤ flat < the number of cases)."""
        return self._case(tuple(int(i) for i in np.unravel_index(flat, self.shape)))

    def _case(self, index: tuple[int, ...]) -> GridCase:
        overrides = list(self.fixed)
        labels = {}
        for axis, i in zip(self.axes, index, strict=True):
            overrides += [f"{k}={v}" for k, v in zip(axis.keys, axis.values[i], strict=True)]
            labels[axis.name] = axis.labels[i]
        return GridCase(index, labels, tuple(overrides))


def _parse(overrides: Sequence[str]) -> list[Override]:
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    try:
        return OverridesParser.create().parse_overrides(list(overrides))
    except HydraException as exc:
        from hipstudy.config.compose import _unparsable

        first = str(exc).splitlines()
        detail = first[1].strip() if len(first) > 1 else ""
        raise ConfigError(f"{_unparsable(overrides)}: malformed override ({first[0].rstrip('.')}"
                          f"{'; ' + detail if detail else ''}); see Hydra's override "
                          "grammar, e.g. key=1,2,3 or key=range(0,10,2).") from None


def _sweep_values(override: Override) -> list[str]:
    from hydra.core.override_parser.types import OverrideType
    from hydra.errors import HydraException

    if override.type == OverrideType.DEL:
        raise ConfigError(f"{override.input_line}: a deletion cannot be swept.")
    if not override.is_discrete_sweep():
        raise ConfigError(f"{override.input_line}: only discrete sweeps (a,b,c / range / choice) "
                          "make a grid; interval() has no finite set of values.")
    try:
        values = list(override.sweep_string_iterator())
    except HydraException:
        raise ConfigError(f"{override.input_line}: glob() sweeps are not supported; list the "
                          "options, e.g. friction=dry,low.") from None
    except ValueError as exc:  # range(a,b,0)
        raise ConfigError(f"{override.input_line}: not a valid sweep ({exc}); e.g. "
                          "range(16,26,2) for 16, 18, ..., 24.") from None
    if not values:
        raise ConfigError(f"{override.input_line}: the sweep has no values.")
    return values


def _label(values: Sequence[str]) -> tuple:
    """Numeric labels when every value parses as a number (25 and 25.0 are one label)."""
    try:
        return tuple(float(v) for v in values)
    except ValueError:
        return tuple(str(v).strip("'\"") for v in values)


def _key_name(key: str) -> str:
    return key.lstrip("+~").split("@")[0]


def split_overrides(overrides: Sequence[str]) -> tuple[list[str], list[tuple[str, list[str]]]]:
    """Separate fixed overrides from sweeps.

    Returns
    -------
    fixed : list of str
        Overrides that are not sweeps, as given.
    sweeps : list of (key, values)
        The sweep key (e.g. ``implant.cup_radius_mm`` or ``friction``) and its value strings.
    """
    fixed, sweeps = [], []
    for override, text in zip(_parse(overrides), overrides, strict=True):
        if override.is_sweep_override():
            key = override.get_key_element()
            if _key_name(key).split(".")[0] in EXECUTION_PREFIXES:
                raise ConfigError(f"{text}: {key} chooses where and how the study runs and "
                                  "cannot be swept; give one value.")
            sweeps.append((key, _sweep_values(override)))
        else:
            fixed.append(text)
    return fixed, sweeps


Sweeps = Sequence[tuple[str, Sequence[str]]]


def command_line_first(file_axes: Sweeps, file_zips: Mapping[str, Sequence[str]],
                       cli_fixed: Sequence[str], cli_axes: Sweeps,
                       ) -> tuple[list[tuple[str, Sequence[str]]], dict[str, list[str]]]:
    """The study file's sweeps and zips less what the command line sets again.

    The command line wins over the study file, for sweeps as for fixed values (Hydra's
    rule for a sweeper's ``params`` too): ``--study demo implant.cup_radius_mm=20`` runs
    the demo grid at 20 mm only, ``-m implant.cup_radius_mm=20,14`` sweeps those instead.
    A key swept again stays in its zip (its new values pair with the others', so they
    must be as many); a key given one value leaves the zip, and a zip left with one key is
    no zip.

    Returns
    -------
    file_axes : list of (key, values)
        The study file's sweeps that the command line does not set.
    zips : dict of str to list of str
        The study file's zips, without the keys the command line sets.
    """
    fixed = {_key_name(o.get_key_element()) for o in _parse(cli_fixed)}
    given = fixed | {_key_name(key) for key, _ in cli_axes}
    axes = [(key, values) for key, values in file_axes if _key_name(key) not in given]
    zips = {}
    for name, keys in file_zips.items():
        kept = [str(k) for k in keys if _key_name(str(k)) not in fixed]
        if len(kept) > 1 or len(kept) == len(keys):
            zips[str(name)] = kept
    return axes, zips


def parameter_names(keys: Sequence[str]) -> dict[str, str]:
    """Readable names of dotted config keys, as grid dims and query columns.

    The group for a config-group choice or an option's ``name`` (``friction``,
    ``friction.name`` → ``friction``); the last component where it names itself with a
    unit or a compound word (``implant.cup_radius_mm`` → ``cup_radius_mm``); otherwise,
    or where two keys share a last component, the key with ``_`` for ``.``
    (``friction.dynamic`` → ``friction_dynamic``, ``solver.rtol`` → ``solver_rtol``).
    """
    def short(key: str) -> str:
        parts = _key_name(key).split(".")
        if len(parts) == 1:
            return parts[0]
        if parts[-1] == "name":
            return parts[0]
        return parts[-1] if "_" in parts[-1] else "_".join(parts)

    names = {key: short(key) for key in keys}
    counts: dict[str, int] = {}
    for name in names.values():
        counts[name] = counts.get(name, 0) + 1
    return {key: (name if counts[name] == 1 else _key_name(key).replace(".", "_"))
            for key, name in names.items()}



def build_grid(fixed: Sequence[str], sweeps: Sequence[tuple[str, Sequence[str]]],
               zips: Mapping[str, Sequence[str]] | None = None) -> Grid:
    """Axes from sweeps, zipping the keys listed under each name of ``zips``.

    Parameters
    ----------
    fixed : sequence of str
        Overrides applied to every case.
    sweeps : sequence of (key, values)
        Sweep keys and value strings, in axis order (see :func:`split_overrides`).
    zips : mapping of str to sequence of str, optional
        Zipped dimension name → the sweep keys that advance together; they must have
        the same number of values.

    Raises
    ------
    ConfigError
        A key swept twice, a zip naming a key that is not swept, zipped sweeps of unequal
        length, or a dimension name that is not an identifier.
    """
    zips = {str(k): [str(x) for x in v] for k, v in (zips or {}).items()}
    values = {}
    for key, vals in sweeps:
        if _key_name(key) in values:
            raise ConfigError(f"{key}: swept twice; give one sweep per key.")
        values[_key_name(key)] = list(vals)
    zipped_of = {}
    for name, keys in zips.items():
        if not NAME_PATTERN.match(name):
            raise ConfigError(f"zip {name}: a zipped dimension needs a name made of letters, "
                              "digits and _, e.g. position.")
        if len(keys) < 2:
            raise ConfigError(f"zip {name}={','.join(keys)}: zip at least two swept keys.")
        for key in keys:
            if _key_name(key) not in values:
                raise ConfigError(f"zip {name}: {key} is not swept; sweep it (e.g. {key}=a,b) "
                                  "or remove it from the zip.")
            if _key_name(key) in zipped_of:
                raise ConfigError(f"zip {name}: {key} is already zipped in "
                                  f"{zipped_of[_key_name(key)]}.")
            zipped_of[_key_name(key)] = name
        lengths = {key: len(values[_key_name(key)]) for key in keys}
        if len(set(lengths.values())) != 1:
            shown = ", ".join(f"{k} has {n}" for k, n in lengths.items())
            raise ConfigError(f"zip {name}: zipped sweeps need equal lengths; {shown} values.")
    single = [key for key, _ in sweeps if _key_name(key) not in zipped_of]
    names = parameter_names(single)
    axes, emitted = [], set()
    for key, vals in sweeps:
        bare = _key_name(key)
        if bare not in zipped_of:
            axes.append(Axis(names[key], (key,), tuple((v,) for v in vals), _label(vals)))
            continue
        name = zipped_of[bare]
        if name in emitted:
            continue
        emitted.add(name)
        keys = [k for k, _ in sweeps if zipped_of.get(_key_name(k)) == name]
        columns = [values[_key_name(k)] for k in keys]
        rows = tuple(zip(*columns, strict=True))
        labels = tuple("/".join(str(x).strip("'\"") for x in row) for row in rows)
        axes.append(Axis(name, tuple(keys), rows, labels))
    dims = [a.name for a in axes]
    if len(set(dims)) != len(dims):
        raise ConfigError(f"grid dimensions {', '.join(dims)}: two axes share a name; "
                          "rename the zipped dimension.")
    return Grid(tuple(fixed), tuple(axes))


def zip_coordinates(axis: Axis) -> dict[str, tuple]:
    """Per-key coordinates along a zipped axis (e.g. ``x_mm`` and ``y_mm`` on ``position``)."""
    if len(axis.keys) == 1:
        return {}
    last = [_key_name(key).split(".")[-1] for key in axis.keys]
    names = dict(zip(axis.keys, last, strict=True)) if len(set(last)) == len(last) else \
        parameter_names(axis.keys)
    return {f"{axis.name}_{names[key]}": _label([row[j] for row in axis.values])
            for j, key in enumerate(axis.keys)}
