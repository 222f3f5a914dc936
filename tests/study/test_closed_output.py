"""Output piped into a reader that stops early (``| head``): a quiet exit 141, as any Unix
tool's, never a traceback; a study so stopped says on stderr that its cases are kept."""

from __future__ import annotations

import subprocess
import sys

from hipstudy import cli
from hipstudy.study.query import open_study
from tests.study.conftest import hipstudy_env


def _first_line_then_close(args: list[str], cwd) -> tuple[str, int, str]:
    """Run ``hipstudy ARGS``, read one line of its stdout, close the pipe (``| head -1``);
    return that line, the exit code and stderr."""
    proc = subprocess.Popen([sys.executable, "-m", "hipstudy.cli", *args], cwd=cwd,
                            env=hipstudy_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    first = proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read()
    return first, proc.wait(timeout=300), err


def test_help_into_a_closed_pipe_exits_quietly(tmp_path):
    # `hipstudy run --help | head -1` printed a BrokenPipeError traceback (exit 1): the
    # help, with every config key, is longer than a pipe's buffer.
    first, code, err = _first_line_then_close(["run", "--help"], tmp_path)
    assert first.startswith("usage: hipstudy run")
    assert code == cli.EXIT_OUTPUT_CLOSED == 141
    assert err == ""


def test_a_run_into_a_closed_pipe_keeps_its_cases_and_says_so(tmp_path):
    # `hipstudy run ... | head -1` ended "hipstudy: error: unexpected BrokenPipeError" with
    # exit 2 after the case had run. The case is kept; the sentence says so.
    store = tmp_path / "piped.zarr"
    first, code, err = _first_line_then_close(
        ["run", "--no-progress", "solver.duration_s=0.01", f"study.store={store}"], tmp_path)
    assert first.startswith("dask dashboard: ")
    assert code == cli.EXIT_OUTPUT_CLOSED
    assert err == f"hipstudy: the output's reader exited (a closed pipe); {cli.RUN_STOPPED}\n"
    assert str(open_study(store).status.values) == "ok"  # one case: no grid dimension
