"""Census of bad inputs by family (issue #12): each one through the ``hipstudy`` CLI.

Every attempt runs ``hipstudy.cli.main(ARGV)`` in this process (stderr captured at the
file-descriptor level, so a log line or a C-level message counts too) in an empty
temporary working directory, and is *handled* when

- the exit code is 2 (an input error),
- stderr is exactly one line, starting ``hipstudy: error:``, with no traceback and not the
  catch-all ``unexpected ...`` sentence,
- that sentence names the key (option, file) and the value given (each attempt lists the
  texts it must contain), and
- nothing was written: the working directory is still empty and the test store unchanged.

A few inputs are odd but valid (a UTF-8 BOM, a quoted header): they are handled when they
are accepted (``run --cfg job`` exits 0).

Families: ``config values`` (every numeric key of the planar and spatial models and of
``cluster.*``/``study.*``: nan, inf, -1e30, 1e30, a word, empty, a list, a bool, and a
fraction for integer keys), ``config choices`` (group options, choice and bool keys, the
band, store names, override syntax, interpolations, sweeps), ``csv gait files``, ``study
files``, ``filters`` (``query --where`` / ``report --cases`` injection and other
selectors), ``cli paths`` (``--out`` a file or a store, ``wav --out DIR``, missing stores).
Store faults (damaged chunks and metadata, disk full, lock files) need a store damaged on
disk and a subprocess per verb; they are the tests of ``tests/study/test_damaged_store.py``,
``test_disk_full.py`` and ``test_lock_safety.py``, counted here by collecting them (run
them with pytest).

Usage::

    PYTHONPATH=. python benchmarks/bad_inputs.py            # every family, the table
    PYTHONPATH=. python benchmarks/bad_inputs.py -k csv -v  # one family, every attempt

Exit status 0 if every input is handled, 1 otherwise. Cost: ~2 min of CPU (113 s user +
sys measured, the 2-case test store and its worker included; ~25 ms per input once Hydra's
compositions are cached): one 2-case store is run first (for the filter and path
families); every other input fails in validation before any simulation. Wall time follows
the machine's load: 313 s at load average 7, 644 s at 13 on the shared 2-core machine.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from hipstudy.cli import main
from hipstudy.config.validate import RULES, SPATIAL_RULES

REPO = Path(__file__).resolve().parents[1]
TIMEOUT_S = 60
"""Per attempt: an input that is wrongly accepted starts a run; it must not hang the census."""
QUIET = ["--no-progress", "solver.duration_s=0.002", "cluster.n_workers=1",
         "analysis.lyapunov=false"]
"""Added to a ``run`` (unless the attempt sets that key): a wrongly accepted input runs a
2 ms case on one worker instead of the 5 s default."""
HEADER = "time [s],f_x [N],f_y [N],omega [rad/s]"
ROWS = "0,0,100,0\n0.5,0,200,1\n1,0,100,0\n"


@dataclass
class Attempt:
    """One bad input: the argv, the texts its sentence must name, what it should end in."""

    family: str
    argv: list[str]
    names: list[tuple[str, ...]] = field(default_factory=list)
    """Each entry: texts of which at least one must be in the sentence (key, value)."""
    accept: bool = False
    """Odd but valid: handled when the CLI accepts it (exit 0)."""
    label: str = ""

    def shown(self) -> str:
        return (self.label or " ".join(self.argv)).replace("\n", "\\n")


class Timeout(BaseException):
    """An attempt ran past :data:`TIMEOUT_S` (a BaseException: main() catches Exception)."""


def _alarm(signum: int, frame: object) -> None:
    raise Timeout


@contextlib.contextmanager
def captured_stderr() -> io.StringIO:
    """Capture fd 2 (and ``sys.stderr``) into the yielded buffer."""
    buffer = io.StringIO()
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield buffer
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            buffer.write(tmp.read().decode("utf-8", "replace"))


def listing(path: Path) -> list[str]:
    """Every path below ``path`` with its size (what 'nothing written' compares)."""
    return sorted(f"{p.relative_to(path)}:{p.stat().st_size if p.is_file() else '-'}"
                  for p in path.rglob("*")) if path.exists() else []


def attempt(item: Attempt, store: Path | None) -> tuple[bool, str]:
    """Run one attempt; return whether it was handled and why not."""
    work = Path(tempfile.mkdtemp(prefix="bad-"))
    before = listing(store) if store else []
    code: object = None
    out = io.StringIO()
    cwd = os.getcwd()
    argv = [a.replace("{work}", str(work)) for a in item.argv]
    signal.alarm(TIMEOUT_S)
    try:
        os.chdir(work)
        with captured_stderr() as err, contextlib.redirect_stdout(out):
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse
                code = exc.code
            except Timeout:
                code = "timeout"
    finally:
        signal.alarm(0)
        os.chdir(cwd)
    text = err.getvalue()
    written = listing(work)
    shutil.rmtree(work, ignore_errors=True)
    if item.accept:
        return (code == 0, "" if code == 0 else f"exit {code}: {text.strip()[:300]}")
    why = []
    if code != 2:
        why.append(f"exit {code}")
    lines = text.splitlines()
    if "Traceback" in text:
        why.append("traceback")
    if len(lines) != 1 or not lines[0].startswith("hipstudy: error: "):
        why.append(f"{len(lines)} stderr lines")
    elif lines[0].startswith("hipstudy: error: unexpected "):
        why.append("the catch-all sentence")
    for options in item.names:
        if not any(o in text for o in options):
            why.append(f"does not name {options[0]!r}")
    if written:
        why.append(f"wrote {written[:3]}")
    if store and listing(store) != before:
        why.append("changed the test store")
    if why:
        return False, "; ".join(why) + f": {text.strip()[:300]!r}"
    return True, ""


# ---------------------------------------------------------------- families of inputs


def _value_spellings(raw: str) -> tuple[str, ...]:
    """How a value may be echoed in a sentence: as typed, or as Python/%g prints it."""
    shown = {raw}
    with contextlib.suppress(ValueError):
        number = float(raw)
        shown |= {repr(number), f"{number:g}"}
        if number.is_integer() and math.isfinite(number):
            shown.add(str(int(number)))
    if raw.startswith("["):
        shown.add(raw.replace(",", ", "))
    if raw in ("true", "false"):
        shown.add(raw.capitalize())
    return tuple(shown)


NUMERIC_BAD = ("nan", "inf", "-1e30", "1e30", "abc", "", "[1,2]", "true")
EXTRA_PLANAR = ("gait.flexion_mean_deg", "gait.flexion_amplitude_deg", "gait.load_scale",
                "gait.period_s")
CONSTANT_GAIT = ("gait.load_n", "gait.load_x_n")
CLUSTER_NUMERIC = ("cluster.n_workers", "cluster.allowed_failures", "cluster.batch_size")
SLURM_NUMERIC = ("cluster.n_jobs", "cluster.cores", "cluster.processes")
STUDY_NUMERIC = ("study.max_cases",)


def _run(*overrides: str) -> list[str]:
    keys = {o.split("=", 1)[0].lstrip("~+") for o in overrides}
    quiet = [q for q in QUIET if q.split("=", 1)[0] not in keys]
    store = [] if keys & {"study.store", "study.name"} else ["study.store={work}/s.zarr"]
    return ["run", *quiet, *overrides, *store]


def config_values() -> list[Attempt]:
    """Every numeric key x the values of :data:`NUMERIC_BAD` (and a fraction if integer)."""
    keys = [(r.key, [], r.integer) for r in RULES]
    keys += [(k, [], False) for k in EXTRA_PLANAR]
    keys += [(k, ["gait=constant"], False) for k in CONSTANT_GAIT]
    keys += [(r.key, ["model=spatial"], r.integer) for r in SPATIAL_RULES]
    keys += [(k, [], True) for k in (*CLUSTER_NUMERIC, *STUDY_NUMERIC)]
    keys += [(k, ["cluster=slurm"], True) for k in SLURM_NUMERIC]
    keys.append(("cluster.no_workers_timeout_s", [], False))
    seen, out = set(), []
    for key, context, integer in keys:
        if key in seen:
            continue
        seen.add(key)
        for raw in (*NUMERIC_BAD, *(("2.5",) if integer else ())):
            out.append(Attempt("config values", _run(*context, f"{key}={raw}"),
                               [(key,), _value_spellings(raw)]))
    return out


def config_choices() -> list[Attempt]:
    """Group options, choice and bool keys, the band, names, syntax, interpolation, sweeps."""
    out = []

    def add(overrides: list[str], *names: tuple[str, ...] | str, multirun: bool = False,
            argv: list[str] | None = None) -> None:
        base = argv if argv is not None else _run(*overrides)
        if multirun:
            base = [base[0], "-m", *base[1:]]
        out.append(Attempt("config choices", base,
                           [n if isinstance(n, tuple) else (n,) for n in names]))

    for group, bad in (("friction", "wet"), ("gait", "walk"), ("initial", "bottom"),
                       ("model", "cube"), ("cluster", "k8s"), ("implant", "nope"),
                       ("material", "steel"), ("contact", "glue"), ("solver", "euler"),
                       ("analysis", "none"), ("friction", "")):
        add([f"{group}={bad}"], f"{group}={bad}")
    for key, bad, context in (("friction.law", "nope", []), ("friction.law", "", []),
                              ("solver.method", "euler", []), ("solver.method", "1", []),
                              ("implant.rim_contact", "glue", ["model=spatial"]),
                              ("model.name", "cube", []), ("gait.name", "walk", []),
                              ("study.time_series", "abc", []), ("study.time_series", "7", []),
                              ("study.time_series", "-5", []), ("study.time_series", "", []),
                              ("cluster.name", "k8s", []),
                              ("cluster.address", "garbage", ["cluster=address"]),
                              ("cluster.address", "foo://h:1", ["cluster=address"]),
                              ("cluster.address", "tcp://h:99999", ["cluster=address"]),
                              ("cluster.address", "", ["cluster=address"]),
                              ("cluster.dashboard_address", "garbage", []),
                              ("cluster.dashboard_address", ":99999", []),
                              ("cluster.dashboard_address", "[1,2]", []),
                              ("cluster.memory", "lots", ["cluster=slurm"]),
                              ("cluster.walltime", "forever", ["cluster=slurm"]),
                              ("cluster.walltime", "", ["cluster=slurm"]),
                              ("cluster.memory", "-5GB", ["cluster=slurm"])):
        add([*context, f"{key}={bad}"], key, _value_spellings(bad))
    for key in ("initial.relative", "analysis.lyapunov"):
        for bad in ("maybe", "1", "", "[true]", "yes please"):
            add([f"{key}='{bad}'" if " " in bad else f"{key}={bad}"], key)
    for bad in ("maybe", "2"):
        add(["gait=csv", "gait.path={work}/../p.csv", f"gait.periodic={bad}"], "gait.periodic")
    for bad in ("abc", "[10000,300]", "[0,1e9]", "[nan,1000]", "[300]", "", "[300,abc]",
                "[-5,100]", "[300,inf]", "[30000,40000]", "[true,false]", "[300,1000,2000]"):
        add([f"analysis.band_hz={bad}"], "analysis.band_hz")
    for bad in ("", "../x", "../../x", "a/b", "/abs", "..", ".", "x\ny", "a b/../../c"):
        add([f"study.name={bad}"], "study.name")
    add(["study.store="], "study.store")
    # Hydra's override grammar, keys and interpolations.
    for bad, named in (("implant.cup_radius_mm=[1,", "malformed override"),
                       ("=5", "=5"), ("implant.cup_radius_mm", "implant"),
                       ("implant.cup_radius=25", "implant.cup_radius=25"),
                       ("nonsense=3", "nonsense=3"), ("+implant.foo=1", "+implant.foo"),
                       ("++implant.foo=1", "implant.foo"), ("~friction.law", "friction.law"),
                       ("~implant", "implant"), ("~solver.cycles", "solver.cycles"),
                       ("implant.cup_radius_mm=${oc.env:NOPE_HIPSTUDY}",
                        "implant.cup_radius_mm"),
                       ("implant.cup_radius_mm=${implant.cup_radius_mm}",
                        "implant.cup_radius_mm"),
                       ("implant.cup_radius_mm=${nope.key}", "implant.cup_radius_mm"),
                       ("implant.cup_radius_mm=${oc.decode:'[1'}", "implant.cup_radius_mm"),
                       ("implant.cup_radius_mm=${oc.select:}", "implant.cup_radius_mm"),
                       ("implant={a:1}", "implant"),
                       ("implant.cup_radius_mm={a:1}", "implant.cup_radius_mm"),
                       ("implant.cup_radius_mm=25,16", "implant.cup_radius_mm")):
        add([bad], named)
    # Sweeps (-m): empty or backwards ranges, a bad value among good ones, a bad zip.
    for bad, named in (("implant.cup_radius_mm=range(16,10)", "implant.cup_radius_mm"),
                       ("implant.cup_radius_mm=range(16,26,0)", "implant.cup_radius_mm"),
                       ("implant.cup_radius_mm=25,abc", "implant.cup_radius_mm"),
                       ("implant.cup_radius_mm=25,-1", "implant.cup_radius_mm"),
                       ("friction=dry,wet", "friction=wet"),
                       ("implant.cup_radius_mm=range(16,26,0.00001)", "study.max_cases"),
                       ("implant.cup_radius_mm=choice()", "implant.cup_radius_mm"),
                       ("implant.cup_radius_mm=interval(1,2)", "implant.cup_radius_mm")):
        add([bad], named, multirun=True)
    add([], "--zip", argv=[*_run("implant.cup_radius_mm=25,16"), "--zip", "bad"])
    add([], ("--zip", "zip z"), argv=["run", "-m", *_run("implant.cup_radius_mm=25,16",
                                               "friction=dry,low,none")[1:],
                           "--zip", "z=implant.cup_radius_mm,friction"])
    add([], "--config-dir", argv=["run", "--config-dir", "{work}/nope", *QUIET])
    add([], "--cfg", argv=["run", "--cfg", "some"])
    add([], "--bogus", argv=["run", "--bogus"])
    add([], "VERB", argv=["frobnicate"])
    add([], "store", argv=["query"])
    return out


def csv_files(inputs: Path) -> list[Attempt]:
    """Gait CSV profiles: encodings, headers, values and periods."""
    cases: dict[str, tuple[bytes, tuple[str, ...], bool]] = {
        "binary": (b"\0\1\2binary" * 20, ("binary",), False),
        "latin-1": ((HEADER + "\n# \xe9t\xe9\n" + ROWS).encode("latin-1"), ("UTF-8",), False),
        "utf-16": (f"{HEADER}\n{ROWS}".encode("utf-16"), ("UTF-8", "binary"), False),
        "empty": (b"", ("empty", "header", "time"), False),
        "header only": (f"{HEADER}\n".encode(), ("row",), False),
        "one row": (f"{HEADER}\n0,0,100,0\n".encode(), ("row",), False),
        "duplicate column": (
            b"time [s],f_x [N],f_y [N],f_y [N],omega [rad/s]\n0,0,1,1,0\n1,0,1,1,0\n",
            ("f_y",), False),
        "duplicate column, other unit": (
            b"time [s],f_x [N],f_y [N],f_y [kN],omega [rad/s]\n0,0,1,1,0\n1,0,1,1,0\n",
            ("f_y",), False),
        "bom + missing column": (
            b"\xef\xbb\xbftime [s],f_y [N],omega [rad/s]\n0,1,0\n1,1,0\n", ("f_x",), False),
        "quoted header + missing column": (
            b'"time [s]","f_y [N]","omega [rad/s]"\n0,1,0\n1,1,0\n', ("f_x",), False),
        "tiny period": ((HEADER + "\n0,0,100,0\n0.5e-12,0,200,1\n1e-12,0,100,0\n").encode(),
                        ("1e-12",), False),
        "tiny period in ms": ((HEADER.replace("[s]", "[ms]") +
                               "\n0,0,100,0\n0.0005,0,200,1\n0.001,0,100,0\n").encode(),
                              ("1e-06", "0.001"), False),
        "missing column": (b"time [s],f_y [N],omega [rad/s]\n0,300,0\n1,300,0\n", ("f_x",),
                           False),
        "NaN row": (f"{HEADER}\n0,0,300,0\n0.5,0,nan,1\n1,0,300,0\n".encode(),
                    ("NaN", "f_y"), False),
        "inf row": (f"{HEADER}\n0,0,300,0\n0.5,0,inf,1\n1,0,300,0\n".encode(),
                    ("inf", "f_y"), False),
        "empty field": (f"{HEADER}\n0,0,300,0\n0.5,0,,1\n1,0,300,0\n".encode(),
                        ("f_y", "line 3", "number"), False),
        "ragged row": (f"{HEADER}\n0,0,300,0\n0.5,0\n1,0,300,0\n".encode(),
                       ("line 3", "field", "column"), False),
        "extra field": (f"{HEADER}\n0,0,300,0\n0.5,0,200,1,9\n1,0,300,0\n".encode(),
                        ("line 3", "field", "column"), False),
        "semicolons": (HEADER.replace(",", ";").encode() + b"\n0;0;1;0\n1;0;1;0\n",
                       ("column", "comma"), False),
        "non-monotonic time": (f"{HEADER}\n0,0,3,0\n0.5,0,3,1\n0.4,0,2,1\n1,0,3,0\n".encode(),
                               ("time",), False),
        "missing unit": (b"time,f_x [N],f_y [N],omega [rad/s]\n0,0,3,0\n1,0,3,0\n",
                         ("'time'",), False),
        "unknown unit": (b"time [s],f_x [lbf],f_y [N],omega [rad/s]\n0,0,3,0\n1,0,3,0\n",
                         ("lbf",), False),
        "not a number": (f"{HEADER}\n0,0,300,0\n0.5,0,heavy,1\n1,0,300,0\n".encode(),
                         ("heavy",), False),
        "open cycle": (f"{HEADER}\n0,0,300,0\n0.5,0,3000,1\n1,0,400,0\n".encode(),
                       ("gait.periodic",), False),
        "absurd force": (f"{HEADER}\n0,0,1e300,0\n0.5,0,1e300,1\n1,0,1e300,0\n".encode(),
                         ("f_y", "1e+300"), False),
        "absurd speed": (f"{HEADER}\n0,0,300,0\n0.5,0,300,1e30\n1,0,300,0\n".encode(),
                         ("omega", "1e+30"), False),
        # Odd but valid: accepted.
        "utf-8 bom": (b"\xef\xbb\xbf" + f"{HEADER}\n{ROWS}".encode(), (), True),
        "quoted header": (('"time [s]","f_x [N]","f_y [N]","omega [rad/s]"\n' + ROWS).encode(),
                          (), True),
        "crlf": (f"{HEADER}\n{ROWS}".replace("\n", "\r\n").encode(), (), True),
        "starts at t < 0": (f"{HEADER}\n-1,0,100,0\n0,0,200,1\n1,0,100,0\n".encode(), (),
                            True),
    }
    out = []
    for number, (name, (content, named, accept)) in enumerate(cases.items()):
        path = inputs / f"gait{number}.csv"
        path.write_bytes(content)
        argv = (["run", "--cfg", "job", "gait=csv", f"gait.path={path}"] if accept else
                _run("gait=csv", f"gait.path={path}"))
        out.append(Attempt("csv gait files", argv, [("gait.path",), named], accept=accept,
                           label=f"csv: {name}"))
    for name, path in (("a directory", inputs), ("no such file", inputs / "absent.csv"),
                       ("empty path", "")):
        out.append(Attempt("csv gait files", _run("gait=csv", f"gait.path={path}"),
                           [("gait.path",)], label=f"csv: {name}"))
    return out


def study_files(inputs: Path) -> list[Attempt]:
    """Study YAML files: syntax, tags, keys, sweeps, overrides, zips.

    A fault of the file itself (YAML, encoding, top-level keys) must name the file; a bad
    value in it must name the key and value (as on the command line)."""
    file = "{file}"
    cases: dict[str, tuple[str, tuple[str, ...], bool]] = {
        "tab": ("description: x\ngrid:\n\timplant.cup_radius_mm: 25,16\n", (file, "tab"), False),
        "bad tag": ("description: !!python/object:os.system x\n", (file, "tag"), False),
        "unclosed": ("description: [unclosed\n", (file, "line 2"), False),
        "latin-1": ("\xe9t\xe9: 1\n", (file, "UTF-8"), False),
        "binary": ("\0\1\2\3", (file,), False),
        "a list": ("- a\n- b\n", (file,), False),
        "a scalar": ("just words\n", (file,), False),
        "unknown key": ("description: x\ngrids:\n  friction: dry,low\n", (file, "grids"), False),
        "grid not a mapping": ("grid: 5\n", (file, "grid"), False),
        "bad sweep value": ("grid:\n  implant.cup_radius_mm: 25,abc\n",
                            ("implant.cup_radius_mm", "abc"), False),
        "bad sweep syntax": ("grid:\n  implant.cup_radius_mm: range(1,\n",
                             ("implant.cup_radius_mm", "range(1,"), False),
        "empty sweep": ("grid:\n  implant.cup_radius_mm: range(16,10)\n",
                        ("implant.cup_radius_mm", "range(16,10)"), False),
        "zero-step sweep": ("grid:\n  implant.cup_radius_mm: range(16,26,0)\n",
                            ("implant.cup_radius_mm", "range(16,26,0)"), False),
        "unknown grid key": ("grid:\n  implant.cup_radius: 25,16\n", ("implant.cup_radius",),
                             False),
        "unknown group option": ("grid:\n  friction: dry,wet\n", ("friction=wet",), False),
        "grid sweep a mapping": ("grid:\n  friction: {a: 1}\n", (file, "friction"), False),
        "grid sweep a list": ("grid:\n  friction: [dry, low]\n", (file, "friction"), False),
        "overrides not a list": ("overrides: solver.duration_s=0.1\n", (file, "overrides"),
                                 False),
        "overrides not strings": ("overrides:\n  - {a: 1}\n", (file, "overrides"), False),
        "overrides bad value": ("overrides:\n  - implant.clearance_mm=-1\n",
                                ("implant.clearance_mm=-1",), False),
        "overrides unknown key": ("overrides:\n  - nonsense=1\n", ("nonsense=1",), False),
        "zip not a mapping": ("grid:\n  friction: dry,low\nzip: 5\n", (file, "zip"), False),
        "zip unequal lengths": ("grid:\n  friction: dry,low\n  implant.cup_radius_mm: 25,20,16\n"
                                "zip:\n  z: [friction, implant.cup_radius_mm]\n",
                                ("zip z", "friction", "implant.cup_radius_mm"), False),
        "zip unknown key": ("grid:\n  friction: dry,low\nzip:\n  z: [friction, nope]\n",
                            ("zip z", "nope"), False),
        "duplicate key": ("description: a\ndescription: b\n", (file, "description"), False),
        "interpolation": ("description: ${oc.env:NOPE_HIPSTUDY}\n", (file, "description"),
                          False),
        "huge grid": ("grid:\n  implant.cup_radius_mm: range(16,26,0.00001)\n",
                      ("study.max_cases", "1000000"), False),
        # Odd but valid: accepted (planned, not run).
        "empty file": ("", (), True),
        "comments only": ("# nothing yet\n", (), True),
    }
    out = []
    for number, (name, (content, texts, accept)) in enumerate(cases.items()):
        path = inputs / f"study{number}.yaml"
        path.write_bytes(content.encode("latin-1"))
        argv = (["run", "--study", str(path), "--cfg", "job"] if accept else
                ["run", "--study", str(path), *QUIET, "study.store={work}/s.zarr"])
        out.append(Attempt("study files", argv,
                           [((path.name,) if t == file else (t,)) for t in texts],
                           accept=accept, label=f"study: {name}"))
    for name, study in (("unknown name", "no_such_study"), ("a directory", str(inputs) + "/"),
                        ("no such file", str(inputs / "absent.yaml"))):
        out.append(Attempt("study files", ["run", "--study", study, *QUIET],
                           [(Path(study).name,)], label=f"study: {name}"))
    return out


FILTER_PAYLOADS = (
    "@pd.io.common.os.system('touch pwned') == 0",
    "@scalars.to_csv('/tmp/hipstudy-pwned.csv') == 0",
    "friction.__class__ == 1",
    "__import__('os').system('touch pwned') == 0",
    "friction[0] == 'd'",
    "(lambda: 1)() == 1",
    "[x for x in friction] == 1",
    "(a := 1) == 1",
    "f'{friction}' == 'dry'",
    "friction.str.contains('d')",
    "cup_radius_mm.sum() > 1",
    "nope > 1",
    "friction ==",
    "friction == 'dry'; import os",
    "friction == 'dry' if True else 1",
    "__builtins__ == 1",
    "*friction == 1",
    "cup_radius_mm ** 1e9 ** 1e9 > 1",
    "1" + " + 1" * 5000,
)


def filters(store: Path) -> list[Attempt]:
    """``query --where`` and ``report --cases``: code, unknown names, syntax; selectors."""
    out = []
    for expr in FILTER_PAYLOADS:
        out.append(Attempt("filters", ["query", str(store), "--where", expr], [("--where",)],
                           label=f"--where {expr[:60]!r}"))
        out.append(Attempt("filters", ["report", str(store), "--out", "{work}/rep",
                                       "--cases", expr], [("--cases",)],
                           label=f"--cases {expr[:60]!r}"))
    for var in ("nope", "__class__", "status,nope"):
        out.append(Attempt("filters", ["query", str(store), "--vars", var], [("--vars",)]))
    out.append(Attempt("filters", ["query", str(store), "--format", "xml"], [("--format",)]))
    for case in ("cup_radius_mm=99", "nope=1", "abc", "cup_radius_mm=abc", "",
                 "cup_radius_mm=25,cup_radius_mm=16", "__class__=1"):
        out.append(Attempt("filters", ["wav", str(store), "--case", case, "--out",
                                       "{work}/a.wav"], [("--case",)]))
    return out


def cli_paths(store: Path, inputs: Path) -> list[Attempt]:
    """Outputs on the wrong kind of path, stores that are not stores, names leaving results/."""
    a_file = inputs / "file.txt"
    a_file.write_text("keep\n")
    not_store = inputs / "plain_dir"
    not_store.mkdir()
    (not_store / "notes.txt").write_text("mine\n")
    case = "cup_radius_mm=25"
    out = [
        Attempt("cli paths", ["report", str(store), "--out", str(a_file)], [("--out",)]),
        Attempt("cli paths", ["report", str(store), "--out", str(store)], [("--out",)]),
        Attempt("cli paths", ["report", str(store), "--out", str(store / "rep")], [("--out",)]),
        Attempt("cli paths", ["report", str(store), "--out", str(store / "status")],
                [("--out",)]),
        Attempt("cli paths", ["report", str(store), "--compare", str(inputs / "absent.zarr"),
                              "--out", "{work}/rep"], [("absent.zarr",)]),
        Attempt("cli paths", ["wav", str(store), "--case", case, "--out", str(inputs)],
                [("--out",)]),
        Attempt("cli paths", ["wav", str(store), "--case", case, "--out", "{work}"],
                [("--out",)]),
        Attempt("cli paths", ["wav", str(store), "--case", case, "--out",  # made: valid
                              "{work}/no/such/dir/a.wav"], accept=True),
        Attempt("cli paths", ["wav", str(store), "--case", case, "--out", str(store / "a.wav")],
                [("--out",)]),
        Attempt("cli paths", ["wav", str(store), "--case", case, "--out", str(a_file / "x")],
                [("--out",)]),
        Attempt("cli paths", _run("study.name=../x"), [("study.name",)]),
        Attempt("cli paths", _run("study.name=../../x"), [("study.name",)]),
        Attempt("cli paths", _run("study.name=/tmp/x"), [("study.name",)]),
        Attempt("cli paths", [*_run(), f"study.store={a_file}"], [("study.store", str(a_file))]),
        Attempt("cli paths", [*_run(), f"study.store={not_store}"],
                [("study.store", str(not_store))]),
        Attempt("cli paths", [*_run(), f"study.store={store / 'status'}"],
                [("study.store", str(store / "status"))]),
    ]
    for verb in ("status", "check", "query"):
        for path in (inputs / "absent.zarr", a_file, not_store, ""):
            out.append(Attempt("cli paths", [verb, str(path)], [(str(path) or "store",)]))
    for path in (inputs / "absent.zarr", a_file, not_store):
        out.append(Attempt("cli paths", ["wav", str(path), "--case", "0", "--out",
                                         "{work}/a.wav"], [(str(path),)]))
        out.append(Attempt("cli paths", ["report", str(path), "--out", "{work}/rep"],
                           [(str(path),)]))
    return out


STORE_FAULT_TESTS = ("tests/study/test_damaged_store.py", "tests/study/test_disk_full.py",
                     "tests/study/test_lock_safety.py")


def store_fault_tests() -> int:
    """The number of store-fault test cases (collected, not run)."""
    done = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q",
                           "-p", "no:cacheprovider", *STORE_FAULT_TESTS], cwd=REPO,
                          capture_output=True, text=True, env=dict(os.environ,
                                                                   PYTHONPATH=str(REPO)))
    return sum(1 for line in done.stdout.splitlines() if "::" in line)


def make_store(where: Path) -> Path:
    """A finished 2-case store (cup radius 25 and 16 mm, 5 ms each)."""
    store = where / "grid.zarr"
    with captured_stderr() as err, contextlib.redirect_stdout(io.StringIO()):
        code = main(["run", "-m", "implant.cup_radius_mm=25,16", "solver.duration_s=0.005",
                     "cluster.n_workers=1", "--no-progress", f"study.store={store}"])
    if code != 0:
        raise SystemExit(f"could not make the test store: {err.getvalue()}")
    return store


def main_census(argv: list[str] | None = None) -> int:
    """Run the census; print the table (and the unhandled inputs); 0 if all handled."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-k", help="only families whose name contains this")
    parser.add_argument("-v", "--verbose", action="store_true", help="print every attempt")
    args = parser.parse_args(argv)
    signal.signal(signal.SIGALRM, _alarm)
    os.environ.pop("HIPSTUDY_TRACEBACK", None)
    start = time.monotonic()
    root = Path(tempfile.mkdtemp(prefix="hipstudy-census-"))
    inputs = root / "inputs"
    inputs.mkdir()
    (root / "p.csv").write_text(f"{HEADER}\n{ROWS}")
    try:
        store = make_store(root)
        families = [*config_values(), *config_choices(), *csv_files(inputs),
                    *study_files(inputs), *filters(store), *cli_paths(store, inputs)]
        for item in families:  # {work}/../p.csv: the good profile beside the work dirs
            item.argv = [a.replace("{work}/../p.csv", str(root / "p.csv")) for a in item.argv]
        if args.k:
            families = [f for f in families if args.k in f.family]
        rows: dict[str, list[float]] = {}
        unhandled: list[tuple[Attempt, str]] = []
        for item in families:
            began = time.monotonic()
            ok, why = attempt(item, store)
            counts = rows.setdefault(item.family, [0, 0, 0.0])
            counts[0] += 1
            counts[1] += ok
            counts[2] += time.monotonic() - began
            if not ok:
                unhandled.append((item, why))
            if args.verbose:
                print(f"{'ok ' if ok else 'BAD'} {item.family}: {item.shown()}"
                      f"{'' if ok else '  -> ' + why}", flush=True)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    faults = store_fault_tests() if not args.k or args.k in "store faults" else 0
    width = max(len(f) for f in [*rows, "store faults (tests)"])
    print(f"{'family':<{width}}  tried  handled  time [s]")
    for family, (tried, handled, seconds) in rows.items():
        print(f"{family:<{width}}  {tried:>5}  {handled:>7}  {seconds:>8.0f}")
    if faults:
        print(f"{'store faults (tests)':<{width}}  {faults:>5}  {'pytest':>7}  {'-':>8}   "
              f"({', '.join(Path(t).name for t in STORE_FAULT_TESTS)})")
    tried = sum(int(r[0]) for r in rows.values())
    handled = sum(int(r[1]) for r in rows.values())
    print(f"{'total (CLI)':<{width}}  {tried:>5}  {handled:>7}  "
          f"{time.monotonic() - start:>8.0f}   (wall, with the test store; load average "
          f"{os.getloadavg()[0]:.1f})")
    if unhandled:
        print(f"\nunhandled ({len(unhandled)}):")
        for item, why in unhandled:
            print(f"- [{item.family}] {item.shown()}\n    {why}")
    return 1 if unhandled else 0


if __name__ == "__main__":
    sys.exit(main_census())
