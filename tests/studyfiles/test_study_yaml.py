"""Issue #12 item 8 (study-file family): a malformed study YAML is one sentence naming the
file, the line and the problem."""

from __future__ import annotations

import pytest

from tests.study.conftest import run_cli


@pytest.mark.parametrize(("content", "expected"), [
    ("description: x\ngrid:\n\timplant.cup_radius_mm: 25,16\n",
     "studies/bad.yaml: not valid YAML at line 3, column 1 (found character '\\t' that cannot "
     "start any token); indent with spaces, not tabs; a study is a mapping of description, "
     "overrides, grid and zip."),
    ("description: !!python/object:os.system x\n",
     "studies/bad.yaml: not valid YAML at line 1, column 14 (could not determine a constructor "
     "for the tag 'tag:yaml.org,2002:python/object:os.system'); a study is a mapping of "
     "description, overrides, grid and zip."),
    ("description: [unclosed\n",
     "studies/bad.yaml: not valid YAML at line 2, column 1 (expected ',' or ']', but got "
     "'<stream end>'); a study is a mapping of description, overrides, grid and zip."),
    ("\xe9t\xe9: 1\n", "studies/bad.yaml: not UTF-8 text (byte at offset 0); save it as UTF-8."),
    ("description: ${oc.env:NOPE_HIPSTUDY}\n",
     "studies/bad.yaml description: its interpolation cannot be resolved"),
    ("grid: 5\n", "studies/bad.yaml grid=5: give a mapping key: sweep."),
])
def test_malformed_study_files(tmp_path, content, expected):
    studies = tmp_path / "studies"
    studies.mkdir()
    (studies / "bad.yaml").write_bytes(content.encode("latin-1"))
    done = run_cli(["run", "--study", "bad", f"study.store={tmp_path / 's.zarr'}"], tmp_path,
                   studies)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"hipstudy: error: {expected}"), done.stderr
    assert not (tmp_path / "s.zarr").exists()
