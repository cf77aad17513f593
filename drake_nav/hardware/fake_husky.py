"""A stand-in for the real Husky behind the same LCM channels (docs/hardware.md).

It listens to ``HUSKY_COMMAND`` as the Husky's driver does (commands older than the
driver's timeout, non-finite or undecodable ones are dropped: the robot stops), moves
as the unicycle model, and publishes ``HUSKY_POSE`` as a camera-based localisation
would: at the sensor rate, with Gaussian noise and Bernoulli drops (drawn as the
simulated :class:`~drake_nav.estimation.PoseSensor` draws them), in the ``site`` frame
and with the measured twist, optionally late (a localisation latency with jitter). It
publishes ``HUSKY_STATUS`` as the Clearpath base does, with e-stops and lockouts at
given times (the base then stops by itself). Messages are stamped with the diagram's
clock (utime = t · 1e6), so the bridge it talks to keeps its default clock offset 0.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem

from drake_nav.estimation.pose_sensor import draw_pose_sample, measurement_covariance
from drake_nav.hardware.bridge import COMMAND_CHANNEL, POSE_CHANNEL, STATUS_CHANNEL
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t, husky_status_t
from drake_nav.hardware.subscriber import MakeTolerantSubscriber
from drake_nav.options import check_choice, check_nonnegative, check_seed
from drake_nav.scenario import SensorConfig
from drake_nav.systems import LaggedUnicyclePlant, UnicyclePlant

#: The fake's plants, as ``--plant`` names them (diagrams.station.PLANTS).
PLANTS = {"kinematic": UnicyclePlant, "realistic": LaggedUnicyclePlant}
#: The jitter of a late pose, as a fraction of its latency: uniform in [0, 0.2 latency].
JITTER_FRACTION = 0.2
#: How often the fake's late poses are sent, and its status (s).
SEND_PERIOD = 1 / 200
STATUS_PERIOD = 0.1

#: The sensor when the scenario has none: the paper's 60 Hz camera, losing one
#: sample in five, 1 cm and 0.01 rad of noise (the example of docs/scenarios.md).
DEFAULT_SENSOR = SensorConfig(rate_hz=60.0, arrival_probability=0.8, noise_xy_m=0.01,
                              noise_theta_rad=0.01)


class DriverCommand(LeafSystem):
    """The Husky driver's view of the command channel.

    Input ``command_message`` (abstract ``husky_command_t``, stamped on the diagram's
    clock). Output ``command`` [v, ω]: the message's, while it is at most ``timeout``
    s old (and not from the future) and finite; zero otherwise, as the driver stops
    the robot — also for bytes that are not a command
    (:class:`~drake_nav.hardware.subscriber.UndecodableMessage`), and while the
    optional input ``motors_disabled`` is [1] (e-stop or lockout). (Before the first
    message the subscriber holds a zero command.)
    """

    def __init__(self, timeout: float):
        super().__init__()
        self.timeout = float(timeout)
        self.DeclareAbstractInputPort("command_message", AbstractValue.Make(husky_command_t()))
        self.DeclareVectorInputPort("motors_disabled", 1)
        self.DeclareVectorOutputPort("command", 2, self._calc_command)

    def _calc_command(self, context, output):
        message = self.get_input_port(0).Eval(context)
        usable = isinstance(message, husky_command_t) and math.isfinite(
            message.v) and math.isfinite(message.omega)
        fresh = usable and 0.0 <= context.get_time() - message.utime * 1e-6 <= self.timeout
        stopped = self.get_input_port(1).HasValue(context) and self.get_input_port(1).Eval(
            context)[0] > 0.5
        output.SetFromVector([message.v, message.omega] if fresh and not stopped else [0.0, 0.0])


class PosePublisher(LeafSystem):
    """A localisation source: publishes the noisy pose on LCM at the sensor's rate.

    Input ``pose`` [x, y, θ] (the true pose). At every sample time t_k = k / rate it
    publishes sample k of :func:`~drake_nav.estimation.pose_sensor.draw_pose_sample`
    (the pose with the sensor's noise, θ wrapped to (−π, π]; none if the sample is
    lost) as a ``husky_pose_t`` stamped t_k, seq = k, in ``frame``, with the diagonal
    covariance of that noise, valid = true and the input ``velocity`` [v, ω] (the
    base's odometry twist) if connected. The draws depend on (``seed``, k) only: runs
    are reproducible.

    ``latency`` (s) > 0: sample k is sent at t_k + latency + jitter_k, jitter_k uniform
    in [0, :data:`JITTER_FRACTION` · latency] (drawn from (seed, k)), on the next
    :data:`SEND_PERIOD` tick; its queue lives in the object (one simulation at a time).
    """

    def __init__(self, lcm, sensor: SensorConfig, seed: int = 0,
                 channel: str = POSE_CHANNEL, *, frame: str = "site", latency: float = 0.0):
        super().__init__()
        self._lcm, self._channel, self.sensor, self.frame = lcm, channel, sensor, frame
        self.seed = check_seed(seed)
        self.latency = check_nonnegative(latency, "latency")
        self._covariance = measurement_covariance(sensor).ravel()
        self._queue: list[tuple[float, bytes]] = []
        self.DeclareVectorInputPort("pose", 3)
        self._velocity = self.DeclareVectorInputPort("velocity", 2)
        self.DeclarePeriodicPublishEvent(1.0 / sensor.rate_hz, 0.0, self._publish)
        if self.latency > 0:
            self.DeclareInitializationPublishEvent(lambda context: self._queue.clear())
            self.DeclarePeriodicPublishEvent(SEND_PERIOD, 0.0, self._send)

    def sample(self, k: int, pose, velocity=None) -> husky_pose_t | None:
        """Sample k of the true ``pose`` (with the measured ``velocity`` [v, ω], if
        given), or None if it is dropped."""
        z = draw_pose_sample(self.sensor, self.seed, k, pose)
        if z is None:
            return None
        message = husky_pose_t()
        message.utime = round(k / self.sensor.rate_hz * 1e6)
        message.x, message.y, message.theta = map(float, z)
        message.covariance = self._covariance.tolist()
        message.valid = True
        message.frame, message.seq = self.frame, k
        if velocity is not None:
            message.twist_valid = True
            message.v, message.omega = map(float, velocity)
        return message

    def delay(self, k: int) -> float:
        """How late sample k is sent (s)."""
        if self.latency == 0:
            return 0.0
        jitter = np.random.default_rng((self.seed, k, 1)).random()
        return self.latency * (1.0 + JITTER_FRACTION * jitter)

    def _publish(self, context):
        k = round(context.get_time() * self.sensor.rate_hz)
        velocity = (self._velocity.Eval(context) if self._velocity.HasValue(context) else None)
        message = self.sample(k, self.get_input_port(0).Eval(context), velocity)
        if message is None:
            return
        if self.latency == 0:
            self._lcm.Publish(self._channel, message.encode(), context.get_time())
        else:
            bisect.insort(self._queue, (context.get_time() + self.delay(k), message.encode()))

    def _send(self, context):
        while self._queue and self._queue[0][0] <= context.get_time() + 1e-9:
            self._lcm.Publish(self._channel, self._queue.pop(0)[1], context.get_time())


class StatusPublisher(LeafSystem):
    """The base's status on LCM: every :data:`STATUS_PERIOD` s a ``husky_status_t``
    stamped t, with estop while t is in one of ``estops`` and lockout while in one of
    ``lockouts`` ((start, end) s windows, the diagram's clock), battery 25.4 V. Output
    ``motors_disabled`` [1] while either holds."""

    def __init__(self, lcm, channel: str = STATUS_CHANNEL, *, estops=(), lockouts=()):
        super().__init__()
        self._lcm, self._channel = lcm, channel
        self.estops, self.lockouts = tuple(map(tuple, estops)), tuple(map(tuple, lockouts))
        self.DeclarePeriodicPublishEvent(STATUS_PERIOD, 0.0, self._publish)
        self.DeclareVectorOutputPort("motors_disabled", 1, lambda context, out: out.SetAtIndex(
            0, float(any(self.state(context.get_time())))))

    def state(self, t: float) -> tuple[bool, bool]:
        """(estop, lockout) at t."""
        return (any(a <= t < b for a, b in self.estops),
                any(a <= t < b for a, b in self.lockouts))

    def _publish(self, context):
        t = context.get_time()
        message = husky_status_t()
        message.utime, message.seq = round(t * 1e6), round(t / STATUS_PERIOD)
        message.estop, message.lockout = self.state(t)
        message.battery_voltage, message.message = 25.4, "fake_husky"
        self._lcm.Publish(self._channel, message.encode(), t)


class FakeHusky(Diagram):
    """The unicycle model behind the Husky's LCM channels.

    ``robot`` a :class:`~drake_nav.scenario.RobotModel`; ``lcm`` the
    ``DrakeLcmInterface`` the bridge uses (it must be pumped by an
    ``LcmInterfaceSystem`` in the same simulation; the bridge has one). ``sensor``
    defaults to :data:`DEFAULT_SENSOR`; ``plant`` names the base's model in
    :data:`PLANTS`; ``latency`` (s) delays the poses (see :class:`PosePublisher`);
    ``estops`` and ``lockouts`` are (start, end) windows (s) of the base's status (see
    :class:`StatusPublisher`). Outputs ``true_pose`` [x, y, θ] and ``velocity`` (the
    [v, ω] the wheels apply), for scoring and logs.

    Subsystems: ``command_subscriber``, ``driver``, ``plant``, ``pose_publisher``,
    ``status_publisher``.
    """

    def __init__(self, robot, lcm, *, initial_pose=(0.0, 0.0, 0.0),
                 sensor: SensorConfig | None = None, seed: int = 0,
                 command_channel: str = COMMAND_CHANNEL, pose_channel: str = POSE_CHANNEL,
                 status_channel: str = STATUS_CHANNEL, plant: str = "kinematic",
                 latency: float = 0.0, frame: str = "site", estops=(), lockouts=()):
        super().__init__()
        check_choice(plant, PLANTS, "plant")
        builder = DiagramBuilder()
        subscriber = builder.AddNamedSystem(
            "command_subscriber",
            MakeTolerantSubscriber(command_channel, husky_command_t, lcm))
        driver = builder.AddNamedSystem("driver", DriverCommand(robot.command_timeout))
        plant = builder.AddNamedSystem("plant", PLANTS[plant](robot, initial_pose=initial_pose))
        sensor = builder.AddNamedSystem("pose_publisher", PosePublisher(
            lcm, sensor or DEFAULT_SENSOR, seed, pose_channel, frame=frame, latency=latency))
        status = builder.AddNamedSystem("status_publisher", StatusPublisher(
            lcm, status_channel, estops=estops, lockouts=lockouts))
        builder.Connect(subscriber.get_output_port(), driver.GetInputPort("command_message"))
        builder.Connect(status.get_output_port(), driver.GetInputPort("motors_disabled"))
        builder.Connect(driver.get_output_port(), plant.GetInputPort("command"))
        builder.Connect(plant.GetOutputPort("pose"), sensor.GetInputPort("pose"))
        builder.Connect(plant.GetOutputPort("velocity"), sensor.GetInputPort("velocity"))
        builder.ExportOutput(plant.GetOutputPort("pose"), "true_pose")
        builder.ExportOutput(plant.GetOutputPort("velocity"), "velocity")
        builder.BuildInto(self)
        self.set_name("fake_husky")
