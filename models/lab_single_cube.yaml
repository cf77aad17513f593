# Paper experiment 1 (Figs. 3-5): a 0.9 m cube straight in front of the robot, the
# goal straight behind it, then back to the start. The classic local minimum of a
# governor with a radial repulsion only.
name: lab_single_cube
robot: {model: husky_a200}
bounds: {min: [-10.0, -10.0], max: [10.0, 10.0]}
start: [0.0, 0.0, 3.14159]
goals: [[-4.0, 0.0], [0.0, 0.0]]
obstacles:
  - name: cube
    polygon: [[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]]
