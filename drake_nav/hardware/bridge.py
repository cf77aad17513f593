"""The Husky on LCM, as a station with the simulated station's ports (SPEC §8)."""

from __future__ import annotations

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem

from drake_nav.hardware.command_sender import CommandSender
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t
from drake_nav.hardware.pose_receiver import MessageCounts, PoseReceiver
from drake_nav.hardware.subscriber import MakeTolerantSubscriber

#: drake_nav -> robot: ``husky_command_t``, every ``publish_period``.
COMMAND_CHANNEL = "HUSKY_COMMAND"
#: robot -> drake_nav: ``husky_pose_t``, at the robot's rate.
POSE_CHANNEL = "HUSKY_POSE"
#: 40 Hz, the control rate: the navigation stack updates every 1/40 s.
PUBLISH_PERIOD = 1 / 40
#: Pose messages are polled at 200 Hz, so that a 60 Hz camera's are seen one by one.
POLL_PERIOD = 1 / 200
#: A command is published this long after it is latched, so that it is the one
#: latched at this period's tick (Drake publishes before it updates at a tick).
PUBLISH_DELAY = 1e-3
#: The station's ports, the same for the simulated station.
INPUT_PORTS = {"command": 2}
OUTPUT_PORTS = {"pose": 3, "velocity": 2, "wheel_speeds": 2, "pose_measurement": 5,
                "pose_measurement_covariance": 9}


class HuskyLcmBridge(Diagram):
    """The robot over LCM: publishes velocity commands, receives poses.

    ``lcm`` is a ``DrakeLcmInterface`` (``DrakeLcm("memq://")`` in tests); the bridge
    pumps it (an ``LcmInterfaceSystem``), so every subscriber on it is served.

    Input ``command`` [v, ω] (m/s, rad/s), before saturation. Outputs ``pose``,
    ``pose_measurement``, ``pose_measurement_covariance`` (see
    :class:`~drake_nav.hardware.pose_receiver.PoseReceiver`), ``velocity`` and
    ``wheel_speeds`` (see :class:`~drake_nav.hardware.command_sender.CommandSender`):
    the command latched and published every ``publish_period`` s on
    ``command_channel``, saturated at the robot's limits, zero while no valid pose has
    arrived for ``robot.command_timeout`` s. Poses on ``pose_channel`` that are not
    finite, out of order, stale, from the future or not a ``husky_pose_t`` at all are
    dropped and counted (:meth:`message_counts`).

    Subsystems: ``lcm_interface``, ``pose_subscriber``, ``pose_receiver``,
    ``command_sender``, ``command_publisher``.
    """

    def __init__(self, robot, lcm, *, initial_pose=(0.0, 0.0, 0.0),
                 publish_period: float = PUBLISH_PERIOD, poll_period: float = POLL_PERIOD,
                 command_channel: str = COMMAND_CHANNEL, pose_channel: str = POSE_CHANNEL):
        super().__init__()
        builder = DiagramBuilder()
        builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
        subscriber = builder.AddNamedSystem(
            "pose_subscriber", MakeTolerantSubscriber(pose_channel, husky_pose_t, lcm))
        receiver = builder.AddNamedSystem("pose_receiver", PoseReceiver(
            initial_pose, max_age=robot.command_timeout, poll_period=poll_period))
        sender = builder.AddNamedSystem("command_sender", CommandSender(robot, publish_period))
        publisher = builder.AddNamedSystem("command_publisher", LcmPublisherSystem.Make(
            command_channel, husky_command_t, lcm, publish_period=publish_period,
            publish_offset=PUBLISH_DELAY))
        builder.Connect(subscriber.get_output_port(), receiver.GetInputPort("pose_message"))
        builder.Connect(receiver.GetOutputPort("last_valid_pose_time"),
                        sender.GetInputPort("last_valid_pose_time"))
        builder.Connect(sender.GetOutputPort("command_message"), publisher.get_input_port())
        builder.ExportInput(sender.GetInputPort("command"), "command")
        for name in OUTPUT_PORTS:
            source = sender if name in ("velocity", "wheel_speeds") else receiver
            builder.ExportOutput(source.GetOutputPort(name), name)
        builder.BuildInto(self)
        self.set_name("station")
        self._receiver, self._sender = receiver, sender

    def message_counts(self, root_context) -> MessageCounts:
        """What became of the pose messages so far (``root_context``: any context
        that contains this bridge's)."""
        return self._receiver.counts(self._receiver.GetMyContextFromRoot(root_context))

    def watchdog_holds(self, root_context) -> bool:
        """True if a command latched now would be zero for lack of a valid pose."""
        return self._sender.watchdog_holds(self._sender.GetMyContextFromRoot(root_context))

    def set_clock_offset(self, root_context, offset_s: float) -> None:
        """The robot's clock minus the diagram's (s): on hardware, the Unix time at which
        the diagram's clock read 0; 0 (the default) when the robot stamps messages
        with the diagram's clock."""
        for system in (self._receiver, self._sender):
            system.set_clock_offset(system.GetMyMutableContextFromRoot(root_context), offset_s)
