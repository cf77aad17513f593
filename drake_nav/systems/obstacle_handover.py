"""The obstacles only the governor knew, handed to the planner when it is stuck."""

import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem


class ObstacleHandover(LeafSystem):
    """Hands the planner ``obstacles`` once the governor reports ``stalled``
    (docs/design.md, "Stuck: the planner is told").

    With the ``oracle`` perception the governor knows the unmodelled obstacles from
    t = 0 and the planner does not (the paper's assumption). Where one closes the
    planned way with its neighbours, the field's local detour ends in a pocket, where
    the governor makes no progress; the planner then replans round them from q_v, as
    it does round the laser's detections.

    Input ``stalled`` [1] (the governor's: no progress for its ``stuck_time``, the
    first sign of ``stuck``). Output ``detections`` (abstract list of
    :class:`~drake_nav.scenario.Obstacle`): empty until the first update (every
    ``period`` s) that reads ``stalled`` set, ``obstacles`` from then on (once: the map
    only grows). :meth:`pending` tells a monitor whether a stuck governor may still get
    a new path."""

    def __init__(self, obstacles, period: float = 1 / 40):
        super().__init__()
        self.obstacles = list(obstacles)
        self.period = float(period)
        self._stalled = self.DeclareVectorInputPort("stalled", 1)
        # The time of the handover (s), NaN before it.
        self._handed = self.DeclareDiscreteState([math.nan])
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "detections", lambda: AbstractValue.Make([]), self._calc_detections,
            prerequisites_of_calc={self.discrete_state_ticket(self._handed)})

    def handed_over_at(self, context) -> float:
        """When the obstacles were handed over (s), NaN before."""
        return context.get_discrete_state(self._handed).GetAtIndex(0)

    def pending(self, context) -> bool:
        """Whether the governor may yet get a new path: not handed over, or handed over
        within the last four periods (the planner, the waypoint selector and the
        governor each take one update to pass a new path on, and one spare)."""
        handed = self.handed_over_at(context)
        return math.isnan(handed) or context.get_time() - handed < 4 * self.period

    def _update(self, context, discrete_state):
        if not math.isnan(self.handed_over_at(context)) or self._stalled.Eval(context)[0] < 0.5:
            return EventStatus.DidNothing()
        discrete_state.get_mutable_vector(self._handed).SetAtIndex(0, context.get_time())
        return EventStatus.Succeeded()

    def _calc_detections(self, context, output):
        output.set_value([] if math.isnan(self.handed_over_at(context)) else self.obstacles)
