"""λ₁ of the grid's one lasting positive exponent, 60°/30°/0, by a second method.

The pipeline's λ₁ integrates the tangent-linear equations; here two trajectories, the
second 1e-4 (then 1e-5) of the tangent norm away, renormalised every 0.25 ms (then 1 ms),
ten gait cycles, the first not averaged, one-cycle batches (the pipeline's statistics):
``tests/spatial/test_lyapunov.py``'s twin, which agrees with the tangent on a rim-loaded
case. Prints one line per setting (``make cup-orientation`` writes twin_check.txt).
"""

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # the twin lives with the tests that check it

import hipstudy  # noqa: E402
from hipstudy.config.spatial_case import build_spatial_case  # noqa: E402
from hipstudy.solver.integrate import LyapunovSettings  # noqa: E402
from tests.spatial.test_lyapunov import twin_exponent  # noqa: E402

CASE = ["model=spatial", "implant.cup_radius_mm=25", "implant.clearance_mm=0.05",
        "friction=dry", "initial=top", "implant.inclination_deg=60",
        "implant.anteversion_deg=30", "gait.microseparation_mm=0", "solver.cycles=10"]


def main() -> None:
    case = build_spatial_case(hipstudy.compose(CASE))
    settings = LyapunovSettings(interval_s=0.005, batches=9, floquet_cycles=0,
                                transient_fraction=0.1, rtol=1e-4)
    for interval_s, separation in ((2.5e-4, 1e-4), (1e-3, 1e-5)):
        start = time.perf_counter()
        lam, half = twin_exponent(case, interval_s, separation, settings)
        print(f"60/30/0, 10 cycles, twin renormalised every {interval_s * 1e3:g} ms to "
              f"{separation:g} of the norm: lambda_1 = {lam:.3g} +- {half:.2g} 1/s "
              f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
