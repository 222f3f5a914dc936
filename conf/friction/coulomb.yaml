# Regularised Coulomb friction: mu(v) = mu_d tanh(v / v_eps); static is not used.
name: coulomb  # the option's name: a queryable column of every case
law: coulomb
static: 0.10
dynamic: 0.10
stribeck_velocity_m_s: 0.01
regularization_velocity_m_s: 0.001
