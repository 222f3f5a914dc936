"""Configuration: Hydra composition, validation with clear errors, and case identity.

Data flow: ``compose(overrides)`` → validated ``DictConfig`` → ``build_case(cfg)`` →
:class:`~hipstudy.config.case.Case` (SI units) for the solver.
"""

from hipstudy.config.case import Case, build_case
from hipstudy.config.compose import Composer, compose, config_dir
from hipstudy.config.identity import canonical_physics, case_id
from hipstudy.config.validate import validate

__all__ = ["Case", "Composer", "build_case", "canonical_physics", "case_id", "compose",
           "config_dir", "validate"]
