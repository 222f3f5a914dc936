"""Test preload: a worker that runs the case with ``implant.cup_radius_mm: 13.5`` dies.

Stands in for a case that takes its worker down (out of memory, a segfault): the process
ends with SIGKILL mid-task, every time, wherever the case is sent. Everything else is the
normal :mod:`hipstudy.study.preload`.
"""

from __future__ import annotations

import os
import signal

from omegaconf import OmegaConf

from hipstudy.study import preload, worker

POISON_RADIUS_MM = 13.5
_run_case = worker.run_case


def _deadly_run_case(task: worker.CaseTask) -> dict:
    if float(OmegaConf.create(task.config_yaml).implant.cup_radius_mm) == POISON_RADIUS_MM:
        os.kill(os.getpid(), signal.SIGKILL)
    return _run_case(task)


def dask_setup(worker_: object) -> None:
    """Warm up as usual, then make the poison case deadly in this worker process."""
    preload.dask_setup(worker_)
    worker.run_case = _deadly_run_case
