# Askari et al. (2015), experiment 4: clearance. Cup radius 25 mm, radial clearance 0.1,
# 0.05, 0.02 mm, the head kept at the same place relative to the clearance (0, 0.998 c),
# dry friction. 20 cycles, last cycle kept.
description: Clearance - c = 0.1/0.05/0.02 mm at (0, 0.998 c), R_b = 25 mm, dry friction.
overrides:
  - implant.cup_radius_mm=25
  - initial=top_relative
  - friction=dry
  - solver.cycles=20
  - solver.record_cycles=1
grid:
  implant.clearance_mm: 0.1,0.05,0.02
