# A Monte Carlo sweep (docs/campaigns.md): every combination of these values runs on
# each of --runs seeds: here 3 x 2 = 6 combinations.
#   drake-nav bench montecarlo --runs 20 --sweep models/sweeps/example.yaml \
#       --results results/example.parquet
arrival_probability: [0.5, 0.2, 0.05]   # the 60 Hz pose camera's arrival probability
plant: [kinematic, realistic]
noise_xy_m: [0.02]                      # position noise (m); noise_theta_rad likewise
robot: [husky_a200]                     # the robot model the sites are generated for
# Where this build's simulate() takes them (else the sweep is refused):
# perception: [lidar, oracle]
# profile: [default]
