"""``drake-nav hardware``: the real-time loop on memq://, against a relay thread or the
fake Husky; the checks made before the robot moves."""

import json
import threading
import time

import pytest
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from drake_nav.cli import main
from drake_nav.errors import InputError
from drake_nav.hardware import COMMAND_CHANNEL, POSE_CHANNEL
from drake_nav.hardware import runner
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t
from drake_nav.scenario import load_scenario


def _pose(x, y, theta, utime, frame="site"):
    message = husky_pose_t()
    message.utime, message.x, message.y, message.theta = utime, x, y, theta
    message.covariance, message.valid = [0.0] * 9, True
    message.frame = frame
    return message


class Relay:
    """Stands in for the robot's relay: publishes a still robot's pose at 60 Hz, stamped
    with Unix time, from a thread; records the commands that reach it."""

    def __init__(self, lcm, pose=(0.15, 0.1, 3.0), frame="site"):
        self.lcm, self.pose, self.frame, self.commands = lcm, pose, frame, []
        lcm.Subscribe(COMMAND_CHANNEL, lambda data: self.commands.append(
            husky_command_t.decode(data)))
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        while not self._stop.is_set():
            message = _pose(*self.pose, round(time.time() * 1e6), self.frame)
            self.lcm.Publish(POSE_CHANNEL, message.encode())
            time.sleep(1 / 60)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def test_hardware_run_against_a_relay():
    lcm = DrakeLcm("memq://")
    with Relay(lcm) as relay:
        summary = runner.run_hardware(load_scenario("lab_single_cube"), "pd", lcm=lcm,
                                      time_limit=0.6)
        lcm.HandleSubscriptions(0)  # the stop command
    assert summary["stopped"] == "time limit" and summary["time_s"] == 0.6
    assert summary["wall_time_s"] >= 0.55  # real time
    assert summary["final_pose"] == [0.15, 0.1, 3.0]  # started from the robot's pose
    counts = summary["pose_messages"]
    assert counts["accepted"] >= 25 and counts["accepted"] == counts["received"]
    assert relay.commands[0].v == 0.0  # no pose through the bridge yet: held
    assert max(c.v for c in relay.commands) == 1.0  # driving, saturated
    # Stamped with Unix time, and a zero command last.
    assert abs(relay.commands[-2].utime * 1e-6 - time.time()) < 1.0
    assert (relay.commands[-1].v, relay.commands[-1].omega) == (0.0, 0.0)


def test_cli_hardware_with_the_fake_husky(tmp_path):
    out = tmp_path / "hw.json"
    assert main(["hardware", "lab_single_cube", "--method", "pd", "--lcm-url", "memq://",
                 "--fake-husky", "--time-limit", "0.5", "--json", str(out)]) == 0
    summary = json.loads(out.read_text())
    assert summary["stopped"] == "time limit" and summary["goals_reached"] == 0
    assert summary["pose_messages"]["accepted"] > 15
    assert summary["final_pose"][0] < -0.2  # it drove towards the first goal (-4, 0)


def test_ctrl_c_stops_the_robot(monkeypatch):
    class Interrupted(Simulator):
        def AdvanceTo(self, t):
            super().AdvanceTo(0.3)
            raise KeyboardInterrupt

    monkeypatch.setattr(runner, "Simulator", Interrupted)
    lcm = DrakeLcm("memq://")
    commands = []
    lcm.Subscribe(COMMAND_CHANNEL, lambda data: commands.append(husky_command_t.decode(data)))
    summary = runner.run_hardware(load_scenario("lab_single_cube"), "pd", lcm=lcm,
                                  fake_husky=True)
    lcm.HandleSubscriptions(0)
    assert summary["stopped"] == "interrupted"
    assert any(c.v != 0.0 for c in commands[:-1])
    assert (commands[-1].v, commands[-1].omega) == (0.0, 0.0)
    assert commands[-1].utime == 300_000


def test_the_simulation_config_sets_the_loop(monkeypatch):
    """run_hardware applies a SimulationConfig's integrator, but always runs in real
    time (a config made for a batch run asks for as fast as possible)."""
    import dataclasses as dc

    from pydrake.systems.analysis import SimulatorConfig

    from drake_nav.simulation_config import SimulationConfig

    made = []

    class Recorded(Simulator):
        def __init__(self, diagram):
            super().__init__(diagram)
            made.append(self)

    monkeypatch.setattr(runner, "Simulator", Recorded)
    base = SimulationConfig()
    simulator = SimulatorConfig(**{f.name: getattr(base.simulator, f.name)
                                   for f in SimulatorConfig.__fields__})
    simulator.max_step_size, simulator.target_realtime_rate = 0.004, 0.0
    summary = runner.run_hardware(load_scenario("lab_single_cube"), "pd",
                                  lcm=DrakeLcm("memq://"), fake_husky=True, time_limit=0.3,
                                  config=dc.replace(base, simulator=simulator))
    assert summary["stopped"] == "time limit"
    (loop,) = made
    assert loop.get_integrator().get_maximum_step_size() == 0.004
    assert loop.get_target_realtime_rate() == 1.0


def test_no_pose_exits_2_with_one_line(capsys):
    assert main(["hardware", "lab_single_cube", "--lcm-url", "memq://",
                 "--first-pose-timeout", "0.2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "HUSKY_POSE: no valid pose within 0.2 s" in err


@pytest.mark.parametrize("argv, message", [
    (["--lcm-url", "udp://1.2.3.4"], "unknown LCM provider 'udp'"),
    (["--time-limit", "0"], "--time-limit: must be positive"),
    (["--config", "no_such_config.yaml"], "no_such_config.yaml"),
])
def test_bad_options_exit_2(argv, message, capsys):
    assert main(["hardware", "lab_single_cube", *argv]) == 2
    assert message in capsys.readouterr().err


def test_clock_skew_is_refused():
    runner.check_clock(_pose(0, 0, 0, utime=100_100_000), now=100.0, tolerance=0.25)
    with pytest.raises(InputError, match="1.500 s ahead of this computer's"):
        runner.check_clock(_pose(0, 0, 0, utime=101_500_000), now=100.0, tolerance=0.25)


def test_start_from_the_robot_pose():
    scenario = load_scenario("lab_single_cube")
    started = runner.start_from_robot(scenario, _pose(1.0, -2.0, 0.5, 0))
    assert started.start == [1.0, -2.0, 0.5] and started.goals == scenario.goals
    with pytest.raises(InputError, match="HUSKY_POSE.*start.*inside obstacle cube"):
        runner.start_from_robot(scenario, _pose(-2.0, 0.0, 0.0, 0))


@pytest.mark.parametrize("relay, message", [
    ({"frame": "odom"}, "HUSKY_POSE: frame: the robot's pose is in frame 'odom', the "
                        "scenario in 'site'"),
    ({"pose": (1.0, 0.0, 3.0)}, "HUSKY_POSE: start: the robot is at (1.00, 0.00, 3.00), 1.00 m"),
    ({"pose": (0.0, 0.0, 2.5)}, "0.64 rad from the scenario's start"),
])
def test_robot_not_ready_is_refused(relay, message):
    lcm = DrakeLcm("memq://")
    with Relay(lcm, **relay):
        with pytest.raises(InputError) as error:
            runner.run_hardware(load_scenario("lab_single_cube"), "pd", lcm=lcm, time_limit=0.5)
    assert message in str(error.value)
    assert relay_commands_are_none(lcm)


def relay_commands_are_none(lcm):
    """Nothing was sent to the robot (the check comes before the loop)."""
    received = []
    lcm.Subscribe(COMMAND_CHANNEL, received.append)
    lcm.HandleSubscriptions(0)
    return received == []


def test_cli_refuses_a_pose_in_another_frame(capsys, monkeypatch):
    lcm = DrakeLcm("memq://")
    monkeypatch.setattr(runner, "open_lcm", lambda url: lcm)
    with Relay(lcm, frame="map"):
        assert main(["hardware", "lab_single_cube", "--lcm-url", "memq://"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "frame 'map'" in err


def test_clock_tolerance_is_well_inside_the_watchdog():
    from drake_nav.hardware.bridge import WATCHDOG_TIMEOUT

    assert runner.CLOCK_TOLERANCE <= WATCHDOG_TIMEOUT / 2
    with pytest.raises(InputError, match="0.150 s behind"):
        runner.check_clock(_pose(0, 0, 0, utime=99_850_000), now=100.0,
                           tolerance=runner.CLOCK_TOLERANCE)


def test_loop_guard_stops_the_robot_while_the_loop_lags():
    from drake_nav.hardware.realtime import LoopGuard

    lcm = DrakeLcm("memq://")
    commands = []
    lcm.Subscribe(COMMAND_CHANNEL, lambda data: commands.append(husky_command_t.decode(data)))
    with LoopGuard(lcm, lambda t: round(t * 1e6), max_lag=0.05) as guard:
        guard.start(10.0)
        for _ in range(4):  # the loop keeps up: nothing sent
            time.sleep(0.025)
            guard.beat(guard.now())
        lcm.HandleSubscriptions(0)
        assert commands == [] and guard.lag_events == 0
        time.sleep(0.2)  # a step that takes 0.2 s: zero commands from the guard
        lcm.HandleSubscriptions(0)
        assert len(commands) >= 3 and all((c.v, c.omega) == (0.0, 0.0) for c in commands)
        assert commands[-1].utime > 10.1e6  # stamped with the time it should be
        guard.beat(guard.now())  # caught up: the guard is quiet again
        sent = len(commands)
        time.sleep(0.03)
        lcm.HandleSubscriptions(0)
    assert len(commands) == sent and guard.lag_events == 1


def test_a_slow_step_is_covered_by_the_guard(monkeypatch):
    """A replanning step that freezes the loop for 0.3 s: the guard sends zero
    commands meanwhile, the summary counts it, and the health line reports it."""
    import io

    class Slow(Simulator):
        def AdvanceTo(self, t):
            super().AdvanceTo(0.5)
            time.sleep(0.3)  # the loop is frozen, as in a long planning query
            super().AdvanceTo(t)

    monkeypatch.setattr(runner, "Simulator", Slow)
    lcm = DrakeLcm("memq://")
    report = io.StringIO()
    summary = runner.run_hardware(load_scenario("lab_single_cube"), "pd", lcm=lcm,
                                  fake_husky=True, time_limit=1.6, report=report)
    # The freeze is seen as a lag and covered by the guard's zero commands. (The rate
    # over a whole second can stay near 1: the loop catches up after the freeze.)
    assert summary["health"]["lag_events"] >= 1 and summary["health"]["guard_stops"] >= 5
    lines = report.getvalue().splitlines()
    assert lines and "real-time rate" in lines[0] and "newest pose" in lines[0]


def test_scenario_frame_field(tmp_path):
    from drake_nav.scenario import ScenarioError

    text = (load_scenario.__globals__["MODELS_DIR"] / "lab_single_cube.yaml").read_text()
    assert load_scenario("lab_single_cube").frame == "site"  # the default
    path = tmp_path / "mocap.yaml"
    path.write_text(text + "\nframe: mocap\n")
    assert load_scenario(str(path)).frame == "mocap"
    path.write_text(text + "\nframe: 'two words'\n")
    with pytest.raises(ScenarioError, match="frame"):
        load_scenario(str(path))
