"""Output piped into a reader that stops early (``| head``): a quiet exit 141, as any Unix
tool's, never a traceback or Python's "Exception ignored ... BrokenPipeError" (exit 120);
a study so stopped says so on stderr, if that is still open.

Python's stdout is block-buffered into a pipe unless PYTHONUNBUFFERED is set (as in some
shells and CI runners): the first write then comes at the end, or at each line. Each test
runs both ways.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from hipstudy import cli
from hipstudy.study.query import open_study
from tests.study.conftest import hipstudy_env

BUFFERING = pytest.mark.parametrize("unbuffered", [
    False,
    # The same with PYTHONUNBUFFERED=1: ~3-10 s a test, CI runs them with make test-slow.
    pytest.param(True, marks=pytest.mark.slow),
], ids=["buffered", "unbuffered"])


def _into_a_closed_pipe(args: list[str], cwd, unbuffered: bool,
                        stderr_too: bool = False) -> tuple[int, str]:
    """Run ``hipstudy ARGS`` with stdout (``stderr_too``: and stderr, ``2>&1``) into a pipe
    whose reader has already exited; return the exit code and stderr."""
    env = hipstudy_env()
    env.pop("PYTHONUNBUFFERED", None)
    if unbuffered:
        env["PYTHONUNBUFFERED"] = "1"
    proc = subprocess.Popen([sys.executable, "-m", "hipstudy", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT if stderr_too else subprocess.PIPE,
                            text=True)
    proc.stdout.close()  # the reader is gone before the first write
    err = "" if stderr_too else proc.stderr.read()
    return proc.wait(timeout=300), err


@BUFFERING
@pytest.mark.parametrize("args", [["run", "--help"], ["completion", "bash"],
                                  ["run", "--cfg", "job"]])
def test_output_into_a_closed_pipe_exits_quietly(tmp_path, unbuffered, args):
    # `hipstudy run --help | head -1` printed a BrokenPipeError traceback (exit 1), and with
    # buffered output "Exception ignored ..." (exit 120).
    code, err = _into_a_closed_pipe(args, tmp_path, unbuffered)
    assert code == cli.EXIT_OUTPUT_CLOSED == 141
    assert err == ""


def test_stderr_into_the_same_closed_pipe_exits_quietly(tmp_path):
    # `... 2>&1 | head`: stderr's buffer is the dead pipe too (it ended in exit 120).
    code, _ = _into_a_closed_pipe(["status", "no_such.zarr"], tmp_path, False, stderr_too=True)
    assert code == cli.EXIT_OUTPUT_CLOSED


@BUFFERING
def test_a_run_into_a_closed_pipe_keeps_its_cases_and_says_so(tmp_path, unbuffered):
    # `hipstudy run ... | head -1` ended "hipstudy: error: unexpected BrokenPipeError" with
    # exit 2. Buffered, the first write is the last: the case runs, then the exit is quiet.
    # Unbuffered, the first line fails: the run stops and says so on stderr.
    store = tmp_path / "piped.zarr"
    code, err = _into_a_closed_pipe(
        ["run", "--no-progress", "solver.duration_s=0.01", f"study.store={store}"], tmp_path,
        unbuffered)
    assert code == cli.EXIT_OUTPUT_CLOSED
    if unbuffered:
        assert err == ("hipstudy: stdout's reader exited (a closed pipe) before the run's last "
                       "line; finished cases are kept; rerun the same command to resume.\n")
    else:
        assert err == ""
        assert str(open_study(store).status.values) == "ok"  # one case: no grid dimension


def test_a_dead_terminal_at_exit_drops_the_rest_quietly(monkeypatch):
    # A terminal that hung up while SIGHUP was ignored fails the final flush with EIO: it
    # printed "unexpected OSError" and a traceback (seen under nohup). The stream is pointed
    # at /dev/null instead; a closed pipe still ends in 141 (raised to main).
    import errno

    class DeadTerminal:
        calls = 0

        def flush(self):
            DeadTerminal.calls += 1
            if DeadTerminal.calls == 1:
                raise OSError(errno.EIO, "Input/output error")

    silenced = []
    monkeypatch.setattr(sys, "stdout", DeadTerminal())
    monkeypatch.setattr(cli, "_silence", silenced.extend)
    cli._flush_standard_streams()
    assert silenced == [1] and DeadTerminal.calls == 2
