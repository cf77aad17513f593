"""The mission: the scenario's goals, visited in order."""

import math

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem


class GoalSequencer(LeafSystem):
    """Holds the mission's goals (K, 2) (world frame, m) and the index of the current one.

    Input ``pose`` [x, y, θ] (the robot's estimate). Every ``period`` s the index advances
    when the robot is within ``tolerance`` (m) of the current goal. Outputs ``goal``
    [x, y] (the current goal; the last one once all are reached) and ``goals_reached``
    [k]. :meth:`mission_complete` tells a monitor when every goal is reached.
    """

    def __init__(self, goals, tolerance: float, period: float = 1 / 40):
        super().__init__()
        self.goals = np.array(goals, dtype=float).reshape(-1, 2)
        self.tolerance = float(tolerance)
        self._pose = self.DeclareVectorInputPort("pose", 3)
        self._index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._advance)
        self.DeclareVectorOutputPort("goal", 2, self._calc_goal,
                                     prerequisites_of_calc={self.discrete_state_ticket(self._index)})
        self.DeclareStateOutputPort("goals_reached", self._index)

    def goals_reached(self, context) -> int:
        return int(context.get_discrete_state_vector()[0])  # the only group: the index

    def mission_complete(self, context) -> bool:
        return self.goals_reached(context) >= len(self.goals)

    def _advance(self, context, discrete_state):
        k = self.goals_reached(context)
        if k >= len(self.goals):
            return EventStatus.DidNothing()
        offset = self._pose.Eval(context)[:2] - self.goals[k]
        if math.sqrt(offset.dot(offset)) <= self.tolerance:  # np.linalg.norm's arithmetic
            discrete_state.get_mutable_vector(self._index).SetAtIndex(0, k + 1)
            return EventStatus.Succeeded()
        return EventStatus.DidNothing()

    def _calc_goal(self, context, output):
        k = min(self.goals_reached(context), len(self.goals) - 1)
        output.SetFromVector(self.goals[k])
