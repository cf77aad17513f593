"""One palette for every view of a run (Meshcat and the paper's figures), as RGB in [0, 1].

The paper's Fig. 9: known obstacles in dark colours, the unmodelled cylinder in orange,
the planned waypoints as blue points and the robot's trajectory as a red curve.
"""

MODELLED = (0.38, 0.44, 0.54)  # obstacles the planner knows (slate grey)
UNMODELLED = (1.00, 0.50, 0.05)  # obstacles only the governor sees (orange)
WAYPOINTS = (0.10, 0.30, 0.95)  # the planned path (blue)
TRAJECTORY = (0.85, 0.08, 0.08)  # the robot's trajectory (red)
ESTIMATE = (0.40, 0.05, 0.05)  # the trajectory the estimator believed (dark red)
REFERENCE = (0.65, 0.10, 0.80)  # the applied reference q_v (purple)
LOCAL_GOAL = (0.05, 0.65, 0.20)  # the current local goal r and the goals (green)
ROBOT = (0.98, 0.78, 0.05)  # the Husky's body (yellow)
ROBOT_HEADING = (0.05, 0.05, 0.05)  # the arrow on the body that shows its heading
BOUNDS = (0.0, 0.0, 0.0)  # the workspace bounds
INFLATED_ALPHA = 0.25  # opacity of an obstacle's inflated outline (its colour, faded)
SCAN = (0.00, 0.70, 0.85)  # the LiDAR's returns (cyan)
DETECTION = (0.90, 0.15, 0.55)  # obstacles the mapper detected (magenta)
