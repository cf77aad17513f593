# A cluttered construction site (paper Fig. 9 and Table 1): a foundation wall and a
# scaffold wall that the straight line crosses, a shipping container, pallets, a rebar
# stack and a column. Straight start-goal distance 15.52 m; the shortest admissible
# path around the modelled obstacles (robot radius 0.6 m) is about 21.8 m. The
# unmodelled cylinder (a concrete bucket) sits on that shortest path: only the
# governor sees it. Passages are at least 1.5 m wide where the robot (1.2 m) may pass
# (the bucket leaves 1.5 m to pallets_b, 2.2 m to the rebar stack; 2.5 m between the
# container and the scaffold wall); the rebar stack and the scaffold wall, 0.5 m
# apart, form one barrier.
name: construction_site
robot: {model: husky_a200}
bounds: {min: [-10.0, -10.0], max: [10.0, 10.0]}
start: [-8.0, -6.0, 0.0]
goals: [[7.0, -2.0]]
obstacles:
  - name: foundation_wall
    polygon: [[-4.3, -10.0], [-4.0, -10.0], [-4.0, 1.8], [-4.3, 1.8]]
  - name: scaffold_wall
    polygon: [[3.5, -1.0], [3.8, -1.0], [3.8, 10.0], [3.5, 10.0]]
  - name: container
    polygon: [[-1.2, -8.5], [4.0, -5.5], [2.8, -3.42], [-2.4, -6.42]]
  - name: pallets_a
    polygon: [[-8.2, -2.0], [-7.0, -2.0], [-7.0, -1.0], [-8.2, -1.0]]
  - name: pallets_b
    polygon: [[-1.5, 2.6], [-0.3, 2.6], [-0.3, 3.6], [-1.5, 3.6]]
  - name: rebar_stack
    polygon: [[1.0, -0.2], [3.0, -0.2], [3.0, 0.6], [1.0, 0.6]]
  - name: column
    cylinder: {center: [-6.5, 4.0], radius: 0.4}
  - name: concrete_bucket
    cylinder: {center: [-1.5, 0.8], radius: 0.3}
    modelled: false
