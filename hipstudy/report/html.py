"""The HTML writer: one self-contained ``index.html`` (inline CSS, relative links, no network)."""

from __future__ import annotations

from html import escape
from pathlib import Path

import pandas as pd

from hipstudy.files import written_whole
from hipstudy.report.compare import matched_count, matched_on
from hipstudy.report.content import (
    ReportContent,
    StudySection,
    display_rows,
    matched_rows,
    model_summary,
    squeak_components,
    table_note,
)

CSS = """
* { box-sizing: border-box; }
body { font-family: -apple-system, "Segoe UI", Roboto, Helvetica, Arial, sans-serif;
       max-width: 1250px; margin: 1.5em auto; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; overflow-wrap: anywhere; }
h2 { border-bottom: 2px solid #0072B2; padding-bottom: 0.15em; margin-top: 2em; }
h3 { margin-top: 1.6em; }
code { overflow-wrap: anywhere; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.6em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #eef3f8; position: sticky; top: 0; }
tr:nth-child(even) td { background: #fafafa; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.evidence { max-width: 28em; min-width: 14em; font-size: 0.9em; color: #444; }
.scroll { max-height: 40em; max-width: 100%; overflow: auto; border: 1px solid #ddd; }
.scroll table { margin: 0; }
.wide { max-width: 100%; overflow-x: auto; }
.keyvals td { overflow-wrap: anywhere; }
figure { margin: 1em 0; max-width: 100%; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #444; }
.cls { padding: 0 0.35em; border-radius: 3px; white-space: nowrap; }
.cls-periodic { background: #0072B2; color: white; }
.cls-quasi-periodic { background: #009E73; color: white; }
.cls-chaotic { background: #D55E00; color: white; }
.cls-unresolved { background: #F0E442; }
.cls-failed { background: #000; color: white; }
.cls-missing { background: #fff; border: 1px solid #999; }
.note { font-size: 0.9em; color: #555; }
.summary { font-size: 1.05em; }
.diff li { margin: 0.15em 0; }
nav a { margin-right: 1em; display: inline-block; }
audio { width: 100%; max-width: 480px; }
.keyvals td:first-child, .fixed td:nth-child(odd) { font-family: monospace; }
details { margin: 0.8em 0; }
summary { cursor: pointer; }
@media (max-width: 600px) {
  body { margin: 0.8em auto; padding: 0 0.6em; }
  h1 { font-size: 1.3em; }
  h2 { margin-top: 1.4em; }
}
"""

NUMERIC_HEADERS = ("[Hz]", "[µm]", "[N]", "[-]", "[1/s]")


def _table(header: list[str], rows: list[list[str]], numeric: set[int] | None = None,
           css_class: str = "") -> str:
    numeric = numeric or set()
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = []
    for cells in rows:
        tds = []
        for k, cell in enumerate(cells):
            text = escape(cell)
            if header[k] == "response class":
                text = f'<span class="cls cls-{escape(cell)}">{text}</span>'
            kind = "num" if k in numeric else ("evidence" if header[k].startswith("evidence")
                                               else "")
            tds.append(f'<td class="{kind}">{text}</td>' if kind else f"<td>{text}</td>")
        body.append("<tr>" + "".join(tds) + "</tr>")
    cls = f' class="{css_class}"' if css_class else ""
    return f"<table{cls}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _wide(table: str) -> str:
    """A table that scrolls sideways inside its box instead of widening the page."""
    return f'<div class="wide">{table}</div>'



def _keyvals(mapping: dict[str, str], key: str = "key", value: str = "value") -> str:
    if not mapping:
        return '<p class="note">None stored.</p>'
    return _wide(_table([key, value], [[k, v] for k, v in mapping.items()],
                        css_class="keyvals"))


def results_table_html(table: pd.DataFrame, axes: list[str]) -> str:
    """The results table (one row per case) as an HTML ``<table>``."""
    header, rows = display_rows(table, axes)
    numeric = {k for k, h in enumerate(header) if h.endswith(NUMERIC_HEADERS)}
    note = table_note(table)
    return (f'<div class="scroll">{_table(header, rows, numeric, "results")}</div>'
            + (f'<p class="note">{escape(note)}</p>' if note else ""))


FIXED_COLUMNS = 3
"""Key/value column pairs of the fixed-parameter table (keeps a long config short)."""


def _fixed_html(fixed: dict[str, str]) -> str:
    """Fixed parameters, folded by default, in :data:`FIXED_COLUMNS` key/value pairs."""
    if not fixed:
        return '<h4>Fixed parameters</h4><p class="note">No resolved config stored.</p>'
    items = list(fixed.items())
    per_column = -(-len(items) // FIXED_COLUMNS)
    columns = [items[k * per_column:(k + 1) * per_column] for k in range(FIXED_COLUMNS)]
    rows = []
    for i in range(per_column):
        cells = []
        for column in columns:
            key, value = column[i] if i < len(column) else ("", "")
            cells += [key, value]
        rows.append(cells)
    table = _table(["config key", "value"] * FIXED_COLUMNS, rows, css_class="keyvals fixed")
    return (f"<details><summary><b>Fixed parameters</b>: {len(items)} config keys, the same "
            f"in every case (click to show)</summary>{_wide(table)}</details>")


def _study_summary(study: StudySection, several: bool) -> str:
    """What the study is and how its cases came out: the paragraph above the results."""
    counts = ", ".join(f"{v} {k}" for k, v in study.counts.items() if k != "total")
    name = f"<b>{escape(study.name)}</b>: " if several else ""
    description = f"{escape(study.description)} " if study.description else ""
    classes = study.table["response_class"].value_counts() if len(study.table) else {}
    shown = ", ".join(f"{n} {escape(str(c))}" for c, n in classes.items()
                      if c not in ("failed", "missing"))
    total = study.counts["total"]
    points = f"{total} grid point" + ("" if total == 1 else "s")
    classes_text = f"; response classes: {shown}" if shown else ""
    return (f'<p class="summary">{name}{description}{points} ({escape(counts)}){classes_text}. '
            f"Store <code>{escape(study.path)}</code>.</p>")


def _study_details(study: StudySection, several: bool) -> str:
    """Grid, fixed parameters and provenance of a study (the end of the report)."""
    parts = [f"<h3>Study {escape(study.name)}</h3>" if several else ""]
    if study.description:
        parts.append(f"<p><b>Study:</b> {escape(study.description)}</p>")
    parts.append("<h4>Grid (swept parameters)</h4>")
    parts.append(_wide(_table(["axis", "values"],
                              [[a, ", ".join(v)] for a, v in study.grid.items()],
                              css_class="keyvals")))
    parts.append(_fixed_html(study.fixed))
    parts.append("<h4>Provenance</h4>")
    parts.append(_keyvals(study.provenance, "attribute", "value"))
    return "\n".join(parts)


def write_html(content: ReportContent, path: Path) -> Path:
    """Write ``index.html`` for ``content`` and return its path.

    Figures and audio are linked by the relative paths stored in ``content``.
    """
    several = len(content.studies) > 1
    names = ", ".join(s.name for s in content.studies)
    title = f"hipstudy report: {names}"
    # Results first (summary, table, class maps and key figures, cases); what was run,
    # the grid, fixed parameters and provenance at the end.
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           '<meta name="viewport" content="width=device-width, initial-scale=1">',
           '<link rel="icon" href="data:,">',
           f"<title>{escape(title)}</title>", f"<style>{CSS}</style></head><body>",
           f"<h1>{escape(title)}</h1>",
           '<nav><a href="#results">Results</a>'
           + ('<a href="#comparisons">Comparison plots</a>' if content.comparisons else "")
           + ('<a href="#differences">Differences</a>' if several else "")
           + '<a href="#cases">Cases</a><a href="#run">What was run</a>'
           '<a href="report.md">report.md</a><a href="summary.csv">summary.csv</a></nav>']
    if several:
        baseline = escape(content.studies[0].name)
        out.append(f"<p>Compared studies: {escape(names)} (baseline {baseline}), "
                   f"{escape(matched_on(content.shared_axes))}.</p>")
    out += [_study_summary(s, several) for s in content.studies]

    out.append('<h2 id="results">Results</h2>')
    out.append('<p class="note">One row per case. Squeak peaks are those of the head '
               f"acceleration ({squeak_components(content)} merged); the class evidence is "
               "the classifier's reason, "
               "λ₁ the tangent-linear Lyapunov exponent and K the 0-1 test statistic (– where the "
               "rule that decided does not read it: a repeating or converging section, or "
               "the first gait cycle).</p>")
    for study in content.studies:
        if several:
            out.append(f"<h3>{escape(study.name)}</h3>")
        out.append(results_table_html(study.table, study.axes))

    if content.comparisons:
        out.append('<h2 id="comparisons">Comparison plots</h2>')
    for entry in content.comparisons:
        out.append(f'<figure><img src="{escape(entry.path)}" alt="{escape(entry.title)}" '
                   f'style="width: {entry.width_px}px">'
                   f"<figcaption><b>{escape(entry.title)}.</b> {escape(entry.caption)}"
                   "</figcaption></figure>")

    if several:
        out.append('<h2 id="differences">Differences</h2>')
        base = content.studies[0].name
        for name, sentences in content.differences.items():
            out.append(f"<h3>{escape(name)} against {escape(base)}</h3><ul class=\"diff\">"
                       + "".join(f"<li>{escape(s)}</li>" for s in sentences) + "</ul>")
            matched = content.matched_tables[name]
            out.append(f"<p>{escape(matched_count(len(matched), content.shared_axes))}, "
                       "side by side:</p>")
            header, rows = matched_rows(matched, content.shared_axes, (base, name))
            numeric = {k for k, h in enumerate(header) if h.endswith(NUMERIC_HEADERS)}
            out.append(f'<div class="scroll">{_table(header, rows, numeric, "matched")}</div>')
            if note := table_note(matched, matched=True):
                out.append(f'<p class="note">{escape(note)}</p>')

    out.append('<h2 id="cases">Cases</h2>')
    out.append(f'<p class="note">{escape(content.panel_selection)} '
               + " ".join(escape(n) for n in content.notes) + "</p>")
    for panel in content.panels:
        out.append(f"<h3>{escape(panel.label)}</h3><p>{escape(panel.summary)}</p>")
        if panel.audio:
            out.append(f'<p>Squeak (band-passed ÿ, looped): <audio controls preload="none" '
                       f'src="{escape(panel.audio)}"></audio> '
                       f'<span class="note">level: {escape(panel.audio_level_text())}</span></p>')
        if panel.figure:
            out.append(f'<figure><img src="{escape(panel.figure)}" alt="{escape(panel.label)}" '
                       f'style="width: {panel.width_px}px">'
                       "<figcaption>Trajectory inside the clearance circle (zoom inset), squeak "
                       "spectrum with the stored peaks, spectrogram over the gait phase, "
                       "contact and stick intervals above the axial load, phase portraits."
                       "</figcaption></figure>")
        for entry in panel.extra_figures:
            out.append(f'<figure><img src="{escape(entry.path)}" alt="{escape(entry.title)}" '
                       f'style="width: {entry.width_px}px"><figcaption>{escape(entry.caption)}'
                       "</figcaption></figure>")
        if panel.note:
            out.append(f'<p class="note">{escape(panel.note)}</p>')
    out.append('<h2 id="run">What was run</h2>')
    out.append("<p>" + escape(" ".join(model_summary(content))) + "</p>")
    out += [_study_details(s, several) for s in content.studies]
    out.append("</body></html>")
    with written_whole(path) as partial:
        partial.write_text("\n".join(out), encoding="utf-8")
    return path
