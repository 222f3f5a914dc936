"""Host pairing benchmark: does a busy second core slow the integration, and which load does?

The 1 -> 2 worker efficiency of a study (``benchmarks/campaign.py``) is bounded by the
host: two processes simulating at once, with no dask at all, reach well below twice one
process's throughput on some machines. This script finds out what the host shares
between its cores, in one run, figures side by side:

* the integration of one case (``integrate``, the study's kernel, no analysis), CPU time
  per call, alone and beside each of four partner loads in a second process:

  - ``integration``: the same integration (what two study workers do);
  - ``register chain``: one dependent floating-point chain in registers (no memory, no
    divider: slows nothing that is really a separate core);
  - ``divider``: eight independent division chains, bound by the core's divider (one
    divider per physical core: a partner on the same physical core, e.g. a hyperthread
    sibling behind two vCPUs, halves its throughput);
  - ``DRAM walk``: a dependent random walk through 64 MiB (memory latency and bandwidth);

* each partner's own work rate alone and beside the integration;
* two divider-bound loops at once: near 1x each on two physical cores, near 2x on one;
* the steal time the kernel reports over the whole run, alone and paired runs together
  (``/proc/stat``: time a hypervisor gave this machine's vCPUs to someone else), beside
  the CPU time the run's wall time offered (cores x wall).

Every process is started and warmed (numba compiled or loaded from its cache) before a
common start signal; a partner keeps working until the integration's process is done.
Read a row as: integration x ratio above 1 with a partner ratio near 1 means the
partner's core is not the integration's bottleneck but something they share is.

Usage::

    python benchmarks/host_pairing.py                  # 1 s case, 6 calls a run
    python benchmarks/host_pairing.py --duration-s 0.5 --calls 10 --json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

WORKER = r"""
import select, sys, time
import numpy as np
from numba import njit

mode, calls, duration_s = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])


@njit(cache=False)
def register_chain(n):
    a = 1.0
    for _ in range(n):
        a = a * 1.0000001 + 1e-9
    return a


@njit(cache=False)
def divider(n):
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = 1.5
    for _ in range(n):
        a0 = 1.0 / (a0 + 1.0); a1 = 1.0 / (a1 + 1.1); a2 = 1.0 / (a2 + 1.2)
        a3 = 1.0 / (a3 + 1.3); a4 = 1.0 / (a4 + 1.4); a5 = 1.0 / (a5 + 1.5)
        a6 = 1.0 / (a6 + 1.6); a7 = 1.0 / (a7 + 1.7)
    return a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7


@njit(cache=False)
def dram_walk(successor, n):
    j = 0
    for _ in range(n):
        j = successor[j]
    return j


if mode == "integration":
    from hipstudy.study.preload import local_numba_cache
    local_numba_cache()
    from hipstudy.config import compose
    from hipstudy.config.case import build_case
    from hipstudy.solver.integrate import integrate
    case = build_case(compose([f"solver.duration_s={duration_s}"]))
    unit = lambda: integrate(case)
elif mode == "register chain":
    unit = lambda: register_chain(50_000_000)
elif mode == "divider":
    unit = lambda: divider(10_000_000)
else:
    order = np.random.default_rng(0).permutation(8 * 2**20)  # 64 MiB of int64
    successor = np.empty_like(order)
    successor[order] = np.roll(order, 1)
    unit = lambda: dram_walk(successor, 1_000_000)
unit()
print("ready", flush=True)
sys.stdin.readline()
times = []
while True:
    start = time.process_time()
    unit()
    times.append(time.process_time() - start)
    if calls and len(times) == calls:
        break
    if not calls and select.select([sys.stdin], [], [], 0)[0]:
        break
print(" ".join(map(repr, times)), flush=True)
"""

PAIRS = (("integration", "integration"), ("integration", "register chain"),
         ("integration", "divider"), ("integration", "DRAM walk"), ("divider", "divider"))
"""(subject, partner) pairs run at once; the last one is the physical-core check."""


def _start(mode: str, calls: int, duration_s: float) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen([sys.executable, "-c", WORKER, mode, str(calls), str(duration_s)],
                            env=env, text=True, stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    if proc.stdout.readline().strip() != "ready":
        raise RuntimeError(f"the {mode} process did not start")
    return proc


def _go(procs: list[subprocess.Popen]) -> None:
    for proc in procs:
        proc.stdin.write("go\n")
        proc.stdin.flush()


def _times(proc: subprocess.Popen, stop: bool = False) -> list[float]:
    if stop:
        proc.stdin.write("stop\n")
        proc.stdin.flush()
    return [float(t) for t in proc.communicate()[0].split()]


def _steal_jiffies() -> int | None:
    try:
        fields = Path("/proc/stat").read_text().splitlines()[0].split()
    except OSError:
        return None
    return int(fields[8]) if len(fields) > 8 else None


def alone(mode: str, calls: int, duration_s: float) -> float:
    """Median CPU time [s] of one unit of ``mode``'s work with the other core idle."""
    proc = _start(mode, calls, duration_s)
    _go([proc])
    return statistics.median(_times(proc))


def paired(subject: str, partner: str, calls: int, duration_s: float
           ) -> tuple[float, float]:
    """Median CPU time [s] of one unit of ``subject``'s work and of ``partner``'s, the two
    running at once in two processes (the partner until the subject's calls are done)."""
    first = _start(subject, calls, duration_s)
    other = _start(partner, 0, duration_s)
    _go([other, first])
    first_times = _times(first)
    return statistics.median(first_times), statistics.median(_times(other, stop=True))


def measure(calls: int, duration_s: float) -> dict:
    """All figures of one run: each load alone, then each pair at once."""
    steal_before = _steal_jiffies()
    start = time.perf_counter()
    alone_s = {mode: alone(mode, calls, duration_s) for mode in dict.fromkeys(sum(PAIRS, ()))}
    rows = []
    for subject, partner in PAIRS:
        subject_s, partner_s = paired(subject, partner, calls, duration_s)
        rows.append({"subject": subject, "partner": partner, "subject_alone_s":
                     alone_s[subject], "subject_paired_s": subject_s,
                     "subject_ratio": subject_s / alone_s[subject],
                     "partner_alone_s": alone_s[partner], "partner_paired_s": partner_s,
                     "partner_ratio": partner_s / alone_s[partner]})
    steal_after = _steal_jiffies()
    steal = None if steal_before is None else (steal_after - steal_before) / os.sysconf(
        "SC_CLK_TCK")
    return {"duration_s": duration_s, "calls": calls, "pairs": rows, "steal_s": steal,
            "wall_s": time.perf_counter() - start, "cores": os.cpu_count() or 1,
            "load_average": os.getloadavg()[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-s", type=float, default=1.0,
                        help="simulated time of the integrated case [s]")
    parser.add_argument("--calls", type=int, default=6, help="integrations per run")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    result = measure(args.calls, args.duration_s)
    if args.json:
        print(json.dumps(result, indent=2))
        return
    print(f"median CPU time of one unit of work [s] ({args.calls} integrations of a "
          f"{args.duration_s:g} s case; the loops as long as they run beside it)")
    print(f"{'subject':>12} {'partner':>15}  subject alone -> paired  x alone  "
          "partner alone -> paired  x alone")
    for row in result["pairs"]:
        print(f"{row['subject']:>12} {row['partner']:>15}  {row['subject_alone_s']:13.4f} -> "
              f"{row['subject_paired_s']:.4f}  {row['subject_ratio']:7.2f}  "
              f"{row['partner_alone_s']:13.4f} -> {row['partner_paired_s']:.4f}  "
              f"{row['partner_ratio']:7.2f}")
    steal = result["steal_s"]
    offered = result["cores"] * result["wall_s"]
    print("steal time over the run: " + ("unknown (no /proc/stat)" if steal is None
                                          else f"{steal:.2f} CPU-s") +
          f" of {offered:.0f} CPU-s ({result['cores']} cores x {result['wall_s']:.0f} s)")
    print(f"host load average {result['load_average']:.2f} (this script's two processes "
          "count for up to 2)")


if __name__ == "__main__":
    main()
