# Clearpath Husky A200, the paper's robot (docs/design.md, paper §5).
name: husky_a200
footprint: [0.99, 0.67]    # length x width (m)
radius: 0.60               # circumscribed radius of the footprint (m): the collision disk
v_max: 1.0                 # |v| <= v_max (m/s)
omega_max: 2.0             # |omega| <= omega_max (rad/s)
wheel_radius: 0.1651       # (m)
track: 0.555               # effective wheel separation (m)
command_timeout: 0.25      # the Husky driver drops commands older than this (s)
accel_max: 3.0             # (m/s^2), the realistic plant only
alpha_max: 6.0             # (rad/s^2), the realistic plant only
velocity_lag: 0.1          # time constant of the base's velocity response (s), assumed
# The governor keeps the paper's parameters, plus a robustness margin for the base's
# velocity lag (2 tau^2 k1 2 v_lim = 2.9 cm, drake_nav/governor/safety_margin.py).
governor:
  model_margin: 0.03       # (m)
# The planar laser (drake_nav.perception.LidarConfig): a 270-degree scanner on the top
# plate, 0.5-degree beams (541), 20 m, 20 Hz, 1 cm (1 sigma) range noise.
lidar:
  fov_deg: 270.0
  resolution_deg: 0.5
  range_max: 20.0          # (m)
  rate_hz: 20.0
  noise_m: 0.01            # (m, 1 sigma)
