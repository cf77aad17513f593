"""All state in the Context, system by system: each stateful system, driven with two
different input sequences in two contexts stepped interleaved, gives exactly the
outputs each context gives stepped alone (no state, and no cache keyed by it, is kept
in Python attributes shared between contexts)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from diagrams.navigation import stabilizer_gains
from diagrams.perception import lidar_config
from drake_nav.estimation import IntermittentEkf
from drake_nav.geometry import ObstacleSet
from drake_nav.governor.parameters import governor_parameters
from drake_nav.perception.lidar import cast_rays
from drake_nav.planning import Path, VeshpPlanner
from drake_nav.scenario import load_scenario
from drake_nav.systems import (ExplicitReferenceGovernor, LidarSensor, ObstacleMapper,
                               PlannerSystem, WaypointSelector)

SCENARIO = load_scenario("construction_site")
START = np.asarray(SCENARIO.start, float)


def _comparable(value):
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, ObstacleSet):
        return value.fingerprint
    return value


def _snapshot(system, context) -> dict:
    return {system.get_output_port(i).get_name(): _comparable(
        system.get_output_port(i).Eval(context)) for i in range(system.num_output_ports())}


def _run(system, drives, steps: int, dt: float) -> list:
    """Per drive (k -> {input: value}, the inputs over slice k), the outputs after
    each of ``steps`` slices of ``dt`` s, the drives' contexts stepped interleaved."""
    simulators = []
    for drive in drives:
        context = system.CreateDefaultContext()
        for name, value in drive(0).items():
            system.GetInputPort(name).FixValue(context, value)
        simulators.append(Simulator(system, context))
        simulators[-1].Initialize()
    logs = [[] for _ in drives]
    for k in range(1, steps + 1):
        for simulator, drive, log in zip(simulators, drives, logs):
            context = simulator.get_mutable_context()
            for name, value in drive(k - 1).items():
                system.GetInputPort(name).FixValue(context, value)
            simulator.AdvanceTo(k * dt)
            log.append(_snapshot(system, context))
    return logs


def _check(system, first, second, steps, dt):
    together = _run(system, [first, second], steps, dt)
    alone = [_run(system, [drive], steps, dt)[0] for drive in (first, second)]
    for log, reference in zip(together, alone):
        for k, (a, b) in enumerate(zip(log, reference)):
            np.testing.assert_equal(a, b, err_msg=f"slice {k}")
    return together


def _differ(a: dict, b: dict) -> bool:
    try:
        np.testing.assert_equal(a, b)
    except AssertionError:
        return True
    return False


def _moving(start, velocity, dt):
    """A pose moving at ``velocity`` [vx, vy] (m/s) from ``start``, its heading along it."""
    heading = math.atan2(velocity[1], velocity[0])
    return lambda k: np.array([start[0] + velocity[0] * k * dt,
                               start[1] + velocity[1] * k * dt, heading])


def test_governor():
    robot, bounds = SCENARIO.robot_model, SCENARIO.bounds
    governor = ExplicitReferenceGovernor(
        robot, bounds.min, bounds.max, params=governor_parameters(robot),
        gains=stabilizer_gains(SCENARIO))
    dt = 1 / 40
    everything, modelled = ObstacleSet(SCENARIO.obstacles), ObstacleSet(
        SCENARIO.modelled_obstacles)

    def drive(goal, obstacles, velocity):
        pose = _moving(START, velocity, dt)
        return lambda k: {"pose": pose(k), "local_goal": np.array([*goal, 0.0]),
                          "obstacles": obstacles, "position_std": [0.02]}

    first = drive((-5.0, -3.0), everything, (0.3, 0.3))
    second = drive((-7.0, -1.5), modelled, (0.1, 0.4))
    logs = _check(governor, first, second, 80, dt)
    assert _differ(logs[0][-1], logs[1][-1])
    assert np.linalg.norm(logs[0][-1]["reference"][:2] - START[:2]) > 0.5  # q_v moved
    assert len(governor.update_log) == 4 * 80  # timed, outside the Context


def test_planner_system():
    planner = PlannerSystem(VeshpPlanner.from_scenario(SCENARIO, clearance=0.05),
                            blocking_radius=SCENARIO.robot_model.radius + 0.05)
    bucket = [o for o in SCENARIO.obstacles if not o.modelled]
    dt = 1 / 40

    def drive(goal, detect_at):
        return lambda k: {"goal": np.asarray(goal, float), "pose": START,
                          "detections": bucket if k >= detect_at else []}

    first, second = drive(SCENARIO.goals[0], 5), drive((-1.0, 2.0), 10**6)
    logs = _check(planner, first, second, 12, dt)
    assert _differ(logs[0][-1], logs[1][-1])
    assert logs[0][-1]["path"] != logs[0][0]["path"]  # replanned round the bucket


def test_waypoint_selector():
    selector = WaypointSelector(0.1, pass_plane=True)
    dt = 1 / 40
    paths = (Path(np.array([[0, 0], [1, 0], [1, 1], [2, 1]], float)),
             Path(np.array([[0, 0], [0, 1], [-1, 1]], float)))

    def drive(path, velocity):
        pose = _moving((0.0, 0.0), velocity, dt)
        return lambda k: {"path": path, "tracked_pose": pose(k)}

    logs = _check(selector, drive(paths[0], (1.0, 0.3)), drive(paths[1], (0.0, 1.0)),
                  60, dt)
    assert _differ(logs[0][-1], logs[1][-1])
    assert _differ(logs[0][0], logs[0][-1])  # advanced along its path


def _scan_drive(config, world, start, velocity, dt):
    pose = _moving(start, velocity, dt)
    angles = config.angles()
    return lambda k: {"scan": cast_rays(pose(k), angles, world, config.range_max,
                                        config.range_min),
                      "pose": pose(k), "position_std": [0.005], "heading_std": [0.002]}


def test_lidar_and_obstacle_mapper():
    config = lidar_config(SCENARIO)
    lidar = LidarSensor(config, SCENARIO.obstacles, seed=3)
    dt = config.period
    first, second = _moving((-3.0, 0.0), (0.2, 0.0), dt), _moving((-1.5, -1.5), (0.0, 0.1), dt)
    logs = _check(lidar, lambda k: {"pose": first(k)}, lambda k: {"pose": second(k)}, 20, dt)
    assert _differ(logs[0][-1], logs[1][-1])

    mapper = ObstacleMapper(config, SCENARIO.modelled_obstacles, SCENARIO.robot_model.radius)
    world = ObstacleSet(SCENARIO.obstacles)
    logs = _check(mapper, _scan_drive(config, world, (-3.0, 0.0, 0.0), (0.2, 0.0), dt),
                  _scan_drive(config, world, (5.0, -8.0, 0.0), (0.0, 0.1), dt), 20, dt)
    assert logs[0][-1]["detections"] and not logs[1][-1]["detections"]  # the bucket


@pytest.mark.parametrize("valid_every", [1, 3])
def test_ekf(valid_every):
    dt = 1 / 60
    ekf = IntermittentEkf(START, dt)
    covariance = np.diag([0.02**2, 0.02**2, 0.01**2]).ravel()

    def drive(seed, velocity):
        rng = np.random.default_rng(seed)
        noise = rng.normal(0.0, 0.02, (200, 3))
        pose = _moving(START, velocity, dt)
        return lambda k: {
            "pose_measurement": [*(pose(k) + noise[k]), k * dt, float(k % valid_every == 0)],
            "pose_measurement_covariance": covariance,
            "velocity": [float(np.hypot(*velocity)), 0.0]}

    logs = _check(ekf, drive(1, (0.5, 0.0)), drive(2, (0.0, 0.3)), 60, dt)
    assert _differ(logs[0][-1], logs[1][-1])


def test_nmpc_controller():
    """Its wall times are in ``update_log``, not in ``solve_info``: the outputs of two
    contexts match those of each alone (they did not while the times were state)."""
    from drake_nav.systems import NmpcController

    controller = NmpcController(SCENARIO.robot_model, SCENARIO.obstacles, SCENARIO.bounds)
    dt = 1 / 40

    def drive(goal, velocity):
        pose = _moving(START, velocity, dt)
        return lambda k: {"pose": pose(k), "local_goal": np.array([*goal, 0.0])}

    logs = _check(controller, drive((-5.0, -3.0), (0.3, 0.3)), drive((-7.0, -1.0), (0.1, 0.4)),
                  12, dt)
    assert _differ(logs[0][-1], logs[1][-1])
    assert len(controller.update_log) == 4 * 12 and controller.update_log.columns[0] == "step_ms"
