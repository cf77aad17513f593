"""Runs a scenario through the navigation diagram and scores it (``drake-nav simulate``)."""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses as dc
import functools
import math
import pathlib
import time

import numpy as np
from pydrake.systems.framework import EventStatus

from diagrams import MakeLcmLoopbackDiagram, MakeNavigationDiagram
from drake_nav.geometry import ObstacleSet
from drake_nav.errors import InputError
from drake_nav.governor.parameters import with_profile
from drake_nav.metrics import score_run
from drake_nav.options import check_nonnegative, check_seconds
from drake_nav.planning import Path
from drake_nav.scenario import Scenario, validate_scenario
from drake_nav.simulation_config import (SimulationConfig, make_simulator,
                                         resolve_simulation_config)
from drake_nav.time_bound import executed_path, time_bound
from drake_nav.visualization.meshcat_view import recording


REFEREE_LOGS = ("pose_log", "estimate_log", "command_log", "reference_log")


@contextlib.contextmanager
def _single_threaded_blas():
    """numpy's OpenBLAS on one thread while the loop runs: its matrices are 3 × 3 (the
    ekf's), and on a loaded machine OpenBLAS's worker threads spin for each call
    (``np.linalg.solve`` of a 3 × 3 took ~0.6 ms instead of ~15 µs: a third of the
    simulation's time in a profile on the shared 2-core machine). Restored after."""
    library = _openblas()
    if library is None:
        yield
        return
    before = library.openblas_get_num_threads64_()
    library.openblas_set_num_threads64_(1)
    try:
        yield
    finally:
        library.openblas_set_num_threads64_(before)


@functools.cache
def _openblas():
    """numpy's bundled OpenBLAS (ctypes), or None where it is not found."""
    try:
        libs = pathlib.Path(np.__file__).parent.parent / "numpy.libs"
        for candidate in sorted(libs.glob("libopenblas*.so*")):
            library = ctypes.CDLL(str(candidate))
            if hasattr(library, "openblas_set_num_threads64_") and hasattr(
                    library, "openblas_get_num_threads64_"):
                return library
    except OSError:
        pass
    return None


@dc.dataclass
class SimulationResult:
    """A scored run: ``summary`` is the JSON of docs/cli.md; the rest are the logs.

    ``times`` (T,) s; ``poses`` (T, 3) true pose; ``commands`` (T, 2) the stabilizer's
    unsaturated [v, ω]; ``references`` (T, 3) the reference it tracked; ``paths`` the
    planned paths, in order; ``estimates`` (T, 3) the ekf's q̂ (θ wrapped);
    ``measurement_counts`` the ekf's {"accepted", "gated", "invalid"} at the end.
    Governed methods also log, at the governor's rate, ``margin_times`` (G,),
    ``margins`` (G, 3) [Δp, Δu, Δo] and ``dsm`` (G,) Δ_T; ``stuck`` tells whether the
    governor reported being stuck (the run then ends).
    ``controller_log`` the controller's ``update_log`` values, one row per update that
    ran, the first column its wall time (ms): the governor's ``update_ms``, NMPC's
    ``SOLVE_INFO``; None for ``pd``.
    With lidar perception, ``detections`` the mapper's detected obstacles at the end
    (Obstacle list) and ``scan`` the last scan as (true pose [x, y, θ], beam angles
    (B,) in the robot frame, ranges (B,), m, ``inf`` = no return).
    """

    scenario: Scenario
    summary: dict
    times: np.ndarray
    poses: np.ndarray
    commands: np.ndarray
    references: np.ndarray
    paths: list[Path]
    estimates: np.ndarray | None = None
    measurement_counts: dict | None = None
    margin_times: np.ndarray | None = None
    margins: np.ndarray | None = None
    dsm: np.ndarray | None = None
    stuck: bool = False
    controller_log: np.ndarray | None = None
    detections: list | None = None
    scan: tuple | None = None


def simulate(
    scenario: Scenario,
    method: str = "veshp+erg",
    *,
    config: SimulationConfig | None = None,
    include_unmodelled: bool = True,
    time_limit: float | None = None,
    via_lcm: bool = False,
    meshcat=None,
    stop_on_collision: bool = False,
    stop_when_reached: bool = False,
    lcm_faults=(),
    latency: float = 0.0,
    profile: str | None = None,
    plant: str | None = None,
    seed: int | None = None,
    perception: str | None = None,
    realtime_rate: float | None = None,
) -> SimulationResult:
    """Simulates ``method`` on ``scenario`` until every goal is reached (as the robot
    believes) or ``time_limit`` (default: the scenario's) passes, and scores the run
    from the true state. ``include_unmodelled=False`` removes the unmodelled obstacles
    from the world (the paper's Table 1 without "*").

    ``config`` (:class:`~drake_nav.simulation_config.SimulationConfig`, default its
    defaults) says how: the seed of the simulated sensors' noise and drops (the same
    seed gives the same run), the ``plant`` (``kinematic``, eq. 7, or ``realistic``:
    velocity lag and acceleration limits), the perception, the loggers' period, the
    LCM URL and Drake's integrator and real-time rate. ``plant``, ``seed`` (its
    ``random_seed``), ``perception`` and ``realtime_rate`` (its
    ``simulator.target_realtime_rate``: 1 runs in real time, 0 as fast as possible),
    when given, replace the config's.

    ``via_lcm=True`` runs the hardware diagram against the fake Husky over LCM
    (the config's ``lcm_url``, default ``memq://``; its pose sensor seeded with the
    seed) and scores the fake Husky's true pose; ``lcm_faults``
    (:class:`~drake_nav.hardware.faults.LinkFault` s) then disturb its LCM links, and
    ``latency`` (s) delays its poses (with jitter; see
    :class:`~drake_nav.hardware.fake_husky.PosePublisher`).

    With a ``meshcat`` (pydrake.geometry.Meshcat) the run is drawn there and recorded:
    afterwards the browser can replay it and ``meshcat.StaticHtml()`` saves the replay.

    Benchmark rules (BARN): ``stop_on_collision`` ends the run when the true robot
    disk touches an obstacle, ``stop_when_reached`` as soon as the true position has
    reached every goal in order within the scenario's ``goal_tolerance`` (rather than
    when the robot believes it has).

    The perception is ``lidar`` (the default: the unmodelled obstacles are sensed,
    mapped and replanned round) or ``oracle`` (the governor knows them from t = 0);
    over LCM only ``oracle``.

    ``profile`` names the governor's and stabilizer's parameter set (``fast`` by
    default, ``paper`` for the paper's; ``models/profiles/``, docs/speed.md).

    The summary's ``outcome`` (docs/replanning.md): ``collision`` if the true robot
    touched an obstacle, else ``reached`` (every goal, in order), ``blocked`` (the
    planner found no path in the known map: the robot held its place; ``blocked``
    in the summary says which goal), ``stuck`` (a path exists but the governor made
    no progress: a defect) or ``timeout``.

    Bad arguments raise an :class:`~drake_nav.errors.InputError` naming them, before
    anything runs."""
    time_limit = check_seconds(time_limit, "time_limit")
    config = resolve_simulation_config(config, plant=plant, seed=seed, perception=perception,
                                       realtime_rate=realtime_rate)
    if lcm_faults and not via_lcm:
        raise InputError("LCM faults need via_lcm=True", field="lcm_faults")
    if check_nonnegative(latency, "latency") and not via_lcm:
        raise InputError("a latency needs via_lcm=True", field="latency")
    validate_scenario(scenario, source=getattr(scenario, "name", "") or "<scenario>")
    if not include_unmodelled:
        scenario = scenario.without_unmodelled()
    scenario = with_profile(scenario, profile or getattr(scenario, "profile", None),
                            "profile")
    if via_lcm:
        diagram = MakeLcmLoopbackDiagram(scenario, method, config=config, meshcat=meshcat,
                                         faults=lcm_faults, latency=latency)
        navigation = diagram.GetSubsystemByName("navigation")
    else:
        diagram = navigation = MakeNavigationDiagram(
            scenario, method, config=config, meshcat=meshcat, profile=scenario.profile)
    simulator = make_simulator(diagram, config)
    context = simulator.get_mutable_context()
    goals = navigation.GetSubsystemByName("goal_sequencer")
    goals_context = goals.GetMyContextFromRoot(context)

    governor = navigation.GetSubsystemByName("governor") if navigation.HasSubsystemNamed(
        "governor") else None
    governor_context = governor.GetMyContextFromRoot(context) if governor else None
    planner = navigation.GetSubsystemByName("planner")
    planner_context = planner.GetMyContextFromRoot(context)
    handover = navigation.GetSubsystemByName("obstacle_handover") if (
        navigation.HasSubsystemNamed("obstacle_handover")) else None
    handover_context = handover.GetMyContextFromRoot(context) if handover else None

    # The truth: the station's pose in simulation, the fake Husky's over LCM.
    station = diagram.GetSubsystemByName("fake_husky") if via_lcm else (
        navigation.GetSubsystemByName("station"))
    truth = station.GetOutputPort("true_pose" if via_lcm else "pose")
    station_context = station.GetMyContextFromRoot(context)
    obstacles = ObstacleSet(scenario.obstacles)
    referee = {"next_goal": 0}
    carry_on = EventStatus.DidNothing()  # returned by value: one object serves every step

    def monitor(root_context):
        if stop_on_collision or stop_when_reached:
            position = truth.Eval(station_context)[:2]
            if stop_on_collision and obstacles.clearance(
                    [position], scenario.robot_model.radius)[0] <= 0:
                return EventStatus.ReachedTermination(station, "collision")
            k = referee["next_goal"]
            if stop_when_reached and np.hypot(*(position - scenario.goals[k])) <= (
                    scenario.goal_tolerance):
                referee["next_goal"] = k = k + 1
                if k == len(scenario.goals):
                    return EventStatus.ReachedTermination(station, "every goal reached")
        if goals.mission_complete(goals_context):
            return EventStatus.ReachedTermination(goals, "every goal reached")
        if planner.blocked(planner_context):
            return EventStatus.ReachedTermination(planner, "no path to the goal")
        if governor is not None and governor.memory(governor_context).stuck and not (
                handover is not None and handover.pending(handover_context)) and not (
                planner.pending(planner_context)):
            return EventStatus.ReachedTermination(governor, "the governor is stuck")
        return carry_on

    simulator.set_monitor(monitor)
    with recording(meshcat, navigation, context), _single_threaded_blas():
        started, cpu_started = time.perf_counter(), time.process_time()
        simulator.Initialize()
        simulator.AdvanceTo(scenario.time_limit if time_limit is None else time_limit)
        wall_time = time.perf_counter() - started
        cpu_time = time.process_time() - cpu_started
    # The referee's logs record the final state too (a run may stop between samples).
    referee_logs = [navigation.GetSubsystemByName(name) for name in REFEREE_LOGS]
    if via_lcm:
        referee_logs.append(diagram.GetSubsystemByName("true_pose_log"))
    for sink in referee_logs:
        sink.ForcedPublish(sink.GetMyContextFromRoot(context))

    def log(name, owner=navigation):
        return owner.GetSubsystemByName(name).FindLog(context)

    times = log("pose_log").sample_times()
    poses, commands, references, estimates = (
        log(name).data().T
        for name in ("pose_log", "command_log", "reference_log", "estimate_log")
    )
    if via_lcm:  # the station's pose is the robot's report: score the fake's truth
        poses = log("true_pose_log", diagram).data().T
    paths = planner.planned_paths(planner_context)
    summary = score_run(
        scenario, method, times, poses, commands,
        planned_lengths=[p.length for p in paths], estimates=estimates,
        wall_time_s=wall_time,
    )
    summary["time_s"] = float(context.get_time())
    # The process's CPU time over the same span: on a shared machine the wall time
    # also counts the time other processes held the cores.
    summary["cpu_time_s"] = cpu_time
    blocked = planner.blocked(planner_context)
    stuck = governor is not None and bool(governor.memory(governor_context).stuck)
    summary["outcome"] = run_outcome(summary, bool(blocked), stuck)
    summary["blocked"] = blocked
    summary["replans"] = int(planner.memory(planner_context).replans)
    robot = scenario.robot_model
    realistic = config.plant == "realistic"
    bound = time_bound(executed_path(paths), robot.v_max, robot.omega_max,
                       heading=scenario.start[2],
                       accel_max=robot.accel_max if realistic else math.inf,
                       alpha_max=robot.alpha_max if realistic else math.inf)
    summary["t_bound_s"] = bound
    summary["profile"] = scenario.profile
    summary["time_ratio"] = summary["time_s"] / bound if bound > 0 else None
    ekf = navigation.GetSubsystemByName("ekf")
    counts = ekf.measurement_counts(ekf.GetMyContextFromRoot(context))
    result = SimulationResult(scenario, summary, times, poses, commands, references, paths,
                              estimates, counts)
    if governor is not None:
        result.margin_times = log("margins_log").sample_times()
        result.margins = log("margins_log").data().T
        result.dsm = log("dsm_log").data()[0]
        result.stuck = stuck
    summary["detections"] = None  # oracle: nothing is sensed
    if navigation.HasSubsystemNamed("obstacle_mapper"):
        mapper = navigation.GetSubsystemByName("obstacle_mapper")
        lidar = navigation.GetSubsystemByName("lidar")
        result.detections = list(mapper.GetOutputPort("detections").Eval(
            mapper.GetMyContextFromRoot(context)))
        result.scan = (truth.Eval(station_context).copy(), lidar.angles(),
                       lidar.GetOutputPort("scan").Eval(lidar.GetMyContextFromRoot(context)))
        summary["detections"] = len(result.detections)
    for name in ("governor", "nmpc"):
        if navigation.HasSubsystemNamed(name):
            result.controller_log = navigation.GetSubsystemByName(name).update_log.values()
    return result


OUTCOMES = ("reached", "blocked", "stuck", "timeout", "collision")


def run_outcome(summary: dict, blocked: bool, stuck: bool) -> str:
    """The outcome of a scored run (one of OUTCOMES): a collision first, then whether
    every goal was reached (by the true pose, in order), then why the run ended."""
    if summary["collision"]:
        return "collision"
    if summary["reached_goal"]:
        return "reached"
    if blocked:
        return "blocked"
    return "stuck" if stuck else "timeout"
