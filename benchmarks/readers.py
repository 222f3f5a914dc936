"""Readers of one existing store, another checkout's against this one's, side by side.

``python benchmarks/readers.py STORE --before /path/to/main`` runs, alternately and
``--repeats`` times each, in fresh interpreters: ``open_study`` (after its imports),
``cases_frame`` of that Dataset, and ``hipstudy query STORE --where ... --format csv``
(interpreter start and imports included). It prints the fastest run of each, the ratio
after / before, the load average, and whether the two query CSVs are identical byte for
byte (issue #15: the store of ``benchmarks/store.py --cases 100000 --time-series none``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
WHERE = "cup_radius_mm >= 20 and status == 'ok'"

TIMED = """
import json, sys, time
from hipstudy.study.query import cases_frame, open_study
start = time.perf_counter()
ds = open_study(sys.argv[1])
open_s = time.perf_counter() - start
start = time.perf_counter()
cases_frame(ds)
print(json.dumps({"open_study_s": open_s, "cases_frame_s": time.perf_counter() - start}))
"""


def _python(root: Path, args: list[str]) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(root))
    done = subprocess.run([sys.executable, *args], env=env, cwd=root, capture_output=True,
                          check=False)
    if done.returncode:
        raise RuntimeError(done.stderr.decode())
    return done


def one_run(root: Path, store: Path) -> tuple[dict, bytes]:
    """Seconds of open_study, cases_frame and the query CLI with the code at ``root``,
    and the query's CSV."""
    times = json.loads(_python(root, ["-c", TIMED, str(store)]).stdout)
    start = time.perf_counter()
    csv = _python(root, ["-m", "hipstudy", "query", str(store), "--where", WHERE,
                         "--format", "csv"]).stdout
    return {**times, "query_cli_s": time.perf_counter() - start}, csv


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("store", type=Path)
    parser.add_argument("--before", type=Path, required=True,
                        help="the other checkout (e.g. /work/main)")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    runs: dict[str, list[dict]] = {"before": [], "after": []}
    csvs: dict[str, bytes] = {}
    loads = []
    for _ in range(args.repeats):
        for side, root in (("before", args.before), ("after", REPO)):
            times, csvs[side] = one_run(root.resolve(), args.store)
            runs[side].append(times)
            loads.append(os.getloadavg()[0])
    print(f"store {args.store}, fastest of {args.repeats}, load average "
          f"{min(loads):.1f}-{max(loads):.1f}")
    print("figure | before [s] | after [s] | after / before")
    for name in ("open_study_s", "cases_frame_s", "query_cli_s"):
        before = min(r[name] for r in runs["before"])
        after = min(r[name] for r in runs["after"])
        print(f"{name} | {before:.2f} | {after:.2f} | {after / before:.2f}")
    same = csvs["before"] == csvs["after"]
    lines = csvs["after"].count(b"\n")
    print(f"query CSV identical byte for byte: {same} ({lines} lines)")


if __name__ == "__main__":
    main()
