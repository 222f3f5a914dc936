"""Time to build a 100-case report (tables and comparison plots over all cases, 8 panels).

Builds a small real study with the CLI (4 cases x 0.2 s), tiles it to 25 cup radii x 4
friction values (100 cases) and times :func:`hipstudy.report.build.build_from_datasets`.

Usage: ``python benchmarks/report.py [--json]``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import hipstudy
from hipstudy.report.build import build_from_datasets


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        store = work / "grid.zarr"
        subprocess.run([sys.executable, "-m", "hipstudy.cli", "run", "-m", "--no-progress",
                        "implant.cup_radius_mm=25,16", "friction=dry,low",
                        "solver.duration_s=0.2", f"study.store={store}"],
                       cwd=work, check=True, capture_output=True)
        small = hipstudy.open_study(store).load()
        big = small.isel(cup_radius_mm=np.arange(25) % 2, friction=np.arange(4) % 2)
        big = big.assign_coords(cup_radius_mm=np.linspace(14.0, 26.0, 25),
                                friction=["dry", "low", "coulomb", "none"])
        start = time.perf_counter()
        build_from_datasets([big], ["big"], ["big"], work / "report")
        elapsed = time.perf_counter() - start
    result = {"cases": 100, "panels": 8, "samples_per_case": int(big.sizes["time"]),
              "report_s": elapsed}
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"100-case report (8 per-case panels, {result['samples_per_case']} samples per "
              f"case): {elapsed:.1f} s")


if __name__ == "__main__":
    main()
