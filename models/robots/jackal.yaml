# Clearpath Jackal, the BARN challenge's robot (docs/design.md).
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
# Governor parameters for the Jackal in BARN (drake_nav.governor.GovernorParameters;
# the rest are the paper's defaults, as for the Husky). BARN's passages leave only
# 3-5 cm per side of the 0.333 m disk, so every clearance budget is scaled down
# (delta < delta_m < eps* < eps still holds): the planner's path keeps delta_m + 1 cm
# (2.5 cm; the cruise clearance delta + 1.2 / kappa_o is smaller), and the prediction keeps
# delta + 1.5 sigma of the estimate (5 mm + 1 cm with the perfect sensor's EKF) from
# the exact cylinders. The speed near obstacles is kappa_o times what is left (a few
# mm in the tightest gaps), so kappa_o is large: every step of q_v is still checked
# by the prediction, kappa_o only sets how far q_v may try to go per step (measured
# on the 8 slowest dev worlds: kappa_o = 3 crawls at 3 cm/s, 40 gives a mean metric
# of 0.46, 100 of 0.49). kappa_u = 2 raises the cruise speed to
# kappa_u (1 - 0.1) 2 / (1 + kappa_u) = 1.2 m/s for BARN's metric.
governor:
  obstacle_margin: 0.005  # delta (m), the prediction's clearance (paper's Husky: 0.05)
  cancellation: 0.015     # delta_m (m): a gap passes with 1.5 cm per side
  std_factor: 1.5         # margins grow by 1.5 sigma of the estimate (default 3)
  vortex: 0.35            # eps* (m)
  influence: 0.5          # eps (m): BARN's cylinders are ~0.5 m apart
  kappa_u: 2.0
  kappa_o: 100.0          # (m/s per m of clearance margin)
# Stabilizer gains for the Jackal (the paper's are k1 = 0.8, k2 = 2.5, k3 = 3 for the
# Husky). At the 1.2 m/s cruise the robot lags rho = v / k1 behind q_v: 1.5 m with
# k1 = 0.8, which cuts BARN's arcs (the inflated cylinders, R ~ 0.36 m) by
# rho^2 / (8 R) ~ 0.8 m where 1-3 cm are free, so the governor had to wait at every
# arc; k1 = 3 makes it 0.4 m. k3 = 0.5 weights the final heading less, so the robot
# heads for q_v instead of swinging out to arrive along theta_v. Measured on the 8
# slowest dev worlds: mean metric 0.19 -> 0.46 (k3 = 3: 0.34). Any positive gains
# keep V' = -k1 rho^2 cos^2(alpha) - k2 alpha^2 <= 0.
stabilizer:
  k1: 3.0
  k3: 0.5
# The front laser of the BARN challenge's Jackal (Xiao et al., "Autonomous Ground
# Navigation in Highly Constrained Spaces: Lessons Learned From the BARN Challenge at
# ICRA 2022"): a SICK TiM571 (data sheet: 270 degrees, 0.33-degree resolution, 0.05-25 m,
# 15 Hz, statistical error 20 mm at 1 sigma). 270 / 0.3333 gives 811 beams.
lidar:
  fov_deg: 270.0
  resolution_deg: 0.3333
  range_max: 25.0          # (m)
  range_min: 0.05          # (m)
  rate_hz: 15.0
  noise_m: 0.02            # (m, 1 sigma)
