# Initial head-centre position relative to the cup centre, at rest.
# relative: true means x_mm and y_mm are fractions of the radial clearance.
name: centre_low  # the option's name: a queryable column of every case
x_mm: 0.0
y_mm: 0.02
vx_m_s: 0.0
vy_m_s: 0.0
relative: false
