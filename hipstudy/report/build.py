"""``build_report``: study stores → figures, audio, ``index.html``, ``report.md``, ``summary.csv``.

Tables and comparison plots cover every case; per-case panels (one figure and one squeak
WAV each) are drawn only for the cases chosen by ``cases`` or, by default, for up to
:data:`DEFAULT_PANEL_LIMIT` cases spread over the grid, so large grids stay readable and
fast.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from hipstudy.analysis.sound import relative_level_db, squeak_audio, write_audio
from hipstudy.errors import StoreError
from hipstudy.files import written_whole
from hipstudy.report import compare
from hipstudy.report.case_figures import (
    PENETRATION_ACCELERATION_NOTE,
    case_figure,
    sample_rate_hz,
)
from hipstudy.report.comparison_figures import (
    SECTION_COLUMN,
    StudyTable,
    choose_comparisons,
    comparison_caption,
    comparison_figure,
)
from hipstudy.report.content import (
    CasePanel,
    FigureEntry,
    ReportContent,
    StudySection,
    provenance,
    study_description,
)
from hipstudy.report.data import (
    MISSING,
    case_dataset,
    case_geometry,
    case_label,
    case_table,
    check_study,
    fixed_parameters,
    format_value,
    grid_axes,
    is_numeric_axis,
    open_store,
    panel_cases,
)
from hipstudy.report.html import write_html
from hipstudy.report.markdown import write_markdown
from hipstudy.report.spatial_figures import (
    contact_map_figure,
    has_rim_map,
    is_spatial,
    rim_map_figure,
)
from hipstudy.report.style import save_figure
from hipstudy.study.objectstore import location
from hipstudy.study.query import cases_frame

DEFAULT_PANEL_LIMIT = 8
"""Cases with per-case panels when no ``cases`` selection is given."""

SPATIAL_PANEL_NOTE = (
    "Spatial case: the trajectory and portraits show the in-plane (x anterior, y superior) "
    "components; on the rim fillet the head centre may leave the clearance circle (rim "
    "penetration reaches tens of µm).")
"""Note of a spatial case's panel."""
FIGURES_DIR = "figures"
AUDIO_DIR = "audio"
ENTRY_FILES = ("summary.csv", "report.md", "index.html")
"""The report's own files, written last, each whole (:func:`hipstudy.files.written_whole`),
``index.html`` last of all. Removed before a report is built into a folder that holds an
older hipstudy report (:func:`is_report_folder`), so that a report left half-written
(interrupted, or failed) has no ``index.html`` showing the older text over new figures;
files of the same names that hipstudy did not write are only replaced at the end."""
REPORT_TITLE = "<title>hipstudy report:"
"""How an ``index.html`` written by hipstudy begins its title (:func:`is_report_folder`)."""
MANIFEST = ".hipstudy-report.json"
"""The files a report wrote, relative to its folder: the next report into the folder
removes those it does not write again (an older report's case figures and audio), also
after a report that was interrupted (its entry files gone, its manifest still there)."""


def report_files(content: ReportContent) -> set[str]:
    """Every file of the report ``content`` describes, relative to its folder."""
    files = set(ENTRY_FILES) | {entry.path for entry in content.comparisons}
    for panel in content.panels:
        files |= {p for p in (panel.figure, panel.audio) if p}
        files |= {entry.path for entry in panel.extra_figures}
    return files


def _manifest(out_dir: Path) -> set[str]:
    """The files the report in ``out_dir`` listed as its own (none if it has no list)."""
    try:
        listed = json.loads((out_dir / MANIFEST).read_text(encoding="utf-8"))["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return set()
    return {name for name in listed if isinstance(name, str)}


def _replace_manifest(out_dir: Path, files: set[str], earlier: set[str]) -> None:
    """List ``files`` as the report's own, then remove the ``earlier`` report's files this
    one did not write: only plain files inside ``out_dir`` that a hipstudy report listed,
    so nothing else in the folder is touched."""
    with written_whole(out_dir / MANIFEST) as partial:
        partial.write_text(json.dumps({"files": sorted(files)}, indent=1), encoding="utf-8")
    root = out_dir.resolve()
    for name in sorted(earlier - files - {MANIFEST}):
        path = out_dir / name
        if not path.is_symlink() and path.is_file() and path.resolve().is_relative_to(root):
            path.unlink()


def is_report_folder(out_dir: Path) -> bool:
    """True if ``out_dir`` holds an ``index.html`` that hipstudy wrote (by its title)."""
    try:
        with open(out_dir / "index.html", encoding="utf-8", errors="replace") as index:
            return REPORT_TITLE in index.read(4096)
    except OSError:
        return False


REPORT_AUDIO_RATE_HZ = 22050
"""Audio rate of a report's squeak WAVs [Hz]: its Nyquist frequency (11 kHz) is above the
10 kHz top of the default squeak band, at half the size of CD-rate files (doubled for a
band reaching above 11 kHz)."""


def _slug(text: str) -> str:
    """A file-name-safe version of a label."""
    return re.sub(r"[^A-Za-z0-9.]+", "_", text).strip("_") or "case"


def _study_names(paths: Sequence[Path | str]) -> list[str]:
    """Short unique study names from the store paths (``results/demo.zarr`` → ``demo``,
    ``s3://bucket/demo.zarr`` → ``demo``)."""
    names = []
    for path in paths:
        base = str(path).rstrip("/").rsplit("/", 1)[-1]
        stem = base.removesuffix(".zarr") or base
        name, k = stem, 2
        while name in names:
            name, k = f"{stem}_{k}", k + 1
        names.append(name)
    return names


def _section(name: str, path: str, ds: xr.Dataset) -> StudySection:
    axes = grid_axes(ds)
    table = case_table(ds)
    counts = {s: int((table["status"] == s).sum()) for s in ("ok", "failed", MISSING)}
    counts["total"] = len(table)
    return StudySection(
        name=name, path=path, axes=axes,
        grid={a: [format_value(v) for v in ds[a].values] for a in axes},
        fixed=fixed_parameters(ds, table, axes), provenance=provenance(ds),
        description=study_description(ds),
        counts=counts, table=table,
    )


MIN_PANEL_SAMPLES = 64
"""Fewest stored samples a case needs for its figure (spectrogram, phase portraits) and
audio; a shorter series (a short case kept at a decimated ``study.time_series`` rate)
gets a note instead."""


def _case_panel(ds: xr.Dataset, section: StudySection, row: pd.Series, prefix: str,
                out_dir: Path) -> tuple[CasePanel, tuple[np.ndarray, int] | None]:
    """Draw one case's figure; return its panel and its squeak audio and audio rate [Hz]
    (written later, on the report's shared scale)."""
    label = case_label(row, section.axes)
    slug = _slug(f"{prefix}{label}")
    case = case_dataset(ds, row, section.axes)
    if row["status"] != "ok":
        summary = f"status {row['status']}: {row['error'] or 'no error recorded'}"
    else:
        squeak = row["dominant_frequency_hz"]
        floor = case_geometry(case).squeak_floor_m_s2
        squeak_text = (f"{squeak:.0f} Hz" if np.isfinite(squeak) else
                       f"none in the band above {floor:g} m/s² RMS" if floor else
                       "none in the band")
        summary = (f"status ok, response class {row['response_class']}, dominant squeak "
                   f"{squeak_text}, max penetration {row['max_penetration_um']:.3g} µm")
    if "ay" not in case:
        return CasePanel(label=prefix + label, summary=summary, figure=None, audio=None,
                         note="No time series in this store (study.time_series=none): its "
                              "figure and audio need them; the results table has the "
                              "case's values."), None
    rows = np.flatnonzero(np.isfinite(np.asarray(case["ay"].values, dtype=float)))
    if rows.size < MIN_PANEL_SAMPLES:
        note = ("No figure or audio: a failed case's results are not results, so the store "
                "reads its time series as NaN (hipstudy.open_study(STORE, mask=False) reads "
                "them up to the failure)." if rows.size == 0 and row["status"] == "failed"
                else "No time series stored for this case." if rows.size == 0 else
                f"Only {rows.size} samples stored for this case (at "
                f"{ds.attrs['layout']['sample_rate_hz']:g} Hz): too few for its figure "
                f"and audio (at least {MIN_PANEL_SAMPLES}).")
        return CasePanel(label=prefix + label, summary=summary, figure=None, audio=None,
                         note=note), None
    # A case's samples sit at their own times on the study's time axis (NaN elsewhere).
    case = case.isel(time=slice(int(rows[0]), int(rows[-1]) + 1))
    geometry = case_geometry(case)
    fig = case_figure(case, geometry, f"{prefix}{label}")
    figure, width_px = save_figure(fig, out_dir / FIGURES_DIR / f"case_{slug}.png")
    extra = []
    if is_spatial(case):
        cup, cup_px = save_figure(contact_map_figure(case, f"{prefix}{label}"),
                                  out_dir / FIGURES_DIR / f"cup_{slug}.png")
        extra.append(FigureEntry(
            "Contact point on the cup", "Where the head touches the cup over the recorded "
            "gait cycle (polar angle from the cup pole, azimuth from the superior meridian), "
            "and the polar angle and normal force over the gait phase.",
            cup.relative_to(out_dir).as_posix(), cup_px))
    rate = _audio_rate(geometry.band_hz)
    audio = squeak_audio(np.asarray(case["ay"].values, dtype=float), sample_rate_hz(case),
                         band_hz=geometry.band_hz, audio_rate_hz=rate)
    note = "" if row["status"] == "ok" else (
        f"Drawn up to the failure at t = {float(case['time'].values[-1]):.4g} s.")
    if extra:
        note = " ".join(filter(None, [note, SPATIAL_PANEL_NOTE]))
    return CasePanel(label=prefix + label, summary=summary,
                     figure=figure.relative_to(out_dir).as_posix(),
                     audio=f"{AUDIO_DIR}/{slug}.wav", note=note, width_px=width_px,
                     extra_figures=extra), (audio, rate)


COUNT_COLUMNS = ("n_impacts",)
"""Integer results: whole numbers in ``summary.csv`` (a non-ok case's is empty, not NaN
forcing ``1.0`` on every other)."""
LIST_SEPARATOR = ";"
"""Between the numbers of a list cell of ``summary.csv`` (the section points)."""


def csv_table(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` as ``summary.csv`` holds it: counts as integers, lists as numbers joined by
    :data:`LIST_SEPARATOR` (``[5.01, 5.02]`` was Python's repr of a list), 17 significant
    digits kept."""
    out = table.copy()
    for column in COUNT_COLUMNS:
        if column in out:
            out[column] = out[column].round().astype("Int64")
    for column in out.columns:
        if out[column].dtype == object and any(isinstance(v, list) for v in out[column]):
            out[column] = [LIST_SEPARATOR.join(repr(float(x)) for x in v)
                           if isinstance(v, list) else v for v in out[column]]
    return out


def _audio_rate(band_hz: tuple[float, float]) -> int:
    return (REPORT_AUDIO_RATE_HZ if band_hz[1] < REPORT_AUDIO_RATE_HZ / 2
            else 2 * REPORT_AUDIO_RATE_HZ)


def _write_audio(panels: list[CasePanel], audios: list[tuple[np.ndarray, int] | None],
                 out_dir: Path) -> None:
    """Write every panel's WAV on one shared scale, so loudness compares by ear.

    The loudest case plays at 0.9 of full scale; each panel states its RMS and peak levels
    against the report's largest [dB] (16-bit audio spans about 96 dB, so a case 90 dB
    quieter is all but silent; one impact's click can set a peak, the RMS is closer to the
    loudness heard).
    """
    peaks = [float(np.max(np.abs(a[0]))) if a is not None else 0.0 for a in audios]
    rms = [float(np.sqrt(np.mean(np.square(a[0])))) if a is not None else 0.0 for a in audios]
    loudest, largest_rms = max(peaks, default=0.0), max(rms, default=0.0)
    for panel, audio, peak, level in zip(panels, audios, peaks, rms, strict=True):
        if audio is None:
            continue
        write_audio(audio[0], audio[1], out_dir / panel.audio,
                    full_scale=loudest if loudest > 0.0 else None)
        panel.audio_level_db = relative_level_db(peak, loudest)
        panel.audio_rms_db = relative_level_db(level, largest_rms)


def build_from_datasets(datasets: Sequence[xr.Dataset], names: Sequence[str],
                        paths: Sequence[str], out_dir: str | Path, cases: str | None = None,
                        panel_limit: int = DEFAULT_PANEL_LIMIT) -> Path:
    """Build the report from study Datasets already open (see :func:`build_report`).

    Parameters
    ----------
    datasets : sequence of xarray.Dataset
        Study Datasets; the first is the baseline of a comparison.
    names, paths : sequence of str
        Short name and source path of each study.
    out_dir : str or pathlib.Path
        Output folder (created).
    cases : str, optional
        Selection of the cases that get per-case panels (a pandas query over the
        results-table columns, e.g. ``"friction == 'dry'"``).
    panel_limit : int
        Size of the default selection.

    Returns
    -------
    pathlib.Path
        ``out_dir / "index.html"``.
    """
    out_dir = Path(out_dir)
    for ds, name in zip(datasets, names, strict=True):
        check_study(ds, name)
    sections = [_section(n, p, ds) for n, p, ds in zip(names, paths, datasets, strict=True)]
    shared = compare.shared_axes(names, [s.axes for s in sections])
    limit = max(1, panel_limit // len(sections))
    selections = [panel_cases(s.table, cases, limit,
                              cases_frame(ds) if cases is not None else None)
                  for s, ds in zip(sections, datasets, strict=True)]
    out_dir.mkdir(parents=True, exist_ok=True)
    earlier = _manifest(out_dir)
    if is_report_folder(out_dir):  # a report left half-written must not open as a whole one
        for entry in ENTRY_FILES:
            (out_dir / entry).unlink(missing_ok=True)
    (out_dir / FIGURES_DIR).mkdir(exist_ok=True)

    tables = [StudyTable(s.name, s.table, tuple(s.axes),
                         tuple(a for a in s.axes if is_numeric_axis(ds, a)))
              for s, ds in zip(sections, datasets, strict=True)]
    numeric = [a for a in shared if all(a in t.numeric_axes for t in tables)]
    comparisons = []
    with_sections = all(SECTION_COLUMN in t.table and t.table[SECTION_COLUMN].map(len).any()
                        for t in tables)
    for chosen in choose_comparisons(shared, numeric, with_sections):
        fig = comparison_figure(tables, chosen)
        path, width_px = save_figure(fig, out_dir / FIGURES_DIR / f"{chosen.slug}.png")
        title = {"lines": "Squeak frequency and penetration vs {}",
                 "strips": "Squeak frequency and penetration per {}",
                 "classes": "Response classes over {}",
                 "bifurcation": "Bifurcation diagram over {}"}[chosen.kind].format(
                     " × ".join(chosen.axes))
        comparisons.append(FigureEntry(title, comparison_caption(chosen, len(tables)),
                                       path.relative_to(out_dir).as_posix(), width_px))

    for section in sections:
        if has_rim_map(section.table, section.axes):
            prefix = f"{_slug(section.name)}_" if len(sections) > 1 else ""
            path, width_px = save_figure(rim_map_figure(section.table, section.axes),
                                         out_dir / FIGURES_DIR / f"{prefix}rim_map.png")
            comparisons.append(FigureEntry(
                "Rim contact over inclination × anteversion",
                "Spatial model, over the whole simulated run (start-up cycle included, "
                "as the analysis sees it): fraction of the time the head rides on the rim "
                "fillet, its peak rim force and the dominant squeak frequency per cup "
                "orientation, one column per value of the remaining axis.",
                path.relative_to(out_dir).as_posix(), width_px))

    panels, audios = [], []
    selected_total = 0
    for section, ds, chosen_rows in zip(sections, datasets, selections, strict=True):
        selected_total += len(chosen_rows)
        prefix = f"{section.name}: " if len(sections) > 1 else ""
        for _, row in chosen_rows.iterrows():
            panel, audio = _case_panel(ds, section, row, prefix, out_dir)
            panels.append(panel)
            audios.append(audio)
    _write_audio(panels, audios, out_dir)
    total = sum(s.counts["total"] for s in sections)
    if cases is not None:
        # As one line: a selector continued over lines (a Makefile's backslashes) keeps
        # their indentation, which pandas ignores and the sentence need not show.
        shown = " ".join(cases.split())
        selection = f"Cases selected by --cases {shown!r}: {selected_total} of {total}."
    else:
        selection = (f"{selected_total} of {total} cases, spread evenly over the grid "
                     f"(choose others with --cases).")

    content = ReportContent(studies=sections, shared_axes=shared, comparisons=comparisons,
                            panels=panels, panel_selection=selection,
                            notes=[f"Penetration portrait: {PENETRATION_ACCELERATION_NOTE}."])
    base = sections[0]
    for other in sections[1:]:
        pair = (base.name, other.name)
        own = sorted((set(base.axes) | set(other.axes)) - set(shared))
        content.differences[other.name] = compare.differences(
            base.table, other.table, shared, pair, (base.fixed, other.fixed), own)
        content.matched_tables[other.name] = compare.matched_cases(
            base.table, other.table, shared, pair)

    summary = pd.concat([s.table.assign(study=s.name) for s in sections], ignore_index=True)
    if len(sections) == 1:
        summary = summary.drop(columns="study")
    else:
        summary = summary[["study", *[c for c in summary.columns if c != "study"]]]
    summary_csv, markdown, index = (out_dir / entry for entry in ENTRY_FILES)
    with written_whole(summary_csv) as partial:
        csv_table(summary).to_csv(partial, index=False)
    write_markdown(content, markdown)
    write_html(content, index)
    _replace_manifest(out_dir, report_files(content), earlier)
    return index


def build_report(stores: list[str | Path], out_dir: str | Path,
                 cases: str | None = None) -> Path:
    """Write the comparison report of one or more study stores.

    Parameters
    ----------
    stores : list of str or pathlib.Path
        Study stores (``hipstudy run`` output); with more than one, the first is the
        baseline and the others are compared with it on their shared grid axes.
    out_dir : str or pathlib.Path
        Output folder: ``index.html``, ``report.md``, ``summary.csv``, ``figures/*.png``,
        ``audio/*.wav``.
    cases : str, optional
        Which cases get per-case panels and audio: a pandas query over the results-table
        columns (``"friction == 'dry' and cup_radius_mm >= 16"``). Default: up to
        :data:`DEFAULT_PANEL_LIMIT` cases spread over the grid.

    Returns
    -------
    pathlib.Path
        The written ``index.html``.

    Raises
    ------
    StoreError
        A store is not a hipstudy store or is empty, the compared stores share no swept
        parameter, or ``cases`` is not a valid selection.

    Examples
    --------
    >>> build_report(["results/demo.zarr"], "reports/demo")  # doctest: +SKIP
    PosixPath('reports/demo/index.html')
    """
    if not stores:
        raise StoreError("No store given; name at least one study store to report on.")
    paths = [location(s) for s in stores]
    datasets = [open_store(p) for p in paths]
    return build_from_datasets(datasets, _study_names(paths), [str(p) for p in paths],
                               out_dir, cases)
