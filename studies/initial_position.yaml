# Askari et al. (2015), experiment 2: initial head position. Cup radius 25 mm, the four
# initial positions top (0, 0.0499), top_offset (0.01, 0.0489), centre_low (0, 0.02) and
# side (0.0489, 0.01) mm, dry friction. 20 cycles, last cycle kept (see implant_size).
description: Initial head position - top / top_offset / centre_low / side, R_b = 25 mm, dry friction.
overrides:
  - implant.cup_radius_mm=25
  - implant.clearance_mm=0.05
  - friction=dry
  - solver.cycles=20
  - solver.record_cycles=1
grid:
  initial: top,top_offset,centre_low,side
