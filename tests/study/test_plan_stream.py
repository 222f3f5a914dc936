"""Issue #15 (last item) / #12 item 10: planning builds each case as a plain dict overlay on
a once-composed base, with the ids, configs, kept rows and errors of composing every case
(the old path), and keeps only ids and rows per case."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from omegaconf import OmegaConf

from hipstudy.config import Composer, build_case, case_id, compose
from hipstudy.errors import ConfigError
from hipstudy.study import plan as plan_module
from hipstudy.study import plan_study
from hipstudy.study import runner as runner_module
from hipstudy.study.cases import CaseBuilder
from hipstudy.study.definition import StudyDefinition
from hipstudy.study.grid import build_grid, split_overrides
from hipstudy.study.store import read_status

EMPTY = StudyDefinition("stream")
CSV = "time [s],f_x [N],f_y [N],omega [rad/s]\n0,0,100,0\n0.5,0,2000,1\n1,0,100,0\n"


def _old_ids(plan) -> list[str]:
    """Ids the old planner gave: every case composed by Hydra and hashed as a config."""
    return [case_id(compose(list(c.overrides))) for c in plan.grid.iter_cases()]


def _check_against_old_path(plan) -> None:
    ids = list(plan.case_ids().reshape(-1))
    assert ids == _old_ids(plan)   # bit-identical, in C order
    for flat in (0, len(plan.cases) - 1):
        case = plan.cases[flat]
        cfg = compose(list(case.grid_case.overrides))
        assert case.config_yaml == OmegaConf.to_yaml(cfg, resolve=True)
        rows = build_case(cfg).recorded_rows
        assert case.time_rows == (rows.start, rows.stop)


def test_planar_ids_equal_the_composed_path_with_zip_csv_gait_and_groups(tmp_path):
    # Groups (friction=dry,low), a zipped position, a CSV gait file (its sha256 is part of
    # the id), a list value and a null.
    gait = tmp_path / "walk.csv"
    gait.write_text(CSV)
    plan = plan_study(EMPTY, [
        "gait=csv", f"gait.path={gait}", "solver.record_cycles=1", "solver.cycles=2",
        "friction=dry,low", "implant.cup_radius_mm=25,20.0",
        "initial.x_mm=0,0.01", "initial.y_mm=0.0499,0.0489",
        "analysis.band_hz=[100,5000],[200,6000]", "implant.head_mass_kg=null,0.2"],
        multirun=True, zips={"position": ["initial.x_mm", "initial.y_mm"]})
    assert plan.grid.shape == (2, 2, 2, 2, 2)
    _check_against_old_path(plan)


@pytest.mark.parametrize("sweep", ["friction.name=a,b", "gait.path={d}/a.csv,{d}/b.csv",
                                   "solver.wall_time_limit_s=10,20"])
def test_values_the_identity_drops_or_rewrites_hash_as_composed(tmp_path, sweep):
    # A name label and a wall-time guard are left out of the id (both values: one id); a
    # swept gait path gets its own file's digest.
    (tmp_path / "a.csv").write_text(CSV)
    (tmp_path / "b.csv").write_text(CSV.replace("2000", "1500"))
    sweep = sweep.format(d=tmp_path)
    fixed, sweeps = split_overrides(["gait=csv", sweep] if "gait" in sweep else [sweep])
    grid = build_grid(fixed, sweeps)
    builder = CaseBuilder(grid)
    for case in grid.iter_cases():
        _, facts = builder.build(case, validated=False)
        assert facts.case_id == case_id(Composer()(case.overrides, validated=False))


def test_spatial_ids_equal_the_composed_path():
    plan = plan_study(EMPTY, ["model=spatial", "friction=dry,low",
                              "implant.inclination_deg=40,50", "gait.microseparation_mm=0,0.5",
                              "implant.rim_contact=elliptic,point"], multirun=True)
    _check_against_old_path(plan)


def test_an_edited_gait_file_is_a_new_case(tmp_path):
    # The file's digest is read at planning; the same path with new contents differs.
    gait = tmp_path / "walk.csv"
    gait.write_text(CSV)
    overrides = ["gait=csv", f"gait.path={gait}", "implant.cup_radius_mm=25,20"]
    before = plan_study(EMPTY, overrides, multirun=True).case_ids()
    gait.write_text(CSV.replace("2000", "1500"))
    after = plan_study(EMPTY, overrides, multirun=True).case_ids()
    assert not set(before.reshape(-1)) & set(after.reshape(-1))


def test_a_swept_interpolation_takes_the_composed_path():
    # ${friction.dynamic} must be resolved per case: the builder composes these cases.
    fixed, sweeps = split_overrides(["friction.static=0.2,${friction.dynamic}",
                                     "friction.dynamic=0.05,0.1"])
    grid = build_grid(fixed, sweeps)
    builder = CaseBuilder(grid)
    for case in grid.iter_cases():
        resolved, facts = builder.build(case)
        cfg = Composer()(case.overrides, validated=False)
        assert resolved == OmegaConf.to_container(cfg, resolve=True)
        assert facts.case_id == case_id(cfg)
    assert builder.composed == 2     # the two ${...} cases; the others are overlays


@pytest.mark.parametrize("overrides", [
    ["implant.clearance_mm=0.05,30"],                              # cross-key: < cup radius
    ["implant.cup_radius_mm=25,0.01"],                             # cross-key, other side
    ["friction=dry,low", "friction.dynamic=0.1,0.12"],             # static >= dynamic
    ["initial.x_mm=0,0.05", "initial.y_mm=0.0499,0.0489"],         # outside the circle
    ["solver.sample_rate_hz=50000,100", "analysis.band_hz=[100,5000]"],   # band vs Nyquist
    ["solver.min_step_s=1e-12,1"],                                  # min <= max step
    ["friction=dry,bogus"],                                         # unknown option
    ["implant.cup_radius_mm=25,abc"],                               # not a number
    ["model=spatial", "implant.rim_radius_mm=1,30"],               # spatial cross-key
    ["model=spatial", "gait=iso14242_1,constant"],                  # spatial gait
    ["gait=csv", "implant.cup_radius_mm=25,20"],                    # gait.path=???
    ["implant.cup_radus_mm=25,20"],                                 # unknown key
])
def test_a_bad_value_gives_the_composed_paths_sentence(overrides):
    # The first bad case in C order, with the message composing it alone gives.
    fixed, sweeps = split_overrides(overrides)
    grid = build_grid(fixed, sweeps)
    expected = None
    for case in grid.iter_cases():
        try:
            compose(list(case.overrides))
        except ConfigError as exc:
            expected = str(exc)
            break
    assert expected is not None
    with pytest.raises(ConfigError) as info:
        plan_study(EMPTY, overrides, multirun=True)
    assert str(info.value) == expected


def test_the_plan_keeps_ids_and_rows_not_configs():
    # 4040 cases: the old planner kept a ~5 kB YAML per case (20 MB) plus a composed config
    # per case; the plan now holds a 16-character id and two ints per case. 8 MB leaves
    # room for the Hydra/OmegaConf composition itself (~1 MB) and the interpreter's noise.
    tracemalloc.start()
    plan = plan_study(EMPTY, ["implant.cup_radius_mm=range(10,30)", "friction=dry,coulomb",
                              "friction.dynamic=range(0.0,0.1,0.001)"], multirun=True)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    n = len(plan.cases)
    assert n == 20 * 2 * 101     # Hydra's float range ends at 0.1 - 1e-17: 101 values
    assert peak < 8 * 2**20, f"planning {n} cases peaked at {peak / 2**20:.1f} MiB"
    assert plan.cases.time_rows.shape == (n, 2) and plan.cases.ids.dtype == object
    # a case's config is rebuilt on demand, equal to composing it
    case = plan.cases[1234]
    assert case.config_yaml == OmegaConf.to_yaml(compose(list(case.grid_case.overrides)),
                                                 resolve=True)
    assert case.case_id == plan.case_ids().reshape(-1)[1234]


def test_streamed_submission_runs_every_case_with_one_batch_in_flight(tmp_path, monkeypatch):
    # One batch of one case in flight at a time: each finished batch submits the next, and
    # a rerun skips them all by id.
    monkeypatch.setattr(runner_module, "MIN_IN_FLIGHT", 1)
    monkeypatch.setattr(runner_module, "IN_FLIGHT_PER_THREAD", 0)
    overrides = ["implant.cup_radius_mm=25,20,16", "solver.duration_s=0.002",
                 "cluster.n_workers=1", "cluster.batch_size=1",
                 f"study.store={tmp_path / 's.zarr'}"]
    plan = plan_study(EMPTY, overrides, multirun=True)
    summary = runner_module.run_study(plan, progress=False, echo=lambda _: None)
    assert (summary.ok, summary.failed, summary.unfinished) == (3, 0, 0)
    again = runner_module.run_study(plan_study(EMPTY, overrides, multirun=True),
                                    progress=False, echo=lambda _: None)
    assert (again.ok, again.skipped) == (0, 3)
    _, stored = read_status(plan.store)
    assert list(np.asarray(stored).reshape(-1)) == list(plan.case_ids().reshape(-1))


def test_a_duplicate_case_is_named_with_its_first_twin():
    # The plan keeps its ids as 16 bytes each and finds duplicates by sorting them: the
    # case named is still the first (C order) whose id an earlier case has, with that
    # earlier case, as when each id was looked up in a dict of those seen.
    grid = build_grid([], [("implant.cup_radius_mm", ["16", "17", "18", "19", "20"])], {})
    ids = np.asarray([b"a" * 16, b"b" * 16, b"c" * 16, b"b" * 16, b"a" * 16], dtype="S16")
    with pytest.raises(ConfigError, match=r"grid points \{'cup_radius_mm': 17.0\} and "
                                          r"\{'cup_radius_mm': 19.0\} are the same case "
                                          r"\(b{16}\)"):
        plan_module._check_unique(grid, ids)
    plan_module._check_unique(grid, np.asarray([b"%016d" % i for i in range(5)]))
    # Through the planner: 20 twice, the second at flat index 2.
    with pytest.raises(ConfigError, match=r"\{'cup_radius_mm': 20.0\} and \{'cup_radius_mm': "
                                          r"20.0\} are the same case \([0-9a-f]{16}\); remove"):
        plan_study(EMPTY, ["implant.cup_radius_mm=20,25,20"], multirun=True)


def test_planned_ids_are_16_bytes_a_case_and_read_as_str():
    plan = plan_study(EMPTY, ["implant.cup_radius_mm=20,25", "friction=dry,coulomb"],
                      multirun=True)
    assert plan.cases._ids.nbytes == 16 * 4
    ids = plan.case_ids()
    assert ids.shape == (2, 2) and ids.dtype == object
    assert all(isinstance(i, str) and len(i) == 16 for i in ids.reshape(-1))
    assert [plan.cases[i].case_id for i in range(4)] == list(ids.reshape(-1)) == _old_ids(plan)


def test_run_results_are_columns_that_read_as_the_dicts_given():
    results = runner_module.CaseResults()
    given = [{"index": (i // 3, i % 3), "case_id": f"{i:016x}",
              "status": "failed" if i == 70 else "ok", "error": "boom" if i == 70 else "",
              "case_time": 0.1 * i, "integration_time": 0.05 * i, "write_time": 1e-3 * i}
             for i in range(100)]  # past the first 64 rows: the columns grow
    given[5] = {"index": (1, 2), "case_id": "0" * 16, "status": "ok", "error": "",
                "case_time": np.nan, "integration_time": np.nan, "write_time": np.nan,
                "reused": True}  # kept_result
    given[9] = {"index": (3, 0), "case_id": "1" * 16, "status": "failed", "error": "lost"}
    for result in given:
        results.append(result)
    assert len(results) == 100

    def known(d: dict) -> dict:
        return {k: v for k, v in d.items() if not (isinstance(v, float) and np.isnan(v))}

    # Each reads back as given, floats bit-equal (float64 kept as float64); timings not
    # given (a lost case) and NaN timings (a reused one) read as NaN.
    for a, b in zip(results, given, strict=True):
        assert known(a) == known(b)
    assert all(np.isnan(results[i][name]) for i in (5, 9) for name in results.TIMES)
    assert results[5]["reused"] is True and "reused" not in results[4]
    assert results[-1] == given[-1] and results[2:4] == given[2:4]
    # Their memory: index, id, flags and timings, not a dict per case (128 rows: grown
    # from 64 by doubling).
    size = sum(a.nbytes for a in (results._index, results._ids, results._status,
                                  results._reused, results._times))
    assert size == 128 * (2 * 8 + 16 + 1 + 1 + 3 * 8)


@pytest.mark.parametrize("n", [0, 1, 5, 3 * 65_536 + 7])
def test_grid_digest_fed_in_blocks_is_that_of_the_whole_text(n, monkeypatch):
    # The digest names ad-hoc stores: it must stay what it was (json.dumps of the whole
    # grid, then SHA-256), for ids given as str or as the plan's 16-byte ASCII ids.
    import hashlib
    import json

    grid = build_grid([], [("implant.cup_radius_mm", ["16", "17.5"])], {})
    ids = [f"{i * 2654435761 % 2**64:016x}" for i in range(n)]
    text = json.dumps({"axes": [[a.name, list(map(str, a.labels))] for a in grid.axes],
                       "cases": ids}, sort_keys=True)
    expected = hashlib.sha256(text.encode()).hexdigest()[:8]
    assert plan_module.grid_digest(grid, ids) == expected
    assert plan_module.grid_digest(grid, np.asarray(ids, dtype="S16")) == expected
    monkeypatch.setattr(plan_module, "DIGEST_BLOCK", 3)  # blocks of 3: joins at the seams
    assert plan_module.grid_digest(grid, ids) == expected
