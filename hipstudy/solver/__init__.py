"""The solver: Butcher tableaux (data), the numba kernel, and ``simulate``: case → Dataset."""

from hipstudy.solver.integrate import Integration, integrate
from hipstudy.solver.simulate import simulate
from hipstudy.solver.tableaux import DOPRI54, RKF45, TABLEAUX, Tableau

__all__ = ["DOPRI54", "RKF45", "TABLEAUX", "Integration", "Tableau", "integrate", "simulate"]
