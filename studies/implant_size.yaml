# Askari et al. (2015), experiment 1: implant size. Cup radius 25, 20, 16, 14 mm at a
# radial clearance of 0.05 mm, head at the dome (0, 0.0499) mm, dry friction.
# 20 ISO 14242-1 cycles so the response class rests on a 20-point stroboscopic section
# and the Lyapunov exponent on 20 s; the store keeps the last cycle's time series.
description: Implant size - cup radius 25/20/16/14 mm, c = 0.05 mm, dry friction, head at the dome.
overrides:
  - implant.clearance_mm=0.05
  - initial=top
  - friction=dry
  - solver.cycles=20
  - solver.record_cycles=1
grid:
  implant.cup_radius_mm: 25,20,16,14
