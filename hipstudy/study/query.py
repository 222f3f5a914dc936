"""The study reader: open a store, one row per case, status counts, case selection.

The CLI (``hipstudy query``, ``show``) and the report (:mod:`hipstudy.report.data`) both
read studies through this module.

Python equivalent of ``hipstudy query``::

    ds = hipstudy.open_study("results/demo.zarr")
    ds.sel(cup_radius_mm=25, friction="dry").max_penetration
    cases_frame(ds).query("friction == 'dry' and cup_radius_mm >= 16")
"""

from __future__ import annotations

import ast
import difflib
import json
import re
from collections import Counter
from collections.abc import Sequence

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from hipstudy.config.identity import NON_PHYSICS_KEYS
from hipstudy.config.units import UNIT_SUFFIXES
from hipstudy.errors import StoreError
from hipstudy.study.grid import parameter_names
from hipstudy.study.store import open_study
from hipstudy.variables import PER_CASE_DIMS

__all__ = ["cases_frame", "grid_dims", "open_study", "select_cases", "status_counts"]

PER_CASE_DIMS = PER_CASE_DIMS
"""Dims that belong to one case (from the output table); every other dim of a study
Dataset is a grid axis."""
SERIES_DIMS = ("time",)
"""Dims that make a variable a series rather than a per-case value in a table."""
CASE_ID_PATTERN = re.compile(r"^[0-9a-f]{16}$")
CONFIG_SKIP_GROUPS = NON_PHYSICS_KEYS
"""Config groups that are not case parameters (where and how the study ran)."""
YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def grid_dims(ds: xr.Dataset) -> tuple[str, ...]:
    """The swept-parameter dims of a study Dataset, in its dim order.

    Read from the Dataset itself (every dim but the per-case ones), so a Dataset whose
    zipped axis was re-indexed by a numeric component still reads right.
    """
    per_case = set(PER_CASE_DIMS) | set(ds.attrs.get("layout", {}).get("sizes", {}))
    return tuple(str(d) for d in ds.dims if d not in per_case)


def table_variables(ds: xr.Dataset) -> list[str]:
    """Variables that are one value (or one short ``peak`` vector) per case."""
    dims = set(grid_dims(ds))
    return [name for name, var in ds.data_vars.items()
            if not set(var.dims) & set(SERIES_DIMS) and set(var.dims) - {"peak"} <= dims]


def flat_config(mapping: dict, prefix: str = "", lists: bool = False) -> dict[str, object]:
    """A nested config dict as ``{"a.b.c": value}``; list values are left out (a table
    cell holds one value) unless ``lists``."""
    out: dict[str, object] = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flat_config(value, f"{name}.", lists))
        elif lists or not isinstance(value, list):
            out[name] = value
    return out


def config_frame(ds: xr.Dataset) -> pd.DataFrame:
    """One row per grid point (C order over :func:`grid_dims`): every case's resolved
    config values as columns named by :func:`~hipstudy.study.grid.parameter_names` (the
    grid's own dim names; NaN where no case)."""
    dims = grid_dims(ds)
    if "config_yaml" not in ds.variables:
        return pd.DataFrame(index=range(int(np.prod([ds.sizes[d] for d in dims]))))
    _load_in_place(ds, "config_yaml")
    texts = np.asarray(ds["config_yaml"].transpose(*dims).values, dtype=object).reshape(-1)
    columns = _config_columns(texts)
    names = parameter_names(list(columns))
    return pd.DataFrame({names[k]: values for k, values in columns.items()},
                        index=range(len(texts)))


def _physics(flat: dict) -> dict:
    return {k: v for k, v in flat.items() if k.split(".")[0] not in CONFIG_SKIP_GROUPS}


def _parse(text: object) -> dict:
    loaded = yaml.load(str(text), Loader=YAML_LOADER) if text else None  # noqa: S506
    return _physics(flat_config(loaded)) if isinstance(loaded, dict) else {}


def line_keys(lines: list[str]) -> dict[int, str]:
    """Line number → dotted key of each ``key: value`` line of a block-style YAML mapping
    (what OmegaConf writes), from its indentation."""
    keys, stack = {}, []
    for number, line in enumerate(lines):
        stripped = line.lstrip(" ")
        if not stripped or stripped.startswith(("#", "-")) or ":" not in stripped:
            continue
        depth = len(line) - len(stripped)
        while stack and stack[-1][0] >= depth:
            stack.pop()
        stack.append((depth, stripped.split(":", 1)[0]))
        keys[number] = ".".join(k for _, k in stack)
    return keys


def _rows_to_columns(rows: list[dict]) -> dict[str, list]:
    keys = list(dict.fromkeys(k for row in rows for k in row))
    return {k: [row.get(k, np.nan) for row in rows] for k in keys}


def _pieces(lines: list[str], varying: list[int]) -> list[str]:
    """The text of ``lines`` cut at its ``varying`` line numbers (sorted): the texts
    between them, so a text of that layout is ``pieces[0] + v1 + pieces[1] + ... + v_k +
    pieces[k]``, each ``v`` one line without its newline."""
    if not varying:
        return ["\n".join(lines)]
    pieces, before = [], -1
    for number in varying:
        between = lines[before + 1:number]
        pieces.append("".join(f"{line}\n" for line in between) if before < 0 else
                      "\n" + "".join(f"{line}\n" for line in between))
        before = number
    pieces.append("".join(f"\n{line}" for line in lines[before + 1:]))
    return pieces


def _line_values(text: str, pieces: list[str]) -> list[str] | None:
    """The varying lines of ``text`` if it is the reference text of :func:`_pieces` but
    for those lines (each without its newline), else None."""
    if not text.startswith(pieces[0]):
        return None
    pos, out = len(pieces[0]), []
    for piece in pieces[1:]:
        end = text.find("\n", pos)
        end = len(text) if end < 0 else end
        out.append(text[pos:end])
        if not text.startswith(piece, end):
            return None
        pos = end + len(piece)
    return out if pos == len(text) else None


def varying_lines(texts: Sequence[str]) -> tuple[list[str], dict[int, list[str]]] | None:
    """Where texts of one line layout differ: the first text's lines and, for every line
    number at which some text differs from it, that line of every text.

    Each text is matched against the first one cut at the lines known to vary
    (:func:`_line_values`: a few ``startswith``/``find`` calls per text, no split), and
    split only when it differs elsewhere too (then its differing lines join the varying
    ones and the matching starts over). None if the texts do not all have the first
    one's number of lines.
    """
    lines = texts[0].split("\n")
    varying: list[int] = []
    while True:
        pieces = _pieces(lines, varying)
        columns: list[list[str]] = [[] for _ in varying]
        for text in texts:
            values = _line_values(text, pieces)
            if values is None:
                own = text.split("\n")
                if len(own) != len(lines):
                    return None
                varying = sorted(set(varying) | {n for n, (a, b) in
                                                  enumerate(zip(own, lines, strict=True))
                                                  if a != b})
                break
            for column, value in zip(columns, values, strict=True):
                column.append(value)
        else:
            return lines, dict(zip(varying, columns, strict=True))


def _column(value: object, n: int, present: np.ndarray) -> object:
    """A config column of one ``value`` (NaN where no case), in the dtype pandas infers
    for the list ``[value, ..., nan, ...]`` (built without that list)."""
    missing = not present.all()
    dtype = pd.Series([value, np.nan] if missing else [value]).dtype
    if dtype.kind not in "fiub" or (missing and not isinstance(value, int | float)):
        column = np.full(n, np.nan, dtype=object)
        column[present] = value
        return column.tolist()
    column = np.full(n, value, dtype=dtype)
    if missing:
        column[~present] = np.nan
    return column


def _config_columns(texts: np.ndarray) -> dict[str, object]:
    """The flat physics config of every case, as columns (NaN where a case has none).

    The cases of one study differ in a few lines of one YAML layout (their swept keys), so
    the first text is parsed once and only the lines that differ are read
    (:func:`varying_lines`), each distinct value once: a full YAML parse costs ~1 ms per
    case, 100 s for 10^5 cases. Texts that do not share one line layout (or differ in
    anything but ``key: scalar`` lines) are parsed whole.
    """
    present = np.asarray([bool(t) for t in texts], dtype=bool)
    if not present.any():
        return {}
    shown = [str(t) for t in texts[present]]
    found = varying_lines(shown)
    if found is None:
        return _rows_to_columns([_parse(t) for t in texts])
    first, lines = found
    base = flat_config(yaml.load(shown[0], Loader=YAML_LOADER) or {})  # noqa: S506
    keys = line_keys(first)
    varying = {}
    for number, values in lines.items():
        key = keys.get(number)
        prefix = first[number].split(":", 1)[0] + ":"
        distinct = set(values)
        if key not in base or not all(v.startswith(prefix) for v in distinct):
            return _rows_to_columns([_parse(t) for t in texts])
        parsed = {v: yaml.load(v[len(prefix):], Loader=YAML_LOADER)  # noqa: S506
                  for v in distinct}
        if any(isinstance(p, dict | list) for p in parsed.values()):
            return _rows_to_columns([_parse(t) for t in texts])
        varying[key] = [parsed[v] for v in values]
    columns = {}
    for key, value in _physics(base).items():
        if key in varying:
            column = np.full(len(texts), np.nan, dtype=object)
            column[present] = varying[key]
            columns[key] = column.tolist()
        else:
            columns[key] = _column(value, len(texts), present)
    return columns


def cases_frame(ds: xr.Dataset, variables: list[str] | None = None,
                config: bool = True) -> pd.DataFrame:
    """One row per case: grid coordinates, config values, then ``variables``.

    Parameters
    ----------
    ds : xarray.Dataset
        A study Dataset (:func:`hipstudy.open_study`).
    variables : list of str, optional
        Per-case variables (default: every table one, see :func:`table_variables`),
        in SI units as stored (their ``units`` attrs: :func:`column_units`).
    config : bool
        Add every case's resolved config values (``friction``, ``cup_radius_mm``,
        ``friction_dynamic``, ...), so any parameter is queryable whether swept or not.

    Returns
    -------
    pandas.DataFrame
        Rows in C order over :func:`grid_dims`; ``peak`` variables become lists (NaN
        padding dropped).
    """
    dims = grid_dims(ds)
    names = table_variables(ds) if variables is None else variables
    coords = list(dims) + [c for c in ds.coords if c not in dims and ds[c].dims and
                           set(ds[c].dims) <= set(dims)]
    shape = tuple(ds.sizes[d] for d in dims)
    n_cases = int(np.prod(shape))
    columns = {}
    for name in coords + names:
        _load_in_place(ds, name)
        var = ds[name]
        own = [d for d in dims if d in var.dims]
        values = np.asarray(var.transpose(*own, ...).values)
        rest = values.shape[len(own):]
        values = values.reshape(tuple(var.sizes[d] if d in var.dims else 1 for d in dims)
                                + rest)
        values = np.broadcast_to(values, shape + rest).reshape((n_cases, *rest))
        if rest:
            columns[name] = _finite_lists(values)
        elif values.dtype.kind in "OUST":
            columns[name] = _texts(values)
        else:
            columns[name] = values
    frame = pd.DataFrame(columns, columns=coords + names)
    if config:
        extra = config_frame(ds)
        extra = extra[[c for c in extra.columns if c not in frame.columns]]
        frame = pd.concat([frame[coords], extra, frame[names]], axis=1)
    return frame


def _load_in_place(ds: xr.Dataset, name: str) -> None:
    """Read a lazily indexed (not dask) variable of ``ds`` into memory in ``ds`` itself:
    a transposed copy would not share the values it reads (xarray's copies do not share
    their cache), so ``config_yaml`` (≈ 150 MB at 10^5 cases) would be read twice."""
    variable = ds.variables[name]
    if variable.chunks is None:
        variable.load()


def _finite_lists(values: np.ndarray) -> list[list[float]]:
    """Each row of a 2-D array as a list of its finite values (floats), in order."""
    values = np.asarray(values, dtype=np.float64).reshape(len(values), -1)
    finite = np.isfinite(values)
    flat = values[finite].tolist()
    ends = np.cumsum(finite.sum(axis=1)).tolist()
    return [flat[start:end] for start, end in zip([0, *ends[:-1]], ends, strict=True)]


def _texts(values: np.ndarray) -> list:
    """A string array as a list of Python objects (bytes and numpy strings as ``str``)."""
    items = values.astype(object).tolist()
    if set(map(type, items)) <= {str, float, type(None)}:
        return items
    return [str(v) if isinstance(v, bytes | np.str_) else v for v in items]


def column_units(ds: xr.Dataset, columns: list[str]) -> dict[str, str]:
    """Units of table columns: a variable's or coordinate's ``units`` attr, or the unit a
    config key's name carries (``cup_radius_mm`` → mm); '' where none applies."""
    units = {}
    for column in columns:
        attr = ds[column].attrs.get("units", "") if column in ds.variables else ""
        if not attr:
            for suffix, unit in UNIT_SUFFIXES:
                if column.endswith(suffix):
                    attr = unit
                    break
        units[column] = "" if attr == "1" else str(attr)
    return units




def _scalar(value: np.ndarray) -> object:
    item = np.asarray(value).item()
    return str(item) if isinstance(item, bytes) else item


def select_cases(ds: xr.Dataset, where: str | None,
                 columns: Sequence[str] | None = None) -> pd.DataFrame:
    """:func:`cases_frame` filtered by a pandas query expression.

    Parameters
    ----------
    ds : xarray.Dataset
        A study Dataset (:func:`hipstudy.open_study`).
    where : str or None
        The filter (:func:`check_filter`); None or empty: every case.
    columns : sequence of str, optional
        The columns the caller uses. When they and the names in ``where`` are all grid
        coordinates or per-case variables, the frame holds only the coordinates and these
        (no config values): a query then reads only those variables, not every string of
        every case (``config_yaml`` ≈ 150 MB at 10^5 cases). Otherwise, or if the filter
        fails, the whole frame, so the rows, values and error messages are the same.

    Raises
    ------
    StoreError
        The expression is invalid or names an unknown column.
    """
    needed = _needed_variables(ds, where, columns)
    if needed is not None:
        frame = cases_frame(ds, needed, config=False)
        try:
            return frame.loc[matching(frame, where, "--where")] if where else frame
        except StoreError:
            pass  # the whole frame's error, which lists every column
    frame = cases_frame(ds)
    if not where:
        return frame
    return frame.loc[matching(frame, where, "--where")]


def _needed_variables(ds: xr.Dataset, where: str | None,
                      columns: Sequence[str] | None) -> list[str] | None:
    """The per-case variables (table order) that ``columns`` and the names of ``where``
    are, besides grid coordinates; None if one is neither (a config value, a typo) or
    ``where`` does not parse."""
    if columns is None:
        return None
    names = set(columns)
    if where:
        try:
            tree = _parsed_filter(where, "--where")
        except (StoreError, ValueError):  # the whole frame's path says why
            return None
        names |= {node.id for node in ast.walk(tree) if isinstance(node, ast.Name)}
    dims = grid_dims(ds)
    coords = {*dims, *(c for c in ds.coords if ds[c].dims and set(ds[c].dims) <= set(dims))}
    table = table_variables(ds)
    if not names <= coords | set(table):
        return None
    return [n for n in table if n in names and n not in coords]


FILTER_NODES = (
    ast.Expression, ast.BoolOp, ast.And, ast.Or, ast.UnaryOp, ast.Not, ast.USub, ast.UAdd,
    ast.Invert, ast.Compare, ast.Eq, ast.NotEq, ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.In,
    ast.NotIn, ast.BinOp, ast.Add, ast.Sub, ast.Mult, ast.Div, ast.FloorDiv, ast.Mod,
    ast.Pow, ast.BitAnd, ast.BitOr, ast.Name, ast.Load, ast.Constant, ast.List, ast.Tuple,
)
"""What a filter may contain: column names, literals, comparisons, and/or/not, in,
arithmetic. No attribute access, calls, subscripts, lambdas or pandas' ``@`` locals, so a
filter is data and never runs code."""


MAX_FILTER_CHARS = 2000
"""Longest ``--where`` / ``--cases`` expression [characters]: a filter of a few terms is a
few dozen; 5000 terms (20 000 characters) exhaust Python's parser (RecursionError)."""


def _parsed_filter(where: str, option: str) -> ast.Expression:
    """``where`` parsed as one Python expression.

    Raises
    ------
    StoreError
        Longer than :data:`MAX_FILTER_CHARS`, or a syntax error.
    """
    if len(where) > MAX_FILTER_CHARS:
        raise StoreError(f"{option} {where[:40]!r}...: is {len(where)} characters long; a "
                         f"filter has at most {MAX_FILTER_CHARS} (select with fewer terms, "
                         "e.g. cup_radius_mm in [16, 20, 25]).")
    try:
        return ast.parse(where.strip(), mode="eval")
    except SyntaxError as exc:
        # Python gives offset 0 for an expression that ends too early ("a >").
        where_at = f"at column {exc.offset}" if exc.offset else "at its end"
        reason = "" if exc.msg == "invalid syntax" else f": {exc.msg}"
        raise StoreError(f"{option} {where!r} is not a valid selection (syntax error "
                         f"{where_at}{reason}); write e.g. \"friction == 'dry' and "
                         "cup_radius_mm >= 16\".") from None


def check_filter(where: str, columns: list[str], option: str) -> None:
    """Refuse a filter that is not a data-only expression over ``columns``.

    Raises
    ------
    StoreError
        A syntax error, a construct outside :data:`FILTER_NODES`, or an unknown name.
    """
    tree = _parsed_filter(where, option)
    # Unknown names tested for equality with a known column read as unquoted text values.
    compared = {operand.id for cmp in ast.walk(tree) if isinstance(cmp, ast.Compare)
                and all(isinstance(op, ast.Eq | ast.NotEq) for op in cmp.ops)
                for operand in [cmp.left, *cmp.comparators]
                if isinstance(operand, ast.Name) and any(
                    isinstance(o, ast.Name) and o.id in columns
                    for o in [cmp.left, *cmp.comparators])}
    for node in ast.walk(tree):
        if not isinstance(node, FILTER_NODES):
            raise StoreError(f"{option} {where!r} is not a valid selection: "
                             f"{type(node).__name__} is not allowed (a filter compares "
                             "columns with literals: ==, <, in, and, or, not, arithmetic).")
        if isinstance(node, ast.Constant) and not isinstance(
                node.value, str | int | float | bool | type(None)):
            raise StoreError(f"{option} {where!r} is not a valid selection: the literal "
                             f"{node.value!r} is not a number or a string.")
        if isinstance(node, ast.Name) and node.id not in columns:
            raise StoreError(f"{option} {where!r} is not a valid selection: no column "
                             f"{node.id!r}"
                             f"{unknown_column_hint(node.id, columns, node.id in compared)}; "
                             "columns "
                             f"are {', '.join(columns)}.")


def unknown_column_hint(name: str, columns: Sequence[str], quote_hint: bool = True) -> str:
    """`` (did you mean X?)`` for a misspelt column, else (``quote_hint``) a reminder that a
    text value is quoted (``friction == dry`` reads ``dry`` as a column), or ''."""
    close = difflib.get_close_matches(name, [str(c) for c in columns], n=2, cutoff=0.75)
    if close:
        return f" (did you mean {' or '.join(close)}?)"
    return f" (a text value is quoted: == '{name}')" if quote_hint else ""


def _holds_lists(column: pd.Series) -> bool:
    """True if a cell of ``column`` is a list (a ``peak`` variable's cells): only object
    columns can hold one, and pandas' C type inference says which hold only strings or
    numbers."""
    if column.dtype != object:
        return False
    if pd.api.types.infer_dtype(column, skipna=True) in SCALAR_INFERRED:
        return False
    return any(isinstance(v, list) for v in column.tolist())


SCALAR_INFERRED = ("string", "empty", "floating", "integer", "mixed-integer-float",
                   "boolean", "decimal", "bytes")
"""What :func:`pandas.api.types.infer_dtype` returns for an object column without a list
(a list makes it ``mixed``)."""


def matching(frame: pd.DataFrame, where: str, option: str) -> pd.Index:
    """Index of the rows of ``frame`` for which the filter ``where`` holds.

    ``where`` is checked by :func:`check_filter` (data only), then evaluated by pandas.

    Raises
    ------
    StoreError
        The expression is invalid, not data-only, or names an unknown column
        (``option`` names the command-line option in the message).
    """
    scalars = frame[[c for c in frame.columns if not _holds_lists(frame[c])]]
    check_filter(where, [str(c) for c in scalars.columns], option)
    try:
        return scalars.query(where, engine="python").index
    except Exception as exc:  # noqa: BLE001 - pandas raises many kinds for a bad expression
        kinds = _kinds(scalars, where) if isinstance(exc, TypeError) and any(
            text in str(exc) for text in MISMATCH_TEXTS) else ""
        if kinds:
            raise StoreError(f"{option} {where!r} is not a valid selection: it compares values "
                             f"of different kinds ({kinds}); a number is written bare "
                             "(cup_radius_mm > 20), a text quoted (friction == 'dry')."
                             ) from None
        known = ", ".join(scalars.columns)
        raise StoreError(f"{option} {where!r} is not a valid selection "
                         f"({type(exc).__name__}: {exc}); columns are {known}.") from None


MISMATCH_TEXTS = ("Invalid comparison", "not supported between")
"""What pandas' and Python's TypeErrors say when a comparison mixes numbers and text (other
TypeErrors, e.g. ``x in 20``, keep their own message)."""


def _kinds(frame: pd.DataFrame, where: str) -> str:
    """What the columns that ``where`` names hold, each with a value of its own:
    ``cup_radius_mm holds numbers, e.g. 25.0; status holds text, e.g. 'ok'``."""
    names = dict.fromkeys(node.id for node in ast.walk(ast.parse(where.strip(), mode="eval"))
                          if isinstance(node, ast.Name) and node.id in frame.columns)
    parts = []
    for name in names:
        column = frame[name]
        kind = ("true/false" if pd.api.types.is_bool_dtype(column) else "numbers"
                if pd.api.types.is_numeric_dtype(column) else "text")
        values = column.dropna().tolist()
        example = f", e.g. {values[0]!r}" if values else ""
        parts.append(f"{name} holds {kind}{example}")
    return "; ".join(parts)


def status_counts(ds: xr.Dataset) -> dict[str, int]:
    """Number of cases per status (``ok``, ``failed``, ``missing``)."""
    counts = Counter(np.asarray(ds.status.values, dtype=object).reshape(-1).tolist())
    return {k: counts.get(k, 0) for k in ("ok", "failed", "missing")}


def parse_selector(ds: xr.Dataset, selector: str) -> dict[str, int]:
    """Grid position of one case from ``dim=value,dim=value`` or its 16-hex case id.

    Raises
    ------
    StoreError
        Unknown dim or value, a dim left out, or an id that is not in the store.
    """
    dims = grid_dims(ds)
    if CASE_ID_PATTERN.match(selector.strip()):
        ids = np.asarray(ds.case_id.values, dtype=object)
        hits = np.argwhere(ids == selector.strip())
        if not hits.size and not (ids.ndim == 0 and ids.item() == selector.strip()):
            raise StoreError(f"--case {selector}: no case with this id in the store.")
        return dict(zip(dims, (int(i) for i in hits[0]), strict=True)) if dims else {}
    at = {}
    for part in filter(None, (p.strip() for p in selector.split(","))):
        dim, sep, text = part.partition("=")
        if not sep or dim not in dims:
            raise StoreError(f"--case {selector}: {part!r} is not dim=value; dims are "
                             f"{', '.join(dims) or 'none (one case: use its id)'}.")
        if dim in at:
            raise StoreError(f"--case {selector}: {dim} is given twice; give each of "
                             f"{', '.join(dims)} once.")
        labels = [_scalar(v) for v in ds[dim].values]
        value = _parse_label(text, labels)
        if value not in labels:
            raise StoreError(f"--case {selector}: {dim}={text} is not in the store; values "
                             f"are {', '.join(map(str, labels))}.")
        at[dim] = labels.index(value)
    missing = [d for d in dims if d not in at]
    if missing:
        raise StoreError(f"--case {selector}: give a value for {', '.join(missing)} too.")
    return at


def _parse_label(text: str, labels: list) -> object:
    if labels and all(isinstance(v, float) for v in labels):
        try:
            return float(text)
        except ValueError:
            return text
    return text.strip("'\"")


def to_json(frame: pd.DataFrame) -> str:
    """Rows as a JSON list of objects (NaN → null)."""
    records = json.loads(frame.to_json(orient="records", double_precision=15))
    return json.dumps(records, indent=2)
