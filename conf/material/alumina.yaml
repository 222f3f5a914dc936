# Alumina (head and cup), handbook values.
youngs_modulus_gpa: 380.0
poisson_ratio: 0.26
density_kg_m3: 3980.0
