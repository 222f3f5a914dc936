# Constant load and no rotation (omega = 0), for validation.
name: constant
period_s: 1.0
load_n: 3000.0
load_x_n: 0.0
