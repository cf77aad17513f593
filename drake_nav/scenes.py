"""Classes of scene for liveness tests, seeded and generated (docs/replanning.md).

Each generator returns ``(scenario, expected)``: a scenario the loader accepts and the
outcome the stack must reach on it (``reached`` or ``blocked``). The widths are set
from what the stack's margins need (:func:`passable_width`) plus a seeded slack, so a
failure is a defect of the stack, not a scene nobody could drive:

* :func:`doorway`: a wall across a yard with one doorway, ``extra`` m wider than the
  passable width;
* :func:`drum_in_corridor`: an unmodelled drum or bucket on the straight way along a
  corridor, the gap beside it ``extra`` m (from 0.1 up) wider than the passable
  width;
* :func:`tight_start_goal`: a start (near an obstacle or near the bounds) and a goal
  (near the bounds) as close as the loader accepts;
* :func:`closed_doorway`: an unmodelled wall closes the doorway on the straight way;
  with ``other_door`` a second doorway exists (``reached``, by replanning), else none
  does (``blocked``).
"""

from __future__ import annotations

import math

import numpy as np

from drake_nav.errors import ScenarioError
from drake_nav.governor.parameters import governor_parameters
from drake_nav.scenario import (Bounds, Cylinder, Obstacle, RobotChoice, Scenario,
                                load_robot_model, validate_scenario)

#: The planner's narrowest clearance for the governor beyond δ_m (m), as in
#: ``diagrams.navigation.waypoint_clearance``.
NARROWEST_EXTRA = 0.005
WALL = 0.2  # m, wall thickness


def passable_width(robot: str = "husky_a200", sensed: int = 0, growth: float = 0.0) -> float:
    """The narrowest gap (m) the governed stack can drive through: the robot's disk
    plus the planner's narrowest clearance (δ_m + 5 mm) on each side, plus ``growth``
    (m) for each of the ``sensed`` sides that is a detection (grown by the mapper)."""
    model = load_robot_model(robot)
    clearance = governor_parameters(model).cancellation + NARROWEST_EXTRA
    return 2 * (model.radius + clearance) + sensed * growth


def _box(x0, y0, x1, y1, name, modelled=True) -> Obstacle:
    return Obstacle(polygon=[[x0, y0], [x1, y0], [x1, y1], [x0, y1]], name=name,
                    modelled=modelled)


def _scenario(name, robot, half, start, goal, obstacles, time_limit=120.0) -> Scenario:
    scenario = Scenario(name=name, robot=RobotChoice(model=robot),
                        bounds=Bounds([-half[0], -half[1]], [half[0], half[1]]),
                        start=[float(c) for c in start], goals=[[float(c) for c in goal]],
                        obstacles=obstacles, time_limit=time_limit)
    validate_scenario(scenario, source=name)
    return scenario


def doorway(seed: int, extra: float, robot: str = "husky_a200"):
    """A 20 × 12 m yard split by a wall at x = 0 with one doorway ``extra`` m wider
    than :func:`passable_width`, at a seeded height; start west, goal east."""
    rng = np.random.default_rng(seed)
    width = passable_width(robot) + extra
    centre = rng.uniform(-2.0, 2.0)
    lo, hi = centre - width / 2, centre + width / 2
    obstacles = [_box(-WALL / 2, -6.0, WALL / 2, lo, "wall_south"),
                 _box(-WALL / 2, hi, WALL / 2, 6.0, "wall_north")]
    start = (-rng.uniform(3.0, 6.0), rng.uniform(-3.0, 3.0), rng.uniform(-math.pi, math.pi))
    goal = (rng.uniform(3.0, 6.0), rng.uniform(-3.0, 3.0))
    return _scenario(f"doorway_{seed}_{width:.2f}", robot, (10.0, 6.0), start, goal,
                     obstacles), "reached"


def detection_growth(robot: str = "husky_a200", range_m: float = 5.0) -> float:
    """How far (m) the mapper's detection of an obstacle seen from ``range_m`` may reach
    beyond it (:meth:`~drake_nav.perception.mapping.MapperSettings.growth_bound`), for
    the robot's laser."""
    from drake_nav.perception.mapping import MapperSettings

    model = load_robot_model(robot)
    return MapperSettings.for_lidar(model.lidar, model.radius).growth_bound(range_m)


def drum_in_corridor(seed: int, extra: float = 0.1, robot: str = "husky_a200",
                     growth: float | None = None):
    """A corridor 16 m long between two walls, an unmodelled drum (r 0.25–0.4 m) on its
    centre line at a seeded place, offset sideways so that the wider side is
    :func:`passable_width` (one sensed side grown by ``growth``, default
    :func:`detection_growth`) plus ``extra`` m; start and goal at the corridor's
    ends."""
    rng = np.random.default_rng(seed)
    growth = detection_growth(robot) if growth is None else growth
    radius = float(rng.uniform(0.25, 0.4))
    side = passable_width(robot, sensed=1, growth=growth) + extra
    width = float(max(side + 2 * radius + rng.uniform(0.0, 1.0), 3.4))
    offset = width / 2 - side - radius  # the drum's centre from the corridor's axis
    x = rng.uniform(-3.0, 3.0)
    y = float(offset * rng.choice([-1.0, 1.0]))
    half = width / 2
    obstacles = [_box(-8.0, -half - WALL, 8.0, -half, "wall_south"),
                 _box(-8.0, half, 8.0, half + WALL, "wall_north"),
                 Obstacle(cylinder=Cylinder([float(x), y], radius), modelled=False,
                          name="drum")]
    start, goal = (-6.0, 0.0, 0.0), (6.0, 0.0)
    return _scenario(f"corridor_{seed}", robot, (10.0, half + 2.0), start, goal,
                     obstacles), "reached"


def closed_doorway(seed: int, other_door: bool, robot: str = "husky_a200"):
    """Two rooms (x < 0, x > 0) joined by a doorway on the straight way from start to
    goal, which an unmodelled wall closes; with ``other_door`` a second doorway 5 m
    along the partition stays open."""
    rng = np.random.default_rng(seed)
    width = passable_width(robot) + rng.uniform(0.3, 0.8)
    y = float(rng.uniform(-1.0, 1.0))
    pieces = [(-8.0, y - width / 2), (y + width / 2, 8.0)]
    if other_door:
        other = y + 5.0 if y < 0 else y - 5.0
        lo, hi = sorted((y, other))
        pieces = [(-8.0, lo - width / 2), (lo + width / 2, hi - width / 2),
                  (hi + width / 2, 8.0)]
    obstacles = [_box(-WALL / 2, a, WALL / 2, b, f"partition_{k}")
                 for k, (a, b) in enumerate(pieces)]
    obstacles.append(_box(0.5, y - width / 2 - 0.3, 0.5 + WALL, y + width / 2 + 0.3,
                          "plywood", modelled=False))
    start = (-rng.uniform(3.0, 5.0), y + rng.uniform(-0.5, 0.5), 0.0)
    goal = (rng.uniform(3.0, 5.0), y + rng.uniform(-0.5, 0.5))
    name = f"closed_doorway_{seed}_{'two' if other_door else 'one'}"
    return (_scenario(name, robot, (10.0, 8.0), start, goal, obstacles),
            "reached" if other_door else "blocked")


def tight_start_goal(seed: int, robot: str = "husky_a200", start_near: str = "obstacle"):
    """A yard with one pallet stack; the start is pushed towards the stack (or, with
    ``start_near="bounds"``, towards the bounds on the side away from the goal) and
    the goal towards the bounds, each as close as the loader accepts (bisection to
    1 mm)."""
    rng = np.random.default_rng(seed)
    half = (8.0, 6.0)
    cx, cy = rng.uniform(-2.0, 2.0), rng.uniform(-1.0, 1.0)
    pallet = _box(cx - 0.6, cy - 0.5, cx + 0.6, cy + 0.5, "pallets")
    angle = rng.uniform(-math.pi, math.pi)
    towards = np.array([math.cos(angle), math.sin(angle)])
    corner = np.array([rng.choice([-1.0, 1.0]) * half[0], rng.uniform(-3.0, 3.0)])

    def accepted(start, goal) -> bool:
        try:
            _scenario("tight", robot, half, (*start, float(angle + math.pi)), goal, [pallet])
        except ScenarioError:
            return False
        return True

    far_goal = np.array([-corner[0] * 0.5, -corner[1]])
    if start_near == "bounds":  # from the yard's middle on the goal's side, outwards
        free = np.array([-corner[0] * 0.5, rng.uniform(-3.0, 3.0)])
        target = np.array([-corner[0], free[1] + rng.uniform(-2.0, 2.0)])
    elif start_near == "obstacle":
        free, target = np.array([cx, cy]) + 4.0 * towards, np.array([cx, cy])
    else:
        raise ValueError(f"start_near must be 'obstacle' or 'bounds', got {start_near!r}")
    start = _closest_accepted(free, target, lambda p: accepted(p, far_goal))
    goal = _closest_accepted(np.array([-corner[0] * 0.5, corner[1]]), corner,
                             lambda p: accepted(start, p))
    heading = float(angle + math.pi)
    scenario = _scenario(f"tight_{seed}_{start_near}", robot, half, (*start, heading),
                         goal, [pallet])
    return scenario, "reached"


def _closest_accepted(free, target, accepted, tolerance: float = 1e-3) -> np.ndarray:
    """The point nearest ``target`` on the segment from ``free`` (accepted) towards it
    that ``accepted`` still accepts (bisection)."""
    lo, hi = 0.0, 1.0
    while (hi - lo) * np.linalg.norm(target - free) > tolerance:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if accepted(free + mid * (target - free)) else (lo, mid)
    return free + lo * (target - free)
