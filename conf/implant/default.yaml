# Cup (acetabular liner) radius and radial clearance; head radius = cup radius - clearance.
cup_radius_mm: 25.0
clearance_mm: 0.05
# null: a solid alumina head, mass = density * 4/3 pi R_j^3
head_mass_kg: null
