# Not in the paper: where does a hip start to squeak? Dynamic friction mu_d from 0.0001
# to 0.3 with mu_s = 1.5 mu_d (zipped: one axis), x clearance 0.1 / 0.05 / 0.02 mm with
# the head at (0, 0.998 c). Dry CoC is 0.7-1.0, lubricated ~0.06 (Walter et al. 2008);
# the critical squeak friction factor is 0.29-0.39 (Fan et al. 2013).
description: Friction map - mu_d 0.0001..0.3 (mu_s = 1.5 mu_d) x clearance 0.1/0.05/0.02 mm.
overrides:
  - implant.cup_radius_mm=25
  - initial=top_relative
  - friction=dry
  - solver.cycles=20
  - solver.record_cycles=1
grid:
  friction.dynamic: 0.0001,0.001,0.01,0.03,0.06,0.1,0.15,0.2,0.3
  friction.static: 0.00015,0.0015,0.015,0.045,0.09,0.15,0.225,0.3,0.45
  implant.clearance_mm: 0.1,0.05,0.02
zip:
  friction_level: [friction.dynamic, friction.static]
