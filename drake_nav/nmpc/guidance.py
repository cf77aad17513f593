"""Where the NMPC heads when an obstacle its planner did not plan round is in the way.

The NMPC's cost pulls the robot straight at its local goal r (the planned path's
waypoint). The planner plans round the obstacles of its map only; an obstacle the NMPC
avoids but the planner did not know (``modelled`` False: with ``--perception oracle``
an unmodelled obstacle, which the campaign's sites drop on the path; with the laser a
detection the planner has not replanned round yet) can then stand
between the robot and r, and the short-horizon problem has its optimum in front of it:
the robot stops there for good (Monte Carlo sites 1 and 3), or r lies inside the
obstacle's clearance and can never be reached.

The governed stack meets the same obstacle with its navigation field, which engages
only an obstacle that is not in the planner's map and is in the straight way to r
(:mod:`drake_nav.governor.navigation_field`). :class:`Guidance` is the NMPC's
counterpart, with the NMPC's own knowledge: when such an obstacle comes closer to the
straight way from the robot to r than the NMPC's clearance d, the NMPC heads instead for
the point ``lookahead`` metres along the shortest path from the robot to the mission's
goal (the planned path's end) in the map of every obstacle it avoids (VESHP, inflated by
the robot radius plus the NMPC's safety margin). Otherwise r is kept: a path the
planner planned round every obstacle in the way is followed exactly as before.
"""

from __future__ import annotations

import numpy as np

from drake_nav.geometry import ObstacleSet
from drake_nav.planning import PlanningError, VeshpPlanner


class Guidance:
    """``obstacles``: every obstacle the NMPC avoids (``modelled`` flags as in the
    scenario); ``bounds`` the workspace; ``radius`` (m) the robot's; ``clearance`` d
    (m) the NMPC's distance from the robot's centre to every obstacle at its nodes;
    ``margin`` (m) beyond the radius by which the guiding map inflates the obstacles;
    ``lookahead`` (m) how far along the guiding path the NMPC heads."""

    def __init__(self, obstacles, bounds, radius: float, clearance: float, margin: float,
                 lookahead: float):
        self.bounds = bounds
        self.radius, self.clearance = float(radius), float(clearance)
        self.margin, self.lookahead = float(margin), float(lookahead)
        self.obstacles = None
        self.set_obstacles(obstacles)

    def set_obstacles(self, obstacles) -> None:
        """Replaces the obstacles the NMPC avoids (the list the stack knows now)."""
        obstacles = list(obstacles)
        if obstacles == self.obstacles:
            return
        self.obstacles = obstacles
        self._unplanned = ObstacleSet([o for o in obstacles if not getattr(o, "modelled", True)])
        self._planner = None  # built when first needed

    def in_the_way(self, start, goal) -> bool:
        """Whether an obstacle the planner did not know comes closer than d to the
        segment from ``start`` to ``goal`` ([x, y], m)."""
        s = self._unplanned
        if not len(s):
            return False
        x0, y0, x1, y1 = float(start[0]), float(start[1]), float(goal[0]), float(goal[1])
        near = s.near((min(x0, x1), min(y0, y1)), (max(x0, x1), max(y0, y1)), self.clearance)
        return any(s.segment_distance(x0, y0, x1, y1, int(i)) < self.clearance for i in near)

    def target(self, pose, local_goal, path) -> np.ndarray:
        """[x, y]: ``local_goal`` unless :meth:`in_the_way`, else the point
        ``lookahead`` m along the guiding path from ``pose`` to ``path``'s end (the
        local goal if there is none)."""
        goal = np.asarray(local_goal, float)[:2]
        if path is None or not self.in_the_way(pose, goal):
            return goal
        try:
            guide = self._guide().plan(np.asarray(pose, float)[:2],
                                       np.asarray(path.waypoints, float)[-1])
        except PlanningError:
            return goal
        return along(guide.waypoints, self.lookahead)

    def _guide(self) -> VeshpPlanner:
        if self._planner is None:
            snap = 2.0 * (self.clearance - self.radius)  # a start a little inside
            self._planner = VeshpPlanner.from_obstacles(
                self.obstacles, self.bounds.min, self.bounds.max,
                self.radius + self.margin).with_snap(snap)
        return self._planner


def along(waypoints, distance: float) -> np.ndarray:
    """The point ``distance`` (m) along the polyline ``waypoints`` (P, 2) from its first
    point (its last point if it is shorter)."""
    w = np.asarray(waypoints, float).reshape(-1, 2)
    lengths = np.linalg.norm(np.diff(w, axis=0), axis=1)
    for k, length in enumerate(lengths):
        if distance <= length and length > 0:
            return w[k] + (w[k + 1] - w[k]) * (distance / length)
        distance -= length
    return w[-1].copy()
