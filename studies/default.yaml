# The default study of a plain `hipstudy run`: one case, the paper's default configuration
# (cup radius 25 mm, clearance 0.05 mm, dry friction, head at the dome, five ISO 14242-1
# walking cycles: conf/solver/rkf45.yaml). Command-line overrides change it; -m sweeps turn
# it into a grid.
description: The default CoC hip (Askari et al. 2015), five ISO 14242-1 walking cycles unless
  the command line says otherwise (see the parameters).
overrides: []
grid: {}
