# Adaptive embedded Runge-Kutta-Fehlberg 4(5), numba-compiled.
method: rkf45
rtol: 1.0e-6
atol_position_m: 1.0e-12
atol_velocity_m_s: 1.0e-8
max_step_s: 1.0e-4
min_step_s: 1.0e-15
max_steps: 50000000
# Simulated time: cycles x gait period, unless duration_s is set. 5 cycles: the first is
# the start-up transient; the stroboscopic section then repeats at solver precision, so
# the default case gets a definite response class (lambda_1 interval +-2.4 1/s).
cycles: 5
duration_s: null
# Keep only the last N gait cycles of the time series in the result (null: all), at
# their true times. The analysis (spectra, classification, Lyapunov) uses the whole run.
record_cycles: 1
sample_rate_hz: 50000.0
wall_time_limit_s: 900.0
