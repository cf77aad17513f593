"""The Explicit Reference Governor as a Drake system (paper §4.2, docs/design.md)."""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_nav.geometry import ObstacleSet
from drake_nav.governor import reference_governor
from drake_nav.governor.parameters import GovernorParameters
from drake_nav.control import StabilizerGains
from drake_nav.systems.timing import UpdateLog


class ExplicitReferenceGovernor(LeafSystem):
    """Moves the applied reference q_v only as fast as the prediction says is safe.

    The update law, the field and the margins are in :mod:`drake_nav.governor`; this
    system runs :class:`~drake_nav.governor.ReferenceGovernor` every ``period`` s.
    ``follow_path``: the local goals are a planned path's waypoints, and the field acts
    only on obstacles in the way to them
    (:mod:`~drake_nav.governor.navigation_field`).

    Inputs:

    * ``pose``: the robot's pose estimate [x, y, θ] (world frame, m, rad);
    * ``local_goal``: [x, y, heading] from the waypoint selector (the heading is not
      used: q_v arrives at the goal along its direction of travel);
    * ``obstacles``: abstract :class:`~drake_nav.geometry.ObstacleSet` of *every*
      obstacle, unmodelled ones included (the governor is the layer that sees them);
    * ``position_std`` (optional, 1-vector, m): the estimate's position standard
      deviation; unconnected means 0. The obstacle and position margins grow by
      ``std_factor`` times it;
    * ``paused`` (optional, 1-vector): [1] while the mission is paused (the base's
      e-stop, a remote stop): q_v and the memory hold; unconnected means running.

    Outputs, all functions of the state (no direct feedthrough):

    * ``reference``: q_v = [x_v, y_v, θ_v], discrete state, initialised at the pose
      when the simulation is initialised;
    * ``dsm``: [Δ_T] of the applied q_v;
    * ``margins``: the raw component margins [Δp (m), Δu (m/s or rad/s, the smaller
      of the two input margins), Δo (m)], not scaled by κ; Δ_T = max(0, min(κ_p Δp,
      κ_u Δu, κ_o Δo));
    * ``stuck``: [1] while q_v makes no progress away from the goal (a local minimum:
      a goal unreachable without a planner), else [0]. The robot is kept safe either
      way;
    * ``stalled``: [1] while q_v has made no progress for ``stuck_time`` (its first
      sign, :meth:`~drake_nav.governor.ReferenceGovernor.stalled`), else [0].

    ``update_log`` (:class:`~drake_nav.systems.timing.UpdateLog`, columns
    ``("update_ms",)``): the wall time (ms) of every update that ran, a diagnostic for
    benchmarks kept outside the Context (not state: nothing the system computes reads
    it).
    """

    def __init__(self, robot, bounds_min, bounds_max, *, period: float = 1 / 40,
                 params: GovernorParameters = GovernorParameters(),
                 gains: StabilizerGains = StabilizerGains(), follow_path: bool = False):
        super().__init__()
        self.update_log = UpdateLog(("update_ms",))
        self.governor = reference_governor.ReferenceGovernor(
            robot, bounds_min, bounds_max, period=period, params=params, gains=gains,
            follow_path=follow_path)
        self._pose = self.DeclareVectorInputPort("pose", 3)
        self._goal = self.DeclareVectorInputPort("local_goal", 3)
        self._obstacles = self.DeclareAbstractInputPort(
            "obstacles", AbstractValue.Make(ObstacleSet([])))
        self._std = self.DeclareVectorInputPort("position_std", 1)
        self._paused = self.DeclareVectorInputPort("paused", 1)
        self._q_v = self.DeclareDiscreteState(3)
        initial = self.governor.initial_state(np.zeros(3), ObstacleSet([]))
        memory = self.DeclareAbstractState(AbstractValue.Make(initial))
        # Read as a plain int: pydrake converts it faster than an AbstractStateIndex,
        # and the state is read at every step (the monitor's and the outputs' reads).
        self._memory = int(memory)
        self.DeclareInitializationUnrestrictedUpdateEvent(self._initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("reference", self._q_v)
        self.DeclareVectorOutputPort("dsm", 1, self._calc_dsm,
                                     prerequisites_of_calc={self.abstract_state_ticket(
                                         memory)})
        self.DeclareVectorOutputPort("margins", 3, self._calc_margins,
                                     prerequisites_of_calc={self.abstract_state_ticket(
                                         memory)})
        self.DeclareVectorOutputPort("stuck", 1, self._calc_stuck,
                                     prerequisites_of_calc={self.abstract_state_ticket(
                                         memory)})
        self.DeclareVectorOutputPort("stalled", 1, self._calc_stalled,
                                     prerequisites_of_calc={self.abstract_state_ticket(
                                         memory), self.time_ticket()})

    def memory(self, context):
        """The :class:`~drake_nav.governor.GovernorState` in ``context``."""
        return context.get_abstract_state(self._memory).get_value()

    def _inputs(self, context):
        std = float(self._std.Eval(context)[0]) if self._std.HasValue(context) else 0.0
        return (self._pose.Eval(context), self._obstacles.Eval(context), max(0.0, std))

    def _store(self, state, memory):
        state.get_mutable_discrete_state(self._q_v).SetFromVector(memory.q_v)
        state.get_mutable_abstract_state(self._memory).set_value(memory)

    def _initialize(self, context, state):
        pose, obstacles, std = self._inputs(context)
        self._store(state, self.governor.initial_state(pose, obstacles, std, context.get_time()))

    def _update(self, context, state):
        if self._paused.HasValue(context) and self._paused.Eval(context)[0] > 0.5:
            return  # paused: q_v holds
        started, now = time.perf_counter(), context.get_time()
        pose, obstacles, std = self._inputs(context)
        memory = self.governor.update(self.memory(context), pose, self._goal.Eval(context)[:2],
                                      obstacles, std, now)
        self._store(state, memory)
        self.update_log.record(now, 1e3 * (time.perf_counter() - started))

    def _calc_dsm(self, context, output: BasicVector):
        output.SetAtIndex(0, self.memory(context).dsm)

    def _calc_margins(self, context, output: BasicVector):
        output.SetFromVector(self.memory(context).margins.as_array())

    def _calc_stuck(self, context, output: BasicVector):
        output.SetAtIndex(0, float(self.memory(context).stuck))

    def _calc_stalled(self, context, output: BasicVector):
        output.SetAtIndex(0, float(self.governor.stalled(self.memory(context),
                                                         context.get_time())))
