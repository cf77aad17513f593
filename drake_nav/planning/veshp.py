"""VESHP: exact Euclidean shortest paths on a polygonal map (paper §3, docs/design.md).

Offline (:meth:`VeshpPlanner.from_scenario`, once per map): inflate the modelled
obstacles by the robot radius and shrink the bounds (:mod:`.free_space`), then build
the static sub-graph over the reflex corners with bitangent pruning, a visibility
polygon per node, all-pairs distances (up to a size), and the sub-region grid
(:mod:`.static_graph`).
The static part is saved and loaded with :meth:`save`/:meth:`load` (:mod:`.storage`).

Online (:meth:`plan`):

1. check start and goal (typed errors name the point and the obstacle);
2. if the goal is visible from the start, the path is the segment;
3. else the dynamic sub-graph: the nodes that see the start (resp. goal) are found
   among the candidates of its sub-region by point-in-visibility-polygon tests, and
   only those whose line to the point is tangent at the node are kept;
4. the shortest path is min over (i, j) of |s−i| + D[i, j] + |j−g|, one vectorised
   reduction over the all-pairs table, and its nodes come from the predecessors; on
   a graph too large for the table, a Dijkstra search confined to an ellipse about
   s and g (:mod:`.search`).

The result equals the shortest path of the full visibility graph searched with
Dijkstra (``tests/test_planning_exactness.py`` checks it to 1e-9 relative).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math

import numpy as np
import shapely

from drake_nav.planning.errors import NoPathError, format_number, format_point
from drake_nav.planning.free_space import FreeSpace
from drake_nav.planning.inflation import DEFAULT_ARC_STEP
from drake_nav.planning.path import Path
from drake_nav.planning.query import QueryTables
from drake_nav.planning.static_graph import StaticGraph


class VeshpPlanner:
    """Shortest admissible paths for a disk robot on one map (world frame, metres).

    Build it with :meth:`from_scenario`, :meth:`from_obstacles` or :meth:`load`;
    then ``plan(start_xy, goal_xy) -> Path``. ``obstacles`` are the merged, inflated
    obstacles the planner avoids (shapely polygons, world frame); ``free_space`` is
    the local-frame :class:`~drake_nav.planning.free_space.FreeSpace`.
    """

    def __init__(self, space: FreeSpace, graph: StaticGraph, fingerprint: str = "",
                 snap: float = 0.0, arc_step: float = DEFAULT_ARC_STEP):
        self.snap = float(snap)
        self.arc_step = float(arc_step)
        self.free_space = space
        self.graph = graph
        self.fingerprint = fingerprint
        self._nodes_world = graph.nodes + space.origin
        self._query = QueryTables(space, graph)

    # -- construction -----------------------------------------------------------------

    @classmethod
    def from_scenario(cls, scenario, clearance: float = 0.0, *, snap: float = 0.0,
                      arc_step: float = DEFAULT_ARC_STEP) -> "VeshpPlanner":
        """The planner of a scenario's modelled obstacles, inflated by the robot radius
        plus ``clearance`` (m), with the bounds shrunk by the same. Built once per
        process for each distinct map (an in-memory cache keyed by the map). ``snap``:
        see :meth:`with_snap`."""
        radius = scenario.robot_model.radius + float(clearance)
        planner = cls.from_obstacles(scenario.modelled_obstacles, scenario.bounds.min,
                                     scenario.bounds.max, radius, arc_step=arc_step)
        return planner.with_snap(snap) if snap else planner

    def with_snap(self, snap: float) -> "VeshpPlanner":
        """This planner (sharing its static part) with a start or goal up to ``snap``
        (m) inside an inflated obstacle or outside the shrunk bounds accepted: the path
        then runs from it to the nearest free point first (or ends with the segment
        from the nearest free point to the goal). Meant for a clearance margin: a point
        the robot may occupy, but closer than the margin to an obstacle."""
        view = copy.copy(self)
        view.snap = float(snap)
        return view

    def with_obstacles(self, obstacles, *, arc_step: float | None = None):
        """This map plus ``obstacles`` detected at run time (Obstacle objects, (K, 2)
        vertex arrays or shapely polygons, world frame), inflated like the modelled
        ones (by :attr:`radius`, ``arc_step`` default: the map's): a new
        :class:`~drake_nav.planning.dynamic.DynamicVeshpPlanner` with the same
        ``plan`` contract and ``snap``, sharing this planner's static part, which is
        not rebuilt; calling it again on the result adds more. No obstacles: this
        planner itself."""
        from drake_nav.planning.dynamic import DynamicVeshpPlanner

        added = [_as_obstacle(o) for o in obstacles]
        if not added:
            return self
        return DynamicVeshpPlanner(self, added, self.snap,
                                   self.arc_step if arc_step is None else arc_step)

    def blocks(self, waypoints, obstacles) -> bool:
        """Whether the path ``waypoints`` ((P, 2) world or a Path: the part still to
        drive) enters one of ``obstacles`` inflated as :meth:`with_obstacles` would
        (:func:`~drake_nav.planning.dynamic.path_blocked`): the trigger for a replan."""
        from drake_nav.planning.dynamic import path_blocked

        return path_blocked(waypoints, obstacles, self.radius, origin=self.free_space.origin,
                            arc_step=self.arc_step)

    @classmethod
    def from_obstacles(cls, obstacles, bounds_min, bounds_max, radius: float = 0.0, *,
                       arc_step: float = DEFAULT_ARC_STEP) -> "VeshpPlanner":
        """The planner of ``obstacles``: :class:`drake_nav.scenario.Obstacle` objects,
        plain polygons (each a (K, 2) sequence of vertices, world frame) or shapely
        Polygons (their exterior), inflated by ``radius`` (m)."""
        obstacles = [_as_obstacle(o) for o in obstacles]
        key = map_fingerprint(obstacles, bounds_min, bounds_max, radius, arc_step)
        planner = _CACHE.get(key)
        if planner is None:
            planner = cls.build(obstacles, bounds_min, bounds_max, radius, arc_step=arc_step)
            if len(_CACHE) >= _CACHE_SIZE:
                _CACHE.pop(next(iter(_CACHE)))
            _CACHE[key] = planner
        return planner

    @classmethod
    def build(cls, obstacles, bounds_min, bounds_max, radius: float = 0.0, *,
              arc_step: float = DEFAULT_ARC_STEP) -> "VeshpPlanner":
        """Like :meth:`from_obstacles`, but always builds (no cache): the offline phase."""
        obstacles = [_as_obstacle(o) for o in obstacles]
        space = FreeSpace.build(obstacles, bounds_min, bounds_max, radius, arc_step)
        key = map_fingerprint(obstacles, bounds_min, bounds_max, radius, arc_step)
        return cls(space, StaticGraph.build(space), key, arc_step=arc_step)

    @classmethod
    def load(cls, path, scenario=None, clearance: float = 0.0) -> "VeshpPlanner":
        """Loads a planner saved by :meth:`save`. With ``scenario`` (and the
        ``clearance`` it was built with), checks that the file is for that map."""
        from drake_nav.planning.storage import load_planner

        expected = None
        if scenario is not None:
            expected = map_fingerprint(
                [_as_obstacle(o) for o in scenario.modelled_obstacles], scenario.bounds.min,
                scenario.bounds.max, scenario.robot_model.radius + clearance,
                DEFAULT_ARC_STEP)
        return load_planner(cls, path, expected)

    def save(self, path) -> None:
        """Writes the static part to ``path`` (a ``.npz`` of plain arrays; loading it
        cannot run code)."""
        from drake_nav.planning.storage import save_planner

        save_planner(self, path)

    # -- the map ----------------------------------------------------------------------

    @property
    def radius(self) -> float:
        """The inflation radius (robot radius plus clearance, m)."""
        return self.free_space.radius

    @property
    def obstacles(self) -> list:
        return self.free_space.obstacles_world()

    @property
    def nodes(self) -> np.ndarray:
        """(N, 2) the static graph's nodes (reflex corners), world frame."""
        return self._nodes_world.copy()

    # -- queries ------------------------------------------------------------------------

    def plan(self, start_xy, goal_xy) -> Path:
        """The shortest admissible path from ``start_xy`` to ``goal_xy`` (world, m).

        A start or goal within τ of the free space (or within ``snap``, see
        :meth:`with_snap`) but not in it is first joined to its nearest free point.
        Raises :class:`~drake_nav.planning.PlanningError` subclasses:
        InvalidQueryError, OutsideWorkspaceError, InsideObstacleError, NoPathError.
        """
        space, graph, query = self.free_space, self.graph, self._query
        start_w, s = space.to_local(start_xy, "start")
        goal_w, g = space.to_local(goal_xy, "goal")
        if not query.admissible_fast(s[0], s[1]):
            s = space.admitted(s, "start", self.snap)
        if not query.admissible_fast(g[0], g[1]):
            g = space.admitted(g, "goal", self.snap)
        if space.segment_admissible(s, g):
            return self._path(start_w, s, np.zeros(0, int), g, goal_w, math.dist(s, g))
        (from_s, ds), (to_g, dg) = query.dynamic_edges(complex(*s), complex(*g))
        found = graph.shortest(s, g, from_s, ds, to_g, dg)
        if found is None:
            raise NoPathError(self._no_path_reason(s, g), field="goal")
        return self._path(start_w, s, np.asarray(found[0], int), g, goal_w, found[1])

    def _path(self, start_w, s, chain, g, goal_w, between: float) -> Path:
        return assemble_path(self.free_space.origin, start_w, s, self._nodes_world[chain],
                             g, goal_w, between)

    def _no_path_reason(self, s: np.ndarray, g: np.ndarray) -> str:
        return no_path_reason(self.free_space, s, g)


def assemble_path(origin, start_w, s, nodes_w, g, goal_w, between: float) -> Path:
    """The path start, s, nodes, g, goal without repeated consecutive waypoints
    (start/goal world as given; s and g local: where they were admitted; ``nodes_w``
    (K, 2) world; ``between`` (m) the length from s to g); its length in the local
    frame."""
    start, goal = start_w - origin, goal_w - origin
    if np.array_equal(s, start) and np.array_equal(g, goal):  # the usual case
        return Path(np.concatenate([start_w[None], nodes_w, goal_w[None]]),
                    exact_length=between)
    world = np.concatenate([start_w[None], (s + origin)[None], nodes_w,
                            (g + origin)[None], goal_w[None]])
    keep = np.r_[True, np.any(world[1:] != world[:-1], axis=1)]
    world = world[keep] if keep.sum() > 1 else world[[0, -1]]
    length = math.dist(start, s) + between + math.dist(g, goal)
    return Path(world, exact_length=length)


def no_path_reason(space: FreeSpace, s: np.ndarray, g: np.ndarray) -> str:
    """Why no path joins the local points s and g of ``space`` (for NoPathError)."""
    start, goal = (format_point(p + space.origin) for p in (s, g))
    part = space.component_of(g)
    around = ", ".join(space.labels_around(part)) if part >= 0 else ""
    enclosed = f"; obstacles {around} close off the goal's free region" if around else ""
    return (f"no admissible path from start {start} to goal {goal}: they lie in "
            f"separate free regions{enclosed} (inflated by {format_number(space.radius)} m)")


#: Planners built in this process, by map fingerprint (oldest dropped first).
_CACHE: dict[str, VeshpPlanner] = {}
_CACHE_SIZE = 16


class _PolygonObstacle:
    """A plain polygon given to :meth:`VeshpPlanner.from_obstacles`."""

    cylinder = None

    def __init__(self, vertices, name=""):
        self.polygon = vertices
        self.name = name


def _as_obstacle(obstacle):
    if hasattr(obstacle, "polygon") or hasattr(obstacle, "cylinder"):
        return obstacle
    if isinstance(obstacle, shapely.Polygon):
        return _PolygonObstacle(np.asarray(obstacle.exterior.coords)[:-1].tolist())
    try:
        return _PolygonObstacle(np.asarray(obstacle, dtype=float).tolist())
    except (TypeError, ValueError):
        return _PolygonObstacle(obstacle)  # the build reports what is wrong with it


def map_fingerprint(obstacles, bounds_min, bounds_max, radius, arc_step) -> str:
    """A hash of everything the static part depends on (saved with it)."""
    from drake_nav.planning.storage import FORMAT_VERSION

    def describe(o):
        cylinder = getattr(o, "cylinder", None)
        try:
            if cylinder is not None:
                shape = {"cylinder": [np.asarray(cylinder.center, float).tolist(),
                                      float(cylinder.radius)]}
            else:
                shape = {"polygon": np.asarray(o.polygon, float).tolist()}
        except (TypeError, ValueError):  # reported by the build, which validates
            shape = {"raw": repr((getattr(o, "polygon", None), cylinder))}
        return {**shape, "name": getattr(o, "name", "")}

    text = json.dumps({
        "version": FORMAT_VERSION,
        "obstacles": [describe(o) for o in obstacles],
        "bounds": [np.ravel(bounds_min).tolist(), np.ravel(bounds_max).tolist()],
        "radius": float(radius), "arc_step": float(arc_step),
    }, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()
