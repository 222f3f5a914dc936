"""Reports of study stores: figures (matplotlib), ``index.html``, ``report.md``, ``summary.csv``.

Public entry: :func:`build_report`.
"""

from hipstudy.report.build import build_report

__all__ = ["build_report"]
