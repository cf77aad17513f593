"""A global planner in the diagram, as a discrete event source (docs/replanning.md)."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
import shapely
import shapely.ops
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_nav.planning import NoPathError, Path, PlanningError


@dc.dataclass(frozen=True)
class PlannerState:
    """What the planner remembers (immutable; a new value replaces it).

    ``goal`` the goal planned for; ``paths`` every path planned, in order (the last is
    the current one); ``errors`` the planning errors' messages; ``detections`` the
    detections the current path was checked against (compared by value; the
    mapper hands the same objects on until its map changes); ``blocked`` the
    message saying why ``goal`` is unreachable in the known map, or ``""``;
    ``clearance`` the current path's clearance (m, None if the planner does not say);
    ``narrowest`` the clearance that the paths to ``goal`` must exceed since the
    governor stalled on one that kept it (None: any); ``widened`` when that last
    happened (s)."""

    goal: tuple | None = None
    paths: tuple = ()
    errors: tuple = ()
    detections: tuple = ()
    blocked: str = ""
    replans: int = 0
    clearance: float | None = None
    narrowest: float | None = None
    widened: float = -np.inf

    def __deepcopy__(self, memo):
        return self  # immutable: pydrake copies abstract state at every update


class PlannerSystem(LeafSystem):
    """Plans a path when a new goal arrives, and replans when a detection blocks it.

    ``planner`` is any object with ``plan(start_xy, goal_xy) -> Path`` and
    ``with_obstacles(obstacles) -> planner`` (the same map plus run-time obstacles,
    the static part shared: :class:`~drake_nav.planning.VeshpPlanner`,
    :class:`~drake_nav.planning.StraightLinePlanner`, ...).

    Inputs:

    * ``goal`` [x, y] (world, m): the current goal;
    * ``pose`` [x, y, θ]: the robot's estimate;
    * ``start`` (optional) [x, y, θ]: where a new path starts, the governor's applied
      reference q_v (unconnected, and for the first plan: ``pose``), so the waypoint
      selector takes a new path without a jump of q_v;
    * ``detections`` (optional, abstract list of
      :class:`~drake_nav.scenario.Obstacle`): obstacles sensed at run time, which
      only grow. When they change and the remaining path (from the point of the path
      nearest ``start`` on) comes within ``blocking_radius`` (m: the robot radius plus
      the planner's narrowest clearance) of one of them, the planner replans from
      ``start`` on the map plus every detection.

    * ``stalled`` (optional) [1 or 0]: the governor has made no progress for its
      stuck time (:meth:`~drake_nav.governor.ReferenceGovernor.stalled`). With a
      planner that has ``clearances`` (widest first), ``wider_than(clearance)`` and
      ``last_clearance`` (:class:`~drake_nav.planning.FallbackPlanner`), and a path
      narrower than the widest, the planner then replans from ``start`` on the
      clearances wider than the current path's, and keeps to them for this goal (no
      path there: ``blocked``), at most once per ``stall_retry`` s: a
      path at a narrow clearance can pass where the governor's own margins (δ, the
      model margin, 3 σ of the estimate) leave it nothing (docs/design.md, "Stalled
      on a narrow path").

    Outputs: ``path`` (abstract :class:`~drake_nav.planning.Path`), the current one;
    ``blocked`` [1] while no path to the goal exists in the known map (the path is
    then ``start`` alone: the robot holds where it is), else [0].

    Checked at initialization and every ``period`` s. A planning error other than a
    missing path (e.g. the start drifted into an inflated obstacle) keeps the straight
    line to the goal (a fresh goal) or the current path (a replan), and the message
    (:meth:`errors`): the governor downstream still enforces every constraint.
    """

    def __init__(self, planner, period: float = 1 / 40, *, blocking_radius: float = 0.0,
                 stall_retry: float = 10.0):
        super().__init__()
        self.planner = planner
        self.blocking_radius = float(blocking_radius)
        self.stall_retry = float(stall_retry)
        self._goal = self.DeclareVectorInputPort("goal", 2)
        self._pose = self.DeclareVectorInputPort("pose", 3)
        self._start = self.DeclareVectorInputPort("start", 3)
        self._detections = self.DeclareAbstractInputPort("detections", AbstractValue.Make([]))
        self._stalled = self.DeclareVectorInputPort("stalled", 1)
        self._state = self.DeclareAbstractState(AbstractValue.Make(PlannerState()))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._update)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "path", lambda: AbstractValue.Make(Path(np.zeros((1, 2)))), self._calc_path,
            prerequisites_of_calc={self.all_state_ticket(), self._pose.ticket()})
        self.DeclareVectorOutputPort("blocked", 1, self._calc_blocked,
                                     prerequisites_of_calc={self.all_state_ticket()})

    # -- queries on a context -------------------------------------------------------------

    def memory(self, context) -> PlannerState:
        return context.get_abstract_state(self._state).get_value()

    def planned_paths(self, context) -> list:
        return list(self.memory(context).paths)

    def errors(self, context) -> list:
        return list(self.memory(context).errors)

    def blocked(self, context) -> str:
        """Why the current goal is unreachable in the known map, or ``""``."""
        return self.memory(context).blocked

    def pending(self, context) -> bool:
        """Whether a stalled governor may yet get going on a wider path: one is due
        (see ``stalled``), or came within the last ``stall_retry`` s (the governor's
        stuck test needs that long to see progress on it)."""
        memory, time = self.memory(context), context.get_time()
        return time - memory.widened < self.stall_retry or self._widen_due(context, memory)

    def _widen_due(self, context, memory) -> bool:
        # The memory's tests first: the stalled port is evaluated at every update.
        return (not memory.blocked and memory.clearance is not None
                and hasattr(self.planner, "wider_than")
                and memory.clearance < self.planner.clearances[0] - 1e-9
                and context.get_time() - memory.widened >= self.stall_retry
                and self._stalled.HasValue(context) and self._stalled.Eval(context)[0] > 0.5)

    # -- the update -----------------------------------------------------------------------

    def _update(self, context, state):
        memory = self.memory(context)
        goal = tuple(self._goal.Eval(context).tolist())
        detections = (tuple(self._detections.Eval(context))
                      if self._detections.HasValue(context) else ())
        if goal == memory.goal and self._widen_due(context, memory):
            start = self._start_xy(context, memory)
            memory = dc.replace(memory, narrowest=memory.clearance,
                                widened=context.get_time())
            new = self._plan(memory, goal, start, detections)
        elif goal == memory.goal and (detections == memory.detections or memory.blocked):
            return EventStatus.DidNothing()  # the map only grows: blocked stays blocked
        elif goal == memory.goal and not self._blocks(
                memory.paths[-1], self._start_xy(context, memory), detections):
            new = dc.replace(memory, detections=detections)
        else:
            new = self._plan(memory, goal, self._start_xy(context, memory), detections)
        state.get_mutable_abstract_state(self._state).set_value(new)
        return EventStatus.Succeeded()

    def _start_xy(self, context, memory) -> np.ndarray:
        """Where a new path starts, [x, y] (m): ``start``, or the estimate when that is
        unconnected or for the first plan (q_v is initialised at the estimate in the
        same initialization, perhaps after this event)."""
        use_start = self._start.HasValue(context) and memory.goal is not None
        return (self._start if use_start else self._pose).Eval(context)[:2]

    def _plan(self, memory, goal, start, detections) -> PlannerState:
        replan = goal == memory.goal
        if not replan:
            memory = dc.replace(memory, narrowest=None, widened=-np.inf)
        planner = self.planner.with_obstacles(list(detections)) if detections else self.planner
        try:
            if memory.narrowest is not None:
                planner = planner.wider_than(memory.narrowest)
            path = planner.plan(start, goal)
        except NoPathError as error:
            if memory.narrowest is not None:
                error = NoPathError(f"the governor stalled on a path keeping "
                                    f"{memory.narrowest:.3f} m, and wider: {error}")
            return dc.replace(memory, goal=goal, detections=detections,
                              paths=memory.paths + (Path(np.array([start])),),
                              blocked=f"goal {_point(goal)} is unreachable: {error}")
        except PlanningError as error:
            # A replan keeps the current path (not listed again: it was not planned
            # anew); a fresh goal falls back to the straight line.
            paths = memory.paths if replan else memory.paths + (Path(np.array([start, goal])),)
            return dc.replace(memory, goal=goal, detections=detections, paths=paths,
                              errors=memory.errors + (str(error),), blocked="")
        return dc.replace(memory, goal=goal, detections=detections,
                          paths=memory.paths + (path,), blocked="",
                          replans=memory.replans + replan,
                          clearance=getattr(planner, "last_clearance", None))

    def _blocks(self, path: Path, start, detections) -> bool:
        """Whether the part of ``path`` from its point nearest ``start`` on comes within
        ``blocking_radius`` of a detection."""
        if not detections or len(path.waypoints) < 2:
            return False
        return remaining_path_blocked(path.waypoints, start, detections,
                                      self.blocking_radius)

    def _calc_path(self, context, output):
        paths = self.memory(context).paths
        output.set_value(paths[-1] if paths else Path(self._pose.Eval(context)[None, :2]))

    def _calc_blocked(self, context, output):
        output.SetFromVector([1.0 if self.memory(context).blocked else 0.0])


#: A path the planner keeps exactly at the blocking radius (tangent to an inflated
#: detection) is not blocked by it (m).
TOUCH = 1e-6


def remaining_path_blocked(waypoints, start, obstacles, radius: float) -> bool:
    """Whether the polyline ``waypoints`` (P, 2), from its point nearest ``start`` on,
    comes closer than ``radius`` (m, less ``TOUCH``) to any of ``obstacles`` (Obstacle
    objects). The exact distance to the detections' shapes, one vectorised shapely
    call: cheaper than :func:`drake_nav.planning.path_blocked`, which inflates each
    detection as the planner does, and called whenever the detections change."""
    line = shapely.LineString(np.asarray(waypoints, float))
    remaining = shapely.ops.substring(line, line.project(shapely.Point(start)), line.length)
    shapes = [o.shape() for o in obstacles]
    return bool(np.any(shapely.distance(remaining, shapes) < radius - TOUCH))


def _point(xy) -> str:
    return f"[{xy[0]:.2f}, {xy[1]:.2f}]"
