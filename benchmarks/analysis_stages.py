"""Per-stage cost of one case's analysis and store write next to its integration.

For the default planar case with one gait cycle and with three, all in one run (the
machine may be shared: compare the ratios, which share its load), the median over
``--repeats`` of:

* the integration as :func:`hipstudy.simulate` runs it (kernel with the tangent-linear
  λ₁ and the monodromy matrix) and without the tangent vectors;
* the solver's Dataset (:func:`~hipstudy.solver.dataset.trajectory_dataset`);
* the analysis stages of :func:`~hipstudy.analysis.case.analyse_case` on that Dataset:
  squeak spectra (ax, ay, merged peaks), stick/slip and contact statistics, the 0-1 test
  as the classification runs it (oversampling guard and K on ẍ; 0 where no rule reads
  K), the whole classification, and the whole ``analyse_case`` (which adds the analysis
  variables to the Dataset);
* the worker's store write of the case (:func:`~hipstudy.study.worker.conform`, then
  :func:`~hipstudy.study.store.write_series`) into a one-case store.

Then the ratio (Dataset + analyse_case + write) / integration, the acceptance figure of
issue #15 (target <= 0.10), and the same with the case's config work added (what a worker
does before the integration: its task's YAML parsed, then ``build_case``), the rest of
what a worker spends on a case besides the integration. Each figure is measured twice,
interleaved repeat by repeat: ``before`` with the two choices issue #15 changed set
back (the 0-1 test run for every model,
:func:`~hipstudy.analysis.classify.rules.model_reads_zero_one` bypassed; the ``series``
chunk compressed with Blosc-zstd level 3) and ``after`` as the code is; any
other code is the same in both columns.

``--codecs`` prints instead, for the one-cycle case's ``series`` chunk, the write time,
bytes and read time of each candidate codec through the real write path.

Usage: ``python benchmarks/analysis_stages.py [--repeats 7] [--json] [--codecs] [--cpu]``
(``--cpu``: every figure in this process's CPU time instead of wall time).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import hipstudy  # noqa: E402
from hipstudy.analysis.case import _classify, _valid_prefix, analyse_case, merge_peaks  # noqa: E402
from hipstudy.analysis.classify import evidence  # noqa: E402
from hipstudy.analysis.classify.zero_one import (  # noqa: E402
    MAX_ZERO_ONE_SAMPLES,
    _zero_one_k,
    oversampling_guard,
)
from hipstudy.analysis.contact import contact_statistics  # noqa: E402
from hipstudy.analysis.spectrum import squeak_spectrum  # noqa: E402
from hipstudy.analysis.stickslip import stick_mask, stick_slip_fractions  # noqa: E402
from hipstudy.config import build_case  # noqa: E402
from hipstudy.config.resolved import config_section, resolved_yaml  # noqa: E402
from hipstudy.solver.dataset import lyapunov_settings, padded, trajectory_dataset  # noqa: E402
from hipstudy.solver.integrate import integrate  # noqa: E402
from hipstudy.solver.tableaux import TABLEAUX  # noqa: E402
from hipstudy.study import store  # noqa: E402

CASES = {"1 cycle": ["solver.cycles=1"], "3 cycles": ["solver.cycles=3"]}
"""The default planar case; the Dataset holds every sample (the analyses see them all),
the store the last cycle (``solver.record_cycles=1``, the default)."""
VARIANTS = ("before", "after")
FORMER_CODEC = store.BloscCodec(cname="zstd", clevel=3, shuffle="shuffle")
"""The ``series`` codec before issue #15."""
CANDIDATE_CODECS = {
    "zstd 3 shuffle (before)": FORMER_CODEC,
    "zstd 1 shuffle": store.BloscCodec(cname="zstd", clevel=1, shuffle="shuffle"),
    "lz4 5 shuffle (after)": store.BloscCodec(cname="lz4", clevel=5, shuffle="shuffle"),
    "lz4 1 shuffle": store.BloscCodec(cname="lz4", clevel=1, shuffle="shuffle"),
    "blosclz 5 shuffle": store.BloscCodec(cname="blosclz", clevel=5, shuffle="shuffle"),
    "lz4 5 bitshuffle": store.BloscCodec(cname="lz4", clevel=5, shuffle="bitshuffle"),
}


CLOCK = [time.perf_counter]
"""The clock of every figure: wall time, or with ``--cpu`` this process's CPU time (all
its threads), which a loaded machine's other processes disturb much less."""
_IN_FORCE = ["after"]
"""The variant :func:`variant` has set."""


@contextlib.contextmanager
def variant(name: str) -> Iterator[None]:
    """``before``: the 0-1 test for every model and the zstd codec; ``after``: as is."""
    saved = evidence.model_reads_zero_one, store.TIME_SERIES_CODEC, _IN_FORCE[0]
    if name == "before":
        evidence.model_reads_zero_one = lambda _evidence: True
        store.TIME_SERIES_CODEC = FORMER_CODEC
    _IN_FORCE[0] = name
    try:
        yield
    finally:
        evidence.model_reads_zero_one, store.TIME_SERIES_CODEC, _IN_FORCE[0] = saved


def _median_s(repeats: int, fn: Callable[[], object]) -> tuple[float, object]:
    """Median wall time [s] of ``repeats`` calls and the last value."""
    times, value = [], None
    clock = CLOCK[0]
    for _ in range(repeats):
        start = clock()
        value = fn()
        times.append(clock() - start)
    return statistics.median(times), value


def _interleaved(repeats: int, fns: dict[str, Callable[[], object]]) -> dict[str, float]:
    """Median wall time [s] per variant, the variants' calls alternating (shared load)."""
    times: dict[str, list[float]] = {name: [] for name in fns}
    for name, fn in fns.items():
        with variant(name):
            fn()  # warm
    clock = CLOCK[0]
    for _ in range(repeats):
        for name, fn in fns.items():
            with variant(name):
                start = clock()
                fn()
                times[name].append(clock() - start)
    return {name: statistics.median(t) for name, t in times.items()}


def _stages(ds, cfg) -> dict[str, Callable[[], object]]:
    """The analysis stages of :func:`analyse_case`, each a call on the case's arrays."""
    an = cfg.analysis
    valid = _valid_prefix(ds)
    rate = float(cfg.solver.sample_rate_hz)
    band = (float(an.band_hz[0]), float(an.band_hz[1]))
    ax = ds["ax"].values[valid]
    threshold = an.stick_threshold_m_s or cfg.friction.regularization_velocity_m_s
    in_contact = ds["in_contact"].values[valid]
    reads_k = {}
    for name in VARIANTS:
        with variant(name):
            reads_k[name] = np.isfinite(_classify(ds, cfg, valid, rate).k_01)

    def spectrum():
        spectra = [squeak_spectrum(ds[n].values[valid], sample_rate_hz=rate, band_hz=band,
                                   n_peaks=int(an.n_peaks),
                                   prominence_db=float(an.prominence_db)) for n in ("ax", "ay")]
        return merge_peaks(spectra, int(an.n_peaks))

    def stick_slip():
        stick = stick_mask(in_contact, ds["sliding_velocity"].values[valid], threshold)
        contact_statistics(ds["time"].values[valid], ds["penetration"].values[valid],
                           ds["normal_force"].values[valid], in_contact)
        return stick_slip_fractions(in_contact, stick)

    def zero_one():
        # As the classification runs it, in the variant in force.
        if not reads_k[_IN_FORCE[0]]:
            return np.nan
        guarded = oversampling_guard(ax)[0][-MAX_ZERO_ONE_SAMPLES:]
        return _zero_one_k(guarded, 100, 0)[0]

    return {"spectrum": spectrum, "stick/slip": stick_slip, "0-1 test (as run)": zero_one,
            "classification": lambda: _classify(ds, cfg, valid, rate),
            "analyse_case": lambda: analyse_case(ds.copy(), cfg)}


def _one_case_store(cfg) -> tuple[Callable[[Path], dict], Callable[[Path], None], object]:
    """The worker's write of the case into a one-case store: (write(path), create(path),
    layout)."""

    from hipstudy.pipeline import simulate
    from hipstudy.study import plan_study
    from hipstudy.study.definition import StudyDefinition
    from hipstudy.study.plan import probe_schema
    from hipstudy.study.worker import conform

    overrides = [f"solver.cycles={int(cfg.solver.cycles)}"]
    plan = plan_study(StudyDefinition("bench"), overrides)
    schema, other = probe_schema(plan)
    ds = simulate(OmegaConf.create(plan.cases[0].config_yaml))
    sizes = dict(other, time=int(ds.sizes["time"]), peak=int(ds.sizes["peak"]))
    rate = float(cfg.solver.sample_rate_hz)
    layout = store.StoreLayout({"case": [0]}, {}, sizes, rate, schema,
                               time_start_row=int(round(float(ds["time"].values[0]) * rate)))
    extra = {name: np.asarray("bench", dtype=object) for name in
             ("config_yaml", "overrides", "host", "run_id", "started_at", "finished_at")}

    def create(path: Path) -> None:
        store.create_store(path, layout, np.asarray(["bench"], dtype=object),
                           {"study": {"name": "bench"}, "provenance": {}, "runs": []})

    def write(path: Path) -> dict:
        values = conform(ds, layout)
        values.update(extra, case_wall_time=np.asarray(0.5))
        return store.write_series(path, layout, (0,), values)

    return write, create, layout


def _write(cfg, repeats: int) -> dict[str, float]:
    """Median worker store write [s] of the case per variant, each into a store created
    with that variant's codec."""
    write, create, _ = _one_case_store(cfg)
    with tempfile.TemporaryDirectory() as tmp:
        paths = {}
        for name in VARIANTS:
            paths[name] = Path(tmp) / f"{name}.zarr"
            with variant(name):
                create(paths[name])
        return _interleaved(repeats, {name: (lambda p=paths[name]: write(p))
                                      for name in VARIANTS})


def measure(overrides: list[str], repeats: int) -> dict[str, dict[str, float]]:
    """Median wall times [s] of the integration, each analysis stage and the write, and
    the ratio, per variant."""
    cfg = hipstudy.compose(overrides)
    case = build_case(cfg)
    settings = lyapunov_settings(cfg)
    tableau = TABLEAUX[cfg.solver.method]
    sections = int(cfg.analysis.section_cycles)
    hipstudy.simulate(cfg)  # compile / warm everything
    out: dict[str, dict[str, float]] = {name: {} for name in VARIANTS}
    integration, run = _median_s(repeats, lambda: integrate(
        case, tableau, lyapunov=settings, section_cycles=sections))
    plain, _ = _median_s(repeats, lambda: integrate(case, tableau, section_cycles=sections))
    run = padded(run, settings)
    dataset, ds = _median_s(repeats, lambda: trajectory_dataset(case, run))
    text = resolved_yaml(cfg)
    config, _ = _median_s(repeats, lambda: build_case(config_section(text)))
    for name in VARIANTS:
        out[name].update({"integration": integration, "integration (no tangent)": plain,
                          "config (YAML -> case)": config, "solver Dataset": dataset})
    stages = {stage: _interleaved(repeats, {name: fn for name in VARIANTS})
              for stage, fn in _stages(ds, cfg).items()}
    stages["store write"] = _write(cfg, repeats)
    for stage, figures in stages.items():
        for name in VARIANTS:
            out[name][stage] = figures[name]
    for name in VARIANTS:
        o = out[name]
        o["ratio"] = (o["solver Dataset"] + o["analyse_case"] + o["store write"]) \
            / o["integration"]
        o["ratio with config"] = o["ratio"] + o["config (YAML -> case)"] / o["integration"]
    return out


def codecs(repeats: int) -> dict[str, dict[str, float]]:
    """Write time [s], chunk bytes and read time [s] of the one-cycle case's ``series``
    chunk for each of :data:`CANDIDATE_CODECS`."""
    import zarr

    cfg = hipstudy.compose(CASES["1 cycle"])
    write, create, layout = _one_case_store(cfg)
    raw = len(store.channels(layout)) * layout.sizes["time"] * np.dtype(
        store.TIME_SERIES_DTYPE).itemsize
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, codec in CANDIDATE_CODECS.items():
            path = Path(tmp) / f"{len(out)}.zarr"
            saved = store.TIME_SERIES_CODEC
            store.TIME_SERIES_CODEC = codec
            try:
                create(path)
            finally:
                store.TIME_SERIES_CODEC = saved
            write(path)
            seconds, _ = _median_s(repeats, lambda p=path: write(p))
            chunk = path / store.SERIES / "c" / "0" / "0" / "0"
            array = zarr.open_array(path / store.SERIES, mode="r")
            read, _ = _median_s(repeats, lambda a=array: a[0])
            out[name] = {"write_s": seconds, "bytes": os.path.getsize(chunk),
                         "fraction": os.path.getsize(chunk) / raw, "read_s": read}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--codecs", action="store_true")
    parser.add_argument("--cpu", action="store_true",
                        help="time with the process's CPU time instead of wall time")
    args = parser.parse_args()
    if args.cpu:
        CLOCK[0] = time.process_time
    load = os.getloadavg()
    if args.codecs:
        results = codecs(args.repeats)
        if args.json:
            print(json.dumps({"load_average": load, "codecs": results}, indent=2))
            return
        print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
        print(f"{'series codec':<26}{'write [ms]':>12}{'MB':>8}{'of f32':>8}{'read [ms]':>11}")
        for name, r in results.items():
            print(f"{name:<26}{r['write_s'] * 1e3:>12.1f}{r['bytes'] / 1e6:>8.2f}"
                  f"{r['fraction']:>8.3f}{r['read_s'] * 1e3:>11.1f}")
        return
    results = {case: measure(ov, args.repeats) for case, ov in CASES.items()}
    load_end = os.getloadavg()
    if args.json:
        print(json.dumps({"load_average": [load, load_end], "cpu": args.cpu,
                          "results": results}, indent=2))
        return
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the start, "
          f"{load_end[0]:.2f} {load_end[1]:.2f} {load_end[2]:.2f} at the end; clock: "
          + ("process CPU time" if args.cpu else "wall time"))
    columns = [(case, name) for case in results for name in VARIANTS]
    print(f"{'median [ms]':<26}" + "".join(f"{case + ' ' + name:>18}" for case, name in columns))
    names = [n for n in results["1 cycle"]["after"] if not n.startswith("ratio")]
    for name in names:
        print(f"{name:<26}" + "".join(f"{results[c][v][name] * 1e3:>18.1f}" for c, v in columns))
    print("ratios to the integration")
    print(f"{'Dataset+analyse+write':<26}"
          + "".join(f"{results[c][v]['ratio']:>18.3f}" for c, v in columns))
    print(f"{'  + config':<26}"
          + "".join(f"{results[c][v]['ratio with config']:>18.3f}" for c, v in columns))


if __name__ == "__main__":
    main()
