"""``run`` and ``status`` list the first failed cases, then count the rest and give the query
that lists them all: 10^4 failed cases are a query, not a screenful."""

from __future__ import annotations

import shlex

from hipstudy import cli
from tests.study.conftest import run_cli

N_CASES = 5
FAILING = ["-m", f"implant.cup_radius_mm=range(20,{20 + N_CASES})", "solver.duration_s=0.3",
           "solver.wall_time_limit_s=1e-6", "cluster.n_workers=1", "--no-progress"]
"""Every case stops at its first wall-time check (1 us): fails at once, with its own time."""


def test_failed_cases_are_listed_up_to_a_limit_then_queried(tmp_path, monkeypatch, capsys):
    store = tmp_path / "failing.zarr"
    done = run_cli(["run", *FAILING, f"study.store={store}"], tmp_path)
    assert done.returncode == cli.EXIT_FAILED_CASES, done.stderr
    # Below the limit, run lists every failure.
    assert done.stdout.count("  failed: cup_radius_mm=") == N_CASES
    monkeypatch.setattr(cli, "MAX_LISTED_FAILURES", 2)
    assert cli.main(["status", str(store)]) == 0
    out = capsys.readouterr().out
    assert out.count("  failed: cup_radius_mm=") == 2
    more = [line for line in out.splitlines() if "more failed cases" in line]
    assert more == [f"  … and {N_CASES - 2} more failed cases: hipstudy query {store} "
                    "--where \"status == 'failed'\" --vars error"]
    # The command it prints lists every failed case with its error.
    argv = shlex.split(more[0].split("cases: ", 1)[1])[1:]
    assert cli.main(argv) == 0
    rows = capsys.readouterr().out.splitlines()[1:]
    assert len(rows) == N_CASES and all("solver.wall_time_limit_s=1e-06" in r for r in rows)
