"""Campaign benchmark: one grid on 1 and on 2 dask workers, embedded and external, in one run.

Prints throughput [cases/s], parallel efficiency from 1 to 2 workers (target >= 90 %)
and the per-case overhead beyond the integration (analysis, store write, dask; target
<= 10 % for the store write and analysis), as a table or ``--json``, for two clusters:
the embedded ``LocalCluster`` (``cluster=local``) and a real ``dask scheduler`` with
``dask worker`` processes this script starts on 127.0.0.1 (``cluster=address``). It also
measures dask's own cost per task (no-op tasks through the external scheduler).

Usage::

    python benchmarks/campaign.py                       # 8 cases x 0.5 s of gait
    python benchmarks/campaign.py --cases 6 --duration-s 1.0 --json
    python benchmarks/campaign.py --clusters local      # the embedded cluster only
    python benchmarks/campaign.py --no-analysis         # the solver and the store only
    python benchmarks/campaign.py --scale 1000 --duration-s 0.05   # one big grid
    python benchmarks/campaign.py --task-stream --clusters local,external,cold

Timing: ``compute`` runs from the first task submitted to the last committed, after the
cluster start and the numba warm-up (fixed costs reported apart as ``startup``).
Efficiency = T(1 worker) / (2 T(2 workers)) on ``compute``. The same cases are also run
without dask, in one process and then split between two processes at once
(:func:`machine_ceiling`): the efficiency the host itself allows, printed beside the
clusters' and as their share of it.

``--task-stream`` adds, per worker and on the workers' own clocks (:class:`TaskClock`),
when its first task arrived and started after the submission, the mean gap between its
tasks, its task time beyond the cases' own timers, its idle tail before the run ended and
its CPU time over its busy time (below 1: it waited for a core), and the CPU time of the
driver, the scheduler and the whole host over the timed window: figures a loaded host does
not distort the way it distorts wall-clock efficiency. ``--clusters cold`` is the external
cluster with its scheduler not prepared (the behaviour before
:func:`hipstudy.study.cluster.prepare_scheduler`), to compare in one run.

``--scale N`` runs one N-case grid (cup radius x clearance) on the embedded cluster with
all cores and reports the end-to-end wall time (planning included), the driver's peak
resident memory (this process: planning, scheduler, collection), the store size and the
tasks' batch size.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager, nullcontext, suppress
from pathlib import Path

import numpy as np
from distributed.diagnostics.plugin import WorkerPlugin

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import hipstudy.study.cluster as cluster_module  # noqa: E402
import hipstudy.study.runner as runner  # noqa: E402
from benchmarks import store as store_bench  # noqa: E402  (its readers' timings)
from hipstudy.study import plan_study, run_study  # noqa: E402
from hipstudy.study.definition import StudyDefinition  # noqa: E402

EFFICIENCY_TARGET = 0.90
OVERHEAD_TARGET = 0.10


REPO = Path(__file__).resolve().parents[1]
NOOP_TASKS = 500


def _grid(n_cases: int) -> list[str]:
    radii = np.linspace(25.0, 16.0, n_cases)
    return ["implant.cup_radius_mm=" + ",".join(f"{r:.4g}" for r in radii)]


def _scale_grid(n_cases: int) -> list[str]:
    """About ``n_cases`` cases: cup radius x radial clearance, near-square."""
    n_radii = math.ceil(math.sqrt(n_cases * 1.6))
    n_clearances = math.ceil(n_cases / n_radii)
    radii = np.linspace(25.0, 14.0, n_radii)
    clearances = np.linspace(0.05, 0.10, n_clearances)
    return ["implant.cup_radius_mm=" + ",".join(f"{r:.4g}" for r in radii),
            "implant.clearance_mm=" + ",".join(f"{c:.4g}" for c in clearances)]


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@contextmanager
def external_cluster(n_workers: int, folder: Path) -> Iterator[str]:
    """``dask scheduler`` + ``n_workers`` ``dask worker --nthreads 1`` on 127.0.0.1.

    Yields the scheduler address; every process (group) is killed on exit.
    """
    from distributed import Client

    address = f"tcp://127.0.0.1:{_free_port()}"
    env = dict(os.environ, PYTHONPATH=str(REPO),
               DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION="1.0")
    common = {"env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL,
              "start_new_session": True, "cwd": folder}
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host",
                               "127.0.0.1", "--port", address.rsplit(":", 1)[1],
                               "--no-dashboard"], **common)]
    try:
        procs += [subprocess.Popen([sys.executable, "-m", "dask", "worker", address,
                                    "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard",
                                    "--preload", "hipstudy.study.preload",
                                    "--local-directory", str(folder / f"w{i}")], **common)
                  for i in range(n_workers)]
        deadline = time.monotonic() + 60
        while True:
            try:
                with Client(address, timeout=5) as client:
                    client.wait_for_workers(n_workers, timeout=deadline - time.monotonic())
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        yield address
    finally:
        for proc in reversed(procs):
            with suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)


def task_overhead_s(address: str, n_tasks: int = NOOP_TASKS) -> float:
    """dask's wall time per no-op task on the scheduler at ``address`` [s] (submit to
    result, tasks in flight together, as a study submits them)."""
    from distributed import Client, wait

    with Client(address, timeout=10) as client:
        wait(client.map(int, range(50), pure=False))
        start = time.perf_counter()
        wait(client.map(int, range(n_tasks), pure=False))
        return (time.perf_counter() - start) / n_tasks


def _process_cpu_s() -> float:
    """User + system CPU time of the calling process [s] (run on a worker or scheduler)."""
    times = os.times()
    return times.user + times.system


def _host_busy_s() -> float:
    """Non-idle CPU time of the whole host since boot [s], summed over cores (/proc/stat)."""
    fields = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = fields[3] + fields[4]  # idle + iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


class TaskClock(WorkerPlugin):
    """On each worker: when each task arrived, started and stopped executing, on the
    worker's own clock (epoch s, the driver's on one host). dask's task stream shifts those
    times by a clock offset estimated from heartbeats, which a loaded host makes wrong by
    tenths of a second (consecutive tasks of one single-threaded worker overlapped)."""

    name = "campaign-task-clock"

    def __init__(self) -> None:
        self.events: dict = {}

    def setup(self, worker: object) -> None:
        """Start with an empty record."""
        self.events = {}

    def transition(self, key: object, start: str, finish: str, **kwargs: object) -> None:
        """Stamp a task's arrival, its start and its end of execution."""
        now = time.time()
        record = self.events.setdefault(str(key), {"arrived": now})
        if finish == "executing":
            record["start"] = now
        elif start == "executing":
            record["stop"] = now


def _task_clock(dask_worker: object) -> dict:
    return dask_worker.plugins[TaskClock.name].events


@contextmanager
def recorded_run(sink: dict) -> Iterator[None]:
    """Record, for the next :func:`run_study` in this process, each task's times on its
    worker (:class:`TaskClock`) and each process's CPU time over the timed window, into
    ``sink``.

    The runner's client is wrapped (``runner.dask_client``): the window opens when the
    runner has registered its WarmUp plugin (it starts its clock right after) and closes
    when the run loop returns. ``sink`` gets ``submitted`` / ``done`` (epoch s), ``tasks``
    (worker address -> key -> times), ``cpu`` (worker address -> CPU s),
    ``scheduler_cpu_s``, ``driver_cpu_s`` (this process: with the embedded cluster its
    scheduler too), ``scheduler_in_driver``, ``host_busy_s`` (all processes, all cores).
    """
    original = runner.dask_client

    @contextmanager
    def client_with_clock(cluster: dict, n_tasks: int | None = None) -> Iterator:
        with original(cluster, n_tasks) as client:
            register = client.register_plugin
            start: dict = {}

            def register_then_mark(plugin: object, *args: object, **kwargs: object) -> object:
                register(TaskClock())
                out = register(plugin, *args, **kwargs)
                start.update(workers=client.run(_process_cpu_s),
                             scheduler=client.run_on_scheduler(_process_cpu_s),
                             driver=_process_cpu_s(), host=_host_busy_s())
                sink["submitted"] = time.time()
                return out

            client.register_plugin = register_then_mark
            yield client
            sink["done"] = time.time()
            sink["host_busy_s"] = _host_busy_s() - start["host"]
            sink["driver_cpu_s"] = _process_cpu_s() - start["driver"]
            workers = client.run(_process_cpu_s)
            sink["scheduler_cpu_s"] = (client.run_on_scheduler(_process_cpu_s)
                                       - start["scheduler"])
            sink["scheduler_in_driver"] = client.run_on_scheduler(os.getpid) == os.getpid()
            sink["cpu"] = {w: workers[w] - start["workers"].get(w, 0.0) for w in workers}
            sink["tasks"] = client.run(_task_clock)

    runner.dask_client = client_with_clock
    try:
        yield
    finally:
        runner.dask_client = original


def stream_figures(sink: dict, results: list[dict]) -> dict:
    """Per worker, from a :func:`recorded_run` record: when its first task started after
    the submission, the gaps between its tasks, its tasks' time beyond the cases' own
    (case + write timers), its idle tail before the run ended, its CPU over its busy time
    (below 1: the process waited for a core), all [s]; and the CPU accounting of the run.
    """
    own = {r["case_id"]: r["case_time"] + r["write_time"] for r in results}
    by_worker: dict = {}
    for address, events in sink["tasks"].items():
        for key, times in events.items():
            if not key.startswith("hipstudy-") or "stop" not in times:
                continue
            cases = [c for c in own if key.startswith(f"hipstudy-{c}-")]
            by_worker.setdefault(address, []).append(
                (times["start"], times["stop"], sum(own[c] for c in cases), times["arrived"]))
    workers = {}
    for address, tasks in sorted(by_worker.items()):
        tasks.sort()
        starts, stops, owns, arrivals = (np.array(v) for v in zip(*tasks, strict=True))
        busy = float((stops - starts).sum())
        workers[address] = {
            "tasks": len(tasks),
            "first_task_delay_s": float(starts[0] - sink["submitted"]),
            "first_arrival_s": float(arrivals[0] - sink["submitted"]),
            "mean_gap_s": float((starts[1:] - stops[:-1]).mean()) if len(tasks) > 1 else 0.0,
            "task_minus_case_s": float(((stops - starts) - owns).mean()),
            "idle_tail_s": float(sink["done"] - stops[-1]),
            "busy_s": busy,
            "cpu_s": sink["cpu"].get(address, math.nan),
            "cpu_per_busy": sink["cpu"].get(address, math.nan) / busy,
        }
    window = sink["done"] - sink["submitted"]
    ours = sum(sink["cpu"].values()) + sink["driver_cpu_s"] + (
        0.0 if sink["scheduler_in_driver"] else sink["scheduler_cpu_s"])
    return {"workers": workers, "window_s": window, "driver_cpu_s": sink["driver_cpu_s"],
            "scheduler_cpu_s": sink["scheduler_cpu_s"],
            "scheduler_in_driver": sink["scheduler_in_driver"],
            "host_busy_cores": sink["host_busy_s"] / window,
            "others_cores": (sink["host_busy_s"] - ours) / window}


def _store_size_mb(path: Path) -> float:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file()) / 1e6


@contextmanager
def cold_scheduler() -> Iterator[None]:
    """The external scheduler not prepared (``cluster.prepare_scheduler`` a no-op), as
    before it existed: the scheduler imports the task code on the first task, in the clock."""
    original = cluster_module.prepare_scheduler
    cluster_module.prepare_scheduler = lambda client, address: None
    try:
        yield
    finally:
        cluster_module.prepare_scheduler = original


def measure(n_workers: int, n_cases: int, duration_s: float, analyse: bool,
            folder: Path, address: str | None = None, task_stream: bool = False,
            cold: bool = False) -> dict:
    """Run the grid on ``n_workers`` into a fresh store; timings and per-case means.

    ``address``: an external scheduler with exactly ``n_workers`` workers; default the
    embedded cluster. ``task_stream``: also the per-worker figures of
    :func:`stream_figures` (key ``stream``). ``cold``: see :func:`cold_scheduler`.
    """
    kind = ("cold" if cold else "external") if address else "local"
    store = folder / f"campaign_{kind}_{n_workers}w.zarr"
    cluster = (["cluster=address", f"cluster.address={address}"] if address
               else [f"cluster.n_workers={n_workers}"])
    plan = plan_study(StudyDefinition("campaign"),
                      [*_grid(n_cases), f"solver.duration_s={duration_s}", *cluster,
                       f"study.store={store}"],
                      multirun=True, analyse=analyse)
    sink: dict = {}
    with (recorded_run(sink) if task_stream else nullcontext(),
          cold_scheduler() if cold else nullcontext()):
        summary = run_study(plan, fresh=True, progress=False, echo=lambda _: None)
    if summary.failed:
        raise RuntimeError(f"{summary.failed} cases failed: {summary.failures}")
    res = summary.results
    integration = np.array([r["integration_time"] for r in res])
    case = np.array([r["case_time"] for r in res])
    write = np.array([r["write_time"] for r in res])
    busy = summary.compute_s * summary.n_workers / n_cases
    return {
        "cluster": kind, "workers": summary.n_workers, "cases": n_cases,
        "compute_s": summary.compute_s, "batch_size": summary.batch_size,
        "startup_s": summary.elapsed_s - summary.compute_s,
        "throughput_cases_per_s": n_cases / summary.compute_s,
        "integration_s_per_case": float(integration.mean()),
        "analysis_s_per_case": float((case - integration).mean()),
        "write_s_per_case": float(write.mean()),
        "dask_s_per_case": float(busy - (case + write).mean()),
        "write_overhead": float(write.sum() / integration.sum()),
        "analysis_overhead": float((case - integration).sum() / integration.sum()),
        "store_mb_per_case": _store_size_mb(store) / n_cases,
        **({"stream": stream_figures(sink, res)} if task_stream else {}),
    }


CEILING_SCRIPT = """
import sys, time
from hipstudy.study.preload import local_numba_cache
local_numba_cache()
import hipstudy
from hipstudy.config import compose
radii, duration, analyse = sys.argv[1].split(","), sys.argv[2], sys.argv[3] == "1"
configs = [compose([f"implant.cup_radius_mm={r}", f"solver.duration_s={duration}"])
           for r in radii]  # composed before the clock, as the study's workers get them
hipstudy.simulate(configs[0], analyse=analyse)  # kernels loaded; wait for the signal
print("ready", flush=True)
sys.stdin.readline()
start = time.perf_counter()
for cfg in configs:
    hipstudy.simulate(cfg, analyse=analyse)
print(time.perf_counter() - start, flush=True)
"""


def _simulate_apart(shares: list[list[str]], duration_s: float, analyse: bool) -> float:
    """Wall time [s] of processes simulating their ``shares`` of the cases at once, with
    no dask: each is started and warm before a common start signal; the slowest's time."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    procs = [subprocess.Popen([sys.executable, "-c", CEILING_SCRIPT, ",".join(share),
                               str(duration_s), "1" if analyse else "0"], env=env, text=True,
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE)
             for share in shares]
    for proc in procs:
        if proc.stdout.readline().strip() != "ready":
            raise RuntimeError("the ceiling process did not start")
    for proc in procs:
        proc.stdin.write("go\n")
        proc.stdin.flush()
    times = [float(proc.communicate()[0].strip()) for proc in procs]
    return max(times)


def machine_ceiling(n_cases: int, duration_s: float, analyse: bool) -> dict:
    """The best 1 -> 2 parallel efficiency this host allows for these cases, without dask.

    The benchmark's cases simulated in one process, then split between two processes
    running at once: T(1) / (2 T(2)) below 1 is the host's own (two busy cores slow each
    other, e.g. shared caches or one physical core behind two vCPUs), a bound no scheduler
    can beat. The cluster efficiencies are also given as a share of it.
    """
    radii = [f"{r:.4g}" for r in np.linspace(25.0, 16.0, n_cases)]
    one = _simulate_apart([radii], duration_s, analyse)
    two = _simulate_apart([radii[0::2], radii[1::2]], duration_s, analyse)
    return {"one_process_s": one, "two_processes_s": two, "efficiency": one / (2 * two)}


def scale(n_cases: int, duration_s: float, analyse: bool, folder: Path) -> dict:
    """One ``n_cases`` grid end to end on the embedded cluster (all cores)."""
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    store = folder / "scale.zarr"
    start = time.perf_counter()
    grid = _scale_grid(n_cases)
    n_grid = math.prod(len(axis.split(",")) for axis in grid)
    plan = plan_study(StudyDefinition("scale"),
                      [*grid, f"solver.duration_s={duration_s}", f"study.store={store}",
                       f"study.max_cases={n_grid}"], multirun=True, analyse=analyse)
    planned = time.perf_counter() - start
    summary = run_study(plan, fresh=True, progress=False, echo=lambda _: None)
    wall = time.perf_counter() - start
    if summary.failed:
        raise RuntimeError(f"{summary.failed} cases failed: {summary.failures[:3]}")
    write = np.array([r["write_time"] for r in summary.results])
    case = np.array([r["case_time"] for r in summary.results])
    return {"cases": len(plan.cases), "workers": summary.n_workers,
            "batch_size": summary.batch_size, "duration_s": duration_s, "wall_s": wall,
            "planning_s": planned, "compute_s": summary.compute_s,
            "cases_per_s": len(plan.cases) / summary.compute_s,
            "case_s_mean": float(np.nanmean(case)), "write_s_mean": float(np.nanmean(write)),
            "driver_peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "driver_rss_after_imports_mb": rss_before,
            "store_mb": _store_size_mb(store), "store_files": sum(1 for _ in store.rglob("*")),
            "readers": store_bench.measure(store, {"cases": len(plan.cases)})}


def _print_scale(r: dict) -> None:
    print(f"scale: {r['cases']} cases x {r['duration_s']:g} s simulated on {r['workers']} "
          f"workers, {r['batch_size']} case(s) per task")
    print(f"  wall {r['wall_s']:.1f} s end to end (planning {r['planning_s']:.1f} s, compute "
          f"{r['compute_s']:.1f} s, {r['cases_per_s']:.1f} cases/s)")
    print(f"  per case: simulate+analyse {r['case_s_mean'] * 1e3:.0f} ms, store write "
          f"{r['write_s_mean'] * 1e3:.0f} ms")
    print(f"  driver peak RSS {r['driver_peak_rss_mb']:.0f} MB "
          f"({r['driver_rss_after_imports_mb']:.0f} MB after imports)")
    print(f"  store {r['store_mb']:.1f} MB in {r['store_files']} files")
    q = r["readers"]
    print(f"  readers (benchmarks/store.py's): open_study {q['open_study_s']:.2f} s, "
          f"cases_frame {q['cases_frame_s']:.2f} s, `hipstudy query --where ... --format csv`"
          f" {q['query_cli_s']:.2f} s, `hipstudy status` {q['status_cli_s']:.2f} s; "
          f"{q['files_per_case']:.3f} files and {q['kb_per_case']:.1f} kB per case")


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print its table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=8)
    parser.add_argument("--duration-s", type=float, default=0.5,
                        help="simulated time per case [s]")
    parser.add_argument("--clusters", default="local,external",
                        help="comma-separated: local (embedded), external (dask scheduler), "
                             "cold (external, its scheduler not prepared: before the fix)")
    parser.add_argument("--scale", type=int, default=0, metavar="N",
                        help="instead: one N-case grid end to end (time, memory, store)")
    parser.add_argument("--no-analysis", action="store_true")
    parser.add_argument("--task-stream", action="store_true",
                        help="also per worker, from dask's task stream: first-task delay, "
                             "gaps, task time beyond the case's own, idle tail, CPU/busy; "
                             "and the CPU time of driver, scheduler and host")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    analyse = not args.no_analysis
    if args.scale:
        with tempfile.TemporaryDirectory() as tmp:
            result = scale(args.scale, args.duration_s, analyse, Path(tmp))
        print(json.dumps(result, indent=2)) if args.json else _print_scale(result)
        return 0
    clusters = [c.strip() for c in args.clusters.split(",") if c.strip()]
    rows, efficiency, overhead = [], {}, None
    with tempfile.TemporaryDirectory() as tmp:
        for kind in clusters:
            pair = []
            for n in (1, 2):
                if kind in ("external", "cold"):
                    with external_cluster(n, Path(tmp)) as address:
                        pair.append(measure(n, args.cases, args.duration_s, analyse,
                                            Path(tmp), address, args.task_stream,
                                            cold=kind == "cold"))
                        if n == 1 and overhead is None:
                            overhead = task_overhead_s(address)
                else:
                    pair.append(measure(n, args.cases, args.duration_s, analyse, Path(tmp),
                                        task_stream=args.task_stream))
            efficiency[kind] = pair[0]["compute_s"] / (2 * pair[1]["compute_s"])
            rows += pair
    ceiling = machine_ceiling(args.cases, args.duration_s, analyse)
    one = rows[0]
    result = {"runs": rows, "parallel_efficiency": efficiency, "machine_ceiling": ceiling,
              "dask_task_overhead_s": overhead,
              "load_average_1min": os.getloadavg()[0], "cpu_count": os.cpu_count(),
              "efficiency_target": EFFICIENCY_TARGET, "overhead_target": OVERHEAD_TARGET,
              "duration_s": args.duration_s, "analyse": analyse}
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"campaign: {args.cases} cases x {args.duration_s:g} s simulated, analysis "
          f"{'on' if result['analyse'] else 'off'}")
    print(f"{'cluster':>8} {'workers':>7} {'compute s':>10} {'startup s':>10} {'cases/s':>8} "
          f"{'integr. s':>10} {'analysis s':>11} {'write s':>8} {'dask s':>7} {'MB/case':>8}")
    for r in rows:
        print(f"{r['cluster']:>8} {r['workers']:>7} {r['compute_s']:>10.2f} "
              f"{r['startup_s']:>10.2f} "
              f"{r['throughput_cases_per_s']:>8.2f} {r['integration_s_per_case']:>10.3f} "
              f"{r['analysis_s_per_case']:>11.3f} {r['write_s_per_case']:>8.3f} "
              f"{r['dask_s_per_case']:>7.3f} {r['store_mb_per_case']:>8.2f}")
    print(f"host load average {result['load_average_1min']:.2f} on {os.cpu_count()} cores "
          "(other processes skew the 2-worker figures)")
    print(f"this host without dask: {args.cases} cases in one process "
          f"{ceiling['one_process_s']:.2f} s, split between two at once "
          f"{ceiling['two_processes_s']:.2f} s: ceiling {ceiling['efficiency']:.1%}")
    for kind, value in efficiency.items():
        print(f"parallel efficiency 1 -> 2 workers, {kind}: {value:.1%} (target >= "
              f"{EFFICIENCY_TARGET:.0%}); {value / ceiling['efficiency']:.1%} of this "
              "host's ceiling")
    if overhead is not None:
        print(f"dask cost per task (no-op tasks, external scheduler, 1 worker): "
              f"{overhead * 1e3:.2f} ms")
    print(f"per case, over the integration (the kernel's own wall_time): store write "
          f"{one['write_overhead']:.1%}; the rest of the case (task YAML parsed, build_case, "
          f"the Dataset, the analysis: the 'analysis s' column) {one['analysis_overhead']:.1%}; "
          f"together {one['write_overhead'] + one['analysis_overhead']:.1%} (target <= "
          f"{OVERHEAD_TARGET:.0%})")
    if args.task_stream:
        _print_streams(rows)
    return 0


def _print_streams(rows: list[dict]) -> None:
    print("task stream per worker, worker clocks [s] (arrive / delay: first task reached the "
          "worker / started, after submission; gap: mean "
          "between its tasks; extra: task minus case + write, mean; tail: idle before the "
          "end; cpu/busy < 1: waited for a core)")
    print(f"{'cluster':>8} {'workers':>7} {'worker':>22} {'tasks':>5} {'arrive':>6} {'delay':>6} "
          f"{'gap':>6} {'extra':>6} {'tail':>6} {'busy':>6} {'cpu/busy':>8}")
    for r in rows:
        for address, w in r["stream"]["workers"].items():
            print(f"{r['cluster']:>8} {r['workers']:>7} {address:>22} {w['tasks']:>5} "
                  f"{w['first_arrival_s']:>6.3f} {w['first_task_delay_s']:>6.3f} "
                  f"{w['mean_gap_s']:>6.3f} "
                  f"{w['task_minus_case_s']:>6.3f} {w['idle_tail_s']:>6.3f} "
                  f"{w['busy_s']:>6.2f} {w['cpu_per_busy']:>8.2f}")
    print("CPU over the timed window [core-s] (driver includes the embedded scheduler; host: "
          "all processes, cores busy on average; others: not this benchmark's processes)")
    print(f"{'cluster':>8} {'workers':>7} {'window':>7} {'driver':>7} {'scheduler':>9} "
          f"{'host cores':>10} {'others':>7}")
    for r in rows:
        s = r["stream"]
        sched = "in drv" if s["scheduler_in_driver"] else f"{s['scheduler_cpu_s']:.2f}"
        print(f"{r['cluster']:>8} {r['workers']:>7} {s['window_s']:>7.2f} "
              f"{s['driver_cpu_s']:>7.2f} {sched:>9} {s['host_busy_cores']:>10.2f} "
              f"{s['others_cores']:>7.2f}")


if __name__ == "__main__":
    sys.exit(main())
