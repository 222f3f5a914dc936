# Dry CoC friction case of the paper: mu_s / mu_d = 0.15 / 0.10, Stribeck law.
law: stribeck
static: 0.15
dynamic: 0.10
stribeck_velocity_m_s: 0.01
regularization_velocity_m_s: 0.001
