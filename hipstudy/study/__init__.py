"""Studies: Hydra grids → validated cases → dask → one labelled, resumable Zarr store.

Data flow: :func:`load_study` (``studies/NAME.yaml``) and command-line overrides →
:func:`plan_study` (grid expansion with Hydra's override parser, every case composed,
validated and identified by :func:`hipstudy.config.case_id`) → :func:`run_study` (store
created or resumed under a lock, cases run as dask tasks that commit their own region)
→ :func:`open_study` (one Dataset with a dim per swept parameter).
"""

from hipstudy.study.definition import StudyDefinition, available_studies, load_study
from hipstudy.study.grid import Axis, Grid, build_grid, split_overrides
from hipstudy.study.plan import StudyPlan, plan_study
from hipstudy.study.runner import RunSummary, run_study
from hipstudy.study.store import open_study

__all__ = ["Axis", "Grid", "RunSummary", "StudyDefinition", "StudyPlan", "available_studies",
           "build_grid", "load_study", "open_study", "plan_study", "run_study",
           "split_overrides"]
