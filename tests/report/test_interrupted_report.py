"""An interrupted report never opens as a whole one: its ``index.html`` is written last, and
an older report's entry files are removed before the new figures overwrite theirs; a
finished report removes the older report's files it did not write again."""

from __future__ import annotations

import pytest

from hipstudy.report import build_report
from hipstudy.report.build import ENTRY_FILES, MANIFEST, _manifest


def _interrupt(*args: object, **kwargs: object) -> None:
    """Stands for the report's audio step: Ctrl-C once the figures are written, before the
    report's text."""
    raise KeyboardInterrupt


def test_an_interrupted_report_has_no_index_over_new_figures(grid_store, tmp_path,
                                                             monkeypatch):
    out = tmp_path / "report"
    out.mkdir()
    for name in ENTRY_FILES:  # an older hipstudy report's text in the folder
        (out / name).write_text("<!DOCTYPE html><html><head><title>hipstudy report: old"
                                "</title></head></html>")

    monkeypatch.setattr("hipstudy.report.build._write_audio", _interrupt)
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

    monkeypatch.setattr("hipstudy.report.build._write_audio", _interrupt)
    with pytest.raises(KeyboardInterrupt):
        build_report([grid_store], out)
    assert (out / "index.html").read_text() == "<html><title>my lab page</title></html>"


def test_a_new_report_removes_the_older_reports_files_it_does_not_write(grid_store, tmp_path):
    # Case figures and audio of another --cases selection would otherwise sit beside the
    # new report's as if they belonged to it; the user's own files are not touched.
    out = tmp_path / "report"
    build_report([grid_store], out, cases="cup_radius_mm == 25")
    first = _manifest(out)
    assert first and all((out / name).is_file() for name in first)
    mine = out / "figures" / "my_notes.png"
    mine.write_bytes(b"not hipstudy's")
    build_report([grid_store], out, cases="cup_radius_mm == 16")
    second = _manifest(out)
    gone = first - second
    assert any(name.endswith(".wav") for name in gone)  # the r = 25 mm cases' audio
    assert not any((out / name).exists() for name in gone)
    assert all((out / name).is_file() for name in second)
    assert mine.read_bytes() == b"not hipstudy's"
    # Every file under the folder is the new report's, its manifest or the user's.
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert on_disk == second | {MANIFEST, "figures/my_notes.png"}


def test_the_older_reports_files_are_pruned_after_an_interrupted_report(grid_store, tmp_path,
                                                                        monkeypatch):
    # The interrupted report removed the entry files, index.html included, but not the
    # manifest: the next finished report still knows the older report's files.
    out = tmp_path / "report"
    build_report([grid_store], out, cases="cup_radius_mm == 25")
    first = _manifest(out)
    with monkeypatch.context() as patch:
        patch.setattr("hipstudy.report.build._write_audio", _interrupt)
        with pytest.raises(KeyboardInterrupt):
            build_report([grid_store], out, cases="cup_radius_mm == 16")
    assert not (out / "index.html").exists()
    build_report([grid_store], out, cases="cup_radius_mm == 16")
    gone = first - _manifest(out)
    assert gone and not any((out / name).exists() for name in gone)
