"""The console script's first module: a Ctrl-C while hipstudy is still importing ends in
one line and exit 130, like every later Ctrl-C (it printed Python's import traceback)."""

from __future__ import annotations

import subprocess
import sys
import types

from hipstudy import __main__ as entry
from hipstudy import cli


class _InterruptedImport(types.ModuleType):
    def __getattr__(self, name: str) -> object:
        raise KeyboardInterrupt  # what a Ctrl-C during `from hipstudy.cli import main` does


def test_a_ctrl_c_during_the_import_is_one_line(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "hipstudy.cli", _InterruptedImport("hipstudy.cli"))
    assert entry.main() == entry.EXIT_INTERRUPTED == cli.EXIT_INTERRUPTED
    assert capsys.readouterr().err == "hipstudy: interrupted; nothing was done.\n"


def test_python_dash_m_hipstudy_is_the_command():
    done = subprocess.run([sys.executable, "-m", "hipstudy", "status", "no_such.zarr"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == cli.EXIT_USER_ERROR
    assert done.stderr == "hipstudy: error: no_such.zarr: no such study store.\n"
