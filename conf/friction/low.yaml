# Low-friction case of the paper: 1000x lower than dry, Stribeck law.
name: low  # the option's name: a queryable column of every case
law: stribeck
static: 0.00015
dynamic: 0.0001
stribeck_velocity_m_s: 0.01
regularization_velocity_m_s: 0.001
