"""The embedded cluster's workers leave SIGINT, SIGTERM and SIGHUP to the driver, and still run the
preloads a user set in dask's config."""

from __future__ import annotations

import signal

import dask

from hipstudy.study.cluster import dask_client

USER_PRELOAD = """
import os
def dask_setup(worker):
    os.environ["HIPSTUDY_TEST_USER_PRELOAD"] = "ran"
"""


def _worker_state() -> tuple[bool, bool, bool, str]:
    import os
    import signal as sig

    return (sig.getsignal(sig.SIGINT) == sig.SIG_IGN, sig.getsignal(sig.SIGTERM) == sig.SIG_IGN,
            sig.getsignal(sig.SIGHUP) == sig.SIG_IGN,
            os.environ.get("HIPSTUDY_TEST_USER_PRELOAD", ""))


def test_embedded_workers_ignore_driver_signals_and_keep_user_preloads(tmp_path):
    user = tmp_path / "user_preload.py"
    user.write_text(USER_PRELOAD)
    driver_sigint = signal.getsignal(signal.SIGINT)  # pytest-xdist's workers set their own
    with dask.config.set({"distributed.worker.preload": [str(user)]}), \
            dask_client({"name": "local", "n_workers": 1, "dashboard_address": ":0"}) as client:
        states = client.run(_worker_state)
    assert list(states.values()) == [(True, True, True, "ran")]
    # The driver's own handler is untouched (Ctrl-C still interrupts it).
    assert signal.getsignal(signal.SIGINT) is driver_sigint
