"""Convergence on the default case (one ISO gait cycle): 10x tighter tolerances, or the
other tableau, move the dominant squeak frequency and the maximum penetration < 1 %."""

import numpy as np
import pytest
from scipy.signal import welch

from tests.solver.cases import run_case, tightened

BAND_HZ = (300.0, 10_000.0)
SEGMENT = 8192  # 6.1 Hz bins at 50 kHz: 0.4 % of the ~1.5 kHz peak, refined below


def dominant_frequency_hz(ds):
    """Welch peak of the vertical acceleration in the squeak band, refined by a parabola
    through the log-power of the peak bin and its neighbours."""
    rate_hz = 1.0 / float(ds["time"][1] - ds["time"][0])
    freqs, power = welch(ds["ay"].values, fs=rate_hz, nperseg=SEGMENT)
    band = np.flatnonzero((freqs >= BAND_HZ[0]) & (freqs <= BAND_HZ[1]))
    peak = band[np.argmax(power[band])]
    lo, mid, hi = np.log(power[peak - 1:peak + 2])
    return freqs[peak] + 0.5 * (lo - hi) / (lo - 2 * mid + hi) * (freqs[1] - freqs[0])


@pytest.fixture(scope="module")
def default_cycle():
    ds, _ = run_case([])
    return dominant_frequency_hz(ds), ds["penetration"].values.max()


@pytest.mark.parametrize("overrides", [tightened(10.0), ["solver.method=dopri54"]],
                         ids=["tolerance/10", "dopri54"])
def test_default_case_is_converged(default_cycle, overrides):
    frequency, max_penetration = default_cycle
    ds, _ = run_case(overrides)
    assert BAND_HZ[0] < frequency < BAND_HZ[1]
    # SPEC §2: < 1 %. Measured: 1e-8 (frequency) and 6e-8 (max penetration) for tol/10.
    assert dominant_frequency_hz(ds) == pytest.approx(frequency, rel=1e-2)
    assert ds["penetration"].values.max() == pytest.approx(max_penetration, rel=1e-2)
