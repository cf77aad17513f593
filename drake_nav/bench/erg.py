"""Governor update time: median and 95th percentile with 10, 50 and 300 obstacles.

Random 20 × 20 m scenes of cylinders and convex polygons for the Husky (10 and 50
obstacles), and BARN-like scenes of 300 cylinders of radius 0.075 m for the Jackal
(BARN's obstacles and robot, spread over the same area); in each, the governor
drives a simulated robot (RK4 unicycle) towards a random goal for ``--steps``
updates, and every :meth:`~drake_nav.governor.ReferenceGovernor.update` is timed
(field, look-ahead, prediction and margins; not Drake's event dispatch). Peers are
in :data:`CONTROLLERS` (name -> factory(robot, lo, hi) returning an object with
``initial_state`` and ``update``), timed side by side in the same run: an NMPC
baseline is added there. JSON (SPEC §10): ``{NAME}_step_ms_median`` (50 obstacles),
``{NAME}_step_ms_p95``, ``{NAME}_step_ms_median_10``, ``{NAME}_step_ms_p95_10``,
``{NAME}_step_ms_median_300``, ``{NAME}_step_ms_p95_300``, ``{NAME}_step_ms_max``,
``{NAME}_first_update_ms_max`` (the first update of a scene, pairs found at
initialisation), ``steps``, ``scenes``.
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
from drake_nav.scenario import Cylinder, Obstacle, load_robot_model
from drake_nav.systems.polar_stabilizer import polar_control

#: Controllers timed side by side: name -> factory(robot, bounds_min, bounds_max).
CONTROLLERS = {"erg": lambda robot, lo, hi: ReferenceGovernor(
    robot, lo, hi, params=governor_parameters(robot))}
BOUNDS = ((-10.0, -10.0), (10.0, 10.0))
PERIOD = 1 / 40


def add_arguments(parser) -> None:
    count = argument(check_count, int)
    parser.add_argument("--scenes", type=count, default=10, help="random scenes per size")
    parser.add_argument("--steps", type=count, default=400, help="updates timed per scene")
    parser.add_argument("--seed", type=argument(check_seed, int), default=0)
    parser.add_argument("--quick", action="store_true", help="2 scenes of 40 updates")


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


def _advance(q, q_v, robot, substeps=4):
    dt = PERIOD / substeps

    def f(s):
        v, w = polar_control(*s, *q_v)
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
    obstacles, (scenes, steps): column 0 is each scene's first update."""
    robot = load_robot_model("jackal" if count >= BARN_LIKE else "husky_a200")
    rng = np.random.default_rng(seed + count)
    times = np.zeros((scenes, steps))
    for scene in range(scenes):
        obstacles, q, goal = random_scene(rng, count, robot)
        controller = CONTROLLERS[name](robot, *BOUNDS)
        state = controller.initial_state(q, obstacles)
        for k in range(steps):
            started = time.perf_counter()
            state = controller.update(state, q, goal, obstacles, 0.0, k * PERIOD)
            times[scene, k] = 1e3 * (time.perf_counter() - started)
            q = _advance(q, state.q_v, robot)
    return times


def run(args) -> dict:
    scenes, steps = (2, 40) if args.quick else (args.scenes, args.steps)
    result = {"scenes": scenes, "steps": steps}
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        def tqdm(iterable, **_):
            return iterable
    jobs = [(name, count) for name in CONTROLLERS for count in COUNTS]
    for name, count in tqdm(jobs, desc="bench erg", disable=None):
        times = time_updates(name, count, scenes, steps, args.seed)
        suffix = "" if count == 50 else f"_{count}"
        result[f"{name}_step_ms_median{suffix}"] = float(np.median(times))
        result[f"{name}_step_ms_p95{suffix}"] = float(np.percentile(times, 95))
        if count == 50:
            result[f"{name}_step_ms_max"] = float(np.max(times))
            result[f"{name}_first_update_ms_max"] = float(np.max(times[:, 0]))
    return result
