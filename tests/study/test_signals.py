"""Ctrl-C, SIGTERM and a hung-up terminal: a study stops as the user asked (or as the
terminal's end forced), says what it kept, and resumes.

A terminal's Ctrl-C sends SIGINT to the whole foreground process group, a batch system's
``scancel`` or time limit sends SIGTERM to every process of the job: the driver and the
embedded cluster's workers alike. The subprocess tests signal the driver's whole process
group the same way. A terminal that goes away (an ssh session dropped) is a real
pseudo-terminal closed under a real shell. The sentence each verb prints is checked
in-process.
"""

from __future__ import annotations

import contextlib
import json
import os
import pty
import select
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import pytest

from hipstudy import cli
from hipstudy.errors import Terminated
from hipstudy.study.query import open_study
from hipstudy.study.store import CONSOLIDATED_WARNING
from tests.study.conftest import hipstudy_env, kill_mid_study, run_cli, written_cases

N_CASES = 16
SWEEP = ["-m", f"implant.cup_radius_mm=range(18,{18 + N_CASES})", "solver.duration_s=0.1",
         "cluster.n_workers=2", "--no-progress"]
"""0.1 s cases (~0.1-0.2 s each): the study lasts a few seconds, long enough for the
signal to land after the first cases are written and before the last."""
RUN_SENTENCE = "finished cases are kept; rerun the same command to resume."
"""True however early the signal lands (before the store exists there is nothing to keep);
the run's record, once written, is closed as interrupted (checked below)."""


@pytest.fixture(autouse=True)
def _signals_as_a_terminal_gives_them():
    """SIGHUP at its default and SIGINT at Python's for each test, put back afterwards.

    A test runner under ``nohup`` inherits SIGHUP ignored, and one started as a background
    job (``cmd &`` in a script) SIGINT ignored; the drivers it starts inherit that, and
    hipstudy rightly leaves an ignored signal ignored. Seen: the SIGINT test's driver ran
    all 16 cases and exited 0 under ``(nohup pytest ... &)``. A Python handler is SIG_DFL
    again in a child after exec."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    before_hup = signal.signal(signal.SIGHUP, signal.SIG_DFL)
    before_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGHUP, before_hup)
        signal.signal(signal.SIGINT, before_int)


def _alive_in_group(pgid: int, field: int = 2) -> list[int]:
    """Processes of group ``pgid`` (``field=3``: of session ``pgid``) still running (an
    exited one not yet reaped by init, a zombie, has ended)."""
    alive = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError):
            fields = stat.read_text().rsplit(")", 1)[1].split()
            if int(fields[field]) == pgid and fields[0] != "Z":
                alive.append(int(stat.parent.name))
    return alive


def _wait_until_gone(pgid: int, field: int = 2) -> list[int]:
    """Wait (30 s at most: a bound, the workers exit with the driver) until no process of
    group (``field=3``: session) ``pgid`` runs; return those still running."""
    deadline = time.monotonic() + 30.0
    while _alive_in_group(pgid, field) and time.monotonic() < deadline:
        time.sleep(0.1)
    return _alive_in_group(pgid, field)


def _assert_closed_and_resumable(store: Path, cwd: Path) -> None:
    """The last run's record was closed as interrupted by the driver (not left open, as a
    kill -9 leaves it) with its ``ok`` count, and the same command finishes the rest."""
    before = open_study(store, mask=False)
    ok_before = int((before.status.values == "ok").sum())
    record = json.loads(json.dumps(before.attrs["runs"]))[-1]
    assert record["state"] == "interrupted" and "finished_at" in record
    assert record["ok"] == ok_before
    rerun = run_cli(["run", *SWEEP, "cluster.n_workers=1", f"study.store={store}"], cwd)
    assert rerun.returncode == 0, rerun.stderr
    assert (f"{N_CASES - ok_before} ok, 0 failed, {ok_before} skipped"
            in rerun.stdout)
    assert (open_study(store).status.values == "ok").all()


@pytest.mark.skipif(not sys.platform.startswith("linux"),
                    reason="reads process groups from /proc")
@pytest.mark.parametrize(("signum", "code", "what"), [
    (signal.SIGINT, cli.EXIT_INTERRUPTED, "interrupted"),
    # ~25 s; CI runs it with make test-slow (the handler itself is tested in-process below)
    pytest.param(signal.SIGTERM, cli.EXIT_TERMINATED, "terminated (SIGTERM)",
                 marks=pytest.mark.slow),
])
def test_a_signalled_study_closes_its_record_and_resumes(tmp_path, signum, code, what):
    store = tmp_path / "signalled.zarr"
    driver = subprocess.Popen([sys.executable, "-m", "hipstudy.cli", "run", *SWEEP,
                               f"study.store={store}"], cwd=tmp_path, env=hipstudy_env(),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              start_new_session=True)  # its own group, as a terminal's job
    signalled = []

    def signal_group() -> None:
        signalled.append(time.monotonic())
        os.killpg(driver.pid, signum)

    killed_at, _, err = kill_mid_study(driver, signal_group, lambda: written_cases(store), 1,
                                       120.0)
    stop_s = time.monotonic() - signalled[0]
    assert killed_at < N_CASES, "the signal should land mid-study"
    # SLURM sends SIGKILL KillWait (30 s by default) after SIGTERM: the driver's cleanup
    # must end well before (2.4-2.7 s measured here on a loaded 2-core machine).
    assert stop_s < 20.0
    # One sentence, no traceback from the driver or from either worker (the embedded
    # workers leave both signals to the driver: hipstudy.study.embedded_worker).
    assert driver.returncode == code, (killed_at, err)
    assert err == f"hipstudy: {what}; {RUN_SENTENCE}\n"
    assert _wait_until_gone(driver.pid) == []
    _assert_closed_and_resumable(store, tmp_path)


def _hang_up_mid_study(line: str, store: Path, cwd: Path) -> tuple[int, int, float]:
    """Type ``line`` into an interactive bash on a new pseudo-terminal; once a case is
    written, close the terminal (the kernel hangs it up: SIGHUP to bash, which sends it on
    to its jobs, or to the command that ``exec`` made the terminal's own process). Return
    the session (the terminal's process id), that process's exit code and the time of the
    hang-up."""
    pid, terminal = pty.fork()
    if pid == 0:  # the child: a login-less interactive shell on the new terminal
        try:
            # As a terminal emulator starts it: a test runner started under nohup (or as a
            # background job) passes SIGHUP (SIGINT) ignored, which a shell cannot undo.
            signal.signal(signal.SIGHUP, signal.SIG_DFL)
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            os.chdir(cwd)
            os.execvpe("bash", ["bash", "--norc", "--noprofile", "-i"], hipstudy_env())
        finally:
            os._exit(127)
    deadline = time.monotonic() + 120.0
    try:
        os.write(terminal, line.encode())
        while written_cases(store) < 1 and time.monotonic() < deadline:
            # Drain the terminal, as a terminal emulator does: a full one blocks its writers.
            if select.select([terminal], [], [], 0.05)[0]:
                with contextlib.suppress(OSError):
                    os.read(terminal, 65536)
    finally:
        hung_up_at = time.monotonic()
        os.close(terminal)
    _, status = os.waitpid(pid, 0)
    return pid, os.waitstatus_to_exitcode(status), hung_up_at


@pytest.mark.slow  # ~25 s; the handler's in-process tests below run in the default suite
@pytest.mark.skipif(not sys.platform.startswith("linux") or not shutil.which("bash"),
                    reason="reads sessions from /proc; types into bash")
def test_a_study_whose_terminal_hangs_up_closes_its_record_and_resumes(tmp_path):
    # `hipstudy run` typed into a shell, stderr to a file, and the ssh session drops: bash
    # sends SIGHUP to the job's group, the driver and the embedded cluster's processes.
    # One sentence in the file and nothing else: no dask traceback from the workers, and
    # none from multiprocessing's resource tracker, which Python leaves deaf to SIGINT and
    # SIGTERM only (killed by SIGHUP and relaunched, it printed a KeyError traceback for
    # each of the workers' semaphores).
    store = tmp_path / "hung_up.zarr"
    command = [sys.executable, "-m", "hipstudy.cli", "run", *SWEEP, f"study.store={store}"]
    session, _, hung_up_at = _hang_up_mid_study(f"{shlex.join(command)} 2> err.log\n",
                                                store, tmp_path)
    assert _wait_until_gone(session, field=3) == []
    # SLURM-like bound as above, a hang would not end (measured: 2-3 s on a loaded host).
    assert time.monotonic() - hung_up_at < 20.0
    assert (tmp_path / "err.log").read_text() == f"hipstudy: hung up (SIGHUP); {RUN_SENTENCE}\n"
    _assert_closed_and_resumable(store, tmp_path)


@pytest.mark.slow  # ~25 s; the same handling as above, stderr on the terminal itself
@pytest.mark.skipif(not sys.platform.startswith("linux") or not shutil.which("bash"),
                    reason="reads sessions from /proc; types into bash")
def test_a_study_run_as_the_terminals_own_process_survives_its_hang_up(tmp_path):
    # `ssh -t host hipstudy run ...` or a terminal window opened on the command: the driver
    # is the terminal's controlling process, SIGHUP comes from the kernel, and every write
    # to the hung-up terminal fails (EIO), the closing sentence included. The driver must
    # still close its record and exit 128 + SIGHUP.
    store = tmp_path / "hung_up.zarr"
    command = [sys.executable, "-m", "hipstudy.cli", "run", *SWEEP, f"study.store={store}"]
    session, code, _ = _hang_up_mid_study(f"exec {shlex.join(command)}\n", store, tmp_path)
    assert code == cli.EXIT_HUNG_UP == 129
    assert _wait_until_gone(session, field=3) == []
    _assert_closed_and_resumable(store, tmp_path)


@pytest.mark.parametrize(("argv", "sentence"), [
    (["status", "S.zarr"], "nothing was changed."),
    (["query", "S.zarr"], "nothing was changed."),
    (["check", "S.zarr"], "nothing was changed."),
    (["check", "S.zarr", "--repair"], "rerun the same command to finish the repair."),
    (["wav", "S.zarr", "--case", "0", "--out", "s.wav"],
     "s.wav was not written; rerun the same command."),
    (["report", "S.zarr", "--out", "rep"],
     "rep may hold a partial report (its index.html is written last); rerun the same "
     "command."),
    (["run", "solver.duration_s=0.01"], RUN_SENTENCE),
])
@pytest.mark.parametrize(("raised", "code", "what"), [
    (KeyboardInterrupt, cli.EXIT_INTERRUPTED, "interrupted"),
    (Terminated, cli.EXIT_TERMINATED, "terminated (SIGTERM)"),
    (Terminated(signal.SIGHUP), cli.EXIT_HUNG_UP, "hung up (SIGHUP)"),
])
def test_each_verb_says_what_an_interruption_left(argv, sentence, raised, code, what,
                                                  monkeypatch, capsys):
    # A read-only verb must not tell the user to "resume" anything.
    def interrupted(args):
        raise raised

    monkeypatch.setattr(cli, f"cmd_{argv[0]}", interrupted)
    assert cli.main(argv) == code
    assert capsys.readouterr().err == f"hipstudy: {what}; {sentence}\n"


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="a real SIGTERM with no handler (off the main thread) ends pytest")
def test_sigterm_becomes_terminated_and_the_handler_is_restored(monkeypatch, capsys):
    # A real SIGTERM delivered while a verb runs: raised as Terminated in the main thread
    # (so every cleanup of Ctrl-C runs), exit 143; afterwards the caller's handler is back.
    before = signal.getsignal(signal.SIGTERM)

    def signalled(args):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(10.0)  # interrupted at once by the handler; never reached
        raise AssertionError("SIGTERM did not stop the verb")

    monkeypatch.setattr(cli, "cmd_status", signalled)
    start = time.monotonic()
    assert cli.main(["status", "S.zarr"]) == cli.EXIT_TERMINATED
    assert time.monotonic() - start < 5.0  # the sleep was cut short (bound only vs 10 s)
    assert capsys.readouterr().err == "hipstudy: terminated (SIGTERM); nothing was changed.\n"
    assert signal.getsignal(signal.SIGTERM) is before
    # A handled SIGTERM leaves SIGHUP as it found it (only a handled hang-up ignores later
    # ones to the exit).
    assert signal.getsignal(signal.SIGHUP) is not signal.SIG_IGN


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="signal handlers are set on the main thread only")
def test_nohup_is_respected_and_sighup_is_handled_otherwise(monkeypatch, capsys):
    # Under `nohup` SIGHUP is ignored from the start: hipstudy leaves it so (the user asked
    # to outlive the terminal). Otherwise it is handled while a verb runs, and the caller's
    # handler is back afterwards.
    seen = []
    monkeypatch.setattr(cli, "cmd_status", lambda args: seen.append(
        signal.getsignal(signal.SIGHUP)) or 0)
    before = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        assert cli.main(["status", "S.zarr"]) == 0
        assert seen[-1] is signal.SIG_IGN
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
        assert cli.main(["status", "S.zarr"]) == 0
        assert callable(seen[-1])
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_DFL
    finally:
        signal.signal(signal.SIGHUP, before)


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="a real SIGHUP with no handler (off the main thread) ends pytest")
def test_a_second_hang_up_during_cleanup_does_not_cut_it_short(monkeypatch, capsys):
    # The shell passes the hang-up on and the kernel sends its own: the second, during the
    # first's cleanup, must neither raise again nor kill; a late one after the exit code is
    # decided is ignored too (SIGHUP stays ignored once one was handled).
    monkeypatch.setattr(cli, "_is_terminal", lambda fd: False)  # never silence pytest's fds
    cleaned = []

    def signalled(args):
        try:
            os.kill(os.getpid(), signal.SIGHUP)
            time.sleep(10.0)  # interrupted at once by the handler
        finally:
            os.kill(os.getpid(), signal.SIGHUP)  # the second hang-up, during cleanup
            time.sleep(0.2)                       # delivered here: must not raise
            cleaned.append(True)

    monkeypatch.setattr(cli, "cmd_status", signalled)
    before = signal.getsignal(signal.SIGHUP)
    try:
        assert cli.main(["status", "S.zarr"]) == cli.EXIT_HUNG_UP
        assert cleaned == [True]
        assert capsys.readouterr().err == "hipstudy: hung up (SIGHUP); nothing was changed.\n"
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGHUP, before)


def test_the_cli_never_shows_zarrs_consolidated_metadata_warning(capsys):
    # zarr warns from its IO thread: a Ctrl-C that ends consolidate()'s wait early let the
    # warning out past consolidate's own filter (seen on stderr after an interrupted run).
    # The CLI filters it for the process; its literal must stay the store's pattern.
    with warnings.catch_warnings():
        assert cli.main(["completion", "bash"]) == 0
        patterns = [f[1].pattern for f in warnings.filters if f[0] == "ignore" and f[1]]
    assert CONSOLIDATED_WARNING in patterns
    capsys.readouterr()
