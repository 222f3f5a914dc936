# ISO 14242-1 walking cycle: digitised axial load (double-peak Paul curve, periodic PCHIP)
# and analytic flexion/extension theta(t) = mean + amplitude cos(2 pi t / T).
name: iso14242_1
period_s: 1.0
flexion_mean_deg: 3.5
flexion_amplitude_deg: 21.5
load_scale: 1.0
