# Lankarani & Nikravesh (1990) hysteresis-damped Hertz contact.
name: lankarani_nikravesh  # the option's name: a queryable column of every case
restitution: 0.9
# Floor on the impact velocity (penetration rate at contact onset) used in the damping term,
# so near-continuous contact does not divide by a vanishing onset speed.
impact_velocity_floor_m_s: 1.0e-4
# A trial step that enters contact deeper than this is rejected and retried smaller,
# so the impact velocity is caught at the true onset (Flores & Ambrosio 2010).
onset_tolerance_m: 1.0e-9
