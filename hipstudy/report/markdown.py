"""The Markdown writer: ``report.md`` with the summary and results table, linking the figures."""

from __future__ import annotations

from pathlib import Path

from hipstudy.files import written_whole
from hipstudy.report.compare import matched_count
from hipstudy.report.content import (
    ReportContent,
    display_rows,
    matched_rows,
    model_summary,
    table_note,
)


def _safe(text: str) -> str:
    """Text from a store (descriptions, labels, errors) with HTML escaped: Markdown renders
    raw HTML, so a study description must not carry a <script> into the page."""
    return str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _cell(text: str) -> str:
    return _safe(text).replace("|", "\\|").replace("\n", " ")


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(_cell(h) for h in header) + " |",
             "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return [*lines, ""]


def write_markdown(content: ReportContent, path: Path) -> Path:
    """Write ``report.md`` for ``content`` and return its path."""
    names = ", ".join(s.name for s in content.studies)
    lines = [f"# hipstudy report: {names}", "", "## What was run", "",
             " ".join(model_summary(content)), ""]
    for study in content.studies:
        counts = ", ".join(f"{v} {k}" for k, v in study.counts.items() if k != "total")
        lines += [f"### Study {_safe(study.name)}", "", _safe(study.description), "",
                  f"Store `{study.path}`: {study.counts['total']} grid points ({counts}).", "",
                  "Grid (swept parameters):", ""]
        lines += _table(["axis", "values"], [[a, ", ".join(v)] for a, v in study.grid.items()])
        if study.fixed:
            lines += ["Fixed parameters:", ""]
            lines += _table(["config key", "value"], [[k, v] for k, v in study.fixed.items()])
        if study.provenance:
            lines += ["Provenance:", ""]
            lines += _table(["attribute", "value"], [[k, v] for k, v in study.provenance.items()])
    lines += ["## Results", ""]
    for study in content.studies:
        if len(content.studies) > 1:
            lines += [f"### {study.name}", ""]
        lines += _table(*display_rows(study.table, study.axes))
        if table_note(study.table):
            lines += [table_note(study.table), ""]
    lines += ["## Comparison plots", ""]
    for entry in content.comparisons:
        lines += [f"![{entry.title}]({entry.path})", "", f"*{entry.title}.* {entry.caption}", ""]
    if content.differences:
        lines += ["## Differences", ""]
        for name, sentences in content.differences.items():
            lines += [f"### {name} against {content.studies[0].name}", ""]
            lines += [f"- {_safe(s)}" for s in sentences] + [""]
            matched = content.matched_tables[name]
            lines += [f"{matched_count(len(matched), content.shared_axes)}, side by side:", ""]
            lines += _table(*matched_rows(matched, content.shared_axes,
                                          (content.studies[0].name, name)))
            if note := table_note(matched, matched=True):
                lines += [note, ""]
    lines += ["## Cases", "", content.panel_selection, "", *content.notes, ""]
    for panel in content.panels:
        lines += [f"### {_safe(panel.label)}", "", _safe(panel.summary), ""]
        if panel.figure:
            lines += [f"![{_safe(panel.label)}]({panel.figure})", ""]
        if panel.audio:
            lines += [f"Squeak audio: [{panel.audio}]({panel.audio}) (level: "
                      f"{panel.audio_level_text()})", ""]
        for entry in panel.extra_figures:
            lines += [f"![{_safe(entry.title)}]({entry.path})", "", _safe(entry.caption), ""]
        if panel.note:
            lines += [_safe(panel.note), ""]
    with written_whole(path) as partial:
        partial.write_text("\n".join(lines), encoding="utf-8")
    return path
