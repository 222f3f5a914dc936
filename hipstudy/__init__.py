"""hipstudy: parametric simulation campaigns of squeaking ceramic-on-ceramic hips.

Public API
----------
compose(overrides)      the default config plus Hydra overrides, validated
simulate(cfg)           one case → xarray.Dataset (time series, scalars, analysis)
open_study(path)        a study store → one Dataset with a dim per swept parameter
"""

__version__ = "0.1.0"

from hipstudy.config import compose  # noqa: E402
from hipstudy.solver import simulate  # noqa: E402
from hipstudy.study import open_study  # noqa: E402

__all__ = ["__version__", "compose", "open_study", "simulate"]
