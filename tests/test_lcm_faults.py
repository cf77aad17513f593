"""LCM faults on the hardware diagram (issue 9, item 5): silence, bursts, stale or
reordered time stamps, NaN payloads and undecodable bytes, in poses and in commands.
The robot must be commanded to stop (a zero command in force within the watchdog's
0.25 s) and must recover when valid data returns — for the bridge alone, stepped by
hand on memq://, and end to end, the loopback diagram with faulty links between the
fake Husky and the bridge."""

import functools
import math
import struct

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmInterfaceSystem

from bridge_harness import Bridge
from diagrams import METHODS
from drake_nav.errors import InputError
from drake_nav.hardware import POSE_CHANNEL
from drake_nav.hardware.faults import LcmFaultInjector, LinkFault
from drake_nav.hardware.fake_husky import DriverCommand
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t
from drake_nav.hardware.subscriber import UndecodableMessage
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate

COMMAND = (0.5, 0.3)
RATE = 60.0  # Hz, the robot's pose rate
FAULT_START, FAULT_END = 0.5, 1.5  # s
TIMEOUT = 0.25  # s, the robot's command_timeout


# --- The bridge alone: a fault from FAULT_START to FAULT_END between valid poses.

def _silence(bridge):
    pass


def _stale(bridge):
    bridge.send_pose(t_measured=bridge.time - 0.5)  # a link lagging 0.5 s


def _reordered(bridge):
    bridge.send_pose(t_measured=2 * FAULT_START - 0.1 - bridge.time)  # time runs backwards


def _replayed(bridge):
    bridge.send_pose(t_measured=bridge.time - FAULT_START)  # the first seconds again


def _nan_pose(bridge):
    bridge.send_pose(xytheta=(math.nan, 2.5, 0.25))


def _nan_covariance(bridge):
    bridge.send_pose(covariance=[math.nan] * 9)


def _undecodable(bridge):
    bridge.lcm.Publish(POSE_CHANNEL, husky_pose_t().encode()[:20])  # cut short


def _stale_burst(bridge):
    for k in range(50):  # 50 old messages between two polls
        bridge.send_pose(t_measured=bridge.time - 0.8 + k * 0.01)


def _nan_command(bridge):
    bridge.set_command((math.nan, 0.3))  # a broken controller; poses are fine
    bridge.send_pose()


POSE_FAULTS = {
    "silence": (_silence, None),
    "stale": (_stale, "stale"),
    "reordered": (_reordered, "out_of_order"),
    "replayed": (_replayed, "out_of_order"),
    "nan_pose": (_nan_pose, "non_finite"),
    "nan_covariance": (_nan_covariance, "non_finite"),
    "undecodable": (_undecodable, "undecodable"),
    "stale_burst": (_stale_burst, "stale"),
    "nan_command": (_nan_command, None),
}


def _command(t, v, omega):
    message = husky_command_t()
    message.utime, message.v, message.omega = round(t * 1e6), v, omega
    return message


def _latched(bridge, start, end):
    """(latch time, v, ω) of the commands published with start <= utime < end."""
    return [(m.utime * 1e-6, m.v, m.omega) for m in bridge.published
            if start <= m.utime * 1e-6 < end]


@pytest.mark.parametrize("fault", POSE_FAULTS)
def test_bridge_stops_the_robot_on_a_fault_and_resumes(fault):
    send, count = POSE_FAULTS[fault]
    bridge = Bridge(command=COMMAND)
    while bridge.time < FAULT_START - 1e-9:
        bridge.send_pose()
        bridge.advance(1 / RATE)
    last_valid = bridge.time - 1 / RATE
    before = bridge.counts()
    while bridge.time < FAULT_END - 1e-9:
        send(bridge)
        bridge.advance(1 / RATE)
    during = bridge.counts()
    bridge.set_command(COMMAND)
    while bridge.time < FAULT_END + 0.5 - 1e-9:
        bridge.send_pose()
        bridge.advance(1 / RATE)

    assert all((v, w) == COMMAND for _, v, w in _latched(bridge, 0.1, FAULT_START))
    # Stopped: every command latched from 0.25 s after the last valid pose is zero.
    stop_by = FAULT_START if fault == "nan_command" else last_valid + TIMEOUT
    held = _latched(bridge, stop_by, FAULT_END)
    assert len(held) >= 30 and all((v, w) == (0.0, 0.0) for _, v, w in held), held[:3]
    # Resumed: the first command latched after valid data returns is the requested one.
    after = _latched(bridge, FAULT_END, FAULT_END + 0.5)
    first = next(t for t, v, w in after if (v, w) == COMMAND)
    assert first <= FAULT_END + 1 / RATE + 1 / 40 + 0.01
    assert all((v, w) == COMMAND for t, v, w in after if t >= first)
    if count is not None:  # every message of the fault was dropped, and counted
        assert getattr(during, count) > getattr(before, count)
        assert during.accepted == before.accepted


def test_a_burst_of_buffered_poses_resumes_on_the_newest():
    """After a stall, the 50 poses buffered by the network arrive in one step: the bridge
    sees the newest (the subscriber keeps the latest message) and drives on it."""
    bridge = Bridge(command=COMMAND)
    bridge.send_pose()
    bridge.advance(0.5)  # silence: stopped
    assert bridge.published[-1].v == 0.0
    before = bridge.counts()
    stamps = np.linspace(bridge.time - 0.49, bridge.time, 50)
    for k, t in enumerate(stamps):
        bridge.send_pose(t_measured=t, xytheta=(1.0 + 0.01 * k, 2.0, 0.0))
    bridge.advance(0.011)  # two polls
    assert bridge.counts().accepted == before.accepted + 1
    np.testing.assert_allclose(bridge.output("pose"), [1.49, 2.0, 0.0])
    np.testing.assert_allclose(bridge.output("pose_measurement")[3], stamps[-1])
    bridge.advance(1 / 40)
    assert (bridge.published[-1].v, bridge.published[-1].omega) == COMMAND


@pytest.mark.parametrize("message", [
    _command(1.0, math.nan, 0.2), _command(1.0, 0.5, math.inf), UndecodableMessage(7, 1)])
def test_fake_driver_stops_on_a_broken_command(message):
    driver = DriverCommand(timeout=TIMEOUT)
    context = driver.CreateDefaultContext()
    driver.get_input_port(0).FixValue(context, AbstractValue.Make(message))
    context.SetTime(1.1)
    assert driver.get_output_port().Eval(context).tolist() == [0.0, 0.0]


# --- The fault injector itself.

def _relay(faults, duration=2.0):
    """Publishes a pose at 60 Hz on ``IN`` through an injector with ``faults`` to
    ``OUT``; returns [(arrival time at OUT, message or None if undecodable)]."""
    lcm = DrakeLcm("memq://")
    builder = DiagramBuilder()
    builder.AddSystem(LcmInterfaceSystem(lcm))
    builder.AddSystem(LcmFaultInjector(lcm, husky_pose_t, "IN", "OUT", faults))
    simulator = Simulator(builder.Build())
    received = []

    def receive(data):
        try:
            received.append((simulator.get_context().get_time(), husky_pose_t.decode(data)))
        except (ValueError, struct.error):
            received.append((simulator.get_context().get_time(), None))

    lcm.Subscribe("OUT", receive)
    for k in range(round(duration * RATE)):
        simulator.AdvanceTo(k / RATE)
        message = husky_pose_t()
        message.utime, message.x = round(k / RATE * 1e6), float(k)
        lcm.Publish("IN", message.encode())
    simulator.AdvanceTo(duration + 0.1)
    lcm.HandleSubscriptions(0)
    return received


def _sent(received):
    """The indices k of the messages received, in order (None: undecodable)."""
    return [None if m is None else round(m.utime * 1e-6 * RATE) for _, m in received]


def test_injector_without_faults_relays_every_message_in_order():
    assert _sent(_relay([])) == list(range(120))


@pytest.mark.parametrize("kind, check", [
    ("blackout", lambda ks: [k for k in range(120) if not 30 <= k < 90] == ks),
    ("reorder", lambda ks: ks[30:34] == [31, 30, 33, 32] and sorted(ks) == list(range(120))),
    ("nan", lambda ks: ks[:30] == list(range(30)) and ks[90:] == list(range(90, 120))),
    ("garbage", lambda ks: ks.count(None) == 60 and ks[90:] == list(range(90, 120))),
    ("replay", lambda ks: ks[30:90] == list(range(0, 60))),
    ("delay", lambda ks: sorted(ks) == list(range(120)) and ks[:30] == list(range(30))),
])
def test_injector_faults(kind, check):
    received = _relay([LinkFault(kind, 0.5, 1.0, lag=0.5)])
    ks = _sent(received)
    assert check(ks), ks
    if kind == "nan":
        assert all(math.isnan(m.x) for _, m in received[30:90])
    if kind == "delay":  # the 60 delayed messages arrive 0.5 s after they were sent
        late = [t - m.utime * 1e-6 for t, m in received if 0.5 <= m.utime * 1e-6 < 1.5]
        assert len(late) == 60 and min(late) >= 0.5


def test_injector_burst_delivers_the_held_messages_in_one_step():
    received = _relay([LinkFault("burst", 0.5, 50 / RATE)])
    assert _sent(received) == list(range(120))
    times = np.array([t for t, _ in received])
    held = times[30:80]
    assert np.ptp(held) == 0.0 and held[0] >= 0.5 + 50 / RATE  # 50 at once, at the end


def test_link_faults_are_checked():
    with pytest.raises(InputError, match="kind"):
        LinkFault("gremlins", 1.0, 1.0)
    with pytest.raises(InputError, match="duration"):
        LinkFault("blackout", 1.0, math.nan)
    with pytest.raises(InputError, match="link"):
        LinkFault("blackout", 1.0, 1.0, link="radio")


# --- End to end: the governed robot over faulty links against the fake Husky.

BEST = next(m for m in ("veshp+erg", "erg") if m in METHODS)
START, DURATION = 6.0, 1.0  # s: the robot is on its way between the two cubes


@functools.cache
def _mission(kind, link, duration=DURATION):
    fault = LinkFault(kind, START, duration, link=link, lag=0.5)
    return simulate(load_scenario("lab_two_cubes"), BEST, via_lcm=True, lcm_faults=[fault])


def _moved(result, start, end) -> float:
    window = (result.times >= start) & (result.times <= end)
    return float(np.max(np.ptp(result.poses[window], axis=0)))


@pytest.mark.parametrize("kind, link, duration", [
    ("blackout", "pose", 1.0),  # a 1 s blackout of the localisation
    ("burst", "pose", 50 / RATE),  # 50 poses held, then delivered in one step
    ("replay", "pose", 1.0),  # old messages replayed
    ("delay", "pose", 1.0),  # every pose 0.5 s late: stale
    ("nan", "pose", 0.5),  # NaN poses for 0.5 s
    ("garbage", "pose", 0.5),  # bytes that do not decode
    ("nan", "command", 0.5),  # NaN commands reach the robot
    ("blackout", "command", 1.0),  # commands lost: the driver's own timeout
])
def test_mission_survives_a_link_fault(kind, link, duration):
    result = _mission(kind, link, duration)
    summary = result.summary
    assert _moved(result, START - 0.5, START) > 0.05  # driving when the fault began
    # Stopped within the 0.25 s timeout (plus the 5 ms poll and the LCM hop), until
    # the window closes.
    assert _moved(result, START + TIMEOUT + 0.02, START + duration) < 1e-9
    assert _moved(result, START + duration, START + duration + 0.5) > 0.02  # resumed
    assert summary["reached_goal"] and not summary["collision"]
    assert summary["constraint_violations"] == 0
