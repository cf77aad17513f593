"""The obstacles the stack knows: the modelled map plus what the LiDAR detected."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_nav import kernels
from drake_nav.geometry import ObstacleSet
from drake_nav.perception.lidar import LidarConfig
from drake_nav.perception.mapping import MapperSettings, ObstacleMap

#: The default delay (s) of the mapper's update after the LiDAR's scan at k·period.
DEFAULT_OFFSET = 1e-4


class ObstacleMapper(LeafSystem):
    """Folds every scan into an :class:`~drake_nav.perception.ObstacleMap` (docs/perception.md).

    ``config``: the LiDAR's :class:`~drake_nav.perception.LidarConfig`;
    ``modelled_obstacles``: the map the planner knows (list of
    :class:`~drake_nav.scenario.Obstacle`); ``robot_radius`` (m): returns closer than
    this are ignored (the robot's own disk). ``period`` (s, default the LiDAR's) and
    ``offset`` (s, default :data:`DEFAULT_OFFSET`): the periodic unrestricted update at
    offset + k·period, just after the LiDAR's scan at k·period, so it maps the fresh
    scan with the estimate of (nearly) that instant. ``settings`` overrides fields of
    :class:`~drake_nav.perception.MapperSettings`.

    Inputs: ``scan`` (B ranges, m, ``inf`` = no return, along the LiDAR's beam angles),
    ``pose`` (the estimate [x, y, θ], W), ``position_std`` (1, m) and ``heading_std``
    (1, rad), the estimate's standard deviations (optional: unconnected = 0).
    Outputs (abstract): ``obstacles``, the :class:`~drake_nav.geometry.ObstacleSet` of
    the modelled obstacles then the detections (built once per change of the
    detections, kept with the map in the state); ``detections``, the list of detected
    :class:`~drake_nav.scenario.Obstacle` (polygons, ``modelled=False``,
    ``detection_K``). The map itself is in the abstract state (:meth:`obstacle_map`).
    """

    def __init__(self, config: LidarConfig, modelled_obstacles, robot_radius: float,
                 period: float | None = None, offset: float = DEFAULT_OFFSET, **settings):
        super().__init__()
        self.config = config.check()
        self.period = config.period if period is None else float(period)
        self._angles = config.angles()
        kernels.load()  # the compiled geometry, if any, ready now
        initial = ObstacleMap(list(modelled_obstacles),
                              MapperSettings.for_lidar(config, robot_radius, **settings))
        self._scan = self.DeclareVectorInputPort("scan", len(self._angles))
        self._pose = self.DeclareVectorInputPort("pose", 3)
        self._position_std = self.DeclareVectorInputPort("position_std", 1)
        self._heading_std = self.DeclareVectorInputPort("heading_std", 1)
        self._map = self.DeclareAbstractState(AbstractValue.Make(initial))
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, offset, self._update)
        self.DeclareForcedUnrestrictedUpdateEvent(self._update)
        ticket = {self.abstract_state_ticket(self._map)}
        self.DeclareAbstractOutputPort(
            "obstacles", lambda: AbstractValue.Make(ObstacleSet([])),
            lambda context, out: out.set_value(self.obstacle_map(context).obstacle_set()),
            prerequisites_of_calc=ticket)
        self.DeclareAbstractOutputPort(
            "detections", lambda: AbstractValue.Make([]),
            lambda context, out: out.set_value(self.obstacle_map(context).obstacles()),
            prerequisites_of_calc=ticket)

    def angles(self) -> np.ndarray:
        """(B,) the beam angles the ``scan`` input is read along (body frame, rad)."""
        return self._angles

    def obstacle_map(self, context) -> ObstacleMap:
        """The current map (an immutable value)."""
        return context.get_abstract_state(self._map).get_value()

    def _update(self, context, state):
        old = self.obstacle_map(context)
        std = [float(port.Eval(context)[0]) if port.HasValue(context) else 0.0
               for port in (self._position_std, self._heading_std)]
        new = old.update(self._scan.Eval(context), self._angles, self._pose.Eval(context),
                         *std)
        if new is old:
            return EventStatus.DidNothing()
        state.get_mutable_abstract_state(self._map).set_value(new)
        return EventStatus.Succeeded()
