# User-supplied profile: CSV with columns "time [s]", "f_x [N]", "f_y [N]", "omega [rad/s]".
name: csv
path: ???
# true: the table is one cycle, repeated with period = its time span.
periodic: true
