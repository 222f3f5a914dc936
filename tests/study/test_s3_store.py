"""Stores on object storage: ``study.store=s3://bucket/name.zarr`` against a real S3 API
(moto's server mode, started here on 127.0.0.1), credentials from the environment."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

moto_server = pytest.importorskip(
    "moto.server", reason="moto[server] is not installed (pip install 'hipstudy[test]'): "
    "no S3 server to test s3:// stores against")
pytest.importorskip("s3fs", reason="s3fs is not installed (pip install 'hipstudy[s3]')")

from hipstudy import open_study  # noqa: E402
from hipstudy.cli import main  # noqa: E402
from hipstudy.errors import StoreError  # noqa: E402
from hipstudy.report.build import _study_names  # noqa: E402
from hipstudy.report.data import open_store  # noqa: E402
from hipstudy.study import objectstore  # noqa: E402
from hipstudy.study.lease import LEASE_ENV, S3Lease, is_held  # noqa: E402
from hipstudy.study.lock import held_check  # noqa: E402
from tests.cluster.conftest import dask_processes, free_port  # noqa: E402, F401
from tests.study.conftest import TINY, hipstudy_env, kill_mid_study  # noqa: E402
from tests.study.test_run import assert_same_results  # noqa: E402

pytestmark = pytest.mark.filterwarnings(
    # botocore and moto call datetime.utcnow() and friends
    "ignore::DeprecationWarning:botocore.*", "ignore::DeprecationWarning:moto.*")

BUCKET = "hipstudy-test"
SWEEP = ["-m", "friction=dry,low", *TINY, "--no-progress"]
RUN_TIMEOUT_S = 300.0
"""A study on moto under a loaded 2-core machine: generous, never reached when healthy."""
CREDENTIALS = ("AWS_ACCESS_KEY_ID", "AWS_SECRET_ACCESS_KEY")


@dataclass
class S3:
    """The running S3 server and the environment that reaches it."""

    endpoint: str
    env: dict

    def url(self, name: str) -> str:
        """The ``s3://`` URL of a store ``name`` in the test bucket."""
        return f"s3://{BUCKET}/{name}"


@pytest.fixture(scope="module")
def s3() -> Iterator[S3]:
    """moto's S3 server on a free loopback port with one bucket; its credentials, endpoint
    and region in this process's environment (and so in every subprocess)."""
    port = free_port()
    server = moto_server.ThreadedMotoServer(ip_address="127.0.0.1", port=port, verbose=False)
    server.start()
    endpoint = f"http://127.0.0.1:{port}"
    env = {"AWS_ACCESS_KEY_ID": "testing", "AWS_SECRET_ACCESS_KEY": "testing",
           "AWS_ENDPOINT_URL": endpoint, "AWS_DEFAULT_REGION": "us-east-1",
           "AWS_EC2_METADATA_DISABLED": "true", "AWS_CONFIG_FILE": os.devnull,
           "AWS_SHARED_CREDENTIALS_FILE": os.devnull}
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    objectstore._FS.clear()
    try:
        objectstore.filesystem().mkdir(BUCKET)
        yield S3(endpoint, env)
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        objectstore._FS.clear()
        server.stop()


def cli(args: list[str], cwd: Path, env: dict | None = None,
        timeout: float = RUN_TIMEOUT_S) -> subprocess.CompletedProcess:
    """``python -m hipstudy.cli ARGS`` with this checkout and the given environment."""
    return subprocess.run([sys.executable, "-m", "hipstudy.cli", *args], cwd=cwd,
                          env=env or hipstudy_env(), capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def stores(s3: S3, tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The same two-case study run into S3 and into a local store."""
    work = tmp_path_factory.mktemp("s3study")
    url, local = s3.url("study.zarr"), work / "local.zarr"
    # Both at once (independent processes): the default suite's time is the longer one.
    runs = {name: subprocess.Popen([sys.executable, "-m", "hipstudy.cli", "run", *SWEEP,
                                    f"study.store={store}"], cwd=work, env=hipstudy_env(),
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for name, store in (("s3", url), ("local", local))}
    for name, proc in runs.items():
        out, err = proc.communicate(timeout=RUN_TIMEOUT_S)
        assert proc.returncode == 0, err
        assert "2 ok, 0 failed, 0 skipped" in out, out
        print(f"{name}: {out.strip().splitlines()[-1]}")  # its wall time, with -s
    return {"s3": url, "local": local, "work": work}


def test_an_s3_store_holds_what_a_local_store_holds(stores):
    remote, local = open_study(stores["s3"]), open_study(stores["local"])
    assert (remote.status.values == "ok").all()
    assert dict(remote.sizes) == dict(local.sizes)
    assert_same_results(remote, local)
    np.testing.assert_array_equal(remote.x.values, local.x.values)  # the series chunks
    assert objectstore.exists(stores["s3"])
    assert not objectstore.exists(stores["s3"] + ".lock"), "the lease is released"


def test_status_query_and_check_read_an_s3_store(stores, capsys):
    # In this process, through the command's entry point (a subprocess each would cost
    # seconds of imports; the study runs above are real commands).
    assert main(["status", stores["s3"]]) == 0
    status = capsys.readouterr().out
    assert status.startswith(f"{stores['s3']}: study ")
    assert "ok 2, failed 0, missing 0" in status
    assert " done: " in status  # the run record, not "interrupted"
    queried = []
    for store in (stores["s3"], str(stores["local"])):
        assert main(["query", store, "--format", "csv", "--vars",
                     "status,max_penetration,peak_normal_force,response_class"]) == 0
        queried.append(capsys.readouterr().out)
    assert queried[0] == queried[1]
    assert queried[0].count("\n") == 3
    assert main(["check", stores["s3"]]) == 0  # every ok case against its manifest
    assert "2 of 2 cases ok, every ok case complete and readable" in capsys.readouterr().out


def test_rerun_of_an_s3_store_skips_every_case(stores):
    rerun = cli(["run", *SWEEP, f"study.store={stores['s3']}"], stores["work"])
    assert rerun.returncode == 0, rerun.stderr
    assert "0 ok, 0 failed, 2 skipped" in rerun.stdout
    runs = open_study(stores["s3"]).attrs["runs"]
    assert [r["state"] for r in runs] == ["done", "done"]


@pytest.mark.slow  # a rerun of the damaged case on S3, ~30 s; the local check/repair tests
# (tests/study/test_damaged_store.py) stay in the default suite; CI runs this one
def test_check_names_a_damaged_s3_case_and_repair_reruns_it(stores, capsys):
    # A copy of the S3 store (the module's store stays whole for the other tests), with
    # the series object of its case 1 deleted, as a lost or expired object would be.
    fs = objectstore.filesystem()
    url = stores["s3"].replace("study.zarr", "damaged.zarr")
    fs.copy(stores["s3"].removeprefix("s3://"), url.removeprefix("s3://"), recursive=True)
    objectstore._FS.clear()  # no listing cached from before the copy
    chunk = f"{url}/series/c/1/0/0"
    assert fs.exists(chunk), fs.find(f"{url}/series")
    fs.rm(chunk)
    fs.invalidate_cache()
    assert main(["check", url]) == 1
    assert capsys.readouterr().out == (
        f"{url}: 1 damaged case (first at grid index [1]: series differs from what was "
        f"written (a missing or altered chunk)); `hipstudy check {url} --repair` marks it "
        "for rerun, then rerun the study.\n")
    assert main(["check", url, "--repair"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{url}: 1 damaged case marked for rerun; rerun the study to "
                          "recompute it (e.g. hipstudy run -m "), out
    assert list(open_study(url).status.values) == ["ok", "missing"]
    assert not objectstore.exists(url + ".lock"), "check --repair released its lease"
    rerun = cli(["run", *SWEEP, f"study.store={url}"], stores["work"])
    assert rerun.returncode == 0, rerun.stderr
    assert "1 ok, 0 failed, 1 skipped" in rerun.stdout, rerun.stdout
    assert main(["check", url]) == 0
    assert "2 of 2 cases ok, every ok case complete and readable" in capsys.readouterr().out
    # The rerun case equals the undamaged local store's: the solver is deterministic and
    # the same float32/float64 values are written, so bit-equality (no tolerance).
    repaired, local = open_study(url), open_study(stores["local"])
    assert_same_results(repaired, local)
    np.testing.assert_array_equal(repaired.x.values, local.x.values)


def test_the_report_reads_an_s3_store(stores):
    ds = open_store(stores["s3"])
    assert _study_names([stores["s3"]]) == ["study"]
    assert (ds.status.values == "ok").all()


@pytest.mark.slow  # its figures: ~20 s on an idle machine, minutes under load
def test_report_of_an_s3_store(stores):
    out = stores["work"] / "report"
    done = cli(["report", stores["s3"], "--out", str(out)], stores["work"])
    assert done.returncode == 0, done.stderr
    assert (out / "index.html").is_file()
    assert "study.zarr" in (out / "report.md").read_text()


def _sentence(done: subprocess.CompletedProcess) -> str:
    assert done.returncode == 2, (done.stdout, done.stderr)
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.startswith("hipstudy: error: ")
    return done.stderr


def _main_sentence(args: list[str], capsys: pytest.CaptureFixture) -> str:
    """``hipstudy ARGS`` in this process (the same code path as the command, faster):
    exit 2 and one sentence on stderr."""
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("hipstudy: error: ")
    return err


def test_a_bad_store_url_is_one_sentence(s3, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    err = _main_sentence(["run", "--no-progress", *TINY, "study.store=gs://bucket/x.zarr"],
                         capsys)
    assert "study.store=gs://bucket/x.zarr: gs:// is not supported" in err


@pytest.mark.parametrize(("store", "words"), [
    ("gs://bucket/x.zarr", "gs:// is not supported"),
    ("s3://Not_A_Bucket/x.zarr", "is not an S3 bucket name"),
    ("s3://bucket", "give the store's key inside the bucket"),
    ("s3://bucket/a/../x.zarr", "give the store's key inside the bucket"),
])
def test_bad_store_urls_are_refused(store, words):
    with pytest.raises(StoreError, match=words):
        objectstore.location(store)


def test_store_urls_are_normalised():
    assert objectstore.location("s3://bucket/dir/x.zarr/") == "s3://bucket/dir/x.zarr"
    assert objectstore.location("results/x.zarr") == Path("results/x.zarr")


def test_a_missing_bucket_is_one_sentence(s3, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    run = _main_sentence(["run", "--no-progress", *TINY,
                          "study.store=s3://no-such-bucket/x.zarr"], capsys)
    assert "no such bucket 'no-such-bucket'" in run
    assert "no such bucket" in _main_sentence(["status", "s3://no-such-bucket/x.zarr"],
                                              capsys)
    assert "no such study store" in _main_sentence(["query", s3.url("absent.zarr")], capsys)


def test_no_credentials_is_one_sentence(s3, capsys, monkeypatch, tmp_path):
    env = {k: v for k, v in hipstudy_env().items() if k not in CREDENTIALS}
    done = cli(["status", s3.url("study.zarr")], tmp_path, env)  # a real command
    assert "no S3 credentials found; set AWS_ACCESS_KEY_ID" in _sentence(done)
    monkeypatch.chdir(tmp_path)
    for name in CREDENTIALS:
        monkeypatch.delenv(name)
    objectstore._FS.clear()
    try:
        err = _main_sentence(["run", "--no-progress", *TINY,
                              f"study.store={s3.url('nocreds.zarr')}"], capsys)
        assert "no S3 credentials found; set AWS_ACCESS_KEY_ID" in err
    finally:
        objectstore._FS.clear()


def test_the_lease_excludes_a_second_run_and_is_released(s3):
    url = s3.url("leased.zarr")
    with S3Lease(url):
        assert is_held(url)
        with pytest.raises(StoreError, match="in use by another hipstudy run"):
            S3Lease(url).__enter__()
    assert not is_held(url)
    with S3Lease(url):  # released: it can be taken again
        pass


def test_a_dead_runs_lease_is_taken_over_and_its_holder_stops(s3, monkeypatch):
    monkeypatch.setenv(LEASE_ENV, "2")
    url = s3.url("stale.zarr")
    dead = S3Lease(url)
    dead.__enter__()
    dead._stop.set()  # its heartbeat stops, as when its driver is killed
    dead._thread.join()
    with pytest.raises(StoreError, match="last heartbeat"):
        S3Lease(url).__enter__()
    time.sleep(3.2)  # the lease (2 s) runs out; S3's LastModified has 1 s resolution
    with S3Lease(url) as taker:
        taker.check()
        held_check(url)()  # what the driver's writer calls before each flush
        assert taker.took_over.startswith(f"pid {os.getpid()} on ")
        assert not dead.renew()  # the dead run's conditional renewal fails: it knows
        with pytest.raises(StoreError, match="lost the store's lock"):
            dead.check()  # ...and commits nothing more
    assert not is_held(url)


def _series_written(url: str) -> int:
    """Cases whose ``series`` chunk a worker has written (objects under series/c/)."""
    try:
        return len(objectstore.filesystem().find(f"{url}/series/c"))
    except FileNotFoundError:
        return 0


@pytest.mark.slow  # two studies of 0.25 s cases and a lease to run out: ~2 min
def test_kill_9_of_the_driver_then_rerun_completes_the_s3_store(s3, tmp_path):
    n = 8
    sweep = ["-m", f"implant.cup_radius_mm=range(18,{18 + n})", "solver.duration_s=0.25",
             "cluster.n_workers=1", "--no-progress"]
    reference = tmp_path / "reference.zarr"
    assert cli(["run", *sweep, f"study.store={reference}"], tmp_path).returncode == 0
    url = s3.url("killed.zarr")
    env = {**hipstudy_env(), LEASE_ENV: "3"}
    driver = subprocess.Popen([sys.executable, "-m", "hipstudy.cli", "run", *sweep,
                               f"study.store={url}"], cwd=tmp_path, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)
    try:
        deadline = time.monotonic() + RUN_TIMEOUT_S
        while _series_written(url) < 3 and time.monotonic() < deadline and \
                driver.poll() is None:
            time.sleep(0.05)
    finally:
        os.killpg(driver.pid, signal.SIGKILL)  # the driver and its local workers
        driver.wait()
    before = open_study(url, mask=False)
    done_before = int((before.status.values == "ok").sum())
    assert done_before < n, "the kill should land mid-study"
    time.sleep(3.5)  # the dead driver's lease (3 s) runs out
    rerun = cli(["run", *sweep, f"study.store={url}"], tmp_path, env)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{n - done_before} ok, 0 failed, {done_before} skipped" in rerun.stdout
    assert "took over the lock of a run that ended without releasing it" in rerun.stdout
    after = open_study(url)
    assert (after.status.values == "ok").all()
    assert [r["state"] for r in json.loads(json.dumps(after.attrs["runs"]))] == \
        ["running", "done"]
    assert_same_results(after, open_study(reference))


@pytest.mark.slow  # a real scheduler and two workers, 0.5 s cases: ~1-2 min
def test_sigkill_of_a_worker_mid_study_loses_nothing_on_s3(s3, dask_processes,  # noqa: F811
                                                           tmp_path):
    cluster = dask_processes(2)  # the workers inherit the S3 environment
    sweep = ["-m", "implant.cup_radius_mm=range(16,24)", "solver.duration_s=0.5",
             "cluster.batch_size=1", "cluster=address", f"cluster.address={cluster.address}",
             "--no-progress"]
    reference = tmp_path / "reference.zarr"
    assert cli(["run", *sweep, f"study.store={reference}"], tmp_path).returncode == 0
    url = s3.url("worker-loss.zarr")
    driver = subprocess.Popen([sys.executable, "-m", "hipstudy.cli", "run", *sweep,
                               f"study.store={url}"], cwd=tmp_path, env=hipstudy_env(),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    killed_at, out, err = kill_mid_study(driver, lambda: cluster.kill_worker(0),
                                         lambda: _series_written(url), 2, RUN_TIMEOUT_S)
    assert 2 <= killed_at < 8, "the kill should land mid-study"
    assert driver.returncode == 0, err
    assert "8 ok, 0 failed, 0 skipped" in out, out
    ds = open_study(url)
    assert (ds.status.values == "ok").all()
    assert_same_results(ds, open_study(reference))
