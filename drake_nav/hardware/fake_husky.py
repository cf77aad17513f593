"""A stand-in for the real Husky behind the same LCM channels (SPEC §8).

It listens to ``HUSKY_COMMAND`` as the Husky's driver does (commands older than the
driver's timeout, non-finite or undecodable ones are dropped: the robot stops), moves
as the unicycle model, and publishes ``HUSKY_POSE`` as a camera-based localisation
would: at the sensor rate, with Gaussian noise and Bernoulli drops (drawn as the
simulated :class:`~drake_nav.estimation.PoseSensor` draws them). Messages are stamped with the diagram's
clock (utime = t · 1e6), so the bridge it talks to keeps its default clock offset 0.
"""

from __future__ import annotations

import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem

from drake_nav.estimation.pose_sensor import draw_pose_sample, measurement_covariance
from drake_nav.hardware.bridge import COMMAND_CHANNEL, POSE_CHANNEL
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t
from drake_nav.hardware.subscriber import MakeTolerantSubscriber
from drake_nav.options import check_seed
from drake_nav.scenario import SensorConfig
from drake_nav.systems import UnicyclePlant

#: The sensor when the scenario has none: the paper's 60 Hz camera, losing one
#: sample in five, 1 cm and 0.01 rad of noise (the example of SPEC §9).
DEFAULT_SENSOR = SensorConfig(rate_hz=60.0, arrival_probability=0.8, noise_xy_m=0.01,
                              noise_theta_rad=0.01)


class DriverCommand(LeafSystem):
    """The Husky driver's view of the command channel.

    Input ``command_message`` (abstract ``husky_command_t``, stamped on the diagram's
    clock). Output ``command`` [v, ω]: the message's, while it is at most ``timeout``
    s old (and not from the future) and finite; zero otherwise, as the driver stops
    the robot — also for bytes that are not a command
    (:class:`~drake_nav.hardware.subscriber.UndecodableMessage`). (Before the first
    message the subscriber holds a zero command.)
    """

    def __init__(self, timeout: float):
        super().__init__()
        self.timeout = float(timeout)
        self.DeclareAbstractInputPort("command_message", AbstractValue.Make(husky_command_t()))
        self.DeclareVectorOutputPort("command", 2, self._calc_command)

    def _calc_command(self, context, output):
        message = self.get_input_port(0).Eval(context)
        usable = isinstance(message, husky_command_t) and math.isfinite(
            message.v) and math.isfinite(message.omega)
        fresh = usable and 0.0 <= context.get_time() - message.utime * 1e-6 <= self.timeout
        output.SetFromVector([message.v, message.omega] if fresh else [0.0, 0.0])


class PosePublisher(LeafSystem):
    """A localisation source: publishes the noisy pose on LCM at the sensor's rate.

    Input ``pose`` [x, y, θ] (the true pose). At every sample time t_k = k / rate it
    publishes sample k of :func:`~drake_nav.estimation.pose_sensor.draw_pose_sample`
    (the pose with the sensor's noise, θ wrapped to (−π, π]; none if the sample is
    lost) as a ``husky_pose_t`` stamped t_k, with the diagonal covariance of that
    noise and valid = true. The draws depend on (``seed``, k) only: runs are
    reproducible and the system has no state.
    """

    def __init__(self, lcm, sensor: SensorConfig, seed: int = 0,
                 channel: str = POSE_CHANNEL):
        super().__init__()
        self._lcm, self._channel, self.sensor = lcm, channel, sensor
        self.seed = check_seed(seed)
        self._covariance = measurement_covariance(sensor).ravel()
        self.DeclareVectorInputPort("pose", 3)
        self.DeclarePeriodicPublishEvent(1.0 / sensor.rate_hz, 0.0, self._publish)

    def sample(self, k: int, pose) -> husky_pose_t | None:
        """Sample k of the true ``pose``, or None if it is dropped."""
        z = draw_pose_sample(self.sensor, self.seed, k, pose)
        if z is None:
            return None
        message = husky_pose_t()
        message.utime = round(k / self.sensor.rate_hz * 1e6)
        message.x, message.y, message.theta = map(float, z)
        message.covariance = self._covariance.tolist()
        message.valid = True
        return message

    def _publish(self, context):
        k = round(context.get_time() * self.sensor.rate_hz)
        message = self.sample(k, self.get_input_port(0).Eval(context))
        if message is not None:
            self._lcm.Publish(self._channel, message.encode(), context.get_time())


class FakeHusky(Diagram):
    """The unicycle model behind the Husky's LCM channels.

    ``robot`` a :class:`~drake_nav.scenario.RobotModel`; ``lcm`` the
    ``DrakeLcmInterface`` the bridge uses (it must be pumped by an
    ``LcmInterfaceSystem`` in the same simulation; the bridge has one). ``sensor``
    defaults to :data:`DEFAULT_SENSOR`. Outputs ``true_pose`` [x, y, θ] and
    ``velocity`` (the [v, ω] the wheels apply), for scoring and logs.

    Subsystems: ``command_subscriber``, ``driver``, ``plant``, ``pose_publisher``.
    """

    def __init__(self, robot, lcm, *, initial_pose=(0.0, 0.0, 0.0),
                 sensor: SensorConfig | None = None, seed: int = 0,
                 command_channel: str = COMMAND_CHANNEL, pose_channel: str = POSE_CHANNEL):
        super().__init__()
        builder = DiagramBuilder()
        subscriber = builder.AddNamedSystem(
            "command_subscriber",
            MakeTolerantSubscriber(command_channel, husky_command_t, lcm))
        driver = builder.AddNamedSystem("driver", DriverCommand(robot.command_timeout))
        plant = builder.AddNamedSystem("plant", UnicyclePlant(robot, initial_pose=initial_pose))
        sensor = builder.AddNamedSystem("pose_publisher", PosePublisher(
            lcm, sensor or DEFAULT_SENSOR, seed, pose_channel))
        builder.Connect(subscriber.get_output_port(), driver.get_input_port())
        builder.Connect(driver.get_output_port(), plant.GetInputPort("command"))
        builder.Connect(plant.GetOutputPort("pose"), sensor.get_input_port())
        builder.ExportOutput(plant.GetOutputPort("pose"), "true_pose")
        builder.ExportOutput(plant.GetOutputPort("velocity"), "velocity")
        builder.BuildInto(self)
        self.set_name("fake_husky")
