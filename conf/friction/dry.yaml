# Dry CoC friction case of the paper: mu_s / mu_d = 0.15 / 0.10, Stribeck law.
name: dry  # the option's name: a queryable column of every case
law: stribeck
static: 0.15
dynamic: 0.10
stribeck_velocity_m_s: 0.01
regularization_velocity_m_s: 0.001
