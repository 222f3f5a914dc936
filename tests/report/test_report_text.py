"""Report prose that depends on the studies: what a spatial study's squeak peaks merge,
its rim law, and fixed positions that are fractions of the clearance (found stale or
misleading by a fresh-user audit)."""

from __future__ import annotations

from types import SimpleNamespace

import pandas as pd

from hipstudy.report.content import SPATIAL_MODEL_SUMMARY, squeak_components
from hipstudy.report.data import _fixed


def _content(*spatial: bool) -> SimpleNamespace:
    columns = [["status", "rim_contact_fraction"] if s else ["status"] for s in spatial]
    return SimpleNamespace(studies=[SimpleNamespace(table=pd.DataFrame(columns=c))
                                    for c in columns])


def test_squeak_peaks_name_the_components_the_analysis_merges():
    # hipstudy.analysis.case merges ax, ay (planar) and ax, ay, az (spatial).
    assert squeak_components(_content(False)) == "ẍ and ÿ"
    assert squeak_components(_content(True)) == "ẍ, ÿ and z̈"
    assert squeak_components(_content(False, True)) == (
        "ẍ and ÿ; ẍ, ÿ and z̈ in the spatial studies")


def test_the_spatial_summary_does_not_claim_one_rim_law():
    # The default rim law is elliptic (conf/model/spatial.yaml); the summary said "point".
    text = " ".join(SPATIAL_MODEL_SUMMARY)
    assert "Hertz point contact on the rim" not in text
    assert "implant.rim_contact" in text


def test_relative_initial_positions_say_they_are_fractions_of_the_clearance():
    fixed = _fixed({"initial.relative": True, "initial.x_mm": 0.0, "initial.y_mm": 0.998,
                    "implant.clearance_mm": 0.05}, [])
    assert fixed["initial.y_mm"] == "0.998 (× the clearance: initial.relative)"
    assert fixed["implant.clearance_mm"] == "0.05"
    assert _fixed({"initial.relative": False, "initial.y_mm": 0.049}, [])["initial.y_mm"] == \
        "0.049"


def test_summary_csv_holds_counts_as_integers_and_lists_as_numbers():
    # n_impacts read "1.0" (NaN of a failed case made the column float) and the section
    # points "[5.0098..., 5.0101...]", Python's repr of a list.
    from hipstudy.report.build import csv_table

    table = pd.DataFrame({"status": ["ok", "failed"], "n_impacts": [1.0, float("nan")],
                          "section_x_um": [[5.0098, 5.0101], []]})
    text = csv_table(table).to_csv(index=False)
    assert text == "status,n_impacts,section_x_um\nok,1,5.0098;5.0101\nfailed,,\n"


def _stored(study: dict):
    import xarray as xr

    return xr.Dataset(attrs={"study": study})


DEMO = {"name": "demo", "description": "Cup radius 25/16 mm x dry/low friction.",
        "overrides": ["solver.duration_s=0.2"],
        "grid": {"implant.cup_radius_mm": "25,16", "friction": "dry,low"}}


def test_the_description_says_what_the_command_line_changed():
    # `--study demo implant.cup_radius_mm=20` holds 20 mm only (the command line wins), so
    # the file's "25/16 mm" alone described cases the store does not have. Execution keys
    # (store, cluster) change no result and are not listed.
    from hipstudy.report.content import study_description

    ds = _stored({**DEMO, "command_overrides": ["implant.cup_radius_mm=20", "cluster.n_workers=1",
                                                "study.store=demo_20.zarr"],
                  "fixed_overrides": ["study.name=demo", "solver.duration_s=0.2",
                                      "implant.cup_radius_mm=20", "cluster.n_workers=1",
                                      "study.store=demo_20.zarr"]})
    assert study_description(ds) == ("Cup radius 25/16 mm x dry/low friction. Set outside "
                                     "the study file, and winning over it: "
                                     "implant.cup_radius_mm=20.")


def test_the_description_names_a_duration_from_the_environment():
    # HIPSTUDY_DURATION_S (hipstudy.study.plan.DURATION_ENV) lands among the fixed overrides
    # and shortens every case: the file's "first 0.2 s" would be wrong.
    from hipstudy.report.content import study_description

    ds = _stored({**DEMO, "command_overrides": [],
                  "fixed_overrides": ["study.name=demo", "solver.duration_s=0.2",
                                      "solver.duration_s=0.01"]})
    assert study_description(ds).endswith("winning over it: solver.duration_s=0.01.")
    # ... also over the command line's value of the same key (the later override wins).
    ds = _stored({**DEMO, "command_overrides": ["solver.duration_s=0.05"],
                  "fixed_overrides": ["study.name=demo", "solver.duration_s=0.2",
                                      "solver.duration_s=0.05", "solver.duration_s=0.01"]})
    assert study_description(ds).endswith("winning over it: solver.duration_s=0.01.")


def test_a_study_run_as_its_file_says_keeps_its_description():
    from hipstudy.report.content import study_description

    ds = _stored({**DEMO, "command_overrides": ["study.store=x.zarr", "cluster=local",
                                                "solver.wall_time_limit_s=5"],
                  "fixed_overrides": ["study.name=demo", "solver.duration_s=0.2",
                                      "study.store=x.zarr", "cluster=local"]})
    assert study_description(ds) == DEMO["description"]
