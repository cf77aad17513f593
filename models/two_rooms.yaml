# Two rooms joined by a doorway (issue 5's acceptance scene): the robot starts in the
# west room and must reach a goal in the east room. The doorway in the partition wall
# is 2.2 m wide (the Husky's disk is 1.2 m across) and the straight start-goal line
# crosses it at its middle, so it is also the shortest admissible path; an unmodelled
# drum (seen only by the governor) stands on that line in the east room. The camera
# loses half of its frames; tests override the sensor to sweep the arrival probability.
name: two_rooms
robot: {model: husky_a200}
bounds: {min: [-7.0, -4.5], max: [7.0, 4.5]}
start: [-4.0, -1.5, 0.0]
goals: [[4.0, 1.5]]
obstacles:
  - name: wall_south
    polygon: [[-6.2, -3.7], [6.2, -3.7], [6.2, -3.5], [-6.2, -3.5]]
  - name: wall_north
    polygon: [[-6.2, 3.5], [6.2, 3.5], [6.2, 3.7], [-6.2, 3.7]]
  - name: wall_west
    polygon: [[-6.2, -3.5], [-6.0, -3.5], [-6.0, 3.5], [-6.2, 3.5]]
  - name: wall_east
    polygon: [[6.0, -3.5], [6.2, -3.5], [6.2, 3.5], [6.0, 3.5]]
  - name: partition_south
    polygon: [[-0.1, -3.5], [0.1, -3.5], [0.1, -1.1], [-0.1, -1.1]]
  - name: partition_north
    polygon: [[-0.1, 1.1], [0.1, 1.1], [0.1, 3.5], [-0.1, 3.5]]
  - name: drum
    cylinder: {center: [2.0, 0.75], radius: 0.3}
    modelled: false
sensor: {rate_hz: 60.0, arrival_probability: 0.5, noise_xy_m: 0.02, noise_theta_rad: 0.02}
