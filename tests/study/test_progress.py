"""The progress bar's counts agree with its position in every frame it draws."""

from __future__ import annotations

import re

from tests.study.conftest import run_cli

FRAME = re.compile(r"(\d+)/(\d+) \[[^\]]*?failed=(\d+), ok=(\d+), remaining=(\d+)\]")


def test_every_progress_frame_counts_what_it_shows(tmp_path):
    # Seen by a fresh-user audit: "100%| 4/4 ... ok=3, remaining=1" (the bar advanced and
    # redrew before its counts were updated). 0.3 s cases: one a batch, each more than the
    # bar's 0.2 s redraw interval apart.
    done = run_cli(["run", "-m", "friction=dry,low,none,coulomb", "solver.duration_s=0.3",
                    "cluster.n_workers=1", f"study.store={tmp_path / 'p.zarr'}"], tmp_path)
    assert done.returncode == 0, done.stderr
    frames = [tuple(map(int, m.groups())) for m in FRAME.finditer(done.stderr)]
    assert frames and frames[-1][:2] == (4, 4)
    for shown, total, failed, ok, remaining in frames:
        assert ok + failed == shown and remaining == total - shown
