"""The HTML report as a person sees it: headless Chromium at 1366 px and at 400 px (phone).

Three reports (one case, the demo grid at 50 ms per case, a compare report) are served on
127.0.0.1 and loaded in the system Chromium over the DevTools protocol (see
:mod:`tests.report.browser`). Each page, at each width: no console error or failed load,
every image decoded, every audio player's WAV loaded, the results table starting in the
first screen, nothing wider than the viewport, and a screenshot that is not blank.
Skipped, with the reason, where no Chromium is installed (``apt-get install chromium``).
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.report.browser import Chromium, PageCheck, find_chromium, serve
from tests.report.conftest import run_cli

pytestmark = pytest.mark.browser

WIDTHS = (1366, 400)
HEIGHT = 900
"""Viewport height [CSS px] (a laptop screen; the phone gets the same)."""
MIN_COLOURS = 16
"""A screenshot with fewer distinct colours is taken as blank (text alone gives dozens)."""
SHORT = ["solver.duration_s=0.05", "cluster.n_workers=2", "--no-progress"]


@pytest.fixture(scope="module")
def chromium() -> Iterator[Chromium]:
    binary = find_chromium()
    if binary is None:
        pytest.skip("no chromium on PATH (apt-get install chromium)")
    browser = Chromium(binary)
    try:
        yield browser
    finally:
        browser.close()


@pytest.fixture(scope="module")
def reports(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Report folders by name: ``single`` (1 case), ``grid`` (demo, 4), ``compare``."""
    if find_chromium() is None:
        pytest.skip("no chromium on PATH (apt-get install chromium)")
    work = tmp_path_factory.mktemp("browser")
    runs = {"single": ["run", *SHORT],
            "grid": ["run", "--study", "demo", *SHORT],
            "low": ["run", "-m", "implant.cup_radius_mm=25,16", "friction=low", *SHORT]}
    for name, args in runs.items():
        done = run_cli([*args, f"study.store={work / name}.zarr"], work)
        assert done.returncode == 0, done.stderr
    out = {}
    for name, args in {"single": ["single.zarr"], "grid": ["grid.zarr"],
                       "compare": ["grid.zarr", "--compare", "low.zarr"]}.items():
        done = run_cli(["report", *args, "--out", str(work / f"report-{name}")], work)
        assert done.returncode == 0, done.stderr
        out[name] = work / f"report-{name}"
    return out


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("name", ["single", "grid", "compare"])
def test_report_in_headless_chromium(chromium, reports, name, width, tmp_path):
    folder = reports[name]
    with serve(folder) as url:
        seen: PageCheck = chromium.check(url + "index.html", width,
                                         folder / "screenshots" / f"{width}.png", HEIGHT)
    facts = seen.facts
    assert seen.errors == [], seen.errors
    assert facts["innerWidth"] == width
    # Results first: the table starts on the first screen; provenance comes last.
    assert facts["resultsTop"] is not None and facts["resultsTop"] < HEIGHT, facts
    assert facts["order"][0] == "results" and facts["order"][-1] == "run", facts["order"]
    # No horizontal scrolling of the page (wide tables scroll inside their box).
    assert facts["scrollWidth"] <= facts["innerWidth"], facts
    assert facts["images"], "the report shows figures"
    for image in facts["images"]:
        assert image["complete"] and image["naturalWidth"] > 0, image
        assert image["right"] <= width + 0.5, image
    assert facts["audio"], "the report has squeak players"
    for audio in facts["audio"]:
        assert audio["error"] is None and audio["duration"] > 0, audio
    assert seen.colours > MIN_COLOURS, f"{seen.screenshot}: {seen.colours} colours"
    shutil.copy(seen.screenshot, tmp_path / seen.screenshot.name)
