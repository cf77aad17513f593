# Clearpath Husky A200 on the Clearpath ROS 2 driver (clearpath_control a200 control.yaml,
# diff_drive_controller "platform_velocity_controller"): the base's own limits, so the
# governor plans with what the base will do. Select with `robot: {model: husky_a200_ros2}`.
name: husky_a200_ros2
footprint: [0.99, 0.67]    # length x width (m)
radius: 0.60               # circumscribed radius of the footprint (m): the collision disk
v_max: 1.0                 # linear.x.max_velocity (m/s)
omega_max: 1.0             # angular.z.max_velocity (rad/s)
wheel_radius: 0.1651       # (m)
track: 0.555               # wheel_separation (m); the controller multiplies it by 1.875 for skid
command_timeout: 0.5       # cmd_vel_timeout (s); drake_nav's own watchdog stays 0.25 s
accel_max: 1.0             # linear.x.max_acceleration (m/s^2)
alpha_max: 1.0             # angular.z.max_acceleration (rad/s^2)
velocity_lag: 0.1          # time constant of the wheels' velocity response (s), assumed
# The base's acceleration limits ramp a step of 0.45 m/s over 0.45 s: the governor's
# robustness margin for the realistic plant (drake_nav/governor/safety_margin.py).
governor:
  model_margin: 0.03       # (m)
