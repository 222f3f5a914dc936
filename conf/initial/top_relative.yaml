# Near the dome at 0.998 of the clearance, for clearance sweeps.
name: top_relative  # the option's name: a queryable column of every case
x_mm: 0.0
y_mm: 0.998
vx_m_s: 0.0
vy_m_s: 0.0
relative: true
