"""Feeds a path to the local controller one waypoint at a time (docs/design.md)."""

from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_nav.planning import Path


class Selection(NamedTuple):
    """The selector's state: the path and the index of its current waypoint."""

    path: Path
    index: int

    def __deepcopy__(self, memo) -> "Selection":
        return self  # immutable: pydrake copies abstract state at every update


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
    resets it to the path's first waypoint after the start that is farther than
    ``skip_radius`` (m) from the start (else its last): for a governed robot the
    stabilizer's terminal-zone radius ρ_stop, the finest step the robot can be steered
    by. A path replanned from q_v where a detection grew into the planner's clearance
    starts with a hop of a centimetre or so out of it, often sideways; a set-point that
    close beside the robot asks for a turn rate the prediction refuses, and q_v could
    never reach it (docs/design.md, "Waypoint selector").

    Output ``local_goal`` [x, y, θ]: the waypoint, and the heading θ of the path
    segment that arrives at it (rad, world frame; the tracked heading if the path has
    no segment of non-zero length).
    """

    def __init__(self, tolerance: float, period: float = 1 / 40, *, pass_plane: bool = False,
                 skip_radius: float = 0.0):
        super().__init__()
        self.tolerance = float(tolerance)
        self.pass_plane = bool(pass_plane)
        self.skip_radius = float(skip_radius)
        self._path_port = self.DeclareAbstractInputPort(
            "path", AbstractValue.Make(Path(np.zeros((1, 2))))
        )
        self._tracked = self.DeclareVectorInputPort("tracked_pose", 3)
        self._state = self.DeclareAbstractState(
            AbstractValue.Make(Selection(Path(np.zeros((1, 2))), 0)))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "local_goal", 3, self._calc_local_goal,
            prerequisites_of_calc={self.abstract_state_ticket(self._state), self._tracked.ticket()})

    def current(self, context) -> Selection:
        """(path, index of the current waypoint)."""
        return context.get_abstract_state(self._state).get_value()

    def _update(self, context, state):
        path, index = context.get_abstract_state(self._state).get_value()
        new_path = self._path_port.Eval(context)
        if new_path != path:
            path, index = new_path, self._first(new_path.waypoints)
        elif index < len(path.waypoints) - 1 and self._reached(
                path, index, self._tracked.Eval(context)[:2]):
            index += 1
        else:
            return EventStatus.DidNothing()
        state.get_mutable_abstract_state(self._state).set_value(Selection(path, index))
        return EventStatus.Succeeded()

    def _first(self, waypoints) -> int:
        """The index of a new path's first waypoint after the start farther than
        ``skip_radius`` from it (the last if none is)."""
        far = np.hypot(*(waypoints[1:] - waypoints[0]).T) > self.skip_radius
        return 1 + int(np.argmax(far)) if far.any() else len(waypoints) - 1

    def _reached(self, path, index, tracked) -> bool:
        """Whether the tracked position has reached waypoint ``index`` (an
        intermediate one): within the tolerance, or past its bisector plane."""
        offset = tracked - path.waypoints[index]
        if np.hypot(*offset.tolist()) <= self.tolerance:
            return True
        if not self.pass_plane:
            return False
        normal = path.bisectors[index - 1]
        return any(normal.tolist()) and float(offset @ normal) >= 0.0

    def _calc_local_goal(self, context, output):
        path, index = self.current(context)
        heading = path.arrival_headings[index]
        if heading is None:  # no segment: keep heading
            heading = self._tracked.Eval(context)[2]
        output.SetFromVector([*path.waypoints[index].tolist(), heading])

