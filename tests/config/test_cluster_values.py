"""Issue #12 items 3, 5, 8, 9 (cluster family): every ``cluster.*`` value is checked before
anything starts, is deleted or is written; one sentence naming key, value and range."""

from __future__ import annotations

import os

import pytest

from hipstudy.errors import ConfigError
from hipstudy.study.cluster import check_address, check_cluster
from tests.study.conftest import TINY, run_cli

WORKERS = f"must be an integer in [1, {4 * (os.cpu_count() or 1)}] (or null: all cores)."
"""A local cluster allows up to four single-threaded workers per core."""
BATCH = "must be an integer in [1, 1000000] (or null: automatic)."
WAIT = "must be a number of seconds in (0, 1e+07]."
DASHBOARD = ("must be [HOST]:PORT with a port in [0, 65535] (e.g. :8787; :0 picks a free "
             "port) or null (no dashboard).")
LOCAL = {"name": "local", "n_workers": None, "allowed_failures": 3, "batch_size": None,
         "no_workers_timeout_s": 60}


@pytest.mark.parametrize(("change", "expected"), [
    ({"batch_size": 0}, f"cluster.batch_size=0: {BATCH}"),
    ({"batch_size": "abc"}, f"cluster.batch_size=abc: {BATCH}"),
    ({"batch_size": 2.5}, f"cluster.batch_size=2.5: {BATCH}"),
    ({"n_workers": 0}, f"cluster.n_workers=0: {WORKERS}"),
    ({"n_workers": "abc"}, f"cluster.n_workers=abc: {WORKERS}"),
    ({"n_workers": True}, f"cluster.n_workers=True: {WORKERS}"),
    ({"n_workers": 100_000}, f"cluster.n_workers=100000: {WORKERS}"),
    ({"name": "address", "address": "tcp://127.0.0.1:8786", "n_workers": 100_000}, None),
    ({"allowed_failures": "abc"},
     "cluster.allowed_failures=abc: must be an integer in [0, 1000] (or null: dask's default)."),
    ({"allowed_failures": -1},
     "cluster.allowed_failures=-1: must be an integer in [0, 1000] (or null: dask's default)."),
    ({"no_workers_timeout_s": 0}, f"cluster.no_workers_timeout_s=0: {WAIT}"),
    ({"no_workers_timeout_s": "soon"}, f"cluster.no_workers_timeout_s=soon: {WAIT}"),
    # Issue #12 census: absurd finite values were accepted (a 1e30 s wait, 10^30 retries).
    ({"no_workers_timeout_s": 1e30}, f"cluster.no_workers_timeout_s=1e+30: {WAIT}"),
    ({"allowed_failures": 10**30}, f"cluster.allowed_failures={10**30}: must be an integer in "
                                   "[0, 1000] (or null: dask's default)."),
    ({"batch_size": 10**7}, "cluster.batch_size=10000000: must be an integer in [1, 1000000] "
                            "(or null: automatic)."),
    ({"name": "slurm", "n_jobs": 10**6}, "cluster.n_jobs=1000000: must be an integer in "
                                         "[1, 10000] (or null: 1)."),
    ({"name": "pbs", "cores": 10**5}, "cluster.cores=100000: must be an integer in [1, 4096] "
                                      "(or null: 1)."),
    # Issue #12 census: a bad dashboard address failed as "unexpected RuntimeError: Cluster
    # failed to start" after creating results/.
    ({"dashboard_address": "garbage"}, f"cluster.dashboard_address=garbage: {DASHBOARD}"),
    ({"dashboard_address": ":99999"}, f"cluster.dashboard_address=:99999: {DASHBOARD}"),
    ({"dashboard_address": 8787}, f"cluster.dashboard_address=8787: {DASHBOARD}"),
    ({"dashboard_address": None}, None),
    ({"dashboard_address": "127.0.0.1:0"}, None),
    ({"name": "slurm", "memory": "lots"},
     "cluster.memory=lots: must be a size per job such as 16GB or 4000MB."),
    ({"name": "slurm", "memory": "-5GB"},
     "cluster.memory=-5GB: must be a size per job such as 16GB or 4000MB."),
    ({"name": "slurm", "walltime": "forever"},
     "cluster.walltime=forever: must be HH:MM:SS (or DAYS-HH:MM:SS), e.g. 02:00:00."),
    ({"name": "slurm", "walltime": 7200},
     "cluster.walltime=7200: must be HH:MM:SS (or DAYS-HH:MM:SS), e.g. 02:00:00."),
    ({"name": "pbs", "memory": "16GB", "walltime": "1-00:30:00"}, None),
    ({"name": "kubernetes"}, "cluster.name=kubernetes: must be one of local, address, slurm, "
                             "pbs."),
    ({"name": "address", "address": "garbage"},
     "cluster.address=garbage: must be a dask scheduler address tcp://HOST:PORT (or "
     "tls://HOST:PORT), e.g. cluster.address=tcp://127.0.0.1:8786."),
    ({"name": "slurm", "n_jobs": 0},
     "cluster.n_jobs=0: must be an integer in [1, 10000] (or null: 1)."),
])
def test_bad_cluster_values(change, expected):
    if expected is None:  # valid (a remote cluster's size is not bounded by our cores)
        check_cluster({**LOCAL, **change})
        return
    with pytest.raises(ConfigError) as info:
        check_cluster({**LOCAL, **change})
    assert str(info.value) == expected


@pytest.mark.parametrize("address", ["garbage", "foo://host:8786", "tcp://host", "tcp://h:0",
                                     "tcp://h:99999", "http://127.0.0.1:8787", "tcp://a b:1",
                                     "", "tcp://:8786"])
def test_malformed_addresses(address):
    with pytest.raises(ConfigError, match=r"must be a dask scheduler address"):
        check_address(address)


@pytest.mark.parametrize(("address", "normal"), [
    ("tcp://127.0.0.1:8786", "tcp://127.0.0.1:8786"), ("node01:8786", "tcp://node01:8786"),
    ("TCP://node-1.example.org:1", "tcp://node-1.example.org:1"),
    ("tcp://[::1]:8786", "tcp://[::1]:8786"), ("tls://h:8786", "tls://h:8786")])
def test_good_addresses(address, normal):
    assert check_address(address) == normal


def _one_line_error(done, text):
    assert done.returncode == 2, done.stdout + done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith("hipstudy: error: ") and text in done.stderr


def test_bad_batch_size_writes_no_store(tmp_path):
    for value in ("0", "abc"):
        store = tmp_path / f"new_{value}.zarr"
        done = run_cli(["run", "--no-progress", *TINY, f"cluster.batch_size={value}",
                        f"study.store={store}"], tmp_path)
        _one_line_error(done, f"cluster.batch_size={value}: must be an integer in [1, ")
        assert not store.exists() and not any(tmp_path.iterdir())  # not even a lock file


def test_bad_dashboard_address_writes_nothing(tmp_path):
    # Before: "unexpected RuntimeError: Cluster failed to start: [Errno -2] Name or service
    # not known", after results/ had been created.
    done = run_cli(["run", "--no-progress", *TINY, "cluster.dashboard_address=garbage"],
                   tmp_path)
    _one_line_error(done, "cluster.dashboard_address=garbage: must be [HOST]:PORT")
    assert not any(tmp_path.iterdir())
