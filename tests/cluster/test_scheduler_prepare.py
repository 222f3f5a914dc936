"""An external scheduler imports hipstudy's task code before a study's clock starts.

dask's scheduler unpickles every task; the first one naming ``hipstudy.study.worker``
used to import it then (1.7 s on the loaded 2-core machine), holding the first tasks of
every fresh scheduler inside the run: the campaign benchmark's 1 -> 2 worker efficiency
of 78-85 % through ``dask scheduler`` (issue #15; ``benchmarks/campaign.py --task-stream``).
"""

from __future__ import annotations

import pytest
from distributed import Client

from hipstudy.errors import ClusterError
from hipstudy.study import preload
from hipstudy.study.cluster import dask_client

pytestmark = pytest.mark.slow  # real scheduler and worker processes, ~20 s


def _scheduler_has(client: Client, module: str) -> bool:
    def has() -> bool:  # nested: cloudpickle sends it by value, importing nothing of ours
        import sys

        return module in sys.modules

    return client.run_on_scheduler(has)


def test_dask_client_has_the_scheduler_import_the_task_code(dask_processes):
    cluster = dask_processes(1)
    with Client(cluster.address, timeout=10) as probe:
        # A fresh scheduler has not: the import would come with the first task.
        assert not _scheduler_has(probe, "hipstudy.study.worker")
    with dask_client({"name": "address", "address": cluster.address}) as client:
        assert _scheduler_has(client, "hipstudy.study.worker")
        # Only the task code: the kernels are never run on the scheduler.
        assert not _scheduler_has(client, "hipstudy.pipeline")


def test_the_preload_on_a_scheduler_imports_the_task_code_only(dask_processes):
    cluster = dask_processes(
        1, scheduler_env={"DASK_DISTRIBUTED__SCHEDULER__PRELOAD": '["hipstudy.study.preload"]'})
    with Client(cluster.address, timeout=10) as probe:
        assert _scheduler_has(probe, "hipstudy.study.worker")
        assert not _scheduler_has(probe, "hipstudy.pipeline")  # no warm-up there


def test_a_scheduler_that_cannot_import_the_task_code_is_one_sentence(dask_processes,
                                                                      monkeypatch):
    # A scheduler from another Python environment cannot unpickle any task: stand in for
    # it with a module no environment has (the driver names the modules to import).
    cluster = dask_processes(1)
    monkeypatch.setattr(preload, "TASK_MODULES", ("hipstudy_no_such_module",))
    with (pytest.raises(ClusterError) as raised,
          dask_client({"name": "address", "address": cluster.address})):
        pytest.fail("dask_client yielded a client for a scheduler that cannot run tasks")
    message = str(raised.value)
    assert message.startswith(f"cluster.address={cluster.address}: the dask scheduler there "
                              "cannot import hipstudy_no_such_module (ModuleNotFoundError")
    assert message.count(". ") == 0 and message.endswith("(it unpickles every task).")
