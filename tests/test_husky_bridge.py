"""The Husky LCM bridge on memq://: ports, round trip, saturation, watchdog, bad messages."""

import math
from dataclasses import replace

import numpy as np
import pytest
from pydrake.lcm import DrakeLcm

from bridge_harness import COVARIANCE, START, Bridge
from diagrams import MakeRobotStation
from drake_nav.hardware import HuskyLcmBridge, MessageCounts
from drake_nav.scenario import load_scenario

#: The station's port contract (name -> size), shared with the simulated station.
INPUTS = {"command": 2}
OUTPUTS = {"pose": 3, "velocity": 2, "wheel_speeds": 2, "pose_measurement": 5,
           "pose_measurement_covariance": 9, "paused": 1, "base_status": 4}


def _ports(system):
    inputs = {system.get_input_port(i).get_name(): system.get_input_port(i).size()
              for i in range(system.num_input_ports())}
    outputs = {system.get_output_port(i).get_name(): system.get_output_port(i).size()
               for i in range(system.num_output_ports())}
    return inputs, outputs


def test_hardware_station_has_the_contract_ports():
    station = MakeRobotStation(load_scenario("lab_two_cubes"), hardware=True,
                               lcm=DrakeLcm("memq://"))
    assert isinstance(station, HuskyLcmBridge)
    assert _ports(station) == (INPUTS, OUTPUTS)


def test_simulated_station_has_the_same_ports():
    scenario = load_scenario("lab_two_cubes")
    hardware = _ports(MakeRobotStation(scenario, hardware=True, lcm=DrakeLcm("memq://")))
    for plant in ("kinematic", "realistic"):
        assert _ports(MakeRobotStation(scenario, plant=plant)) == hardware


def test_pose_round_trip():
    bridge = Bridge()
    np.testing.assert_array_equal(bridge.output("pose"), START)
    measurement = bridge.output("pose_measurement")
    assert measurement[3] == -math.inf and measurement[4] == 0.0
    bridge.advance(0.1)
    bridge.send_pose(t_measured=0.095)
    bridge.advance(0.02)
    np.testing.assert_allclose(bridge.output("pose"), [1.5, 2.5, 0.25])
    np.testing.assert_allclose(bridge.output("pose_measurement"), [1.5, 2.5, 0.25, 0.095, 1.0])
    np.testing.assert_array_equal(bridge.output("pose_measurement_covariance"), COVARIANCE)
    assert bridge.counts() == MessageCounts(received=1, accepted=1)


def test_command_round_trip():
    bridge = Bridge(command=(0.4, -0.7))
    bridge.send_pose()
    bridge.advance(0.21)
    last = bridge.published[-1]
    assert (last.v, last.omega) == (0.4, -0.7)
    # Stamped with the tick it was latched at, published at 40 Hz.
    stamps = np.array([m.utime for m in bridge.published]) * 1e-6
    np.testing.assert_allclose(np.diff(stamps), 1 / 40, atol=1e-6)
    assert stamps[-1] == pytest.approx(0.2, abs=1e-6)
    np.testing.assert_allclose(bridge.output("velocity"), [0.4, -0.7])


def test_commands_are_resaturated():
    bridge = Bridge(command=(3.0, -5.0))
    bridge.send_pose()
    bridge.advance(0.1)
    last = bridge.published[-1]
    assert (last.v, last.omega) == (bridge.robot.v_max, -bridge.robot.omega_max)
    np.testing.assert_allclose(bridge.output("velocity"), [1.0, -2.0])
    half_track = bridge.robot.track / 2
    np.testing.assert_allclose(
        bridge.output("wheel_speeds"),
        np.array([1.0 - 2.0 * half_track, 1.0 + 2.0 * half_track]) / bridge.robot.wheel_radius)
    bridge.set_command((math.nan, 0.1))  # a broken controller: stop
    bridge.send_pose()
    bridge.advance(0.05)
    assert (bridge.published[-1].v, bridge.published[-1].omega) == (0.0, 0.0)


def _stream_poses(bridge, duration, rate=60.0):
    """Sends a pose every 1/rate s for ``duration`` s; returns the time of the last."""
    for _ in range(round(duration * rate)):
        bridge.send_pose()
        last = bridge.time
        bridge.advance(1 / rate)
    return last


def test_watchdog_stops_within_the_timeout_and_resumes():
    bridge = Bridge(command=(0.5, 0.3))
    bridge.advance(0.1)  # no pose yet: held
    assert bridge.published and all(m.v == 0.0 and m.omega == 0.0 for m in bridge.published)
    assert bridge.bridge.watchdog_holds(bridge.context)
    last_pose = _stream_poses(bridge, 1.0)
    moving = [m for m in bridge.published if 0.15 < m.utime * 1e-6 <= last_pose]
    assert moving and all((m.v, m.omega) == (0.5, 0.3) for m in moving)

    bridge.advance(1.0)  # silence
    timeout = bridge.robot.command_timeout
    after = [(m.utime * 1e-6, m.v) for m in bridge.published if m.utime * 1e-6 > last_pose]
    first_zero = next(t for t, v in after if v == 0.0)
    assert first_zero <= last_pose + timeout
    assert all(v == 0.0 for t, v in after if t >= first_zero)
    assert any(v == 0.5 for t, v in after)  # not held on the first lost sample
    np.testing.assert_array_equal(bridge.output("velocity"), [0.0, 0.0])
    np.testing.assert_array_equal(bridge.output("wheel_speeds"), [0.0, 0.0])

    resumed = bridge.time
    _stream_poses(bridge, 0.2)
    back = [m.utime * 1e-6 for m in bridge.published if m.v == 0.5 and m.utime * 1e-6 > resumed]
    assert back and back[0] <= resumed + 1 / 40 + 0.01
    assert not bridge.bridge.watchdog_holds(bridge.context)


def test_bad_messages_are_dropped_and_counted():
    bridge = Bridge()
    bridge.advance(1.0)
    bridge.send_pose(t_measured=0.99, xytheta=(1.0, 1.0, 0.0))
    bridge.advance(0.01)
    expected = MessageCounts(received=1, accepted=1)
    assert bridge.counts() == expected

    def send(expect, **message):
        bridge.send_pose(**message)
        bridge.advance(0.01)
        assert bridge.counts() == expect
        # None of these moved the pose or the last sample.
        np.testing.assert_allclose(bridge.output("pose"), [1.0, 1.0, 0.0])
        np.testing.assert_allclose(bridge.output("pose_measurement"), [1, 1, 0, 0.99, 1])

    send(expected := replace(expected, received=2, out_of_order=1), t_measured=0.98)
    send(expected := replace(expected, received=3, out_of_order=2), t_measured=0.99,
         xytheta=(5.0, 5.0, 0.0))  # same time, different pose: a reordered duplicate
    send(expected := replace(expected, received=4, non_finite=1), xytheta=(math.nan, 1, 0))
    send(expected := replace(expected, received=5, non_finite=2),
         covariance=[math.inf] + COVARIANCE[1:])
    bridge.advance(0.5)
    # Measured after the last sample, but more than 0.25 s before it arrived.
    send(expected := replace(expected, received=6, stale=1), t_measured=bridge.time - 0.3)
    future = bridge.time + 5.0
    send(expected := replace(expected, received=7, future=1), t_measured=future)
    # An exact repeat of the last message is not a new message.
    bridge.send_pose(t_measured=future)
    bridge.advance(0.01)
    bridge.advance(0.01)
    assert bridge.counts() == expected

    # Flagged invalid: forwarded as a measurement with valid = 0, not used as the pose.
    t_invalid = bridge.time - 0.005
    bridge.send_pose(t_measured=t_invalid, xytheta=(9.0, 9.0, 0.0), valid=False)
    bridge.advance(0.01)
    assert bridge.counts() == replace(expected, received=8, invalid=1)
    np.testing.assert_allclose(bridge.output("pose"), [1.0, 1.0, 0.0])
    np.testing.assert_allclose(bridge.output("pose_measurement"), [9, 9, 0, t_invalid, 0])
    assert bridge.counts().dropped == 6


def test_invalid_poses_do_not_feed_the_watchdog():
    bridge = Bridge(command=(0.5, 0.0))
    for _ in range(30):
        bridge.send_pose(valid=False)
        bridge.advance(1 / 60)
    assert all(m.v == 0.0 for m in bridge.published)


def test_heading_is_unwrapped_like_the_simulated_plant():
    bridge = Bridge()
    for theta in [3.1, -3.1, -2.9]:  # crossing ±π counter-clockwise
        bridge.advance(0.02)
        bridge.send_pose(xytheta=(0.0, 0.0, theta))
    bridge.advance(0.01)
    assert bridge.output("pose")[2] == pytest.approx(-2.9 + 2 * math.pi)
    assert bridge.output("pose_measurement")[2] == pytest.approx(-2.9 + 2 * math.pi)
    assert bridge.counts().accepted == 3


def test_clock_offset_converts_robot_time():
    bridge = Bridge()
    offset = 1.7e9  # the robot stamps Unix time; the diagram started at that instant
    bridge.bridge.set_clock_offset(bridge.context, offset)
    bridge.advance(0.5)
    bridge.send_pose(t_measured=0.49, offset=offset)
    bridge.advance(0.01)
    assert bridge.output("pose_measurement")[3] == pytest.approx(0.49, abs=1e-6)
    bridge.advance(0.1)
    assert bridge.published[-1].utime * 1e-6 - offset == pytest.approx(0.6, abs=1e-6)
    bridge.send_pose(offset=offset + 1.0)  # the robot's clock 1 s ahead
    bridge.advance(0.01)
    assert bridge.counts() == MessageCounts(received=2, accepted=1, future=1)
