"""Feeds a path to the local controller one waypoint at a time (SPEC §7)."""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_nav.geometry import ObstacleSet
from drake_nav.planning import Path

#: The rejoin point after skipped waypoints has this many times the blocked clearance.
REJOIN_FACTOR = 2.0
#: The segment is searched for it every this many metres.
REJOIN_STEP = 0.05


class WaypointSelector(LeafSystem):
    """Passes one waypoint of the current path at a time as the local goal r.

    Inputs ``path`` (abstract :class:`~drake_nav.planning.Path`) and ``tracked_pose``
    [x, y, θ]: the applied reference q_v for a governed robot, the robot itself for an
    ungoverned one. Every ``period`` s it advances to the next waypoint when the
    tracked position is within ``tolerance`` (m) of the current one or, with
    ``pass_plane``, when it has passed the waypoint's bisector plane (the line through
    the waypoint that halves the turn between the segments arriving and leaving,
    crossed in the direction of travel): a reference held off a waypoint (by an
    unmodelled obstacle on it) goes on along the path as soon as it is abreast of it,
    without turning back to it. The last waypoint is the goal and is held. A new path
    resets it to the path's first waypoint after the start.

    Optional input ``obstacles`` (abstract :class:`~drake_nav.geometry.ObstacleSet`,
    every obstacle, unmodelled ones included) with ``blocked_clearance`` = (radius,
    clearance) (m): an intermediate waypoint where a disk of that radius has less than
    that clearance — an unmodelled obstacle dropped onto the path, which the planner
    did not see — cannot be reached, and is skipped. The local goal is then the
    *rejoin point*: the first point of the segment that leaves the last skipped
    waypoint with ``REJOIN_FACTOR`` times that clearance (else that segment's end),
    passed like a waypoint (within the tolerance, or past the line through it across
    the segment); the governor goes round the obstacle to it. Heading for the next
    waypoint itself instead would cut the path's corner, through whatever modelled
    obstacle the path went round there. The planner keeps its waypoints farther than
    the clearance from the modelled obstacles, so only unmodelled ones make it skip.

    Output ``local_goal`` [x, y, θ]: the waypoint, and the heading θ of the path
    segment that arrives at it (rad, world frame; the tracked heading if the path has
    no segment of non-zero length).
    """

    def __init__(self, tolerance: float, period: float = 1 / 40, *, pass_plane: bool = False,
                 blocked_clearance: tuple | None = None):
        super().__init__()
        self.tolerance = float(tolerance)
        self.pass_plane = bool(pass_plane)
        self.blocked_clearance = blocked_clearance
        # (waypoints, obstacles, blocked flags) of the last check, recomputed only for
        # other waypoints (by value: the state's path is a copy after each update) or
        # another obstacle set (immutable: pydrake's copies of it are the set itself),
        # not every period: a clearance query costs ~0.1 ms, a third of a governor update.
        self._blocked_memo = (None, None, None)
        self._path_port = self.DeclareAbstractInputPort(
            "path", AbstractValue.Make(Path(np.zeros((1, 2))))
        )
        self.DeclareVectorInputPort("tracked_pose", 3)
        self._obstacles = self.DeclareAbstractInputPort(
            "obstacles", AbstractValue.Make(ObstacleSet([])))
        # State: (path, index of the current waypoint, rejoin point before it or None).
        self._state = self.DeclareAbstractState(
            AbstractValue.Make((Path(np.zeros((1, 2))), 0, None)))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("local_goal", 3, self._calc_local_goal)

    def current(self, context) -> tuple[Path, int]:
        """(path, index of the current waypoint)."""
        return context.get_abstract_state(self._state).get_value()[:2]

    def rejoin(self, context):
        """The rejoin point [x, y] the local goal stands at (before the current
        waypoint), or None."""
        return context.get_abstract_state(self._state).get_value()[2]

    def _update(self, context, state):
        path, index, rejoin = context.get_abstract_state(self._state).get_value()
        new_path = self._path_port.Eval(context)
        before, changed = (index, rejoin), new_path != path
        waypoints = new_path.waypoints if changed else path.waypoints
        last = len(waypoints) - 1
        if changed:
            path, index, rejoin = new_path, min(1, last), None
        else:
            tracked = self.get_input_port(1).Eval(context)[:2]
            if rejoin is not None:
                if self._passed(tracked, rejoin, waypoints[index] - rejoin):
                    rejoin = None
            elif index < last and self._reached(waypoints, index, tracked):
                index += 1
        if index < last and rejoin is None:
            blocked = self._blocked(context, waypoints)
            if blocked is not None and blocked[index]:
                while index < last and blocked[index]:
                    index += 1
                rejoin = self._rejoin_point(context, waypoints[index - 1], waypoints[index])
        if not changed and (index, rejoin) == before:
            return EventStatus.DidNothing()
        state.get_mutable_abstract_state(self._state).set_value((path, index, rejoin))
        return EventStatus.Succeeded()

    def _blocked(self, context, waypoints):
        """(P,) whether the ``blocked_clearance`` disk at each waypoint has less than
        its clearance, or None without obstacles."""
        if self.blocked_clearance is None or not self._obstacles.HasValue(context):
            return None
        obstacles = self._obstacles.Eval(context)
        memo_waypoints, memo_obstacles, blocked = self._blocked_memo
        same = memo_waypoints is not None and np.array_equal(waypoints, memo_waypoints)
        if not same or obstacles is not memo_obstacles:
            clearance = self._clearance(context, waypoints)
            blocked = None if clearance is None else clearance < self.blocked_clearance[1]
            self._blocked_memo = (waypoints, obstacles, blocked)
        return blocked

    def _clearance(self, context, points):
        """(P,) clearance (m) of the ``blocked_clearance`` disk at each point, or None
        without obstacles."""
        if self.blocked_clearance is None or not self._obstacles.HasValue(context):
            return None
        obstacles = self._obstacles.Eval(context)
        if not len(obstacles):
            return None
        return obstacles.clearance(points, self.blocked_clearance[0])

    def _rejoin_point(self, context, a, b):
        """The first point from ``a`` to ``b`` (every 5 cm) with ``REJOIN_FACTOR`` times
        the blocked clearance, or None (then ``b`` itself is the goal)."""
        steps = max(1, int(np.ceil(np.hypot(*(b - a)) / REJOIN_STEP)))
        points = a + np.linspace(0.0, 1.0, steps + 1)[1:-1, None] * (b - a)
        if not len(points):
            return None
        clear = np.flatnonzero(self._clearance(context, points)
                               >= REJOIN_FACTOR * self.blocked_clearance[1])
        return tuple(float(c) for c in points[clear[0]]) if clear.size else None

    @staticmethod
    def _passed(tracked, point, direction) -> bool:
        """Whether ``tracked`` has passed the line through ``point`` across
        ``direction`` (or ``point`` is the waypoint itself)."""
        return bool(float((tracked - np.asarray(point)) @ direction) >= 0.0)

    def _reached(self, waypoints, index, tracked) -> bool:
        """Whether the tracked position has reached waypoint ``index`` (an
        intermediate one): within the tolerance, or past its bisector plane."""
        offset = tracked - waypoints[index]
        if np.hypot(*offset) <= self.tolerance:
            return True
        if not self.pass_plane:
            return False
        normal = (_direction(waypoints[index] - waypoints[index - 1])
                  + _direction(waypoints[index + 1] - waypoints[index]))
        return bool(normal.any()) and float(offset @ normal) >= 0.0

    def _calc_local_goal(self, context, output):
        path, index = self.current(context)
        rejoin = self.rejoin(context)
        waypoints = path.waypoints
        heading = self.get_input_port(1).Eval(context)[2]  # no segment: keep heading
        for k in range(index, 0, -1):  # the last segment of non-zero length up to here
            dx, dy = waypoints[k] - waypoints[k - 1]
            if dx or dy:
                heading = math.atan2(dy, dx)
                break
        output.SetFromVector([*(waypoints[index] if rejoin is None else rejoin), heading])


def _direction(vector) -> np.ndarray:
    """The unit vector along ``vector`` (zero for a zero vector)."""
    norm = np.hypot(*vector)
    return vector / norm if norm > 0 else np.zeros(2)
