"""The parts of the build pyproject.toml cannot say: ``conf/`` and ``studies/`` (top-level
in the repository, the user-facing config tree) ship inside the package as
``hipstudy/conf`` and ``hipstudy/studies``.

An installed hipstudy finds them there (:func:`hipstudy.config.compose.config_dir`); a
clone or an editable install reads the top-level ``conf/`` and ``studies/`` directly.
Every data directory is declared as a (namespace) package so setuptools installs its
files without its "absent from the packages configuration" warnings.
"""

from pathlib import Path

from setuptools import find_namespace_packages, setup

HERE = Path(__file__).parent
GROUPS = sorted(p.name for p in (HERE / "conf").iterdir() if p.is_dir()
                and p.name != "__pycache__")
CODE = find_namespace_packages(include=["hipstudy", "hipstudy.*"],
                               exclude=["*.__pycache__", "hipstudy.conf", "hipstudy.conf.*",
                                        "hipstudy.studies", "hipstudy.studies.*"])

setup(
    packages=[*CODE, "hipstudy.conf", *(f"hipstudy.conf.{g}" for g in GROUPS),
              "hipstudy.studies"],
    package_dir={"hipstudy.conf": "conf", "hipstudy.studies": "studies"},
    package_data={"hipstudy.physics.data": ["*.csv"], "hipstudy.conf": ["*.yaml"],
                  **{f"hipstudy.conf.{g}": ["*.yaml"] for g in GROUPS},
                  "hipstudy.studies": ["*.yaml"]},
)
