"""No command answers for another config (issue #10): stores, identity, kept cycles."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import hipstudy
from hipstudy.config import case_id, compose
from hipstudy.study.plan import ad_hoc_name, physics_overrides
from tests.study.conftest import run_cli

TINY = ["solver.duration_s=0.005", "cluster.n_workers=1", "--no-progress"]


def _store_of(stdout: str) -> str:
    return next(line for line in stdout.splitlines() if ".zarr:" in line).split(":", 1)[0]


@pytest.fixture(scope="module")
def single_run(tmp_path_factory: pytest.TempPathFactory):
    """``hipstudy run`` of the tiny default case in a work directory (the tests below add
    runs of other configs there): the directory and the finished process."""
    work = tmp_path_factory.mktemp("single")
    done = run_cli(["run", *TINY], work)
    assert done.returncode == 0, done.stderr
    return work, done


def test_a_changed_single_case_never_prints_the_old_result(single_run) -> None:
    work, dry = single_run
    low = run_cli(["run", *TINY, "friction=low"], work)
    assert low.returncode == 0, low.stderr
    assert _store_of(dry.stdout) != _store_of(low.stdout)
    assert "1 ok, 0 failed, 0 skipped" in low.stdout
    case = [ln for ln in low.stdout.splitlines() if ln.startswith("case ")]
    assert case and case != [ln for ln in dry.stdout.splitlines() if ln.startswith("case ")]


def test_a_one_case_store_of_another_config_is_refused(single_run) -> None:
    """The 0-d store once passed the conflict check (np.argwhere on a 0-d array)."""
    work, dry = single_run
    store = work / _store_of(dry.stdout)
    before = sorted(p.relative_to(store) for p in store.rglob("*"))
    # Quoted: the ad-hoc store name holds '=' and ','.
    refused = run_cli(["run", *TINY, f"study.store='{store}'", "friction=low"], work)
    assert refused.returncode == 2
    assert "belongs to another grid" in refused.stderr and "has another config" in refused.stderr
    assert sorted(p.relative_to(store) for p in store.rglob("*")) == before


def test_a_grid_after_a_single_case_gets_its_own_store(single_run) -> None:
    work, _ = single_run
    grid = run_cli(["run", "-m", *TINY, "implant.cup_radius_mm=25,20"], work)
    assert grid.returncode == 0, grid.stderr
    assert "cup_radius_mm=25,20" in _store_of(grid.stdout)


def test_edited_gait_csv_is_a_new_case(tmp_path: Path) -> None:
    profile = tmp_path / "profile.csv"
    rows = ["time [s],f_x [N],f_y [N],omega [rad/s]"]
    rows += [f"{t:.2f},0,{1000 + 2000 * np.sin(np.pi * t):.3f},0" for t in np.arange(0, 1.01, 0.1)]
    profile.write_text("\n".join(rows) + "\n")
    overrides = ["gait=csv", f"gait.path={profile}"]
    before = case_id(compose(overrides))
    profile.write_text(profile.read_text().replace(",1000", ",100"))
    assert case_id(compose(overrides)) != before


def test_option_labels_and_execution_keys_do_not_change_identity() -> None:
    typed_out = ["friction.static=0.00015", "friction.dynamic=0.0001"]
    assert case_id(compose(["friction=low"])) == case_id(compose(typed_out))
    assert case_id(compose(["solver.wall_time_limit_s=5"])) == case_id(compose([]))


@pytest.mark.parametrize(("overrides", "named"), [
    (["friction=low", "cluster.n_workers=2", "study.store=x.zarr"], ["friction=low"]),
    (["solver.wall_time_limit_s=3"], []),
    # A config-group choice of where it runs is no physics either (it named the store).
    (["cluster=local", "friction=low"], ["friction=low"]),
])
def test_only_physics_overrides_name_a_store(overrides: list[str], named: list[str]) -> None:
    assert physics_overrides(overrides) == named


def test_ad_hoc_names_are_file_names() -> None:
    name = ad_hoc_name("default", ["gait.path=/tmp/a b/p.csv", "implant.cup_radius_mm=16"],
                       "0123abcd")
    assert name == "default__path=-tmp-a-b-p.csv__cup_radius_mm=16__0123abcd"
    # ".." would be refused as a store name (a parent directory): collapsed to "."
    assert ad_hoc_name("default", ["gait.path=../walk.csv"], "0123abcd") == (
        "default__path=.-walk.csv__0123abcd")


@pytest.mark.parametrize(("study", "overrides"), [
    ("default", ["implant.cup_radius_mm=20"]),
    ("demo", ["implant.cup_radius_mm=20,14"]),
])
def test_every_case_config_names_the_ad_hoc_store(study: str, overrides: list[str]) -> None:
    # The configs kept in the store (and printed by --cfg) said study.name=default and
    # study.store=results/default.zarr for a run that wrote results/default__...zarr.
    from dataclasses import replace

    from omegaconf import OmegaConf

    from hipstudy.study.definition import default_study, load_study
    from hipstudy.study.plan import plan_study

    definition = default_study() if study == "default" else load_study(study)
    plan = plan_study(definition, overrides, multirun=True)
    assert Path(plan.store).name.startswith(f"{study}__cup_radius_mm=20")
    for case in plan.cases:
        cfg = OmegaConf.create(case.config_yaml)
        assert cfg.study.store == str(plan.store)
        assert cfg.study.name == Path(plan.store).stem
    # A study file's own study.name does not win over the ad-hoc name (two runs with
    # other overrides would share its store).
    named_file = replace(definition, overrides=(*definition.overrides, "study.name=mine"))
    assert Path(plan_study(named_file, overrides, multirun=True).store).name.startswith(
        f"{study}__cup_radius_mm=20")
    # The name is no physics: the ids are those of the same cases in a named store.
    named = plan_study(definition, [*overrides, "study.name=mine"], multirun=True)
    assert [c.case_id for c in named.cases] == [c.case_id for c in plan.cases]


def test_record_cycles_keeps_the_kept_cycle_at_its_true_time(tmp_path: Path) -> None:
    store = tmp_path / "cycles.zarr"
    done = run_cli(["run", "--no-progress", "cluster.n_workers=1", "gait.period_s=0.01",
                    "solver.cycles=3", "solver.record_cycles=1", "analysis.lyapunov=false",
                    f"study.store={store}"], tmp_path)
    assert done.returncode == 0, done.stderr
    ds = hipstudy.open_study(store)
    # 3 cycles of 10 ms at 50 kHz, the last kept: t = 20 ms ... 30 ms, 501 samples.
    assert ds.sizes["time"] == 501
    assert float(ds["time"][0]) == pytest.approx(0.02, abs=1e-12)
    assert float(ds["time"][-1]) == pytest.approx(0.03, abs=1e-12)
    # The kept rows are the last cycle of the whole run, bit for bit once both are float32
    # as the store keeps series: the same case simulated here with every row kept
    # (record_cycles=null) has them at rows 1000-1500.
    full = hipstudy.simulate(["gait.period_s=0.01", "solver.cycles=3", "analysis.lyapunov=false",
                              "solver.record_cycles=null"])
    assert full.sizes["time"] == 1501
    np.testing.assert_array_equal(np.asarray(ds["y"].values).reshape(-1),
                                  full["y"].values[1000:].astype(ds["y"].dtype))


def test_a_failed_case_prints_its_error_not_nan_fields(tmp_path: Path) -> None:
    done = run_cli(["run", *TINY, "solver.max_steps=10"], tmp_path)
    assert done.returncode == 1
    assert "status failed" in done.stdout and "error: solver.max_steps=10 reached" in done.stdout
    assert "nan" not in done.stdout.lower()


def test_resuming_a_store_of_other_code_says_so(grid_store: Path, studies_dir: Path,
                                                 tmp_path: Path) -> None:
    """A case's identity covers its config and input files, not the code: resuming a store
    whose finished cases came from another commit must say the store now mixes code
    versions, and --fresh is the way to one version."""
    import shutil

    import zarr

    from hipstudy.study.store import store_attrs, update_attrs

    store = tmp_path / "older.zarr"
    shutil.copytree(grid_store, store)
    runs = store_attrs(store)["runs"]
    update_attrs(store, {"runs": [{**r, "code_version": "0123456789abcdef0123"} for r in runs]})
    zarr.open_array(str(store), path="status", mode="r+")[0, 0] = ""  # one case to rerun
    args = ["run", "--study", "grid2x2", "--no-progress", "cluster.n_workers=1",
            f"study.store={store}"]
    done = run_cli(args, tmp_path, studies_dir)
    assert done.returncode == 0, done.stderr
    assert "1 ok, 0 failed, 3 skipped" in done.stdout
    assert (f"note: {store}: the 3 finished cases kept were computed by other code "
            "(0123456789ab) than this run (") in done.stdout
    assert "rerun with --fresh to compute every case with this code." in done.stdout
    # The run records its own version (this checkout's commit, as the test process reads
    # it), so a rerun under the same code adds no note.
    from hipstudy.study.provenance import code_version

    assert store_attrs(store)["runs"][-1]["code_version"] == code_version()
    zarr.open_array(str(store), path="status", mode="r+")[0, 1] = ""
    update_attrs(store, {"runs": [r for r in store_attrs(store)["runs"]
                                  if r.get("code_version") != "0123456789abcdef0123"]})
    again = run_cli(args, tmp_path, studies_dir)
    assert again.returncode == 0, again.stderr
    assert "note:" not in again.stdout
