"""The ``hipstudy`` command: run studies, inspect and query their stores, listen to a case.

Verbs (``hipstudy VERB --help`` for each):

- ``run [-m] [--study NAME|FILE] [--config-dir DIR] [--cfg job|all] [--fresh]
  [--zip NAME=KEY,KEY] [overrides...]`` (``run --help`` lists the config groups and keys)
- ``status STORE``
- ``check STORE [--repair]``
- ``query STORE [--where EXPR] [--vars a,b,c] [--format table|csv|json]``
- ``wav STORE --case SELECTOR --out FILE.wav``
- ``report STORE [--compare STORE2 ...] --out DIR [--cases EXPR]``
- ``completion bash|zsh``: the shell completion script (verbs, options, groups, keys)

Exit codes: 0 success, 1 some case failed (or ``check`` found damaged cases), 2 a user
error or a fault (one line on stderr, nothing written), 130 interrupted by Ctrl-C (SIGINT),
143 by SIGTERM (``scancel``, a batch job's time limit) and 129 by SIGHUP (the terminal went
away, unless started under ``nohup``): each way finished cases are kept and the run's record
is closed as interrupted; rerun the same command to resume. 141 when stdout's reader
exited early (``| head``), quietly. No fault prints a traceback unless
``HIPSTUDY_TRACEBACK=1`` is set.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import select
import shlex
import signal
import sys
import threading
import warnings
from collections.abc import Callable, Sequence
from typing import NoReturn

import numpy as np

from hipstudy.errors import ConfigError, HipstudyError, StoreError, Terminated
from hipstudy.variables import VARIABLES, display

EXIT_FAILED_CASES = 1
EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 128 + signal.SIGTERM
EXIT_HUNG_UP = 128 + signal.SIGHUP
EXIT_OUTPUT_CLOSED = 128 + signal.SIGPIPE
RUN_STOPPED = "finished cases are kept; rerun the same command to resume."
MAX_LISTED_FAILURES = 20
"""Failed cases ``run`` and ``status`` list one per line; the rest are counted, with the query
that lists them."""
DEFAULT_QUERY_VARS = ("status", "max_penetration", "peak_normal_force", "dominant_frequency",
                      "response_class", "error")


def _zips(items: Sequence[str]) -> dict[str, list[str]]:
    zips = {}
    for item in items:
        name, sep, keys = item.partition("=")
        if not sep or not keys:
            raise ConfigError(f"--zip {item}: write --zip NAME=KEY,KEY, e.g. "
                              "--zip position=initial.x_mm,initial.y_mm.")
        zips[name.strip()] = [k.strip() for k in keys.split(",") if k.strip()]
    return zips


SUMMARY_RESULTS = ("max_penetration", "peak_normal_force", "dominant_frequency",
                   "rim_contact_fraction", "peak_rim_force", "max_contact_polar_angle")
"""Results of the one-case summary shown by label and display unit of the output table
(those a case has: the rim results are the spatial model's)."""
CLI_FORMAT = "{:.5g}"
"""Number format of the one-case summary (more digits than the report's tables)."""


def _format_single(ds: object) -> list[str]:
    def has(name: str) -> bool:
        return name in ds.data_vars

    def value(name: str) -> float:
        return float(ds[name].values)

    status = ds.status.values.item()
    lines = [f"case {ds.case_id.values.item()}  status {status}"]
    if status != "ok":
        # A failed case's results are not results: show why, not NaN fields.
        return lines + [f"error: {ds.error.values.item() or 'no error recorded'}"]
    floor = _squeak_floor_m_s2(ds)
    rows = [(VARIABLES[name].label, _summary_value(name, value(name), floor))
            for name in SUMMARY_RESULTS if has(name)]
    if has("peak_frequency"):
        freqs = np.asarray(ds.peak_frequency.values, dtype=float)
        amps = np.asarray(ds.peak_amplitude.values, dtype=float) if has("peak_amplitude") \
            else np.full(freqs.shape, np.nan)
        shown = [f"{f:.5g} Hz ({a:.3g} m/s² RMS)" if np.isfinite(a) else f"{f:.5g} Hz"
                 for f, a in zip(freqs, amps, strict=True) if np.isfinite(f)]
        rows.append(("squeak peaks", ", ".join(shown) or "none"))
    if has("stick_fraction") and has("slip_fraction"):
        stick, slip = value("stick_fraction"), value("slip_fraction")
        rows.append(("stick / slip", f"{stick:.3f} / {slip:.3f} of the contact time"
                     if np.isfinite(stick) and np.isfinite(slip) else "no contact time"))
    if has("response_class"):
        # One line a user can act on: the class and its evidence in units (the reason
        # starts with the class when it is one, e.g. "periodic, period 1 gait cycle, ...").
        label = str(ds.response_class.values.item())
        reason = str(ds.classification_reason.values.item()) if has("classification_reason") \
            else ""
        rows.append(("response", reason if reason.startswith(label) else
                     f"{label}: {reason}" if reason else label))
    if has("accepted_steps"):
        rows.append(("steps", f"{value('accepted_steps'):.0f} accepted, "
                              f"{value('rejected_steps'):.0f} rejected"))
    if has("wall_time"):
        rows.append(("wall time", f"{value('wall_time'):.3g} s integration, "
                                  f"{value('case_wall_time'):.3g} s for the whole case"))
    width = max((len(r[0]) for r in rows), default=0)
    return lines + [f"{name:<{width}}  {text}" for name, text in rows]


def _squeak_floor_m_s2(ds: object) -> float:
    """The case's ``analysis.squeak_floor_m_s2`` [m/s²]; 0 for a case stored without it."""
    if "config_yaml" not in ds.variables:
        return 0.0
    import yaml

    loaded = yaml.safe_load(str(ds.config_yaml.values.item())) or {}
    floor = (loaded.get("analysis") or {}).get("squeak_floor_m_s2", 0.0)
    return float(floor) if isinstance(floor, int | float) and not isinstance(floor, bool) \
        else 0.0


def _summary_value(name: str, number: float, squeak_floor_m_s2: float = 0.0) -> str:
    """One result of the one-case summary in its display unit, or what its absence means."""
    if name == "max_penetration" and number < 0.0:
        # The largest penetration of a case that never touched is its smallest gap.
        gap = display(name, -number, CLI_FORMAT)
        return f"none: no contact (closest gap {gap})"
    if name == "dominant_frequency" and not np.isfinite(number):
        if squeak_floor_m_s2 > 0.0:
            return ("none: no squeak peak in analysis.band_hz above analysis.squeak_floor_m_s2 "
                    f"({squeak_floor_m_s2:g} m/s² RMS)")
        return "none: no squeak peak found in analysis.band_hz"
    return display(name, number, CLI_FORMAT)


def _print_configs(plan: object, which: str) -> None:
    """``--cfg job``: the first case's resolved config; ``--cfg all``: every case's."""
    cases = plan.cases if which == "all" else plan.cases[:1]
    print(f"# store: {plan.store}")
    for number, case in enumerate(cases, 1):
        labels = ", ".join(f"{k}={v}" for k, v in case.grid_case.labels.items())
        if len(plan.cases) > 1:
            more = "" if which == "all" else " (--cfg all prints every case)"
            print(f"{'---' + chr(10) if number > 1 else ''}# case {number} of "
                  f"{len(plan.cases)}: {labels}{more}")
        print(case.config_yaml, end="")


def _refuse_verbs_as_overrides(overrides: Sequence[str]) -> None:
    """``hipstudy run status STORE``: a verb typed after ``run`` is not an override."""
    from hipstudy.completion import verbs

    names = verbs(build_parser())
    for override in overrides:
        if override in names:
            raise ConfigError(f"hipstudy run {override}: {override} is a verb of its own, not "
                              f"an override (key=value); did you mean hipstudy {override} ...?")


def cmd_run(args: argparse.Namespace) -> int:
    """``hipstudy run``: plan the study, run what is missing, print a summary."""
    from hipstudy.study import load_study, plan_study, run_study
    from hipstudy.study.definition import default_study
    from hipstudy.study.query import open_study

    _refuse_verbs_as_overrides(args.overrides)
    _use_config_dirs(args.config_dir)
    definition = load_study(args.study) if args.study else default_study()
    plan = plan_study(definition, args.overrides, multirun=args.multirun,
                      zips=_zips(args.zip), analyse=not args.no_analysis,
                      max_cases=float("inf") if args.yes else None,
                      note=lambda text: print(f"hipstudy: {text}", file=sys.stderr))
    if args.cfg:
        _print_configs(plan, args.cfg)
        return 0
    summary = run_study(plan, fresh=args.fresh, progress=not args.no_progress,
                        argv=sys.argv, repair=args.repair)
    print(f"{plan.store}: {summary.ok} ok, {summary.failed} failed, {summary.skipped} "
          f"skipped (already done) in {summary.elapsed_s:.1f} s")
    print_failures(summary.failures, plan.store)
    if summary.note:
        print(f"hipstudy: {summary.note}", file=sys.stderr)
    elif not plan.grid.axes:
        print("\n".join(_format_single(open_study(plan.store))))
    return EXIT_FAILED_CASES if summary.failed or summary.unfinished else 0


def print_failures(failures: Sequence[tuple[dict, str]], store: object) -> None:
    """Print the first :data:`MAX_LISTED_FAILURES` failed cases (grid values and error) of
    ``store``, then how to list the rest: 10^4 failed cases are a query, not a screenful."""
    for coords, error in failures[:MAX_LISTED_FAILURES]:
        where = ", ".join(f"{k}={v}" for k, v in coords.items()) or "the case"
        print(f"  failed: {where}: {error}")
    if len(failures) > MAX_LISTED_FAILURES:
        print(f"  … and {len(failures) - MAX_LISTED_FAILURES} more failed cases: hipstudy "
              f"query {shlex.quote(str(store))} --where \"status == 'failed'\" --vars error")


def cmd_status(args: argparse.Namespace) -> int:
    """``hipstudy status``: counts by status, the failures and the run history."""
    from hipstudy.study.lock import is_locked
    from hipstudy.study.status import study_status

    # Through zarr alone: no xarray, pandas or dask to import (hipstudy.study.status).
    status = study_status(args.store)
    shape = " x ".join(f"{d} ({n})" for d, n in status.sizes.items()) or "one case"
    study = status.attrs.get("study", {})
    print(f"{args.store}: study {study.get('name', '?')}, {shape}")
    print("  " + ", ".join(f"{k} {v}" for k, v in status.counts.items()))
    print_failures(status.failed, args.store)
    prov = status.attrs.get("provenance", {})
    print(f"  created {prov.get('created_at', '?')} on {prov.get('host', '?')} by hipstudy "
          f"{prov.get('hipstudy_version', '?')} ({prov.get('git_commit', '?')})")
    locked = is_locked(args.store)
    for run in status.attrs.get("runs", [])[-5:]:
        state = run.get("state", "?")
        if state == "running" and not locked:
            state = "interrupted (it ended without closing its record, e.g. kill -9)"
        print(f"  run {run['run_id']} {state}: {run.get('started_at', '?')} → "
              f"{run.get('finished_at', '…')}, ok {run.get('ok', '?')}, failed "
              f"{run.get('failed', '?')}, skipped {run.get('skipped', '?')}")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    """``hipstudy check``: verify every ok case is complete and readable; ``--repair`` marks
    the damaged ones for rerun."""
    from hipstudy.study.lock import store_lock
    from hipstudy.study.store import check_store, repair_store

    report = check_store(args.store)
    if not report.damaged or not args.repair:
        print(report.sentence())
        for index, reason in report.damaged[1:]:
            print(f"  damaged: grid index {list(index)}: {reason}")
        return EXIT_FAILED_CASES if report.damaged else 0
    with store_lock(args.store):
        marked = repair_store(args.store, report)
    runs = store_runs(args.store)
    again = " ".join(runs[-1]["argv"][1:]) if runs and runs[-1].get("argv") else "run ..."
    print(f"{args.store}: {marked} damaged case{'s' * (marked != 1)} marked for rerun; "
          f"rerun the study to recompute {'them' if marked != 1 else 'it'} (e.g. hipstudy "
          f"{again}).")
    return 0


def store_runs(store: str) -> list:
    """The run records of a store (empty if unreadable)."""
    from hipstudy.study.store import store_attrs

    try:
        return list(store_attrs(store).get("runs", []))
    except HipstudyError:
        return []


def cmd_query(args: argparse.Namespace) -> int:
    """``hipstudy query``: one row per selected case, as a table, CSV or JSON."""
    from hipstudy.study.query import (
        column_units,
        grid_dims,
        open_study,
        select_cases,
        table_variables,
        to_json,
        unknown_column_hint,
    )

    ds = open_study(args.store)
    known = table_variables(ds)
    wanted = [v.strip() for v in args.vars.split(",") if v.strip()] if args.vars else \
        [v for v in DEFAULT_QUERY_VARS if v in known]
    frame = select_cases(ds, args.where, wanted)
    unknown = [v for v in wanted if v not in frame.columns]
    if unknown:
        hint = unknown_column_hint(unknown[0], list(frame.columns), quote_hint=False)
        raise StoreError(f"--vars {unknown[0]}: not a per-case variable or config column of "
                         f"this store{hint}; choose from {', '.join(frame.columns)}.")
    dims = [c for c in frame.columns if c in grid_dims(ds) or
            (c in ds.coords and c not in known)]
    frame = frame[dims + [v for v in wanted if v not in dims]]
    if args.format == "csv":
        print(frame.to_csv(index=False), end="")
    elif args.format == "json":
        print(to_json(frame))
    elif not len(frame):
        print(f"no case matches (grid dims: {', '.join(grid_dims(ds)) or 'none'}).")
    else:
        units = column_units(ds, list(frame.columns))
        shown = frame.rename(columns={c: f"{c} [{u}]" for c, u in units.items() if u})
        print(shown.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    return 0


def cmd_wav(args: argparse.Namespace) -> int:
    """``hipstudy wav``: the case's vertical head acceleration as a listenable WAV."""
    from hipstudy.analysis.sound import squeak_audio, write_audio
    from hipstudy.study.query import grid_dims, open_study, parse_selector

    if os.path.isdir(args.out):
        raise StoreError(f"--out {args.out}: is a directory; give a file name, e.g. "
                         f"--out {os.path.join(args.out, 'squeak.wav')}.")
    suffix = os.path.splitext(args.out)[1].lower()
    if suffix in OTHER_AUDIO_SUFFIXES:
        stem = os.path.splitext(args.out)[0]
        raise StoreError(f"--out {args.out}: hipstudy wav writes WAV audio (16-bit PCM), not "
                         f"{suffix[1:]}; give a name ending in .wav and convert it, e.g. sox "
                         f"{stem}.wav {args.out}.")
    _refuse_out_in_stores(args.out, [args.store])
    parent = os.path.dirname(os.path.abspath(args.out))
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        raise StoreError(f"--out {args.out}: {parent} is a file, not a directory; give a file "
                         "name in a directory.")
    ds = open_study(args.store)
    dims = grid_dims(ds)
    if args.case is None and ds.case_id.size > 1:
        raise StoreError(f"--case is needed: {args.store} holds {ds.case_id.size} cases; give "
                         f"{', '.join(d + '=VALUE' for d in dims)} or a case id "
                         f"(hipstudy query {args.store}).")
    case = (ds.isel(parse_selector(ds, args.case)) if args.case is not None
            else ds.isel({d: 0 for d in dims}))
    if case.status.values.item() != "ok":
        which = f"--case {args.case}" if args.case is not None else args.store
        raise StoreError(f"{which}: the case is {case.status.values.item()}, "
                         "there is no squeak to write.")
    from dask.local import get_sync

    # One case is one chunk: computed in this thread by a callable scheduler, so dask does
    # not import distributed to look for a client (≈ 0.5 s; a scheduler name would).
    ay = np.asarray(case.ay.compute(scheduler=get_sync).values, dtype=float)
    ay = ay[np.isfinite(ay)]
    from omegaconf import OmegaConf

    cfg = OmegaConf.create(str(case.config_yaml.values.item()))
    band = tuple(float(b) for b in cfg.analysis.band_hz)
    rate_hz = float(ds.attrs["layout"]["sample_rate_hz"])
    audio = squeak_audio(ay, rate_hz, band_hz=band, audio_rate_hz=WAV_RATE_HZ)
    path = write_audio(audio, WAV_RATE_HZ, args.out, min_duration_s=WAV_MIN_S)
    motion_s = ay.size / rate_hz
    looped = f", looped to at least {WAV_MIN_S:g} s of audio" if motion_s < WAV_MIN_S else ""
    floor = float(cfg.analysis.get("squeak_floor_m_s2", 0.0))  # 0: stored before the key
    if floor > 0.0 and not np.isfinite(float(case.dominant_frequency.values)):
        # Normalised to its own peak, whatever motion there is plays as loud as a squeak.
        peak = float(np.max(np.abs(audio))) if audio.size else 0.0
        looped += (f"; no squeak peak above analysis.squeak_floor_m_s2 ({floor:g} m/s² RMS): "
                   + (f"normalised to its own peak of {peak:.3g} m/s², the file plays what "
                      "is left (impacts, broadband motion) as loud as a squeak" if peak > 0
                      else "the band holds no motion, the file is silent"))
    # Into stdout itself (--out /dev/stdout > a.wav, or | sox ...), the line would be
    # written after the audio, into the file or the pipe: it goes to stderr then.
    print(f"{path}: vertical head acceleration, band {band[0]:g}-{band[1]:g} Hz, "
          f"{motion_s:.3g} s of motion{looped}",
          file=sys.stderr if _is_stdout(args.out) else sys.stdout)
    return 0


def _is_stdout(path: str) -> bool:
    """True when ``path`` is the file or pipe this process's stdout writes to."""
    try:
        here, out = os.stat(path), os.fstat(sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        return False
    return (here.st_dev, here.st_ino) == (out.st_dev, out.st_ino)


WAV_MIN_S = 3.0
"""Shortest audio ``hipstudy wav`` writes [s]: shorter motion is looped (a 0.2 s case is
too short to hear as a tone)."""
WAV_RATE_HZ = 44100
"""Audio rate of ``hipstudy wav`` [Hz]."""
OTHER_AUDIO_SUFFIXES = (".mp3", ".ogg", ".oga", ".opus", ".flac", ".m4a", ".aac", ".aif",
                        ".aiff", ".wma")
"""Names of other audio formats, refused for ``hipstudy wav --out`` (it would write WAV
under them); any other name, ``/dev/stdout`` included, is written as given."""


def _refuse_out_in_stores(out: str, stores: Sequence[str]) -> None:
    """Refuse an ``--out`` path that is one of ``stores`` or inside one."""
    from pathlib import Path

    target = Path(out).resolve()
    for store in stores:
        if "://" in store:
            continue  # an object-store URL: --out (a local path) cannot be inside it
        inside = Path(store).resolve()
        if target == inside or inside in target.parents:
            raise StoreError(f"--out {out}: is inside the store {store}; give a path "
                             "outside it (a store holds only its results).")


def cmd_report(args: argparse.Namespace) -> int:
    """``hipstudy report``: the HTML/Markdown comparison report of one or more stores."""
    from pathlib import Path

    from hipstudy.report import build_report

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise StoreError(f"--out {args.out}: is a file; give a directory for the report "
                         "(it is created if missing).")
    _refuse_out_in_stores(args.out, [args.store, *args.compare])
    index = build_report([args.store, *args.compare], args.out, cases=args.cases)
    print(f"{index}: report of {', '.join([args.store, *args.compare])}")
    return 0


def _use_config_dirs(dirs: Sequence[str]) -> None:
    from hipstudy.config.compose import add_user_config_dir

    for path in reversed(dirs or []):
        add_user_config_dir(path)


def _flat_defaults(node: object, prefix: str = "") -> dict[str, object]:
    if isinstance(node, dict):
        flat = {}
        for key, value in node.items():
            flat.update(_flat_defaults(value, f"{prefix}{key}."))
        return flat
    return {prefix[:-1]: node}


def config_listing() -> str:
    """The config groups with their options and every key with its default and unit."""
    from omegaconf import OmegaConf

    from hipstudy.config.compose import compose, config_groups
    from hipstudy.config.units import key_unit
    from hipstudy.study.definition import available_studies

    cfg = compose(validated=False)
    defaults = _flat_defaults(OmegaConf.to_container(cfg, resolve=False))
    choices = {group: str(cfg[group].get("name", "")) if group in cfg else ""
               for group in config_groups()}
    lines = ["config groups (GROUP=OPTION; * the default):"]
    for group, options in config_groups().items():
        default = _default_option(group, options, choices[group])
        shown = [f"{o}*" if o == default else o for o in options]
        lines.append(f"  {group:<10} {', '.join(shown)}")
    lines += ["", "keys (KEY=VALUE; the default, [unit]):"]
    width = max(len(k) for k in defaults)
    for key, value in defaults.items():
        unit = key_unit(key)
        text = "null" if value is None else str(value)
        lines.append(f"  {key:<{width}}  {text}" + (f"  [{unit}]" if unit else ""))
    lines += ["", f"studies (--study NAME): {', '.join(available_studies()) or 'none'}",
              "", "Your own options and studies: --config-dir DIR (or HIPSTUDY_CONFIG_PATH) "
              "with e.g. implant/delta_36mm.yaml, gait/my_lab.yaml, studies/my_campaign.yaml."]
    return "\n".join(lines)


def _default_option(group: str, options: Sequence[str], name: str) -> str:
    """The default option of a group, from conf/config.yaml's defaults list."""
    from omegaconf import OmegaConf

    from hipstudy.config.compose import CONFIG_NAME, config_dir

    primary = OmegaConf.load(config_dir() / f"{CONFIG_NAME}.yaml")
    for item in primary.get("defaults", []):
        if OmegaConf.is_dict(item) and group in item:
            return str(item[group])
    return name if name in options else ""


class _RunHelp(argparse.Action):
    """``run --help``: the usage, then the config groups, keys and studies (composed)."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS,
                 default: object = argparse.SUPPRESS, help: str | None = None) -> None:
        super().__init__(option_strings, dest, nargs=0, default=default, help=help)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        parser.print_help()
        try:
            _use_config_dirs(getattr(namespace, "config_dir", None) or [])
            print("\n" + config_listing())
        except HipstudyError as exc:
            print(f"\n(config listing unavailable: {exc})")
        parser.exit()


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (like every other error)."""

    def error(self, message: str) -> NoReturn:
        """Print ``hipstudy: error: MESSAGE; see PROG --help.`` and exit 2."""
        self.exit(EXIT_USER_ERROR, f"hipstudy: error: {message}; see {self.prog} --help.\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``hipstudy`` command."""
    parser = _Parser(
        prog="hipstudy", description="Parametric simulation campaigns of squeaking "
        "ceramic-on-ceramic hip prostheses.")
    verbs = parser.add_subparsers(dest="verb", required=True, metavar="VERB")

    run = verbs.add_parser("run", help="run a study (resumes an existing store)",
                           add_help=False,
                           description="Run a study; rerunning resumes it. Overrides use "
                           "Hydra's syntax, e.g. implant.cup_radius_mm=20 friction=low; "
                           "with -m, sweeps like implant.cup_radius_mm=25,20 make a grid.")
    run.add_argument("-h", "--help", action=_RunHelp,
                     help="show this help, the config groups, keys and studies, and exit")
    run.add_argument("-m", "--multirun", action="store_true",
                     help="allow sweeps (a=1,2, range(...), group choices) on the command line")
    run.add_argument("--study", metavar="NAME|FILE",
                     help="a study by name (studies/ of --config-dir, then the built-in ones) "
                     "or a study file path (default: the default study)")
    run.add_argument("--config-dir", action="append", default=[], metavar="DIR",
                     help="a directory of your own config options (GROUP/OPTION.yaml) and "
                     "studies (studies/NAME.yaml), searched after the built-in configs; "
                     "repeatable; also $HIPSTUDY_CONFIG_PATH (dirs separated by ':')")
    run.add_argument("--cfg", choices=("job", "all"),
                     help="print the resolved config (job: the first case; all: every case "
                     "of the grid) and exit without running")
    run.add_argument("--fresh", action="store_true", help="replace the store instead of "
                     "resuming it")
    run.add_argument("--zip", action="append", default=[], metavar="NAME=KEY,KEY",
                     help="advance the sweeps of these keys together along one dim NAME")
    run.add_argument("--no-analysis", action="store_true",
                     help="store the time series and counters only (no spectra, stick/slip, "
                     "classification)")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument("--yes", action="store_true", help="run a grid larger than "
                     "study.max_cases (default 10000)")
    run.add_argument("--repair", action="store_true", help="check the store first and rerun "
                     "its damaged cases too (see hipstudy check)")
    run.add_argument("overrides", nargs="*", help="Hydra overrides")
    run.set_defaults(handler=cmd_run)

    status = verbs.add_parser("status", help="counts by status, failures, run history")
    status.add_argument("store")
    status.set_defaults(handler=cmd_status)

    check = verbs.add_parser("check", help="verify every ok case is complete and readable",
                             description="Verify every ok case of a store against its "
                             "manifest; exit 1 if some are damaged. --repair marks them for "
                             "rerun (the next hipstudy run recomputes them).")
    check.add_argument("store")
    check.add_argument("--repair", action="store_true",
                       help="mark the damaged cases for rerun")
    check.set_defaults(handler=cmd_check)

    query = verbs.add_parser("query", help="one row per case, selected by an expression")
    query.add_argument("store")
    query.add_argument("--where", help="pandas query over grid coordinates and per-case "
                       "values, e.g. \"friction == 'dry' and cup_radius_mm >= 16\"")
    query.add_argument("--vars", help="comma-separated per-case variables to print")
    query.add_argument("--format", choices=("table", "csv", "json"), default="table")
    query.set_defaults(handler=cmd_query)

    wav = verbs.add_parser("wav", help="write a case's squeak as a WAV file")
    wav.add_argument("store")
    wav.add_argument("--case", metavar="SELECTOR",
                     help="dim=value,dim=value (every grid dim) or the case id; optional "
                          "when the store holds one case")
    wav.add_argument("--out", required=True, metavar="FILE.wav")
    wav.set_defaults(handler=cmd_wav)

    report = verbs.add_parser("report", help="HTML/Markdown report with figures")
    report.add_argument("store")
    report.add_argument("--compare", nargs="+", default=[], metavar="STORE",
                        help="further stores compared with the first on shared axes")
    report.add_argument("--out", required=True, metavar="DIR")
    report.add_argument("--cases", metavar="EXPR",
                        help="pandas query choosing the cases with per-case panels and audio")
    report.set_defaults(handler=cmd_report)

    completion = verbs.add_parser(
        "completion", help="print the shell completion script (bash or zsh)",
        description="Print the completion script of verbs, options, config groups, their "
        "options, keys and studies. bash: eval \"$(hipstudy completion bash)\" in ~/.bashrc; "
        "zsh: eval \"$(hipstudy completion zsh)\" in ~/.zshrc.")
    completion.add_argument("shell", nargs="?", choices=("bash", "zsh"), default="bash")
    completion.add_argument("--line", help=argparse.SUPPRESS)
    completion.set_defaults(handler=cmd_completion)
    return parser


def cmd_completion(args: argparse.Namespace) -> int:
    """``hipstudy completion``: the script, or (``--line``, from the script) the candidates."""
    from hipstudy.completion import candidates, script

    if args.line is not None:
        print("\n".join(candidates(args.line, build_parser())))
    else:
        print(script(args.shell), end="")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hipstudy`` console script; returns the exit code.

    Output piped into a reader that stops early (``hipstudy query ... | head``) ends the
    command quietly with 141 (128 + SIGPIPE), as any Unix tool's; a study so stopped says
    so on stderr, if that is still open.
    """
    try:
        try:
            return _main(argv)
        finally:  # argparse's --help and errors leave by SystemExit
            _flush_standard_streams()
    except BrokenPipeError:
        gone = _gone_readers()
        if not gone:
            raise
        _silence(gone)  # what is left in Python's buffers goes nowhere, quietly
        return EXIT_OUTPUT_CLOSED


def _flush_standard_streams() -> None:
    """Write what Python still buffers for stdout and stderr here, not at exit, where a
    closed pipe's error prints "Exception ignored ... BrokenPipeError" and ends with exit
    120. A closed pipe is raised (:func:`main` ends quietly with 141); any other failure,
    e.g. EIO from a terminal that hung up while SIGHUP was ignored, drops that stream's
    rest into ``/dev/null``."""
    for fd, stream in ((1, sys.stdout), (2, sys.stderr)):
        try:
            stream.flush()
        except BrokenPipeError:
            raise
        except (OSError, ValueError):
            _silence([fd])
            with contextlib.suppress(OSError, ValueError):
                stream.flush()


def _gone_readers() -> list[int]:
    """stdout and stderr, those of them that are pipes whose reader has exited (``poll``
    reports an error on the writing end)."""
    gone = []
    for fd in (1, 2):
        try:
            poller = select.poll()
            poller.register(fd, select.POLLOUT)
            if any(events & select.POLLERR for _, events in poller.poll(0)):
                gone.append(fd)
        except (OSError, ValueError, AttributeError):
            pass
    return gone


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    args, rest = parser.parse_known_args(argv)
    if rest and (args.verb != "run" or any(r.startswith("-") for r in rest)):
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    if rest:
        args.overrides += rest
    handler: Callable[[argparse.Namespace], int] = args.handler
    restore: Callable[[], None] | None = None
    # Expected and never shown (hipstudy.study.store.CONSOLIDATED_WARNING), however a
    # Ctrl-C interleaves with zarr's IO thread; a literal, to keep zarr out of the import.
    warnings.filterwarnings("ignore", message="Consolidated metadata is currently not",
                            category=UserWarning)
    try:
        restore = _stop_on_signals()
        return handler(args)
    except HipstudyError as exc:
        print(f"hipstudy: error: {_one_line(str(exc))}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt as exc:
        terminated = isinstance(exc, Terminated)
        print(f"hipstudy: {exc.what if terminated else 'interrupted'}; "
              f"{_interrupted_sentence(args)}", file=sys.stderr)
        return 128 + exc.signum if terminated else EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - every fault ends in one sentence
        if isinstance(exc, BrokenPipeError) and (gone := _gone_readers()):
            if args.verb == "run" and not args.cfg and 2 not in gone:
                print("hipstudy: stdout's reader exited (a closed pipe) before the run's last "
                      f"line; {RUN_STOPPED}", file=sys.stderr)
            raise
        if os.environ.get("HIPSTUDY_TRACEBACK"):
            raise
        print(f"hipstudy: error: {_one_line(_fault_sentence(args, exc))}", file=sys.stderr)
        return EXIT_USER_ERROR
    finally:
        if restore is not None:
            restore()


def _stop_on_signals() -> Callable[[], None] | None:
    """Make SIGTERM and SIGHUP stop this command as Ctrl-C does (raise :class:`Terminated`)
    and return what puts the handlers they replaced back; ``None`` off the main thread (a
    library caller's), where no handler can be installed.

    A batch system ends a job with SIGTERM, then SIGKILL some seconds later (SLURM's
    ``KillWait``, 30 s by default): in between the run closes its record, keeps its
    finished cases, releases its lock and stops its cluster. A SIGTERM during that cleanup
    ends the process at once (the default action), as a user asking twice expects.

    SIGHUP comes when the terminal goes away (an ssh session dropped, a window closed) and
    is handled the same way, except where it is ignored (``nohup hipstudy run ...``), which
    is left as it is. Hang-ups after the first signal only silence the terminal, and after
    a handled hang-up SIGHUP stays ignored to the exit. From a hang-up on, whatever the
    command would print to that terminal goes to ``/dev/null`` (a hung-up terminal fails
    every write with EIO, which would end the cleanup); output redirected to a file still
    gets the closing line.
    """
    if threading.current_thread() is not threading.main_thread():
        return None
    terminal_fds = [fd for fd in (1, 2) if _is_terminal(fd)]

    handled: list[int] = []

    def hung_up_again(signum: int, frame: object) -> None:
        _silence(terminal_fds)

    def stop(signum: int, frame: object) -> None:
        # From the first on, whichever it was: a SIGTERM ends the process at once, and a
        # hang-up only silences the terminal. A hang-up comes more than once (the shell
        # passes it on to its jobs, and the kernel sends its own to the terminal's
        # foreground group as the shell exits): the later ones are not a person asking
        # twice.
        if signal.SIGTERM in previous:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
        if signal.SIGHUP in previous:
            signal.signal(signal.SIGHUP, hung_up_again)
        if signum == signal.SIGHUP:
            _silence(terminal_fds)
        handled.append(signum)
        raise Terminated(signum)

    previous = {}
    for signum in (signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(signum) is not signal.SIG_IGN:
            previous[signum] = signal.signal(signum, stop)

    def restore() -> None:
        for signum, handler in previous.items():
            if signum == signal.SIGHUP and signal.SIGHUP in handled:
                # Ignored to the end: a late hang-up must not kill the exit itself.
                signal.signal(signum, signal.SIG_IGN)
                continue
            # None: a handler installed outside Python, which cannot be put back; the default.
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)

    return restore


def _is_terminal(fd: int) -> bool:
    try:
        return os.isatty(fd)
    except OSError:
        return False


def _silence(fds: Sequence[int]) -> None:
    """Point ``fds`` (a hung-up terminal) at ``/dev/null``."""
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            os.dup2(null, fd)
    finally:
        os.close(null)


def _interrupted_sentence(args: argparse.Namespace) -> str:
    """What an interruption of ``args.verb`` left behind, and what to do next."""
    verb = args.verb
    if verb == "run":
        return RUN_STOPPED
    if verb == "report":
        return (f"{args.out} may hold a partial report (its index.html is written last); "
                "rerun the same command.")
    if verb == "wav":
        return f"{args.out} was not written; rerun the same command."
    if verb == "check" and args.repair:
        return "rerun the same command to finish the repair."
    return "nothing was changed."


def _one_line(text: str) -> str:
    """``text`` on one line: a line break in an echoed value is shown as ``\\n``."""
    return text.replace("\r", "\\r").replace("\n", "\\n")


def _fault_sentence(args: argparse.Namespace, exc: BaseException) -> str:
    """One sentence for an unexpected exception: a damaged store, a full disk, or else what
    failed and how to see the traceback."""
    import errno

    lines = str(exc).strip().splitlines()
    brief = f"{type(exc).__name__}: {lines[0][:200]}" if lines else type(exc).__name__
    store = getattr(args, "store", None)
    if isinstance(exc, OSError) and exc.errno == errno.ENOSPC:
        where = exc.filename or store or "the store"
        return (f"disk full writing {where}; cases done are safe (committed cases are "
                "never lost); free space and rerun the same command.")
    out = getattr(args, "out", None)
    if isinstance(exc, OSError) and out and exc.filename and os.path.abspath(
            str(exc.filename)).startswith(os.path.abspath(out)):
        return f"--out {out}: cannot write it ({exc.strerror or brief}); give a writable path."
    if store and args.verb in ("status", "query", "report", "wav"):
        return (f"{store}: cannot read the store ({brief}); run `hipstudy check {store}` "
                f"to find the damaged cases and `hipstudy check {store} --repair` to mark them "
                "for rerun.")
    return (f"unexpected {brief} (hipstudy {args.verb}); set HIPSTUDY_TRACEBACK=1 to see "
            "the traceback.")


if __name__ == "__main__":
    sys.exit(main())
