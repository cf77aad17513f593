"""Real site maps, imported and driven (``drake-nav bench site_maps``, issue 15 item 4).

For a BIM model (``--ifc``, cut on ``--storey``) and an occupancy grid (``--grid``):
the import time (cold: no cache), then plans checked against the source data
independently of the planner (each segment keeps the robot's radius from the IFC
elements' section polygons, or from the grid's occupied and unknown cells read
straight from its image), and ``veshp+erg`` simulations.

* The model, with the Jackal: a path between every pair of rooms of the storey
  (rooms: the ``IfcSpace`` footprints cut at the same height, each represented by
  its free point farthest from walls); a pair that cannot be planned is reported
  with why (the doors of the two rooms, with their widths against the robot's
  diameter).
* The grid, with the Husky: paths between seeded random free points.
"""

from __future__ import annotations

import dataclasses as dc
import itertools
import time
from pathlib import Path

import numpy as np
import shapely
import shapely.ops

from drake_nav.errors import InputError

#: The admissibility check's tolerance (m), as in the planner's own tests.
TOLERANCE = 1e-6


def add_arguments(parser) -> None:
    parser.add_argument("--ifc", type=Path, required=True, help="a BIM model (IFC)")
    parser.add_argument("--storey", default=None, help="its storey (default: the lowest)")
    parser.add_argument("--cut-height", type=float, default=0.3)
    parser.add_argument("--grid", type=Path, required=True,
                        help="a ROS map_server YAML (occupancy grid)")
    parser.add_argument("--pairs", type=int, default=30, help="random pairs on the grid")
    parser.add_argument("--simulations", type=int, default=3,
                        help="veshp+erg runs per map (default 3)")
    parser.add_argument("--seed", type=int, default=0)


def run(args) -> dict:
    for option in ("pairs", "simulations"):
        if getattr(args, option) < 0:
            raise InputError(f"must not be negative, got {getattr(args, option)}",
                             field=f"--{option}")
    house = house_plans(args.ifc, args.storey, args.cut_height)
    depot = grid_plans(args.grid, args.pairs, args.seed)
    return {
        "ifc": {**house.report(), "simulations": simulate_pairs(
            house.scenario, house.roomy_pairs()[:args.simulations])},
        "grid": {**depot.report(), "simulations": simulate_pairs(
            depot.scenario, depot.roomy_pairs()[:args.simulations])},
    }


@dc.dataclass
class MapPlans:
    """Plans on one imported map: the scenario (its ``map:`` key expanded), the import
    time, the source obstacles the paths are checked against, and per pair a row."""

    scenario: object
    import_s: float
    source_obstacles: shapely.Geometry
    rows: list = dc.field(default_factory=list)

    def planned_pairs(self):
        return [(r["start"], r["goal"]) for r in self.rows if "length_m" in r]

    def roomy_pairs(self):
        """The planned pairs whose start and goal leave the governor room: at least its
        cruise clearance beyond the robot's radius from the source obstacles. (The
        planner accepts a goal 1 cm from the inflated obstacles; the governor keeps its
        margins and stops short of it, reporting ``stuck``.)"""
        from drake_nav.governor.parameters import governor_parameters

        robot = self.scenario.robot_model
        room = robot.radius + governor_parameters(robot).cruise_clearance(robot.v_max)
        return [(a, b) for a, b in self.planned_pairs()
                if min(shapely.distance(shapely.points([a, b]), self.source_obstacles))
                >= room]

    def report(self) -> dict:
        planned = [r for r in self.rows if "length_m" in r]
        return {"import_s": round(self.import_s, 3), "obstacles": len(self.scenario.obstacles),
                "pairs": len(self.rows), "planned": len(planned),
                "unreachable": len(self.rows) - len(planned),
                "all_admissible": all(r["admissible"] for r in planned),
                "min_clearance_m": min((r["clearance_m"] for r in planned), default=None),
                "rows": self.rows}


def house_plans(path: Path, storey=None, cut_height: float = 0.3,
                robot: str = "jackal") -> MapPlans:
    """Plans between every pair of rooms of the storey (see the module's doc)."""
    from drake_nav.maps import ifc

    started = time.perf_counter()
    section = ifc.load_ifc(path, storey, cut_height)
    import_s = time.perf_counter() - started
    model = ifc.open_model(path)
    rooms, doors = {}, []
    for element, vertices, faces in ifc.element_meshes(
            model, model.by_type("IfcSpace") + model.by_type("IfcDoor")):
        footprint = ifc.section_of_mesh(vertices, faces, section.height)
        if footprint.is_empty:
            continue
        if element.is_a("IfcSpace"):
            rooms[element.LongName or element.Name] = footprint
        else:
            doors.append((element.Name, float(element.OverallWidth or 0.0), footprint))
    scenario = _scenario({"ifc": str(Path(path).resolve()), "storey": section.storey.index,
                          "cut_height": cut_height}, robot)
    radius = scenario.robot_model.radius
    points = {name: _room_point(footprint, scenario, radius)
              for name, footprint in rooms.items()}
    result = MapPlans(scenario, import_s, shapely.union_all(
        [g for _, _, g in section.sections.values()]))
    planner = _planner(scenario)
    for a, b in itertools.combinations(sorted(points), 2):
        row = {"rooms": [a, b]}
        if points[a] is None or points[b] is None:
            row["error"] = f"{a if points[a] is None else b} has no room for the robot"
        else:
            row.update(_plan(planner, points[a], points[b], result.source_obstacles,
                             scenario))
            if "error" in row:
                row["why"] = _why(rooms[a], rooms[b], doors, radius)
        result.rows.append(row)
    return result


def grid_plans(path: Path, pairs: int = 30, seed: int = 0, robot: str = "husky_a200",
               ) -> MapPlans:
    """Plans between seeded random free points of an occupancy grid."""
    from PIL import Image

    from drake_nav.maps.occupancy_grid import load_occupancy_grid
    from drake_nav.scenario import free_space

    started = time.perf_counter()
    grid = load_occupancy_grid(path)
    import_s = time.perf_counter() - started
    # The source cells, straight from the image (not the importer's mask): free is
    # only the map saver's free value, as this map's trinary thresholds read it.
    pixels = np.asarray(Image.open(Path(path).parent / _image_name(path)).convert("L"))
    cells = shapely.union_all(grid.cell_boxes(pixels < 254))
    scenario = _scenario({"occupancy_grid": str(Path(path).resolve())}, robot)
    # Random points of the largest free region inside the map's extent (the default
    # bounds reach beyond it, so that the governor's tightened bounds hold the map).
    extent = shapely.box(*grid.extent)
    parts = shapely.get_parts(free_space(scenario).buffer(-0.01).intersection(extent))
    space = max(parts, key=lambda p: p.area)
    shapely.prepare(space)
    rng = np.random.default_rng(seed)
    xmin, ymin, xmax, ymax = space.bounds
    points = []
    while len(points) < 2 * pairs:
        p = rng.uniform([xmin, ymin], [xmax, ymax], (200, 2))
        points += list(p[shapely.contains_xy(space, p[:, 0], p[:, 1])])
    result = MapPlans(scenario, import_s, cells)
    planner = _planner(scenario)
    for start, goal in np.array(points[:2 * pairs]).reshape(-1, 2, 2):
        result.rows.append(_plan(planner, start, goal, cells, scenario))
    return result


def simulate_pairs(scenario, pairs) -> list[dict]:
    """``veshp+erg`` from each pair's start (heading towards the goal) to its goal."""
    from drake_nav.simulation import simulate

    rows = []
    for start, goal in pairs:
        heading = float(np.arctan2(goal[1] - start[1], goal[0] - start[0]))
        mission = dc.replace(scenario, start=[*start, heading], goals=[list(goal)],
                             time_limit=300.0)
        summary = simulate(mission, "veshp+erg").summary
        rows.append({"start": start, "goal": goal, **{k: summary[k] for k in (
            "reached_goal", "collision", "constraint_violations", "time_s",
            "path_length_m", "planned_length_m", "min_clearance_m", "wall_time_s")}})
    return rows


# -- helpers ---------------------------------------------------------------------------


def _scenario(map_entry: dict, robot: str):
    """A scenario on the map (start and goal: placeholders from import-map's rule)."""
    import yaml

    from drake_nav.maps import expand_map
    from drake_nav.maps.export import placeholders
    from drake_nav.scenario import (Bounds, MapSource, Obstacle, RobotChoice, Scenario,
                                    scenario_from_yaml)

    base = {"robot": {"model": robot}, "map": map_entry}
    polygons, extent = expand_map(MapSource(**map_entry), Path.cwd(), "bench")
    scenario = Scenario(name=Path(next(iter(map_entry.values()))).stem,
                        robot=RobotChoice(model=robot),
                        bounds=Bounds(min=list(extent[:2]), max=list(extent[2:])),
                        obstacles=[Obstacle(polygon=p, name=f"map[{i}]")
                                   for i, p in enumerate(polygons)])
    start, goal = placeholders(scenario)
    text = yaml.safe_dump({**base, "start": [*map(float, start), 0.0],
                           "goals": [list(map(float, goal))]})
    return scenario_from_yaml(text, source=f"a scenario on {scenario.name}")


def _image_name(path: Path) -> str:
    import yaml

    return yaml.safe_load(Path(path).read_text())["image"]


def _planner(scenario):
    from drake_nav.planning import VeshpPlanner

    return VeshpPlanner.from_scenario(scenario)


def _plan(planner, start, goal, source: shapely.Geometry, scenario) -> dict:
    from drake_nav.planning import PlanningError

    start, goal = [round(float(v), 3) for v in start], [round(float(v), 3) for v in goal]
    row = {"start": start, "goal": goal}
    try:
        path = planner.plan(start, goal)
    except PlanningError as error:
        row["error"] = str(error)
        return row
    clearance = path_clearance(path.waypoints, source)
    lo, hi = np.asarray(scenario.bounds.min), np.asarray(scenario.bounds.max)
    radius = scenario.robot_model.radius
    inside = bool(np.all(path.waypoints >= lo + radius - TOLERANCE)
                  and np.all(path.waypoints <= hi - radius + TOLERANCE))
    row.update(length_m=round(path.length, 4), clearance_m=round(clearance, 6),
               admissible=bool(clearance >= radius - TOLERANCE and inside))
    return row


def path_clearance(waypoints: np.ndarray, obstacles: shapely.Geometry) -> float:
    """The least distance (m) of the path's segments to the obstacles."""
    w = np.asarray(waypoints, float)
    segments = shapely.linestrings(np.stack([w[:-1], w[1:]], axis=1))
    still = np.hypot(*(w[1:] - w[:-1]).T) < 1e-12
    segments[still] = shapely.points(w[:-1][still])
    return float(np.min(shapely.distance(segments, obstacles)))


def _room_point(footprint, scenario, radius):
    """The room's free point farthest from obstacles (None if the robot fits nowhere)."""
    from drake_nav.scenario import free_space

    region = footprint.intersection(free_space(scenario, radius))
    parts = [p for p in shapely.get_parts(region) if p.geom_type == "Polygon" and p.area > 0]
    if not parts:
        return None
    best = max(parts, key=lambda p: p.area)
    point = shapely.ops.polylabel(best, tolerance=0.01)
    return [point.x, point.y]


def _why(room_a, room_b, doors, radius) -> str:
    """The doors of the two rooms and their widths against the robot's diameter."""
    near = [(name, width) for name, width, footprint in doors
            if footprint.buffer(0.3).intersects(room_a) or footprint.buffer(0.3).intersects(
                room_b)]
    narrow = [f"{name} {width:.3f} m" for name, width in near if width < 2 * radius]
    if narrow:
        return (f"the doors {', '.join(narrow)} are narrower than the robot "
                f"({2 * radius:.3f} m)")
    return "no passage as wide as the robot joins them"
