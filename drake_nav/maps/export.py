"""``drake-nav import-map``: a map file written as a plain scenario (docs/maps.md).

The scenario lists the map's polygons as modelled obstacles, the map's extent as
its bounds, the robot, and a start and a goal: the ones given, or else two
placeholders chosen far apart in the largest connected region of the free space
(the robot's centre, obstacles inflated by its radius), so the file loads as it is
and can be edited for a real mission.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely
import yaml

from drake_nav.errors import InputError
from drake_nav.maps import load_map_file
from drake_nav.scenario import Bounds, Obstacle, RobotChoice, Scenario, free_space, \
    scenario_from_yaml

#: Placeholders keep at least this much (m) beyond the robot's radius from obstacles.
PLACEHOLDER_MARGIN = 0.05


def import_map(path: str | Path, *, storey=None, cut_height: float | None = None,
               robot: str = "husky_a200", start=None, goal=None,
               name: str | None = None) -> tuple[str, Scenario]:
    """(YAML text, the scenario it loads as) for the map file ``path``."""
    path = Path(path)
    polygons, extent = load_map_file(path, storey, cut_height)
    scenario = Scenario(
        name=name or path.stem, robot=RobotChoice(model=robot),
        bounds=Bounds(min=list(extent[:2]), max=list(extent[2:])),
        obstacles=[Obstacle(polygon=[list(v) for v in p], name=f"map[{i}]")
                   for i, p in enumerate(polygons)])
    if (start is None) != (goal is None):
        raise InputError("give both --start and --goal, or neither", source="command line")
    if start is None:
        start, goal = placeholders(scenario)
    scenario.start = [float(start[0]), float(start[1]), 0.0]
    scenario.goals = [[float(goal[0]), float(goal[1])]]
    text = scenario_text(scenario, source=path)
    return text, scenario_from_yaml(text, source=f"the scenario imported from {path}")


def placeholders(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """Two free points far apart in the largest region of the free space."""
    space = free_space(scenario).buffer(-PLACEHOLDER_MARGIN)
    parts = [p for p in shapely.get_parts(space) if not p.is_empty]
    if not parts:
        raise InputError(f"the map leaves no room for the robot {scenario.robot.model!r} "
                         f"(radius {scenario.robot_model.radius} m)", source="import-map")
    region = max(parts, key=lambda p: p.area)
    shapely.prepare(region)
    xmin, ymin, xmax, ymax = region.bounds
    step = max(xmax - xmin, ymax - ymin) / 200
    xs, ys = np.meshgrid(np.arange(xmin, xmax, step), np.arange(ymin, ymax, step))
    points = np.c_[xs.ravel(), ys.ravel()]
    points = points[shapely.contains_xy(region, points[:, 0], points[:, 1])]
    if len(points) < 2:
        points = np.array([region.representative_point().coords[0]] * 2)
    from drake_nav.governor.admissible import RestCheck

    check = RestCheck(scenario)  # the scenario loader's test of a start and a goal
    a = _governable(check, points, points.mean(axis=0))
    b = _governable(check, points, a)
    return np.round(a, 3), np.round(b, 3)  # mm moves them far less than the margin


def _governable(check, points: np.ndarray, away_from) -> np.ndarray:
    """The point of ``points`` farthest from ``away_from`` where the governor can hold
    the robot at rest (``check``, a :class:`~drake_nav.governor.admissible.RestCheck`);
    the farthest point if there is none."""
    order = np.argsort(-np.linalg.norm(points - np.asarray(away_from), axis=1))
    for k in order[:: max(1, len(order) // 400)]:  # at most ~400 predictions
        if not check.problem(points[k]):
            return points[k]
    return points[order[0]]


def scenario_text(scenario: Scenario, source) -> str:
    """The scenario as YAML (coordinates written exactly, as Python's repr)."""
    data = {
        "name": scenario.name,
        "robot": {"model": scenario.robot.model},
        "bounds": {"min": scenario.bounds.min, "max": scenario.bounds.max},
        "start": scenario.start,
        "goals": scenario.goals,
        "obstacles": [{"polygon": o.polygon, "name": o.name} for o in scenario.obstacles],
    }
    header = (f"# Imported from {source} by drake-nav import-map: the map's polygons\n"
              f"# (conservative, see docs/maps.md). start and goals are placeholders: two\n"
              f"# free points far apart, unless given. Edit them for a mission.\n")
    return header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None,
                                   width=100)
