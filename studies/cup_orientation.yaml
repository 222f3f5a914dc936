# Spatial model (SPEC §10): where does the head reach the rim, and does it squeak there?
# Cup inclination 30-65 deg x anteversion 0-30 deg (Murray 1993 radiographic) x ISO 14242-4
# microseparation 0 / 0.5 / 1 mm, the paper's implant (25 mm cup, 50 um clearance,
# alumina, dry friction), 160 deg coverage with a 1 mm rim fillet. 3 gait cycles: the
# first is the start-up transient, the section of the other two decides periodicity; the
# store keeps the last cycle. 96 cases, 14 min on 2 workers (849 s, idle machine, 2026-12-25).
# analysis.lyapunov_rtol 1e-4, not the default 1e-5: on a 1 mm microseparation case
# (50/0/1, 3 cycles, no Floquet block) 1e-5 took 7.8x the steps of 1e-4 (15.7 M against
# 2.0 M accepted, 155 s against 19 s) and moved lambda_1 from -3.006 to -3.055 1/s, inside
# its +-40 1/s interval; with the Floquet block that case passed solver.wall_time_limit_s.
# On 45/10/0 (one cycle) 1e-5 took 1.13x the steps: -0.832 +- 4.4 against -0.833 +- 4.2.
description: Cup orientation - inclination 30..65 x anteversion 0..30 deg x microseparation 0/0.5/1 mm, spatial model, 3 cycles.
overrides:
  - model=spatial
  - implant.cup_radius_mm=25
  - implant.clearance_mm=0.05
  - friction=dry
  - initial=top
  - solver.cycles=3
  - solver.record_cycles=1
  - analysis.section_cycles=2
  - analysis.lyapunov_rtol=1e-4
grid:
  implant.inclination_deg: 30,35,40,45,50,55,60,65
  implant.anteversion_deg: 0,10,20,30
  gait.microseparation_mm: 0,0.5,1
