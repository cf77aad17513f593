"""The Husky on LCM, as a station with the simulated station's ports (docs/hardware.md)."""

from __future__ import annotations

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem, LcmPublisherSystem

from drake_nav.hardware.command_sender import CommandSender
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t, husky_status_t, husky_stop_t
from drake_nav.hardware.mission_status import MissionStatus
from drake_nav.hardware.pose_receiver import MessageCounts, PoseReceiver
from drake_nav.hardware.subscriber import MakeTolerantSubscriber

#: drake_nav -> robot: ``husky_command_t``, every ``publish_period``.
COMMAND_CHANNEL = "HUSKY_COMMAND"
#: robot -> drake_nav: ``husky_pose_t``, at the robot's rate.
POSE_CHANNEL = "HUSKY_POSE"
#: robot -> drake_nav: ``husky_status_t`` (e-stop, lockout, battery).
STATUS_CHANNEL = "HUSKY_STATUS"
#: laptop -> drake_nav: ``husky_stop_t``, a remote stop (and its release).
STOP_CHANNEL = "HUSKY_STOP"
#: The bridge's watchdog (s): zero command once no valid pose has arrived for this
#: long, and poses older than this are stale; the robot's ``command_timeout`` if shorter.
WATCHDOG_TIMEOUT = 0.25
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
                "pose_measurement_covariance": 9, "paused": 1}


class HuskyLcmBridge(Diagram):
    """The robot over LCM: publishes velocity commands, receives poses.

    ``lcm`` is a ``DrakeLcmInterface`` (``DrakeLcm("memq://")`` in tests); the bridge
    pumps it (an ``LcmInterfaceSystem``), so every subscriber on it is served.

    Input ``command`` [v, ω] (m/s, rad/s), before saturation. Outputs ``pose``,
    ``pose_measurement``, ``pose_measurement_covariance`` (see
    :class:`~drake_nav.hardware.pose_receiver.PoseReceiver`), ``velocity`` and
    ``wheel_speeds`` (see :class:`~drake_nav.hardware.command_sender.CommandSender`;
    the measured twist when the poses carry a fresh one), ``paused`` and
    ``base_status`` (see :class:`~drake_nav.hardware.mission_status.MissionStatus`):
    the command latched and published every ``publish_period`` s on
    ``command_channel``, saturated at the robot's limits, zero while paused (the
    base's e-stop or lockout on ``STATUS_CHANNEL``, a remote stop on ``STOP_CHANNEL``)
    or while no valid pose has arrived for min(``robot.command_timeout``,
    :data:`WATCHDOG_TIMEOUT`) s. Poses on ``pose_channel`` that are not finite, out of
    order, stale, from the future, not in ``frame`` (if given) or not a
    ``husky_pose_t`` at all are dropped and counted (:meth:`message_counts`).

    Subsystems: ``lcm_interface``, ``pose_subscriber``, ``pose_receiver``,
    ``status_subscriber``, ``stop_subscriber``, ``mission_status``,
    ``command_sender``, ``command_publisher``.
    """

    def __init__(self, robot, lcm, *, initial_pose=(0.0, 0.0, 0.0),
                 publish_period: float = PUBLISH_PERIOD, poll_period: float = POLL_PERIOD,
                 command_channel: str = COMMAND_CHANNEL, pose_channel: str = POSE_CHANNEL,
                 status_channel: str = STATUS_CHANNEL, stop_channel: str = STOP_CHANNEL,
                 frame: str | None = None):
        super().__init__()
        timeout = min(robot.command_timeout, WATCHDOG_TIMEOUT)
        builder = DiagramBuilder()
        builder.AddNamedSystem("lcm_interface", LcmInterfaceSystem(lcm))
        subscriber = builder.AddNamedSystem(
            "pose_subscriber", MakeTolerantSubscriber(pose_channel, husky_pose_t, lcm))
        receiver = builder.AddNamedSystem("pose_receiver", PoseReceiver(
            initial_pose, max_age=timeout, poll_period=poll_period, frame=frame))
        status = builder.AddNamedSystem("mission_status", MissionStatus())
        for name, channel, lcm_type in (("status", status_channel, husky_status_t),
                                        ("stop", stop_channel, husky_stop_t)):
            builder.Connect(builder.AddNamedSystem(
                f"{name}_subscriber", MakeTolerantSubscriber(channel, lcm_type, lcm)
            ).get_output_port(), status.GetInputPort(f"{name}_message"))
        sender = builder.AddNamedSystem("command_sender",
                                        CommandSender(robot, publish_period, timeout))
        builder.Connect(status.GetOutputPort("paused"), sender.GetInputPort("paused"))
        builder.Connect(receiver.GetOutputPort("measured_twist"),
                        sender.GetInputPort("measured_twist"))
        publisher = builder.AddNamedSystem("command_publisher", LcmPublisherSystem.Make(
            command_channel, husky_command_t, lcm, publish_period=publish_period,
            publish_offset=PUBLISH_DELAY))
        builder.Connect(subscriber.get_output_port(), receiver.GetInputPort("pose_message"))
        builder.Connect(receiver.GetOutputPort("last_valid_pose_time"),
                        sender.GetInputPort("last_valid_pose_time"))
        builder.Connect(sender.GetOutputPort("command_message"), publisher.get_input_port())
        builder.ExportInput(sender.GetInputPort("command"), "command")
        for name in (*OUTPUT_PORTS, "base_status"):
            source = (sender if name in ("velocity", "wheel_speeds") else
                      status if name in ("paused", "base_status") else receiver)
            builder.ExportOutput(source.GetOutputPort(name), name)
        builder.BuildInto(self)
        self.set_name("station")
        self._receiver, self._sender, self._status = receiver, sender, status

    def message_counts(self, root_context) -> MessageCounts:
        """What became of the pose messages so far (``root_context``: any context
        that contains this bridge's)."""
        return self._receiver.counts(self._receiver.GetMyContextFromRoot(root_context))

    def paused(self, root_context) -> bool:
        """True while the mission is paused (e-stop, lockout or a remote stop)."""
        return self._sender.paused(self._sender.GetMyContextFromRoot(root_context))

    def watchdog_holds(self, root_context) -> bool:
        """True if a command latched now would be zero for lack of a valid pose."""
        return self._sender.watchdog_holds(self._sender.GetMyContextFromRoot(root_context))

    def set_clock_offset(self, root_context, offset_s: float) -> None:
        """The robot's clock minus the diagram's (s): on hardware, the Unix time at which
        the diagram's clock read 0; 0 (the default) when the robot stamps messages
        with the diagram's clock."""
        for system in (self._receiver, self._sender):
            system.set_clock_offset(system.GetMyMutableContextFromRoot(root_context), offset_s)
