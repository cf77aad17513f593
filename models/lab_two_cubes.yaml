# Paper experiment 2 (Figs. 1, 6-8): two 0.9 m cubes inside the lab's walls; the
# goal lies behind both.
name: lab_two_cubes
robot: {model: husky_a200}
bounds: {min: [-10.0, -10.0], max: [10.0, 10.0]}
start: [0.0, 0.0, 3.14159]
goals: [[-5.5, -1.5]]
obstacles:
  - name: cube_1
    polygon: [[-2.45, -0.75], [-1.55, -0.75], [-1.55, 0.15], [-2.45, 0.15]]
  - name: cube_2
    polygon: [[-4.45, -2.05], [-3.55, -2.05], [-3.55, -1.15], [-4.45, -1.15]]
  - name: wall_south
    polygon: [[-7.2, -3.2], [1.7, -3.2], [1.7, -3.0], [-7.2, -3.0]]
  - name: wall_north
    polygon: [[-7.2, 2.5], [1.7, 2.5], [1.7, 2.7], [-7.2, 2.7]]
  - name: wall_west
    polygon: [[-7.2, -3.0], [-7.0, -3.0], [-7.0, 2.5], [-7.2, 2.5]]
  - name: wall_east
    polygon: [[1.5, -3.0], [1.7, -3.0], [1.7, 2.5], [1.5, 2.5]]
