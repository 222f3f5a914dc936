# A small demo grid: 2 cup radii x 2 friction cases over the first 0.2 s of the walking
# cycle (the first load peak), four cases; runs in well under a minute on 2 cores.
description: Cup radius 25/16 mm x dry/low friction, first 0.2 s of the ISO 14242-1 cycle.
overrides:
  - solver.duration_s=0.2
grid:
  implant.cup_radius_mm: 25,16
  friction: dry,low
