"""Property-based tests of the planner (issue 9): on random maps and queries it returns
an exact admissible path or a typed error — never a crash, never a path through an
obstacle."""

import numpy as np
import shapely
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from drake_nav.planning import PlanningError, VeshpPlanner
from drake_nav.planning.errors import (
    InsideObstacleError,
    InvalidGeometryError,
    NoPathError,
    OutsideWorkspaceError,
)
from planning_helpers import assert_clear_of, assert_same_length, brute_force, brute_force_length

LO, HI = (-10.0, -10.0), (10.0, 10.0)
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


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygons=st.lists(convex_polygon(), min_size=1, max_size=8),
       radius=st.sampled_from([0.0, 0.2, 0.6]),
       queries=st.lists(st.tuples(point, point), min_size=1, max_size=4))
def test_exact_admissible_path_or_typed_error(polygons, radius, queries):
    try:
        planner = VeshpPlanner.from_obstacles(polygons, LO, HI, radius)
    except InvalidGeometryError:
        event("invalid map")
        return  # e.g. the obstacles fill the workspace: a typed error is the answer
    reference = brute_force(planner)
    space = planner.free_space
    for start, goal in queries:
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
        assert np.allclose(path.waypoints[0], start) and np.allclose(path.waypoints[-1], goal)
        assert_same_length(path.length, brute_force_length(reference, planner, start, goal))
        assert_clear_of(path, polygons, LO, HI, radius)
        event(f"path with {min(len(path.waypoints), 5)}+ waypoints")
