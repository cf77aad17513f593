"""The BARN benchmark worlds (Perille et al. 2020) as scenarios (docs/results.md).

The file (``shared/benchmarks/barn/barn_dev.json``) lists, per world, the cylinders
(r = 0.075 m, the walls included), the challenge's start pose and goal, and the length
of the reference path. Each world becomes a :class:`~drake_nav.scenario.Scenario` with
the Jackal, every cylinder modelled (the planner gets polygonal outer approximations of
them, the governor the exact cylinders), the success radius as the goal tolerance and
the timeout as the time limit.

The workspace bounds: the worlds are a 4.5 × 10 m field walled on three sides,
x ∈ [−4.5, 0], open towards the goal at y = 13 m. The bounds leave 1.5 m around the
field's walls and the goal, so they never bind before a wall does.
"""

import dataclasses as dc
import json
import math
from pathlib import Path

import numpy as np
import shapely

from drake_nav.errors import InputError
from drake_nav.scenario import Bounds, Cylinder, Obstacle, RobotChoice, Scenario, validate_scenario

BOUNDS = Bounds(min=[-6.0, -1.5], max=[1.5, 14.5])
V_REFERENCE = 2.0  # m/s: t_opt = reference_path_length / V_REFERENCE (docs/results.md)


@dc.dataclass
class BarnWorld:
    """One world: its index in BARN, its scenario and its reference path length (m)."""

    index: int
    scenario: Scenario
    reference_path_length: float


@dc.dataclass
class BarnRules:
    """The challenge's rules: success radius (m) and timeout (s)."""

    success_radius: float
    timeout: float


def load_barn_worlds(path) -> tuple[BarnRules, list[BarnWorld]]:
    """Reads a BARN worlds file; every problem is an InputError naming the field."""
    path = Path(path)
    source = str(path)
    if path.is_dir():
        raise InputError("is a directory, not a file", source=source)
    try:
        data = json.loads(path.read_bytes())
    except FileNotFoundError:
        raise InputError("file not found", source=source) from None
    except OSError as error:
        raise InputError(f"cannot be read ({error.strerror})", source=source) from None
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as error:
        raise InputError(f"not a JSON file ({error})"[:200], source=source) from None
    if not isinstance(data, dict) or not isinstance(data.get("worlds"), list):
        raise InputError("expected an object with a 'worlds' list", source=source)
    if not data["worlds"]:
        raise InputError("the list is empty", source=source, field="worlds")
    rules = BarnRules(
        success_radius=_positive(data, "success_radius_m", source, ""),
        timeout=_positive(data, "timeout_s", source, ""),
    )
    worlds, seen = [], {}
    for i, entry in enumerate(data["worlds"]):
        world = _world(entry, rules, source, f"worlds[{i}]")
        if world.index in seen:
            raise InputError(f"index {world.index} repeats worlds[{seen[world.index]}]",
                             source=source, field=f"worlds[{i}].index")
        seen[world.index] = i
        worlds.append(world)
    return rules, worlds


def barn_metric(success: bool, time_s: float, reference_path_length: float) -> float:
    """success · t_opt / clip(t, 2 t_opt, 8 t_opt) with t_opt = L / 2 m/s (at most 0.5)."""
    if not success:
        return 0.0
    t_opt = reference_path_length / V_REFERENCE
    return t_opt / float(np.clip(time_s, 2 * t_opt, 8 * t_opt))


def route_clearance(scenario: Scenario, resolution: float = 0.002) -> float:
    """The widest route's clearance (m, beyond the robot's radius) from the start to the
    goal past the true cylinders: the largest c (to ``resolution``, m) at which both lie
    in one part of the bounds less the cylinders grown by radius + c (negative: the
    robot does not fit; −radius: not even a point passes). What sensing may add to the
    cylinders before the way closes (docs/results.md)."""
    radius = scenario.robot_model.radius
    box = shapely.box(*scenario.bounds.min, *scenario.bounds.max)
    centres = shapely.points([o.cylinder.center for o in scenario.obstacles])
    sizes = np.array([o.cylinder.radius for o in scenario.obstacles])
    start, goal = shapely.Point(scenario.start[:2]), shapely.Point(scenario.goals[-1])

    def joined(c: float) -> bool:
        free = box.difference(shapely.union_all(shapely.buffer(centres, sizes + radius + c,
                                                               quad_segs=64)))
        return any(part.covers(start) and part.covers(goal)
                   for part in getattr(free, "geoms", [free]))

    lo, hi = -radius, 1.0
    if not joined(lo):
        return lo
    while hi - lo > resolution:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if joined(mid) else (lo, mid)
    return lo


def _world(entry, rules: BarnRules, source: str, field: str) -> BarnWorld:
    if not isinstance(entry, dict):
        raise InputError("expected an object", source=source, field=field)
    radius = _positive(entry, "cylinder_radius", source, field)
    centers = _points(entry, "cylinders", source, field)
    start = _numbers(entry, "start", 3, source, field)
    goal = _numbers(entry, "goal", 2, source, field)
    index = entry.get("index")
    if isinstance(index, bool) or not isinstance(index, int):
        raise InputError("expected an integer", source=source, field=f"{field}.index")
    scenario = Scenario(
        name=f"barn_{index}",
        robot=RobotChoice(model="jackal"),
        bounds=dc.replace(BOUNDS),
        start=start,
        goals=[goal],
        obstacles=[Obstacle(cylinder=Cylinder(list(c), radius)) for c in centers],
        goal_tolerance=rules.success_radius,
        time_limit=rules.timeout,
    )
    validate_scenario(scenario, source=f"{source}: {field}")
    return BarnWorld(index, scenario, _positive(entry, "reference_path_length", source, field))


def _positive(entry: dict, key: str, source: str, field: str) -> float:
    value = entry.get(key)
    if not (_is_number(value) and value > 0):
        raise InputError(f"must be a positive number, got {value!r}", source=source,
                         field=f"{field}.{key}" if field else key)
    return float(value)


def _is_number(value) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value))


def _numbers(entry: dict, key: str, size: int, source: str, field: str) -> list[float]:
    value = entry.get(key)
    if not (isinstance(value, list) and len(value) == size and all(map(_is_number, value))):
        raise InputError(f"expected {size} finite numbers, got {value!r}"[:120], source=source,
                         field=f"{field}.{key}")
    return [float(v) for v in value]


def _points(entry: dict, key: str, source: str, field: str) -> np.ndarray:
    value = entry.get(key)
    if not (isinstance(value, list) and all(
            isinstance(p, list) and len(p) == 2 and all(map(_is_number, p)) for p in value)):
        raise InputError("expected a list of finite [x, y] pairs", source=source,
                         field=f"{field}.{key}")
    return np.array(value, dtype=float).reshape(-1, 2)
