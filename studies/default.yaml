# The default study of a plain `hipstudy run`: one case, the paper's default configuration
# (cup radius 25 mm, clearance 0.05 mm, dry friction, head at the dome, one ISO 14242-1
# walking cycle). Command-line overrides change it; -m sweeps turn it into a grid.
description: One walking cycle of the default CoC hip (Askari et al. 2015).
overrides: []
grid: {}
