# ISO 14242-1 walking cycle: digitised axial load (double-peak Paul curve, periodic PCHIP)
# and analytic flexion/extension theta(t) = mean + amplitude cos(2 pi t / T).
name: iso14242_1
period_s: 1.0
flexion_mean_deg: 3.5
flexion_amplitude_deg: 21.5
load_scale: 1.0
# Swing-phase minimum of the axial load [N]; null: the table's 300 N (x load_scale). The
# load is mapped affinely between it and the 3000 N peaks.
swing_load_n: null
