"""Random construction sites for Monte Carlo campaigns (issue 9), seeded.

A site is a 20 × 20 m yard with the clutter of a building site: long walls (some with
a doorway), shipping containers, pallets and columns, all modelled; a start and a goal
at least 8 m apart with an admissible path between them; and one unmodelled cylinder (a
concrete bucket) dropped onto that path. The bucket may close a passage: the robot must
sense it and replan another way, or, where no other way exists
(:func:`route_exists` is False), report the goal ``blocked``. The same seed gives the
same site.
"""

import dataclasses as dc
import math

import numpy as np
import shapely

from drake_nav.errors import DrakeNavError
from drake_nav.geometry import ObstacleSet
from drake_nav.governor.parameters import governor_parameters
from drake_nav.planning import PlanningError, VeshpPlanner
from drake_nav.scenario import (
    Bounds,
    Cylinder,
    Obstacle,
    RobotChoice,
    Scenario,
    SensorConfig,
    validate_scenario,
)

HALF_SIZE = 10.0  # m: the yard is [-10, 10]²
CONTAINER = (6.06, 2.44)  # m: a 20 ft container
PALLET = (1.2, 1.0)  # m
MIN_START_GOAL = 8.0  # m
#: Sparse, noisy poses: half of the 60 Hz camera's samples are lost.
SENSOR = SensorConfig(rate_hz=60.0, arrival_probability=0.5, noise_xy_m=0.02,
                      noise_theta_rad=0.02)


class SiteGenerationError(DrakeNavError):
    """No admissible site was found for a seed within the allowed attempts."""


def random_construction_site(seed: int, *, robot: str = "husky_a200",
                             clearance: float = 0.3, attempts: int = 200) -> Scenario:
    """A random site (see the module docstring). ``clearance`` (m, beyond the robot's
    radius) is kept by the bucket from everything else, and by the path that proves
    the goal reachable (:func:`proof_planner`: also from the governor's tightened
    position bounds, which the robot cannot leave; 0.3 m, so that the governor, whose
    margins on the realistic plant with sparse poses are ~0.12 m, passes every
    corner of it at a walk rather than a crawl); the start and the goal keep at least the
    governor's cruise
    clearance (:meth:`~drake_nav.governor.parameters.GovernorParameters.cruise_clearance`,
    0.53 m for the Husky) from the modelled obstacles, so the robot can leave at once
    and arrive at speed: a robot parked against a wall is a start the governor handles
    (slowly), not a site the campaign should sample."""
    rng = np.random.default_rng(seed)
    for _ in range(attempts):
        scenario = _attempt(rng, seed, robot, clearance)
        if scenario is not None:
            validate_scenario(scenario, source=f"random site {seed}")
            return scenario
    raise SiteGenerationError(f"no admissible site for seed {seed} in {attempts} attempts")


def _attempt(rng, seed, robot_name, clearance):
    obstacles = _clutter(rng)
    base = Scenario(name=f"site_{seed}", robot=RobotChoice(model=robot_name),
                    bounds=Bounds([-HALF_SIZE] * 2, [HALF_SIZE] * 2), start=[0.0, 0.0, 0.0],
                    goals=[[0.0, 0.0]], obstacles=obstacles, sensor=dc.replace(SENSOR),
                    time_limit=240.0)
    radius = base.robot_model.radius
    keep = radius + clearance
    parameters = governor_parameters(base.robot_model)
    ends = radius + max(clearance, parameters.cruise_clearance(base.robot_model.v_max))
    start, goal = _free_point(rng, obstacles, ends), _free_point(rng, obstacles, ends)
    if start is None or goal is None or math.dist(start, goal) < MIN_START_GOAL:
        return None
    try:
        path = proof_planner(base, clearance).plan(start, goal)
    except PlanningError:
        return None
    bucket = _bucket_on(rng, path, obstacles, start, goal, keep)
    if bucket is None:
        return None
    return dc.replace(base, start=[*start, float(rng.uniform(-math.pi, math.pi))],
                      goals=[list(goal)], obstacles=obstacles + [bucket])


def route_exists(scenario: Scenario, clearance: float | None = None) -> bool:
    """Whether every goal, in order, is reachable in the *true* map (the unmodelled
    obstacles included) with the planner's narrowest clearance for the governor
    (``clearance``, default: its cancellation clearance δ_m + 5 mm, as
    ``diagrams.navigation.waypoint_clearance``): where it is not, a run's right outcome
    is ``blocked``."""
    if clearance is None:
        clearance = governor_parameters(scenario.robot_model).cancellation + 0.005
    planner = proof_planner(scenario, clearance, every_obstacle=True)
    points = [scenario.start[:2], *scenario.goals]
    try:
        for a, b in zip(points[:-1], points[1:]):
            planner.plan(a, b)
    except PlanningError:
        return False
    return True


def proof_planner(scenario: Scenario, clearance: float, *,
                  every_obstacle: bool = False) -> VeshpPlanner:
    """The planner that proves a site solvable: the modelled obstacles (or
    ``every_obstacle``, the bucket too) inflated by the robot radius plus
    ``clearance`` (m), in the governor's tightened position bounds (δ_p × half the
    range in from the yard's) shrunk by ``clearance``."""
    radius = scenario.robot_model.radius
    lo, hi = np.asarray(scenario.bounds.min, float), np.asarray(scenario.bounds.max, float)
    tightening = governor_parameters(scenario.robot_model).delta_p * 0.5 * (hi - lo)
    shrink = np.maximum(0.0, tightening - radius)  # the planner shrinks by radius + clearance
    obstacles = scenario.obstacles if every_obstacle else scenario.modelled_obstacles
    return VeshpPlanner.from_obstacles(obstacles, lo + shrink, hi - shrink, radius + clearance)


def _clutter(rng) -> list:
    obstacles = []
    for k in range(rng.integers(1, 4)):
        obstacles += _wall(rng, k)
    for k in range(rng.integers(1, 4)):
        obstacles.append(_box(rng, CONTAINER, f"container_{k}"))
    for k in range(rng.integers(3, 9)):
        obstacles.append(_box(rng, PALLET, f"pallets_{k}"))
    for k in range(rng.integers(0, 4)):
        center = rng.uniform(-8.5, 8.5, 2)
        obstacles.append(Obstacle(cylinder=Cylinder(center.tolist(), float(rng.uniform(0.2, 0.4))),
                                  name=f"column_{k}"))
    return obstacles


def _wall(rng, k) -> list:
    """A 0.2-0.3 m thick wall, 5-12 m long, axis-aligned, maybe with a 1.8-2.5 m door."""
    length, thickness = rng.uniform(5.0, 12.0), rng.uniform(0.2, 0.3)
    center = rng.uniform(-6.0, 6.0, 2)
    along = np.array([1.0, 0.0]) if rng.random() < 0.5 else np.array([0.0, 1.0])
    pieces = [(-length / 2, length / 2)]
    if rng.random() < 0.5:
        door = rng.uniform(-length / 4, length / 4)
        width = rng.uniform(1.8, 2.5)
        pieces = [(-length / 2, door - width / 2), (door + width / 2, length / 2)]
    walls = []
    for j, (a, b) in enumerate(pieces):
        mid = center + along * (a + b) / 2
        size = (b - a, thickness) if along[0] else (thickness, b - a)
        walls.append(_rectangle(mid, size, 0.0, f"wall_{k}_{j}"))
    return walls


def _box(rng, size, name) -> Obstacle:
    return _rectangle(rng.uniform(-8.5, 8.5, 2), size, rng.uniform(0, math.pi), name)


def _rectangle(center, size, angle, name) -> Obstacle:
    half = np.array(size) / 2
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
    c, s = math.cos(angle), math.sin(angle)
    vertices = corners @ np.array([[c, s], [-s, c]]) + center
    return Obstacle(polygon=np.round(vertices, 4).tolist(), name=name)


def _free_point(rng, obstacles, keep, tries=200):
    """A point at least ``keep`` from every obstacle and 1.5 m inside the yard."""
    obstacle_set = ObstacleSet(obstacles)
    points = rng.uniform(-HALF_SIZE + 1.5, HALF_SIZE - 1.5, (tries, 2))
    free = np.flatnonzero(obstacle_set.clearance(points, keep) > 0)
    return points[free[0]].tolist() if free.size else None


def _bucket_on(rng, path, obstacles, start, goal, keep):
    """The unmodelled bucket, centred on the path between 30 % and 70 % of its length,
    clear of the start, the goal and the modelled obstacles."""
    line = shapely.LineString(path.waypoints)
    radius = float(rng.uniform(0.25, 0.4))
    for _ in range(20):
        center = np.array(line.interpolate(rng.uniform(0.3, 0.7), normalized=True).coords[0])
        far_from_ends = min(math.dist(center, start), math.dist(center, goal)) > keep + radius
        clear = ObstacleSet(obstacles).clearance([center], radius + 0.05)[0] > 0
        if far_from_ends and clear:
            return Obstacle(cylinder=Cylinder(center.tolist(), radius), modelled=False,
                            name="bucket")
    return None
