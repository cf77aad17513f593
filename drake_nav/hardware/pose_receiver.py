"""Turns the pose messages of the robot into the station's pose ports, dropping bad ones."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from drake_nav.hardware.lcmtypes import husky_pose_t
from drake_nav.hardware.subscriber import UndecodableMessage
from drake_nav.control import wrap_angle


@dc.dataclass(frozen=True)
class MessageCounts:
    """What became of the pose messages the bridge has seen.

    ``received`` every new message; of those, ``accepted`` (valid, used as the pose),
    ``invalid`` (the message's ``valid`` flag is false: forwarded on
    ``pose_measurement`` with valid = 0, not used as the pose) and the dropped ones:
    ``non_finite`` (a NaN or infinite field), ``out_of_order`` (measured no later than
    the last forwarded sample: reordered or repeated), ``stale`` (measured more than
    ``max_age`` before it arrived) and ``future`` (measured more than ``max_age`` after
    it arrived: the two clocks disagree), ``undecodable`` (bytes that are not a
    ``husky_pose_t``: see :mod:`drake_nav.hardware.subscriber`) and ``wrong_frame``
    (not in the mission's frame).
    """

    received: int = 0
    accepted: int = 0
    invalid: int = 0
    non_finite: int = 0
    out_of_order: int = 0
    stale: int = 0
    future: int = 0
    undecodable: int = 0
    wrong_frame: int = 0

    @property
    def dropped(self) -> int:
        return (self.non_finite + self.out_of_order + self.stale + self.future
                + self.undecodable + self.wrong_frame)


_COUNT_NAMES = tuple(f.name for f in dc.fields(MessageCounts))


#: The ``valid`` entry of an undecodable message's fields (a real message's is 0 or 1),
#: and of a message in another frame.
UNDECODABLE = -1.0
WRONG_FRAME = -2.0
FIELD_COUNT = 18


def message_fields(message: husky_pose_t | UndecodableMessage, frame: str | None = None
                   ) -> np.ndarray:
    """The message as 18 numbers: utime (µs), x, y, θ, covariance (9), valid, seq,
    twist_valid, v, ω; for an :class:`UndecodableMessage`, its size and checksum, NaNs
    and valid = UNDECODABLE. If ``frame`` is given and the message is in another
    frame, valid = WRONG_FRAME."""
    if isinstance(message, UndecodableMessage):
        return np.r_[message.size, message.checksum, np.full(11, np.nan), UNDECODABLE,
                     np.full(4, np.nan)]
    valid = WRONG_FRAME if frame is not None and message.frame != frame else float(message.valid)
    twist = [message.v, message.omega] if message.twist_valid else [0.0, 0.0]
    return np.array([message.utime, message.x, message.y, message.theta,
                     *message.covariance, valid, message.seq, float(message.twist_valid),
                     *twist], dtype=float)


class PoseReceiver(LeafSystem):
    """Checks every pose message and keeps the latest good pose.

    Input ``pose_message``: the latest ``husky_pose_t`` (abstract, from an
    ``LcmSubscriberSystem``; an :class:`~drake_nav.hardware.subscriber.UndecodableMessage`
    is counted and dropped, as is a pose not in ``frame``, if given). Every ``poll_period`` s, if
    the message differs from the
    one seen last (an exact repeat is not a new message), it is checked in order —
    finite fields, measured after the last forwarded sample, measured within
    ``max_age`` (s) of its arrival — and counted (:class:`MessageCounts`).

    Times: a message's ``utime`` (µs) is on the robot's clock; the diagram's clock is
    t = utime · 1e-6 − ``clock_offset`` (s), a numeric parameter (default 0: the
    robot stamps with the diagram's clock, as the fake Husky does; on hardware the
    Unix time at which the diagram's clock read 0, see :meth:`set_clock_offset`).
    The arrival time is the diagram time of the poll that saw the message.

    Outputs (state):

    * ``pose`` [x, y, θ] (m, rad, world frame): the latest accepted valid pose
      (``initial_pose`` until one arrives). θ is unwrapped against the previous
      sample, so it is continuous like the simulated plant's.
    * ``pose_measurement`` [x, y, θ, t_measured, valid]: the latest forwarded sample
      (valid or flagged invalid; dropped messages never appear); t_measured is −∞
      and valid 0 until the first sample.
    * ``pose_measurement_covariance``: its 3×3 covariance of [x, y, θ], row-major.
    * ``last_valid_pose_time``: the arrival time of the latest valid pose (−∞ before).
    * ``measured_twist`` [v, ω, t_arrival]: the base's measured twist (m/s, rad/s,
      base frame) of the latest accepted pose that had one, and its arrival time (−∞
      before).
    """

    def __init__(self, initial_pose=(0.0, 0.0, 0.0), *, max_age: float = 0.25,
                 poll_period: float = 1 / 200, frame: str | None = None):
        super().__init__()
        self.max_age = float(max_age)
        self.frame = frame
        initial_pose = np.asarray(initial_pose, dtype=float)
        self._message_port = self.DeclareAbstractInputPort(
            "pose_message", AbstractValue.Make(husky_pose_t()))
        self._clock_offset = self.DeclareNumericParameter(BasicVector([0.0]))
        self._pose = self.DeclareDiscreteState(initial_pose)
        self._measurement = self.DeclareDiscreteState(
            np.concatenate([initial_pose, [-math.inf, 0.0]]))
        self._covariance = self.DeclareDiscreteState(9)
        self._last_valid = self.DeclareDiscreteState([-math.inf])
        self._last_message = self.DeclareDiscreteState(message_fields(husky_pose_t(), frame))
        self._twist = self.DeclareDiscreteState([0.0, 0.0, -math.inf])
        self._counts = self.DeclareDiscreteState(len(_COUNT_NAMES))
        self.DeclarePeriodicDiscreteUpdateEvent(poll_period, 0.0, self._receive)
        self.DeclareStateOutputPort("pose", self._pose)
        self.DeclareStateOutputPort("pose_measurement", self._measurement)
        self.DeclareStateOutputPort("pose_measurement_covariance", self._covariance)
        self.DeclareStateOutputPort("last_valid_pose_time", self._last_valid)
        self.DeclareStateOutputPort("measured_twist", self._twist)

    def set_clock_offset(self, context, offset_s: float) -> None:
        """Sets t = utime · 1e-6 − ``offset_s`` (s) for this context."""
        context.get_mutable_numeric_parameter(self._clock_offset).SetAtIndex(0, offset_s)

    def counts(self, context) -> MessageCounts:
        values = context.get_discrete_state(self._counts).value()
        return MessageCounts(*(int(n) for n in values))

    def _receive(self, context, discrete_state):
        fields = message_fields(self._message_port.Eval(context), self.frame)
        last = context.get_discrete_state(self._last_message).value()
        if np.array_equal(fields, last, equal_nan=True):
            return EventStatus.DidNothing()
        discrete_state.get_mutable_vector(self._last_message).SetFromVector(fields)
        verdict = self._check(context, fields)
        counts = discrete_state.get_mutable_vector(self._counts)
        for name in ("received", verdict):
            index = _COUNT_NAMES.index(name)
            counts.SetAtIndex(index, counts.GetAtIndex(index) + 1)
        if verdict in ("accepted", "invalid"):
            self._forward(context, discrete_state, fields, valid=verdict == "accepted")
        return EventStatus.Succeeded()

    def _measured_time(self, context, utime: float) -> float:
        return utime * 1e-6 - context.get_numeric_parameter(self._clock_offset).GetAtIndex(0)

    def _check(self, context, fields) -> str:
        """The :class:`MessageCounts` field this message counts under."""
        if fields[13] == UNDECODABLE:
            return "undecodable"
        if fields[13] == WRONG_FRAME:
            return "wrong_frame"
        if not np.all(np.isfinite(fields)):
            return "non_finite"
        measured = self._measured_time(context, fields[0])
        if measured <= context.get_discrete_state(self._measurement).GetAtIndex(3):
            return "out_of_order"
        age = context.get_time() - measured
        if age > self.max_age:
            return "stale"
        if -age > self.max_age:
            return "future"
        return "accepted" if fields[13] else "invalid"

    def _forward(self, context, discrete_state, fields, *, valid: bool):
        x, y, theta = fields[1:4]
        previous = context.get_discrete_state(self._pose).value()
        theta = previous[2] + wrap_angle(theta - previous[2])
        measured = self._measured_time(context, fields[0])
        discrete_state.get_mutable_vector(self._measurement).SetFromVector(
            [x, y, theta, measured, float(valid)])
        discrete_state.get_mutable_vector(self._covariance).SetFromVector(fields[4:13])
        if valid:
            discrete_state.get_mutable_vector(self._pose).SetFromVector([x, y, theta])
            discrete_state.get_mutable_vector(self._last_valid).SetAtIndex(0, context.get_time())
            if fields[15]:
                discrete_state.get_mutable_vector(self._twist).SetFromVector(
                    [fields[16], fields[17], context.get_time()])
