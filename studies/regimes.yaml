# Where, if anywhere, does the planar model leave periodicity? The inputs that could make
# it irregular: friction (mu_s = 1.5 mu_d, zipped), clearance, the swing-phase load down
# to near 0 N (where the head can leave the cup wall and impact again) and restitution.
# 10 gait cycles per case: the first is the start-up transient, the section of the other
# nine decides (it repeats at solver precision within 2-3 cycles when the motion is
# periodic); the store keeps the last cycle. 36 cases.
description: Regimes - mu_d 0.01/0.1/0.3 x clearance 0.05/0.02 mm x swing load 300/30/3 N x restitution 0.9/0.6, 10 cycles.
overrides:
  - implant.cup_radius_mm=25
  - initial=top_relative
  - friction=dry
  - solver.cycles=10
  - solver.record_cycles=1
  - analysis.section_cycles=9
grid:
  friction.dynamic: 0.01,0.1,0.3
  friction.static: 0.015,0.15,0.45
  implant.clearance_mm: 0.05,0.02
  gait.swing_load_n: 300,30,3
  contact.restitution: 0.9,0.6
zip:
  friction_level: [friction.dynamic, friction.static]
