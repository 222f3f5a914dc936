"""The batch-size estimate of a case's time: the workers' probe timing (WarmUp), scaled by
the longest case's simulated time over the probe's (hipstudy.study.runner.estimate_case_s).
"""

from __future__ import annotations

import math

import pytest

from hipstudy.study import plan_study
from hipstudy.study.definition import StudyDefinition
from hipstudy.study.preload import PROBE_DURATION_S
from hipstudy.study.runner import batch_size, estimate_case_s
from hipstudy.study.worker import WarmUp, probe_seconds


class Workers:
    """A client stand-in whose ``run`` answers with each worker's probe time, as
    ``client.run(probe_seconds)`` does (NaN: a worker without the plugin)."""

    def __init__(self, times: dict[str, float]):
        self.times = times

    def run(self, function, on_error="raise"):
        assert function is probe_seconds and on_error == "ignore"
        return dict(self.times)


REL = 1e-12
"""Tolerance of the estimates: one product and one quotient of floats (a few ulp)."""


def _plan(overrides: list[str]):
    return plan_study(StudyDefinition("estimate"), overrides, multirun=True)


def test_the_slowest_workers_probe_is_scaled_by_the_longest_case() -> None:
    plan = _plan(["solver.duration_s=0.01,0.04"])
    workers = Workers({"tcp://a": 0.004, "tcp://b": 0.006, "tcp://c": math.nan})
    # 0.006 s for the 2 ms probe, the longest case 40 ms: 20 times the probe.
    assert estimate_case_s(workers, plan) == pytest.approx(0.006 * 0.04 / PROBE_DURATION_S,
                                                           rel=REL)


def test_cycles_count_in_gait_periods() -> None:
    plan = _plan(["solver.duration_s=null", "solver.cycles=2", "gait.period_s=0.5"])
    # 2 cycles of 0.5 s: 1 s simulated, 500 times the probe.
    assert estimate_case_s(Workers({"tcp://a": 0.002}), plan) == pytest.approx(
        0.002 * 1.0 / PROBE_DURATION_S, rel=REL)


def test_no_timing_means_one_case_per_task() -> None:
    plan = _plan(["solver.duration_s=0.01,0.02"])
    assert math.isnan(estimate_case_s(Workers({"tcp://a": math.nan}), plan))
    assert math.isnan(estimate_case_s(Workers({}), plan))
    assert batch_size({}, math.nan, n_cases=100, n_workers=2) == 1


def test_a_worker_without_the_plugin_reads_as_nan() -> None:
    class Worker:
        plugins: dict = {}

    assert math.isnan(probe_seconds(Worker()))
    worker = Worker()
    plugin = WarmUp("{}", analyse=True)
    plugin.probe_s = 0.0123
    worker.plugins = {WarmUp.name: plugin}
    assert probe_seconds(worker) == 0.0123
