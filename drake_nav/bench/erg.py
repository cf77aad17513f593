"""Governor vs NMPC: per-step compute time side by side, on the same scenes and scenarios.

1. **Random scenes** (the timing of docs/cli.md): 20 × 20 m scenes of cylinders and convex
   polygons for the Husky (10 and 50 obstacles), and BARN-like scenes of 300 cylinders
   of radius 0.075 m for the Jackal. In each, a controller of :data:`CONTROLLERS`
   drives a simulated robot (RK4 unicycle) towards a random goal and every update is
   timed: the governor's :meth:`~drake_nav.governor.ReferenceGovernor.update` (field,
   look-ahead, prediction, margins) and NMPC's whole control step (warm start, SNOPT,
   safety check), neither with Drake's event dispatch. NMPC is timed on the first
   ``NMPC_STEPS`` updates of each scene (its solves are ~100× dearer) and not on the
   300-cylinder scenes (its program grows with horizon × obstacles).
2. **Scenarios**: lab_single_cube, lab_two_cubes and construction_site (with and without
   its unmodelled obstacle), each with erg, veshp+erg, nmpc and veshp+nmpc, simulated
   in full: success, path length, time, collision, and the median / p95 of the
   controller's per-step time in that run (its ``controller_log``).

JSON (docs/cli.md): ``{NAME}_step_ms_median`` and ``{NAME}_step_ms_p95`` (50 obstacles;
NAME is ``erg`` or ``nmpc``), the same with ``_10`` and ``_300``,
``{NAME}_step_ms_max``, ``{NAME}_first_update_ms_max`` (a scene's first update),
``ratio_median`` (NMPC / ERG at 50 obstacles), ``steps``, ``scenes``, and
``scenarios``: a row per run.
"""

from __future__ import annotations

import math
import time

import numpy as np
import shapely

from drake_nav.geometry import ObstacleSet
from drake_nav.governor import ReferenceGovernor
from drake_nav.governor.parameters import governor_parameters
from drake_nav.options import argument, check_count, check_seed
from drake_nav.scenario import Bounds, Cylinder, Obstacle, load_robot_model, load_scenario
from drake_nav.control import polar_control

BOUNDS = ((-10.0, -10.0), (10.0, 10.0))
PERIOD = 1 / 40
NMPC_STEPS = 80  # updates timed per scene for NMPC


class GovernorDriver:
    """The governor with the polar stabilizer: one timed update, then the robot moves."""

    def __init__(self, robot, obstacles: ObstacleSet, q):
        self.robot, self.obstacles = robot, obstacles
        self.governor = ReferenceGovernor(robot, *BOUNDS, params=governor_parameters(robot))
        self.state = self.governor.initial_state(q, obstacles)

    def step(self, q, goal, t) -> float:
        started = time.perf_counter()
        self.state = self.governor.update(self.state, q, goal, self.obstacles, 0.0, t)
        return 1e3 * (time.perf_counter() - started)

    def advance(self, q):
        return _advance(q, lambda s: polar_control(*s, *self.state.q_v), self.robot)


class NmpcDriver:
    """The NMPC controller system: one timed control step, then the robot moves."""

    def __init__(self, robot, obstacles: ObstacleSet, q):
        from drake_nav.systems import NmpcController

        self.robot = robot
        self.controller = NmpcController(robot, obstacles.obstacles, Bounds(*BOUNDS),
                                         period=PERIOD)
        self.context = self.controller.CreateDefaultContext()

    def step(self, q, goal, t) -> float:
        self.controller.GetInputPort("pose").FixValue(self.context, q)
        self.controller.GetInputPort("local_goal").FixValue(self.context, [*goal, 0.0])
        self.context.SetDiscreteState(
            self.controller.EvalUniquePeriodicDiscreteUpdate(self.context))
        return float(self.controller.update_log.values()[-1, 0])  # step_ms

    def advance(self, q):
        command = self.controller.GetOutputPort("command").Eval(self.context)
        return _advance(q, lambda s: command, self.robot)


#: Controllers timed side by side: name -> (driver class, updates timed per scene or
#: None for all, obstacle counts it is timed on).
CONTROLLERS = {"erg": (GovernorDriver, None, (10, 50, 300)),
               "nmpc": (NmpcDriver, NMPC_STEPS, (10, 50))}
#: Scenario runs: (scenario, with its unmodelled obstacles), each with these methods.
SCENARIO_RUNS = (("lab_single_cube", True), ("lab_two_cubes", True),
                 ("construction_site", True), ("construction_site", False))
SCENARIO_METHODS = ("erg", "veshp+erg", "nmpc", "veshp+nmpc")


def add_arguments(parser) -> None:
    count = argument(check_count, int)
    parser.add_argument("--scenes", type=count, default=10, help="random scenes per size")
    parser.add_argument("--steps", type=count, default=400, help="updates timed per scene")
    parser.add_argument("--seed", type=argument(check_seed, int), default=0)
    parser.add_argument("--quick", action="store_true",
                        help="2 scenes of 40 updates, and no scenario runs")
    parser.add_argument("--no-scenarios", action="store_true",
                        help="time the random scenes only")


#: Obstacle counts timed; the largest is BARN-like (cylinders of 0.075 m, the Jackal).
COUNTS = (10, 50, 300)
BARN_LIKE = 300


def random_scene(rng, count: int, robot):
    """``count`` obstacles, a start clear of them and a goal."""
    obstacles = []
    if count >= BARN_LIKE:
        centers = rng.uniform(-9, 9, (count, 2))
        obstacles = [Obstacle(cylinder=Cylinder(c.tolist(), 0.075)) for c in centers]
    while len(obstacles) < count:
        center = rng.uniform(-9, 9, 2)
        if rng.random() < 0.4:
            obstacles.append(Obstacle(cylinder=Cylinder(center.tolist(), rng.uniform(0.1, 0.5))))
            continue
        points = center + rng.uniform(-0.7, 0.7, (8, 2))
        hull = shapely.MultiPoint(points).convex_hull
        if hull.area > 0.05:
            obstacles.append(Obstacle(polygon=list(hull.exterior.coords)[:-1]))
    obstacle_set = ObstacleSet(obstacles)
    while True:
        start, goal = rng.uniform(-8, 8, (2, 2))
        if obstacle_set.clearance([start], robot.radius + 0.1)[0] > 0:
            return obstacle_set, np.array([*start, rng.uniform(-math.pi, math.pi)]), goal


def _advance(q, command, robot, substeps=4):
    """RK4 of the unicycle over one period under ``command(state) -> (v, ω)``,
    saturated at the robot's limits."""
    dt = PERIOD / substeps

    def f(s):
        v, w = command(s)
        v, w = np.clip(v, -robot.v_max, robot.v_max), np.clip(w, -robot.omega_max, robot.omega_max)
        return np.array([v * math.cos(s[2]), v * math.sin(s[2]), w])

    for _ in range(substeps):
        k1 = f(q)
        k2 = f(q + 0.5 * dt * k1)
        k3 = f(q + 0.5 * dt * k2)
        k4 = f(q + dt * k3)
        q = q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return q


def time_updates(name, count, scenes, steps, seed) -> np.ndarray:
    """Update times (ms) of controller ``name`` over the scenes with ``count``
    obstacles, (scenes, steps): column 0 is each scene's first update. The scenes are
    the same for every controller (same seed)."""
    robot = load_robot_model("jackal" if count >= BARN_LIKE else "husky_a200")
    rng = np.random.default_rng(seed + count)
    driver_class, limit = CONTROLLERS[name][:2]
    steps = min(steps, limit or steps)
    times = np.zeros((scenes, steps))
    for scene in range(scenes):
        obstacles, q, goal = random_scene(rng, count, robot)
        driver = driver_class(robot, obstacles, q)
        for k in range(steps):
            times[scene, k] = driver.step(q, goal, k * PERIOD)
            q = driver.advance(q)
    return times


def scenario_rows(methods=SCENARIO_METHODS, runs=SCENARIO_RUNS) -> list[dict]:
    """Each method on each scenario, in full: outcome and per-step time."""
    from drake_nav.simulation import simulate

    rows = []
    for name, unmodelled in runs:
        for method in methods:
            # NMPC sees every obstacle: so does the governor (oracle), for a fair match.
            result = simulate(load_scenario(name), method, include_unmodelled=unmodelled,
                              perception="oracle")
            steps = result.controller_log[:, 0]  # one row per update
            summary = result.summary
            rows.append({
                "scenario": name, "unmodelled": unmodelled, "method": method,
                **{k: summary[k] for k in ("reached_goal", "collision",
                                           "constraint_violations", "path_length_m",
                                           "time_s", "min_clearance_m")},
                "step_ms_median": float(np.median(steps)),
                "step_ms_p95": float(np.percentile(steps, 95)),
            })
    return rows


def run(args) -> dict:
    from tqdm import tqdm

    scenes, steps = (2, 40) if args.quick else (args.scenes, args.steps)
    result = {"scenes": scenes, "steps": steps}
    jobs = [(name, count) for name, (_, _, counts) in CONTROLLERS.items() for count in counts]
    for name, count in tqdm(jobs, desc="bench erg", disable=None):
        times = time_updates(name, count, scenes, steps, args.seed)
        suffix = "" if count == 50 else f"_{count}"
        result[f"{name}_step_ms_median{suffix}"] = float(np.median(times))
        result[f"{name}_step_ms_p95{suffix}"] = float(np.percentile(times, 95))
        if count == 50:
            result[f"{name}_step_ms_max"] = float(np.max(times))
            result[f"{name}_first_update_ms_max"] = float(np.max(times[:, 0]))
    result["ratio_median"] = result["nmpc_step_ms_median"] / result["erg_step_ms_median"]
    if not (args.quick or args.no_scenarios):
        result["scenarios"] = scenario_rows()
    return result
