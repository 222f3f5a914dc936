"""hipstudy: parametric simulation campaigns of squeaking ceramic-on-ceramic hips.

Public API
----------
compose(overrides)      the default config plus Hydra overrides, validated
simulate(cfg)           one case → xarray.Dataset (time series, scalars, analysis)
"""

__version__ = "0.1.0"

from hipstudy.config import compose  # noqa: E402
from hipstudy.solver import simulate  # noqa: E402

__all__ = ["__version__", "compose", "simulate"]
