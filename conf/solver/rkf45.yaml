# Adaptive embedded Runge-Kutta-Fehlberg 4(5), numba-compiled.
method: rkf45
rtol: 1.0e-6
atol_position_m: 1.0e-12
atol_velocity_m_s: 1.0e-8
max_step_s: 1.0e-4
min_step_s: 1.0e-15
max_steps: 50000000
# Simulated time: cycles x gait period, unless duration_s is set.
cycles: 1
duration_s: null
# Keep only the last N gait cycles of the time series in the result (null: all). The
# analysis (spectra, classification, Lyapunov) always uses the whole run.
record_cycles: null
sample_rate_hz: 50000.0
wall_time_limit_s: 900.0
