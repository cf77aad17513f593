"""Turns the navigation stack's command into the velocity command the robot receives."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, NumericParameterIndex

from drake_nav.hardware.lcmtypes import husky_command_t
from drake_nav.control.kinematics import saturate, wheel_speeds


class CommandSender(LeafSystem):
    """Re-saturates the command and holds the robot still when its pose goes silent.

    Inputs ``command`` [v, ω] requested (m/s, rad/s), ``last_valid_pose_time``
    (s, diagram clock: when the latest valid pose arrived, −∞ if none has), and two
    optional ones: ``paused`` ([1]: the mission is paused, e.g. e-stop or a remote
    stop; unconnected: running) and ``measured_twist`` [v, ω, t_arrival] (the base's
    odometry, arrived at t_arrival s on the diagram's clock, −∞ if none).

    Every ``period`` s the applied command is latched into the state: the requested
    one saturated at the robot's limits — or zero if paused, if the request is not
    finite, or (the watchdog holds) if the latest valid pose arrived more than
    ``timeout − period`` s ago (``timeout``: ``robot.command_timeout`` unless given).
    The latched command stays in force for one period, so no command is in force more
    than ``timeout`` after the last valid pose. The watchdog holds from the start until
    the first valid pose, and releases as soon as poses return.

    Outputs: ``velocity`` (the measured twist while one arrived within ``timeout``,
    else the latched [v, ω]: what the estimator predicts with), ``wheel_speeds``
    [φ̇_r, φ̇_l] (rad/s) of it, and ``command_message`` (abstract ``husky_command_t``: the latched
    command,
    stamped with the latch time on the robot's clock, utime = (t + clock_offset)·1e6;
    see :meth:`set_clock_offset`; zero as soon as ``paused``, even before the next
    latch), which an ``LcmPublisherSystem`` sends.
    """

    def __init__(self, robot, period: float = 1 / 40, timeout: float | None = None):
        super().__init__()
        self.robot = robot
        self.period = float(period)
        self.timeout = float(robot.command_timeout if timeout is None else timeout)
        self.DeclareVectorInputPort("command", 2)
        self.DeclareVectorInputPort("last_valid_pose_time", 1)
        self._paused = self.DeclareVectorInputPort("paused", 1)
        self._twist = self.DeclareVectorInputPort("measured_twist", 3)
        self._clock_offset = self.DeclareNumericParameter(BasicVector([0.0]))
        # State: the applied [v, ω] and the time it was latched.
        self._latched = self.DeclareDiscreteState(3)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._latch)
        self.DeclareVectorOutputPort(
            "velocity", 2, lambda context, out: out.SetFromVector(self._applied(context)),
            prerequisites_of_calc={self.discrete_state_ticket(self._latched),
                                   self._twist.ticket(), self.time_ticket()})
        self.DeclareVectorOutputPort(
            "wheel_speeds", 2,
            lambda context, out: out.SetFromVector(
                wheel_speeds(self.robot, *self._applied(context))),
            prerequisites_of_calc={self.discrete_state_ticket(self._latched),
                                   self._twist.ticket(), self.time_ticket()})
        self.DeclareAbstractOutputPort(
            "command_message", lambda: AbstractValue.Make(husky_command_t()),
            self._calc_message,
            prerequisites_of_calc={self.discrete_state_ticket(self._latched),
                                   self._paused.ticket(),
                                   self.numeric_parameter_ticket(NumericParameterIndex(self._clock_offset))})

    def set_clock_offset(self, context, offset_s: float) -> None:
        """Stamps commands with utime = (t + ``offset_s``)·1e6 in this context."""
        context.get_mutable_numeric_parameter(self._clock_offset).SetAtIndex(0, offset_s)

    def watchdog_holds(self, context) -> bool:
        """True if a command latched now would be zero for lack of a recent valid pose."""
        silence = context.get_time() - self.get_input_port(1).Eval(context)[0]
        return not silence <= self.timeout - self.period

    def paused(self, context) -> bool:
        """True if the ``paused`` input holds (unconnected: running)."""
        return self._paused.HasValue(context) and self._paused.Eval(context)[0] > 0.5

    def _applied(self, context) -> np.ndarray:
        if self._twist.HasValue(context):
            v, omega, arrived = self._twist.Eval(context)
            if context.get_time() - arrived <= self.timeout:
                return np.array([v, omega])
        return context.get_discrete_state(self._latched).value()[:2]

    def _latch(self, context, discrete_state):
        requested = self.get_input_port(0).Eval(context)
        if (self.watchdog_holds(context) or self.paused(context)
                or not np.all(np.isfinite(requested))):
            applied = np.zeros(2)
        else:
            applied = saturate(self.robot, *requested)
        discrete_state.get_mutable_vector(self._latched).SetFromVector(
            [*applied, context.get_time()])

    def _calc_message(self, context, output):
        v, omega, latched_at = context.get_discrete_state(self._latched).value()
        if self.paused(context):
            v = omega = 0.0
        offset = context.get_numeric_parameter(self._clock_offset).GetAtIndex(0)
        message = husky_command_t()
        message.utime = round((latched_at + offset) * 1e6)
        message.v, message.omega = float(v), float(omega)
        output.set_value(message)
