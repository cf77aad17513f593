"""The fake Husky: its driver's command timeout, its pose sensor, and the robot over LCM."""

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem
from pydrake.systems.primitives import ConstantVectorSource

from drake_nav.hardware import COMMAND_CHANNEL, POSE_CHANNEL, FakeHusky
from drake_nav.hardware.fake_husky import DriverCommand, PosePublisher
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t
from drake_nav.scenario import SensorConfig, load_scenario

SENSOR = SensorConfig(rate_hz=60.0, arrival_probability=0.8, noise_xy_m=0.01,
                      noise_theta_rad=0.02)


def _command(utime, v, omega):
    message = husky_command_t()
    message.utime, message.v, message.omega = utime, v, omega
    return message


@pytest.mark.parametrize("now, expected", [(1.0, [0.5, -0.2]), (1.25, [0.5, -0.2]),
                                           (1.26, [0.0, 0.0]), (0.9, [0.0, 0.0])])
def test_driver_drops_commands_older_than_its_timeout(now, expected):
    driver = DriverCommand(timeout=0.25)
    context = driver.CreateDefaultContext()
    driver.get_input_port(0).FixValue(context, AbstractValue.Make(_command(1_000_000, 0.5, -0.2)))
    context.SetTime(now)
    np.testing.assert_array_equal(driver.get_output_port().Eval(context), expected)


def test_pose_samples_are_noisy_dropped_and_reproducible():
    sensor = PosePublisher(DrakeLcm("memq://"), SENSOR, seed=7)
    pose = [1.0, 2.0, math.pi - 0.01]
    samples = [sensor.sample(k, pose) for k in range(3000)]
    arrived = [s for s in samples if s is not None]
    assert len(arrived) / len(samples) == pytest.approx(0.8, abs=0.03)
    errors = np.array([[s.x - 1.0, s.y - 2.0, math.remainder(s.theta - pose[2], 2 * math.pi)]
                       for s in arrived])
    np.testing.assert_allclose(errors.std(axis=0), [0.01, 0.01, 0.02], rtol=0.1)
    np.testing.assert_allclose(errors.mean(axis=0), 0.0, atol=2e-3)
    assert all(-math.pi < s.theta <= math.pi for s in arrived)  # wrapped, as odometry is
    assert any(s.theta < 0 for s in arrived)
    first = next(k for k, s in enumerate(samples) if s is not None)
    assert samples[first].utime == round(first / 60 * 1e6) and samples[first].valid
    np.testing.assert_allclose(samples[first].covariance,
                               np.diag([1e-4, 1e-4, 4e-4]).ravel())
    again = PosePublisher(DrakeLcm("memq://"), SENSOR, seed=7).sample(first, pose)
    assert again.encode() == samples[first].encode()
    other = PosePublisher(DrakeLcm("memq://"), SENSOR, seed=8).sample(first, pose)
    assert other is None or other.x != samples[first].x


def test_pose_publisher_publishes_at_the_sensor_rate():
    lcm = DrakeLcm("memq://")
    received = []
    lcm.Subscribe(POSE_CHANNEL, lambda data: received.append(husky_pose_t.decode(data)))
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource([1.0, 2.0, 0.5]))
    sensor = builder.AddSystem(PosePublisher(lcm, SENSOR, seed=0))
    builder.Connect(source.get_output_port(), sensor.GetInputPort("pose"))
    Simulator(builder.Build()).AdvanceTo(2.0)
    lcm.HandleSubscriptions(0)
    assert 0.7 * 121 < len(received) < 0.9 * 121
    stamps = np.array([m.utime for m in received]) * 1e-6 * 60
    np.testing.assert_allclose(stamps, np.round(stamps), atol=1e-4)  # on the 60 Hz ticks


def test_fake_husky_drives_on_commands_and_stops_when_they_stop():
    robot = load_scenario("lab_two_cubes").robot_model
    lcm = DrakeLcm("memq://")
    builder = DiagramBuilder()
    builder.AddSystem(LcmInterfaceSystem(lcm))
    husky = builder.AddSystem(FakeHusky(robot, lcm, initial_pose=(0.0, 0.0, 0.0)))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    poses = []
    lcm.Subscribe(POSE_CHANNEL, lambda data: poses.append(husky_pose_t.decode(data)))
    for k in range(40):  # 1 s of commands at 40 Hz: 0.5 m/s straight ahead
        t = k / 40
        simulator.AdvanceTo(t)
        lcm.Publish(COMMAND_CHANNEL, _command(round(t * 1e6), 0.5, 0.0).encode())
    simulator.AdvanceTo(2.0)
    true_pose = husky.GetOutputPort("true_pose").Eval(husky.GetMyContextFromRoot(context))
    # It drives until the last command is older than the driver's timeout.
    assert true_pose[0] == pytest.approx(0.5 * (39 / 40 + robot.command_timeout), abs=0.02)
    np.testing.assert_allclose(true_pose[1:], 0.0, atol=1e-12)
    assert husky.GetOutputPort("velocity").Eval(husky.GetMyContextFromRoot(context))[0] == 0
    assert len(poses) > 60 and poses[-1].x == pytest.approx(true_pose[0], abs=0.05)
