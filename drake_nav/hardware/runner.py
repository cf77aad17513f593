"""Runs a mission on the robot in real time (``drake-nav hardware``)."""

from __future__ import annotations

import dataclasses as dc
import math
import os
import sys
import tempfile
import time

from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from diagrams import MakeLcmLoopbackDiagram, MakeNavigationDiagram
from drake_nav.errors import InputError
from drake_nav.hardware.bridge import COMMAND_CHANNEL, POSE_CHANNEL
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t
from drake_nav.hardware.realtime import MAX_LAG, HealthReport, LoopGuard
from drake_nav.hardware.remote_stop import terminal_keys
from drake_nav.options import check_seconds
from drake_nav.scenario import Scenario, validate_scenario
from drake_nav.simulation_config import SimulationConfig, resolve_simulation_config
from drake_nav.control import wrap_angle

#: How long to wait for the robot's first pose before giving up (s).
FIRST_POSE_TIMEOUT = 10.0
#: The first pose's time stamp may differ from this computer's clock by this much (s):
#: clock skew plus the localisation's latency, well inside the 0.25 s watchdog, so
#: that the bridge's staleness check keeps most of its margin for the link.
CLOCK_TOLERANCE = 0.1
#: The robot's first pose must be within this of the scenario's start (m, rad): the
#: mission was planned from there (put the robot on its start mark).
START_TOLERANCE = (0.3, 0.3)


def open_lcm(url: str = "", field: str = "--lcm-url"):
    """``DrakeLcm(url)``, or an :class:`~drake_nav.errors.InputError` naming ``field`` if
    LCM cannot open it. (LCM reports such a URL only on the process's stderr and carries
    on without a network; the report becomes the error.)"""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as capture:
        os.dup2(capture.fileno(), 2)
        try:
            lcm = DrakeLcm(url)
        except RuntimeError as error:
            lcm, report = None, str(error)
        else:
            report = ""
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        capture.seek(0)
        report = (report or capture.read().decode(errors="replace")).strip()
    if lcm is None or report.startswith("Error"):
        reason = report.splitlines()[0].removeprefix("Error: ")
        raise InputError(f"cannot open {url!r}: {reason}", field=field)
    return lcm


def wait_for_first_pose(lcm, timeout: float = FIRST_POSE_TIMEOUT,
                        channel: str = POSE_CHANNEL) -> husky_pose_t:
    """The first valid, finite pose message on ``channel`` within ``timeout`` s of wall
    time; an :class:`~drake_nav.errors.InputError` naming the channel if none comes."""
    received = []

    def handle(data: bytes) -> None:  # called from C: must not raise
        try:
            message = husky_pose_t.decode(data)
        except ValueError:
            return
        fields = (message.x, message.y, message.theta, *message.covariance)
        if message.valid and all(math.isfinite(f) for f in fields):
            received[:] = [message]

    lcm.Subscribe(channel, handle)
    deadline = time.monotonic() + timeout
    while not received and (remaining := deadline - time.monotonic()) > 0:
        lcm.HandleSubscriptions(max(1, int(min(remaining, 0.1) * 1000)))
    if not received:
        raise InputError(f"no valid pose within {timeout:g} s (is the robot's relay running, "
                         f"on the same LCM URL, {lcm.get_lcm_url()}?)",
                         source=f"LCM channel {channel}")
    return received[0]


def check_clock(message: husky_pose_t, now: float, tolerance: float,
                channel: str = POSE_CHANNEL) -> None:
    """Raises an InputError if the robot's clock (the message's utime) and this
    computer's (``now``, Unix time) differ by more than ``tolerance`` s: the bridge
    would drop every pose as stale or from the future."""
    skew = message.utime * 1e-6 - now
    if abs(skew) > tolerance:
        raise InputError(
            f"the robot's clock is {abs(skew):.3f} s {'ahead of' if skew > 0 else 'behind'} "
            f"this computer's (more than {tolerance:g} s): synchronise them (e.g. chrony)",
            source=f"LCM channel {channel}", field="utime")


def check_frame(scenario: Scenario, message: husky_pose_t, channel: str = POSE_CHANNEL) -> None:
    """Raises an InputError unless the pose is in the scenario's frame."""
    if message.frame != scenario.frame:
        raise InputError(f"the robot's pose is in frame {message.frame!r}, the scenario in "
                         f"{scenario.frame!r} (set the relay's localisation source, or the "
                         f"scenario's frame)", source=f"LCM channel {channel}", field="frame")


def check_start(scenario: Scenario, message: husky_pose_t, tolerance=START_TOLERANCE,
                channel: str = POSE_CHANNEL) -> None:
    """Raises an InputError if the robot's pose and the scenario's start differ by more
    than ``tolerance`` = (metres, radians)."""
    x, y, theta = scenario.start
    distance = math.hypot(message.x - x, message.y - y)
    turn = abs(wrap_angle(message.theta - theta))
    if distance > tolerance[0] or turn > tolerance[1]:
        raise InputError(
            f"the robot is at ({message.x:.2f}, {message.y:.2f}, {message.theta:.2f}), "
            f"{distance:.2f} m and {turn:.2f} rad from the scenario's start "
            f"{[round(v, 2) for v in scenario.start]} (more than {tolerance[0]:g} m or "
            f"{tolerance[1]:g} rad)", source=f"LCM channel {channel}", field="start")


def start_from_robot(scenario: Scenario, message: husky_pose_t) -> Scenario:
    """The scenario with its start replaced by the robot's pose, checked (the robot
    must be inside the bounds and clear of every obstacle)."""
    started = dc.replace(scenario, start=[message.x, message.y, message.theta])
    validate_scenario(started, source=f"LCM channel {POSE_CHANNEL} (the robot's pose)")
    return started


def publish_stop(lcm, utime: int, channel: str = COMMAND_CHANNEL) -> None:
    """Publishes a zero velocity command stamped ``utime`` (µs)."""
    message = husky_command_t()
    message.utime = int(utime)
    lcm.Publish(channel, message.encode())


def run_hardware(
    scenario: Scenario,
    method: str = "veshp+erg",
    *,
    lcm,
    fake_husky: bool = False,
    time_limit: float | None = None,
    first_pose_timeout: float = FIRST_POSE_TIMEOUT,
    start_tolerance=START_TOLERANCE,
    report=sys.stderr,
    keys=None,
    config: SimulationConfig | None = None,
) -> dict:
    """Runs ``method`` on the robot over ``lcm`` in real time, until every goal is
    reached (as the robot believes), ``time_limit`` (default: the scenario's) passes,
    or Ctrl-C; then publishes a zero command.

    On the robot, the mission starts from the robot's first valid pose (the
    scenario's start is replaced by it), and the bridge's clock offset is the Unix
    time at which the diagram's clock reads 0: the robot must stamp its poses with
    Unix time, synchronised with this computer's within :data:`CLOCK_TOLERANCE`,
    in the scenario's ``frame``, within ``start_tolerance`` (m, rad) of its start
    (all checked on the first pose: an InputError, exit 2, before anything moves).
    ``config`` (:class:`~drake_nav.simulation_config.SimulationConfig`, default the
    defaults) sets the seed, plant (of the fake Husky), perception, log period and
    integrator; its real-time rate is always 1 here.
    ``fake_husky=True`` runs the fake Husky in this process instead (a dry run of
    the real-time loop, e.g. to watch the channels with ``lcm-spy``); its clock is
    the diagram's.

    While it runs: every second a health line on ``report`` (real-time rate, age of
    the newest pose; None: silent); a :class:`~drake_nav.hardware.realtime.LoopGuard`
    publishes zero commands while the loop lags the wall clock by more than
    :data:`~drake_nav.hardware.realtime.MAX_LAG`; the mission pauses on the base's
    e-stop or lockout and on a remote stop (``HUSKY_STOP``), which the terminal's keys
    send if ``keys`` (default: standard input) is a terminal
    (:mod:`~drake_nav.hardware.remote_stop`).

    Returns a summary: ``scenario``, ``method``, ``stopped`` ("mission complete",
    "time limit" or "interrupted"), ``goals_reached``, ``time_s``, ``wall_time_s``,
    ``final_pose`` (the station's), ``pose_messages`` (the bridge's
    :class:`~drake_nav.hardware.MessageCounts`) and ``health``
    (``min_realtime_rate``, ``max_pose_age_s``, ``lag_events``, ``guard_stops``).
    """
    time_limit = check_seconds(time_limit, "time_limit")
    first_pose_timeout = check_seconds(first_pose_timeout, "first_pose_timeout")
    config = resolve_simulation_config(config, realtime_rate=1.0)
    if fake_husky:
        diagram = MakeLcmLoopbackDiagram(scenario, method, config=config, lcm=lcm)
        navigation = diagram.GetSubsystemByName("navigation")
    else:
        first = wait_for_first_pose(lcm, first_pose_timeout)
        check_clock(first, time.time(), CLOCK_TOLERANCE)
        check_frame(scenario, first)
        check_start(scenario, first, start_tolerance)
        scenario = start_from_robot(scenario, first)
        diagram = navigation = MakeNavigationDiagram(scenario, method, config=config,
                                                     hardware=True, lcm=lcm)
    bridge = navigation.GetSubsystemByName("station")
    goals = navigation.GetSubsystemByName("goal_sequencer")
    simulator = Simulator(diagram)
    ApplySimulatorConfig(config.simulator, simulator)
    context = simulator.get_mutable_context()
    goals_context = goals.GetMyContextFromRoot(context)
    clock_offset = 0.0 if fake_husky else time.time() - context.get_time()
    bridge.set_clock_offset(context, clock_offset)
    guard = LoopGuard(lcm, lambda t: round((t + clock_offset) * 1e6), max_lag=MAX_LAG)
    health = HealthReport(report) if report is not None else None
    receiver = bridge.GetSubsystemByName("pose_receiver")
    last_pose = receiver.GetOutputPort("last_valid_pose_time")
    receiver_context = receiver.GetMyContextFromRoot(context)

    def monitor(root):
        t = root.get_time()
        guard.beat(t)
        if health is not None:
            health.update(t, t - last_pose.Eval(receiver_context)[0], bridge.paused(root))
        if goals.mission_complete(goals_context):
            return EventStatus.ReachedTermination(goals, "mission complete")
        return EventStatus.DidNothing()

    simulator.set_monitor(monitor)
    started = time.perf_counter()
    stopped = "time limit"
    try:
        stamp = lambda: round((guard.now() + clock_offset) * 1e6)  # noqa: E731
        with guard, terminal_keys(lcm, stamp, keys):
            simulator.Initialize()
            guard.start(context.get_time())
            simulator.AdvanceTo(scenario.time_limit if time_limit is None else time_limit)
        if goals.mission_complete(goals_context):
            stopped = "mission complete"
    except KeyboardInterrupt:
        stopped = "interrupted"
    finally:
        publish_stop(lcm, round((context.get_time() + clock_offset) * 1e6))
    station_context = bridge.GetMyContextFromRoot(context)
    return {
        "scenario": scenario.name,
        "method": method,
        "stopped": stopped,
        "goals_reached": goals.goals_reached(goals_context),
        "time_s": float(context.get_time()),
        "wall_time_s": time.perf_counter() - started,
        "final_pose": bridge.GetOutputPort("pose").Eval(station_context).tolist(),
        "pose_messages": dc.asdict(bridge.message_counts(context)),
        "health": {**(health.summary() if health is not None else {}),
                   "lag_events": guard.lag_events, "guard_stops": guard.stops},
    }
