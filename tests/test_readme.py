"""The README is executable: every command of its user-facing sections runs, in order.

The walk-through runs in a fresh temporary directory exactly as written, with one
documented environment variable, ``HIPSTUDY_DURATION_S``, shortening every case (see
README "Using it"). What is not run, and why:

- ``make run`` / ``make test`` (Quick start): they build the repository's own ``.venv``;
  ``make test`` is the command that runs this test, and ``.ci/run`` runs both routes.
- "From one laptop to a cluster", "Performance", "The paper's experiments": they need a
  scheduler or batch system, or take minutes to hours; tests/cluster, the benchmarks and
  tests/study/test_paper_studies.py cover them.
- "Stores on object storage (S3)": it needs an S3 endpoint and credentials;
  tests/study/test_s3_store.py runs the same verbs against moto's S3 server.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
USER_SECTIONS = ("Quick start", "Using it", "Studies, the store and queries", "Reports",
                 "Spatial model")
"""``## `` sections whose commands a user types as written."""
NOT_RUN = ("make ",)
"""Command prefixes not run here (see the module docstring)."""
DURATION_S = "0.05"
"""Simulated time per case [s]: the first load rise of the gait cycle, enough for contact,
squeak peaks and stick/slip, and fast (about 5 s per command including the dask start)."""
COMMAND_TIMEOUT_S = 300


def _sections(text: str) -> dict[str, str]:
    parts = re.split(r"^## ", text, flags=re.MULTILINE)
    return {part.splitlines()[0].strip(): part for part in parts[1:]}


def _blocks(section: str, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", section, flags=re.MULTILINE | re.DOTALL)


def _commands(block: str) -> list[str]:
    """Shell commands of a block: continuation lines joined, comment-only lines dropped."""
    commands, current = [], ""
    for line in block.splitlines():
        if line.rstrip().endswith("\\"):
            current += line.rstrip()[:-1] + " "
            continue
        current += line
        if current.strip() and not current.strip().startswith("#"):
            commands.append(current.strip())
        current = ""
    return commands


def walkthrough() -> list[tuple[str, str]]:
    """(kind, text) of every runnable item of the user-facing sections, in README order:
    ``bash`` commands, ``python`` blocks and ``text`` blocks showing ``$ command`` + output.
    """
    items = []
    for title, section in _sections(README.read_text(encoding="utf-8")).items():
        if not title.startswith(USER_SECTIONS):
            continue
        for match in re.finditer(r"^```(bash|python|text)\n(.*?)^```", section,
                                 flags=re.MULTILINE | re.DOTALL):
            language, body = match.groups()
            if language == "bash":
                items += [("bash", c) for c in _commands(body)
                          if not c.startswith(NOT_RUN)]
            elif language == "python":
                items.append(("python", body))
            elif body.startswith("$ "):
                items.append(("text", body))
    return items


def _env() -> dict[str, str]:
    env = dict(os.environ, HIPSTUDY_DURATION_S=DURATION_S)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


def _run(kind: str, text: str, cwd: Path) -> subprocess.CompletedProcess:
    args = [sys.executable, "-c", text] if kind == "python" else ["bash", "-c", text]
    return subprocess.run(args, cwd=cwd, env=_env(), capture_output=True, text=True,
                          timeout=COMMAND_TIMEOUT_S, stdin=subprocess.DEVNULL)


def test_readme_walkthrough_runs_as_written(tmp_path: Path) -> None:
    """Every command exits as documented; configs that differ print different results."""
    items = walkthrough()
    assert sum(kind == "bash" for kind, _ in items) >= 12, "the walk-through lost commands"
    outputs: dict[str, str] = {}
    for kind, text in items:
        if kind == "text":
            command, *expected = text.rstrip("\n").splitlines()
            result = _run("bash", command.removeprefix("$ "), tmp_path)
            assert result.returncode == 2, (command, result.stderr)
            assert result.stderr.strip().splitlines() == expected, command
            continue
        result = _run(kind, text, tmp_path)
        assert result.returncode == 0, f"{text}\nstdout:\n{result.stdout}\nstderr:\n{result.stderr}"
        outputs[re.sub(r"\s+#.*$", "", text)] = result.stdout
    default = outputs["hipstudy run"]
    other = next(out for cmd, out in outputs.items()
                 if cmd.startswith("hipstudy run implant.cup_radius_mm=16 friction=low"))

    def field(out: str, name: str) -> str:
        return next(line for line in out.splitlines() if line.startswith(name))

    # Another config prints its own case and physics, never the default's (issue #10).
    assert field(default, "case ") != field(other, "case ")
    assert field(default, "stick / slip") != field(other, "stick / slip")
    assert field(default, "max penetration") != field(other, "max penetration")
    # The query reads the default case's friction option although it was not swept.
    query = next(out for cmd, out in outputs.items()
                 if cmd.startswith("hipstudy query results/default.zarr"))
    assert "dry" in query and "[m]" in query
    assert (tmp_path / "reports" / "dry_vs_low" / "index.html").is_file()
    assert (tmp_path / "squeak.wav").stat().st_size > 44


def test_rerunning_a_readme_command_resumes_its_store(tmp_path: Path) -> None:
    """The same command twice: the second skips the finished case and prints its result."""
    command = "hipstudy run implant.cup_radius_mm=16 friction=low --no-progress"
    first = _run("bash", command, tmp_path)
    second = _run("bash", command, tmp_path)
    assert first.returncode == second.returncode == 0, second.stderr
    assert "1 ok, 0 failed, 0 skipped" in first.stdout
    assert "0 ok, 0 failed, 1 skipped" in second.stdout
    stores = sorted(p.name for p in (tmp_path / "results").glob("*.zarr"))
    assert len(stores) == 1 and stores[0].startswith("default__cup_radius_mm=16__friction=low__")
    case_line = [ln for ln in first.stdout.splitlines() if ln.startswith("case ")]
    assert case_line == [ln for ln in second.stdout.splitlines() if ln.startswith("case ")]


@pytest.mark.parametrize("kind", ["bash", "python"])
def test_walkthrough_has_every_kind(kind: str) -> None:
    """The parser finds the README's shell and Python examples (guards the regexes)."""
    found = [text for k, text in walkthrough() if k == kind]
    assert found, kind
    if kind == "bash":
        assert any(re.sub(r"\s+#.*$", "", c) == "hipstudy run" for c in found)
        assert all(shlex.split(c, comments=True) for c in found)


def _layout_modules(block: str) -> set[str]:
    """Paths under ``hipstudy/`` the Layout block lists: one entry a line, nested by two
    spaces; a package's line (``config/``) stands for its ``__init__.py``."""
    stack: list[str] = []
    listed = set()
    for line in block.splitlines():
        match = re.match(r"^( *)(\S+)", line)
        if not match or not match.group(2).endswith(("/", ".py")):
            continue  # a continuation of the line above
        depth, name = len(match.group(1)) // 2, match.group(2)
        stack[depth:] = [name]
        path = "".join(stack)
        if path.startswith("hipstudy/") and path != "hipstudy/":
            listed.add(path + "__init__.py" if name.endswith("/") else path)
    return listed


def test_the_layout_lists_every_module_once() -> None:
    # README "Layout" shows the package as it is: every module, and no module that is gone.
    (block,) = _blocks(_sections(README.read_text(encoding="utf-8"))["Layout"], "")
    package = README.parent / "hipstudy"
    modules = {str(p.relative_to(README.parent)) for p in package.rglob("*.py")}
    listed = _layout_modules(block)
    assert sorted(modules - listed) == [] and sorted(listed - modules) == []
