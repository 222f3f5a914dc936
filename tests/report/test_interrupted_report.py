"""An interrupted report never opens as a whole one: its ``index.html`` is written last, and
an older report's entry files are removed before the new figures overwrite theirs."""

from __future__ import annotations

import pytest

from hipstudy.report import build_report
from hipstudy.report.build import ENTRY_FILES


def test_an_interrupted_report_has_no_index_over_new_figures(grid_store, tmp_path,
                                                             monkeypatch):
    out = tmp_path / "report"
    out.mkdir()
    for name in ENTRY_FILES:  # an older hipstudy report's text in the folder
        (out / name).write_text("<!DOCTYPE html><html><head><title>hipstudy report: old"
                                "</title></head></html>")

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt  # Ctrl-C once the figures are written, before the text

    monkeypatch.setattr("hipstudy.report.build._write_audio", interrupted)
    with pytest.raises(KeyboardInterrupt):
        build_report([grid_store], out)
    # The new figures are there; the old index.html, report.md and summary.csv, which
    # would present another report's text over them, are gone.
    assert any((out / "figures").glob("*.png"))
    assert not any((out / name).exists() for name in ENTRY_FILES)


def test_files_hipstudy_did_not_write_are_kept_by_a_failed_report(grid_store, tmp_path,
                                                                  monkeypatch):
    # --out . in a folder with the user's own index.html: replaced only by a finished
    # report, never removed by one that fails.
    out = tmp_path / "site"
    out.mkdir()
    (out / "index.html").write_text("<html><title>my lab page</title></html>")

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("hipstudy.report.build._write_audio", interrupted)
    with pytest.raises(KeyboardInterrupt):
        build_report([grid_store], out)
    assert (out / "index.html").read_text() == "<html><title>my lab page</title></html>"
