# Frictionless contact.
name: none  # the option's name: a queryable column of every case
law: none
static: 0.0
dynamic: 0.0
stribeck_velocity_m_s: 0.01
regularization_velocity_m_s: 0.001
