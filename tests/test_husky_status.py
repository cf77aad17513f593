"""Pause and stop: the base's e-stop/lockout (HUSKY_STATUS), the remote stop
(HUSKY_STOP), end to end with the fake Husky over memq://; the measured twist and
the frame filter of the bridge; the fake Husky's latency."""


import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from bridge_harness import Bridge
from diagrams import MakeLcmLoopbackDiagram
from drake_nav.hardware import COMMAND_CHANNEL, POSE_CHANNEL, STATUS_CHANNEL, STOP_CHANNEL
from drake_nav.hardware.fake_husky import DEFAULT_SENSOR, PosePublisher
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t, husky_status_t
from drake_nav.hardware.mission_status import MissionStatus
from drake_nav.hardware.remote_stop import handle_key, publish_remote_stop
from drake_nav.hardware.subscriber import UndecodableMessage
from drake_nav.scenario import load_scenario

PERIOD = 1 / 40


def _status(estop=False, lockout=False):
    message = husky_status_t()
    message.estop, message.lockout, message.battery_voltage = estop, lockout, 25.0
    return message


def test_mission_status_pauses_on_estop_lockout_stop_and_garbage():
    status = MissionStatus()
    context = status.CreateDefaultContext()

    def paused(status_message, stop_message):
        status.get_input_port(0).FixValue(context, AbstractValue.Make(status_message))
        status.get_input_port(1).FixValue(context, AbstractValue.Make(stop_message))
        return status.GetOutputPort("paused").Eval(context)[0]

    from drake_nav.hardware.lcmtypes import husky_stop_t
    stop, release = husky_stop_t(), husky_stop_t()
    stop.stop = True
    assert paused(husky_status_t(), husky_stop_t()) == 0.0  # nothing received: running
    assert paused(_status(), release) == 0.0
    assert paused(_status(estop=True), release) == 1.0
    assert paused(_status(lockout=True), release) == 1.0
    assert paused(_status(), stop) == 1.0
    assert paused(UndecodableMessage(3, 1), release) == 1.0  # fail safe
    assert paused(_status(), UndecodableMessage(3, 1)) == 1.0
    assert list(status.GetOutputPort("base_status").Eval(context))[:3] == [0.0, 0.0, 1.0]


def test_bridge_zeroes_the_command_while_the_base_is_estopped():
    bridge = Bridge(command=(0.4, -0.7))
    for _ in range(4):
        bridge.send_pose()
        bridge.advance(PERIOD)
    assert bridge.published[-1].v == 0.4
    bridge.lcm.Publish(STATUS_CHANNEL, _status(estop=True).encode())
    bridge.send_pose()
    bridge.advance(PERIOD)
    assert bridge.bridge.paused(bridge.context)
    assert (bridge.published[-1].v, bridge.published[-1].omega) == (0.0, 0.0)
    bridge.lcm.Publish(STATUS_CHANNEL, _status().encode())
    bridge.send_pose()
    bridge.advance(2 * PERIOD)
    assert not bridge.bridge.paused(bridge.context) and bridge.published[-1].v == 0.4


def test_bridge_velocity_is_the_measured_twist_while_fresh():
    bridge = Bridge(command=(0.4, -0.7))
    message = husky_pose_t()
    message.utime, message.x, message.y, message.valid = 0, 1.0, 2.0, True
    message.twist_valid, message.v, message.omega = True, 0.3, 0.1
    bridge.advance(0.01)
    message.utime = round(bridge.time * 1e6)
    bridge.lcm.Publish(POSE_CHANNEL, message.encode())
    bridge.advance(PERIOD)
    assert list(bridge.output("velocity")) == [0.3, 0.1]
    bridge.advance(0.3)  # no pose since: the twist is stale, and the watchdog holds
    assert list(bridge.output("velocity")) == [0.0, 0.0]


def test_bridge_drops_poses_in_another_frame():
    from drake_nav.hardware import HuskyLcmBridge

    lcm = DrakeLcm("memq://")
    robot = load_scenario("lab_two_cubes").robot_model
    bridge = HuskyLcmBridge(robot, lcm, frame="site")
    simulator = Simulator(bridge)
    bridge.GetInputPort("command").FixValue(simulator.get_mutable_context(), [0.0, 0.0])
    simulator.Initialize()
    for frame in ("odom", "site"):
        message = husky_pose_t()
        message.utime = round((simulator.get_context().get_time()) * 1e6)
        message.valid, message.frame, message.x = True, frame, 1.0
        lcm.Publish(POSE_CHANNEL, message.encode())
        simulator.AdvanceTo(simulator.get_context().get_time() + 0.02)
    counts = bridge.message_counts(simulator.get_context())
    assert (counts.wrong_frame, counts.accepted) == (1, 1)


def test_fake_husky_poses_arrive_late_with_jitter():
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    lcm = DrakeLcm("memq://")
    arrivals = []
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource([1.0, 2.0, 0.5]))
    publisher = builder.AddSystem(PosePublisher(lcm, DEFAULT_SENSOR, seed=3, latency=0.05))
    builder.Connect(source.get_output_port(), publisher.GetInputPort("pose"))
    simulator = Simulator(builder.Build())
    context = simulator.get_context()
    lcm.Subscribe(POSE_CHANNEL, lambda data: arrivals.append(
        (context.get_time(), husky_pose_t.decode(data))))
    simulator.Initialize()
    for k in range(1, 1001):  # 1 ms steps: the arrival time to 1 ms
        simulator.AdvanceTo(k / 1000)
        lcm.HandleSubscriptions(0)
    delays = np.array([t - m.utime * 1e-6 for t, m in arrivals])
    assert len(arrivals) > 30 and all(m.frame == "site" for _, m in arrivals)
    # 50 ms plus up to 10 ms of jitter, sent on the next 5 ms tick.
    assert delays.min() >= 0.05 - 1e-9 and delays.max() <= 0.06 + 0.005 + 0.001 + 1e-9
    assert np.ptp(delays) > 0.004  # jitter
    assert all(0.05 <= publisher.delay(k) <= 0.06 for k in range(100))


def _loopback(**kwargs):
    """lab_single_cube, veshp+erg, over memq:// against the fake Husky; records every
    command the fake Husky receives as (arrival time, message)."""
    lcm = DrakeLcm("memq://")
    scenario = load_scenario("lab_single_cube")
    diagram = MakeLcmLoopbackDiagram(scenario, "veshp+erg", lcm=lcm, **kwargs)
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_maximum_step_size(0.01)  # as simulate() does
    context = simulator.get_mutable_context()
    commands = []
    lcm.Subscribe(COMMAND_CHANNEL, lambda data: commands.append(
        (context.get_time(), husky_command_t.decode(data))))
    navigation = diagram.GetSubsystemByName("navigation")
    governor = navigation.GetSubsystemByName("governor")
    goals = navigation.GetSubsystemByName("goal_sequencer")
    simulator.Initialize()
    return SimpleRun(lcm, simulator, context, commands, governor, goals,
                     diagram.GetSubsystemByName("fake_husky"))


class SimpleRun:
    def __init__(self, lcm, simulator, context, commands, governor, goals, fake):
        self.lcm, self.simulator, self.context, self.commands = lcm, simulator, context, commands
        self.governor, self.goals, self.fake = governor, goals, fake

    def advance_to(self, t):
        self.simulator.AdvanceTo(t)

    def q_v(self):
        return self.governor.GetOutputPort("reference").Eval(
            self.governor.GetMyContextFromRoot(self.context)).copy()

    def speed(self):
        return abs(self.fake.GetOutputPort("velocity").Eval(
            self.fake.GetMyContextFromRoot(self.context))[0])

    def commands_between(self, a, b):
        return [m for t, m in self.commands if a <= t < b]

    def mission_complete(self):
        return self.goals.mission_complete(self.goals.GetMyContextFromRoot(self.context))


def test_estop_pauses_the_mission_and_release_resumes_it():
    run = _loopback(estops=[(4.0, 6.0)])
    run.advance_to(3.95)
    assert run.speed() > 0.1  # driving
    run.advance_to(4.2)  # status at 10 Hz: seen within 0.1 s, then one control period
    held = run.q_v()
    run.advance_to(6.0)
    assert np.array_equal(run.q_v(), held)  # the governor held q_v
    assert all((m.v, m.omega) == (0.0, 0.0) for m in run.commands_between(4.15, 6.0))
    assert run.speed() == 0.0
    run.advance_to(7.0)
    assert run.speed() > 0.05 and not np.array_equal(run.q_v(), held)  # resumed
    while not run.mission_complete() and run.context.get_time() < 60:
        run.advance_to(run.context.get_time() + 5)
    assert run.mission_complete()


def test_remote_stop_stops_within_one_control_period():
    run = _loopback()
    run.advance_to(4.01)  # between two control ticks (4.0 and 4.025)
    assert run.speed() > 0.1
    publish_remote_stop(run.lcm, True, utime=4_010_000, source="test")
    sent = len(run.commands)  # the remote stop's own zero command comes first
    run.advance_to(4.5)
    _, immediate = run.commands[sent]
    assert (immediate.v, immediate.omega) == (0.0, 0.0)
    after = [(t, m) for t, m in run.commands[sent + 1:]]
    assert all((m.v, m.omega) == (0.0, 0.0) for _, m in after)
    latency = after[0][0] - 4.01  # the bridge's first command after the stop: zero
    assert latency <= PERIOD + 1e-9
    held = run.q_v()
    run.advance_to(5.0)
    assert np.array_equal(run.q_v(), held) and run.speed() == 0.0
    publish_remote_stop(run.lcm, False, utime=5_000_000, source="test")
    run.advance_to(6.0)
    assert run.speed() > 0.05


def test_terminal_keys(capsys):
    lcm = DrakeLcm("memq://")
    received = []
    from drake_nav.hardware.lcmtypes import husky_stop_t
    lcm.Subscribe(STOP_CHANNEL, lambda data: received.append(husky_stop_t.decode(data)))
    lcm.Subscribe(COMMAND_CHANNEL, lambda data: received.append(husky_command_t.decode(data)))
    assert handle_key("s", lcm, lambda: 7) == "stop"
    assert handle_key("r", lcm, lambda: 8) == "release"
    assert handle_key("x", lcm, lambda: 9) is None
    lcm.HandleSubscriptions(0)
    stop, zero, release = received
    assert (stop.stop, stop.utime, stop.source) == (True, 7, "terminal")
    assert (zero.v, zero.omega, zero.utime) == (0.0, 0.0, 7)
    assert (release.stop, release.utime) == (False, 8)
    assert "remote stop" in capsys.readouterr().err


def test_terminal_keys_on_a_pseudo_terminal():
    import os
    import pty
    import time

    from drake_nav.hardware.lcmtypes import husky_stop_t
    from drake_nav.hardware.remote_stop import terminal_keys

    lcm = DrakeLcm("memq://")
    stops = []
    lcm.Subscribe(STOP_CHANNEL, lambda data: stops.append(husky_stop_t.decode(data)))
    master, slave = pty.openpty()
    with os.fdopen(slave, "r") as stream:
        with terminal_keys(lcm, lambda: 42, stream) as active:
            assert active
            os.write(master, b"s")
            deadline = time.monotonic() + 2.0
            while not stops and time.monotonic() < deadline:
                lcm.HandleSubscriptions(10)
        assert [(s.stop, s.utime) for s in stops] == [(True, 42)]
    os.close(master)
    with open(os.devnull) as null, terminal_keys(lcm, lambda: 0, null) as active:
        assert not active  # not a terminal: no keys
