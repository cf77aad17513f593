"""Property-based tests of the planner (issue 9): on random maps and queries it returns
an exact admissible path or a typed error — never a crash, never a path through an
obstacle.

Two kinds of maps: generic ones (random convex polygons and rotated rectangles, real
coordinates), and degenerate ones whose vertices and query points are snapped to a
coarse grid, so that obstacles share vertices, touch at corners (pinches) and along
edges, have collinear edges and touch the bounds, and starts and goals sit exactly on
vertices, on edges and at pinch points. Either kind may be moved far from the origin
(UTM-like, 5 600 000 m)."""

import numpy as np
import shapely
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from drake_nav.planning import PlanningError, VeshpPlanner
from drake_nav.planning.errors import (
    InsideObstacleError,
    InvalidGeometryError,
    NoPathError,
    OutsideWorkspaceError,
)
from planning_helpers import assert_clear_of, assert_same_length, brute_force, brute_force_length

LO, HI = np.array([-10.0, -10.0]), np.array([10.0, 10.0])
FAR = 5.6e6  # m: UTM-like northing
GRID = 0.5  # m: the step of the degenerate maps' vertices
coordinate = st.floats(-10.0, 10.0, allow_nan=False)
point = st.tuples(coordinate, coordinate)


@st.composite
def convex_polygon(draw):
    """The convex hull of 3-7 random points in a box up to 5 m wide (rectangles,
    slivers, triangles), or a rotated rectangle."""
    center = np.array(draw(st.tuples(st.floats(-9, 9), st.floats(-9, 9))))
    if draw(st.booleans()):
        width, height = draw(st.floats(0.1, 5.0)), draw(st.floats(0.1, 2.0))
        angle = draw(st.floats(0.0, np.pi))
        c, s = np.cos(angle), np.sin(angle)
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [width / 2, height / 2]
        return (corners @ np.array([[c, s], [-s, c]]) + center).tolist()
    size = draw(st.floats(0.2, 5.0))
    points = center + np.array(draw(st.lists(
        st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)), min_size=3, max_size=7))) * size
    hull = shapely.MultiPoint(points).convex_hull
    if hull.geom_type != "Polygon" or hull.area < 1e-3:
        return [[center[0] - 0.2, center[1] - 0.2], [center[0] + 0.2, center[1] - 0.2],
                [center[0], center[1] + 0.2]]
    return np.asarray(hull.exterior.coords)[:-1].tolist()


# Grid coordinates: mostly a small central patch (so obstacles meet), sometimes the
# bounds themselves (so they touch the walls).
grid_index = st.one_of(st.integers(-5, 5), st.integers(-5, 5), st.sampled_from([-20, 20]))


@st.composite
def grid_polygon(draw):
    """An axis-aligned rectangle or a triangle with vertices on the grid."""
    x, y = draw(grid_index), draw(grid_index)
    if draw(st.booleans()):
        w, h = draw(st.integers(1, 4)), draw(st.integers(1, 4))
        x, y = min(x, 20 - w), min(y, 20 - h)
        corners = [[x, y], [x + w, y], [x + w, y + h], [x, y + h]]
    else:
        offsets = st.tuples(st.integers(-3, 3), st.integers(-3, 3))
        (ax, ay), (bx, by) = draw(offsets), draw(offsets)
        if ax * by - ay * bx == 0:  # collinear: make it a right triangle
            ax, ay, bx, by = 2, 0, 0, 2
        corners = [[x, y], [x + ax, y + ay], [x + bx, y + by]]
    corners = np.array(corners, float)
    corners -= np.minimum(corners.min(axis=0) + 20, 0) + np.maximum(corners.max(axis=0) - 20, 0)
    return (corners * GRID).tolist()  # moved inside the bounds: it may touch them


@st.composite
def query_point(draw, polygons):
    """A random point, a grid point, a vertex of an obstacle, or a point on one of its
    edges (its midpoint or a quarter point)."""
    kind = draw(st.sampled_from(["random", "grid", "vertex", "edge"]))
    if kind == "random" or not polygons:
        return draw(point)
    if kind == "grid":
        return tuple(GRID / 2 * np.array(draw(st.tuples(st.integers(-12, 12),
                                                        st.integers(-12, 12)))))
    polygon = np.array(draw(st.sampled_from(polygons)))
    k = draw(st.integers(0, len(polygon) - 1))
    if kind == "vertex":
        return tuple(polygon[k])
    t = draw(st.sampled_from([0.25, 0.5]))
    return tuple((1 - t) * polygon[k] + t * polygon[(k + 1) % len(polygon)])


@st.composite
def scene(draw):
    """(polygons, radius, queries, shift): a generic or a degenerate map, queries on
    it, and how far it is moved from the origin (m, both axes)."""
    degenerate = draw(st.booleans())
    shape = grid_polygon() if degenerate else convex_polygon()
    polygons = draw(st.lists(shape, min_size=1, max_size=8))
    # 0.25 m on the grid makes obstacles 0.5 m apart touch after inflation.
    radius = draw(st.sampled_from([0.0, 0.0, 0.25] if degenerate else [0.0, 0.2, 0.6]))
    ends = query_point(polygons) if degenerate else point
    queries = draw(st.lists(st.tuples(ends, ends), min_size=1, max_size=4))
    shift = draw(st.sampled_from([0.0, 0.0, FAR]))
    return polygons, radius, queries, shift


PINCH_AT_A_SHARED_VERTEX = (
    [[[-2.0, -1.5], [0.0, -1.5], [0.0, -0.5], [-2.0, -0.5]], [[0.0, 0.0], [0.0, 0.5], [0.5, 0.0]],
     [[0.0, -0.5], [0.0, 0.0], [0.25, 0.0]]], 0.0, [((0.0, 0.0), (0.0, -1.0))], 0.0)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene())
@example(PINCH_AT_A_SHARED_VERTEX)
def test_exact_admissible_path_or_typed_error(case):
    polygons, radius, queries, shift = case
    polygons = [(np.array(p) + shift).tolist() for p in polygons]
    lo, hi = LO + shift, HI + shift
    try:
        planner = VeshpPlanner.from_obstacles(polygons, lo, hi, radius)
    except InvalidGeometryError:
        event("invalid map")
        return  # e.g. the obstacles fill the workspace: a typed error is the answer
    reference = brute_force(planner)
    space = planner.free_space
    for start, goal in queries:
        start, goal = np.add(start, shift), np.add(goal, shift)
        try:
            path = planner.plan(start, goal)
        except (InsideObstacleError, OutsideWorkspaceError) as error:
            bad = [p for p in (start, goal) if not space.region.buffer(space.tau).covers(
                shapely.Point(np.asarray(p) - space.origin))]
            assert bad, f"{error} for points in the free space"
            event("start or goal not free")
            continue
        except NoPathError:
            assert not np.isfinite(brute_force_length(reference, planner, start, goal))
            event("no path")
            continue
        except PlanningError as error:  # any other planning error is a bug here
            raise AssertionError(f"unexpected {type(error).__name__}: {error}") from None
        assert np.array_equal(path.waypoints[0], start)
        assert np.array_equal(path.waypoints[-1], goal)
        assert_same_length(path.length, brute_force_length(reference, planner, start, goal))
        assert_clear_of(path, polygons, lo, hi, radius)
        event(f"path with {min(len(path.waypoints), 5)}+ waypoints")
