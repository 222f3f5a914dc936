# Alumina (head and cup), handbook values.
name: alumina  # the option's name: a queryable column of every case
youngs_modulus_gpa: 380.0
poisson_ratio: 0.26
density_kg_m3: 3980.0
