# How a scenario is simulated (drake_nav.simulation_config.SimulationConfig; docs/design.md,
# "Configuration"): the defaults, written out. `drake-nav simulate --config FILE` reads a
# file like this one; omitted keys keep these values.
random_seed: 0          # the pose sensor's noise and drops, the LiDAR's noise
plant: kinematic        # kinematic (eq. 7) or realistic (velocity lag, acceleration limits)
perception: null        # lidar or oracle; null: lidar in simulation, oracle on hardware
log_period: 0.01        # s, the referee's loggers
lcm_url: null           # null: memq:// for the fake Husky loopback, LCM's default on the robot
simulator:              # pydrake SimulatorConfig, applied with ApplySimulatorConfig
  integration_scheme: runge_kutta2
  max_step_size: 0.01   # s
  accuracy: 0.0001      # unused by runge_kutta2 (fixed steps)
  use_error_control: false
  start_time: 0.0       # must be 0
  target_realtime_rate: 0.0   # 0: as fast as possible
  publish_every_time_step: false
