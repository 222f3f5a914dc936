# Squeak spectrum of the head acceleration, stick/slip and response classification.
band_hz: [300.0, 10000.0]
n_peaks: 5
prominence_db: 10.0
# Smallest RMS amplitude of a squeak peak [m/s^2] (0: every prominent peak). Prominence is
# relative: without a floor, frictionless walking reports its numerical noise as squeaks
# (2e-4 m/s^2 at 5.9 kHz, or a 2.7e-6 m/s^2 comb when the tangent equations set the steps).
# A 1e-3 m/s^2 tone is inaudible up to 3.3 kHz even radiated as a plane wave at the ear
# (2 pi f x 20 uPa / 413 Pa s/m). The weakest real line in reports/ is 1.4e-3 m/s^2
# (mu_d 1e-4, 0.02 mm: the friction map); the dry squeak is 152 m/s^2.
squeak_floor_m_s2: 1.0e-3
# null: the friction regularisation velocity
stick_threshold_m_s: null
# Lyapunov exponents from the tangent-linear equations, integrated in the kernel on the
# simulation's own steps (Benettin; saltation at contact onsets). ~1.4x the simulation.
lyapunov: true
lyapunov_interval_s: 0.005
# Relative local-error tolerance of the tangent vectors in the step-size control (they
# share the reference's steps; null: solver.rtol). Against a finite-difference monodromy
# (ln|mu_max| = -3.448 per cycle, friction=low): 1e-4 gave lambda_1 = -3.24 +- 0.19 1/s
# (the interval misses it), 1e-5 -3.39 +- 0.16, 1e-6 -3.42 +- 0.16. Steps over the plain
# run: +2 / +12 / +42 % (default case), +12 / +49 / +123 % (friction=low, 10 cycles).
lyapunov_rtol: 1.0e-5
# 1: the largest exponent only; up to 4 (the spectrum of x, y, vx, vy; QR renormalisation)
lyapunov_exponents: 1
# Not averaged: the first gait cycle when >= 3 cycles are simulated, else this fraction.
lyapunov_transient_fraction: 0.1
# Batch means for the 95 % confidence interval of the largest exponent (whole gait cycles
# per batch when >= 3 cycles are simulated).
lyapunov_batches: 10
# Tangent maps (monodromy matrices) of the last N gait cycles: Floquet multipliers of
# period 1 ... N. 0: none.
floquet_cycles: 1
# Stroboscopic section: (x, y, vx, vy) at t = nT for the last N gait cycles, NaN-padded.
section_cycles: 20
