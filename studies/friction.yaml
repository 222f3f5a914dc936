# Askari et al. (2015), experiment 3: friction. Cup radius 25 mm, head at the dome,
# dry (mu_s/mu_d = 0.15/0.10) vs low (0.00015/0.0001). 20 cycles, last cycle kept.
description: Friction - dry (0.15/0.10) vs low (0.00015/0.0001), R_b = 25 mm, head at the dome.
overrides:
  - implant.cup_radius_mm=25
  - implant.clearance_mm=0.05
  - initial=top
  - solver.cycles=20
  - solver.record_cycles=1
grid:
  friction: dry,low
