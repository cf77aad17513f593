# Clearpath Jackal, the BARN challenge's robot (SPEC §2).
# omega_max: the Jackal's driver accepts up to 4 rad/s, but 2 rad/s is chosen here, as for
# the Husky: at the 2 m/s top speed it bounds the lateral acceleration v*omega to 4 m/s^2,
# which the skid-steer base tracks without slipping in BARN's 0.7 m gaps.
name: jackal
footprint: [0.508, 0.430]  # length x width (m)
radius: 0.333              # circumscribed radius of the footprint (m)
v_max: 2.0                 # (m/s)
omega_max: 2.0             # (rad/s), see above
wheel_radius: 0.098        # (m)
track: 0.37                # (m)
command_timeout: 0.25      # (s)
accel_max: 4.0             # (m/s^2), assumed; the realistic plant only
alpha_max: 8.0             # (rad/s^2), assumed; the realistic plant only
velocity_lag: 0.1          # (s), assumed
