# Squeak spectrum of the head acceleration, stick/slip and response classification.
band_hz: [300.0, 10000.0]
n_peaks: 5
prominence_db: 10.0
# null: the friction regularisation velocity
stick_threshold_m_s: null
# Two-trajectory largest Lyapunov exponent (a twin simulation); costs one more simulation.
lyapunov: true
lyapunov_interval_s: 0.005
lyapunov_perturbation_m: 1.0e-10
