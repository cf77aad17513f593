"""A global planner in the diagram, as a discrete event source."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_nav.planning import Path, PlanningError


class PlannerSystem(LeafSystem):
    """Plans a path whenever a new goal arrives, and only then.

    ``planner`` is any object with ``plan(start_xy, goal_xy) -> Path`` (a
    :class:`~drake_nav.planning.StraightLinePlanner`, a VESHP planner, ...).
    Inputs ``goal`` [x, y] and ``pose`` [x, y, θ] (the robot's estimate, the start of
    the new path). Output ``path``: the current :class:`~drake_nav.planning.Path`
    (abstract). The goal is checked at initialization and every ``period`` s; the
    state keeps every path planned so far (:meth:`planned_paths`).

    If the planner raises :class:`~drake_nav.planning.PlanningError` (e.g. the
    estimate has drifted into an inflated obstacle), the path falls back to the
    straight line to the goal and the error is kept (:meth:`errors`): the governor
    downstream still enforces every constraint.
    """

    def __init__(self, planner, period: float = 1 / 40):
        super().__init__()
        self.planner = planner
        self.DeclareVectorInputPort("goal", 2)
        self.DeclareVectorInputPort("pose", 3)
        # State: (goal planned for, list of paths, list of error messages).
        self._state = self.DeclareAbstractState(AbstractValue.Make((None, [], [])))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._replan)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._replan)
        self.DeclareAbstractOutputPort(
            "path", lambda: AbstractValue.Make(Path(np.zeros((1, 2)))), self._calc_path
        )

    def planned_paths(self, context) -> list:
        return context.get_abstract_state(self._state).get_value()[1]

    def errors(self, context) -> list:
        return context.get_abstract_state(self._state).get_value()[2]

    def _replan(self, context, state):
        planned_for, paths, errors = context.get_abstract_state(self._state).get_value()
        goal = self.get_input_port(0).Eval(context)
        if planned_for is not None and np.array_equal(goal, planned_for):
            return EventStatus.DidNothing()
        start = self.get_input_port(1).Eval(context)[:2]
        try:
            path = self.planner.plan(start, goal)
        except PlanningError as error:
            path, errors = Path(np.array([start, goal])), errors + [str(error)]
        state.get_mutable_abstract_state(self._state).set_value(
            (np.array(goal), paths + [path], errors)
        )
        return EventStatus.Succeeded()

    def _calc_path(self, context, output):
        paths = self.planned_paths(context)
        output.set_value(paths[-1] if paths else Path(self.get_input_port(1).Eval(context)[:2]))
