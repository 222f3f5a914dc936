"""The README's run: a plain ``hipstudy run`` (one full gait cycle), and ``--fresh``."""

from __future__ import annotations

import hipstudy
from tests.study.conftest import run_cli


def test_plain_run_ends_with_a_definite_class(tmp_path):
    # No duration override: 5 cycles x 1 s at 50 kHz, the last cycle kept (t = 4 ... 5 s).
    done = run_cli(["run", "--no-progress"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "max penetration" in done.stdout and "dominant frequency" in done.stdout
    response = next(ln for ln in done.stdout.splitlines() if ln.startswith("response"))
    assert "periodic, period 1 gait cycle" in response and "nan" not in response
    ds = hipstudy.open_study(tmp_path / "results" / "default.zarr")
    assert ds.sizes["time"] == 50_001
    assert float(ds["time"][0]) == 4.0 and float(ds["time"][-1]) == 5.0
    assert str(ds["status"].values) == "ok"
    assert str(ds["response_class"].values) == "periodic"
    # The section repeats: |mu_max| << 1 and lambda_1's 95 % interval lies below 0
    # (measured -22.4 +- 2.4 1/s, |mu_max| = 4.1e-10 against ln|mu|/T = -21.6 1/s).
    lam, half = float(ds["lyapunov_exponent"]), float(ds["lyapunov_ci_halfwidth"])
    assert lam + half < 0.0
    assert float(ds["floquet_multiplier"]) < 1e-6
    # Static Hertz at the 3000 N peak: (F/K)^(2/3) = 2.14 µm; dynamics add < 1 %.
    assert 2.12e-6 < float(ds["max_penetration"]) < 2.16e-6


def test_fresh_replaces_a_store_of_another_schema(tmp_path):
    store = tmp_path / "s.zarr"
    short = ["solver.duration_s=0.002", "--no-progress", f"study.store={store}"]
    assert run_cli(["run", "--no-analysis", *short], tmp_path).returncode == 0
    refused = run_cli(["run", *short], tmp_path)
    # With analysis the variables differ: refused without --fresh, replaced with it.
    assert refused.returncode == 2 and "--fresh" in refused.stderr
    done = run_cli(["run", "--fresh", *short], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "dominant_frequency" in hipstudy.open_study(store)
