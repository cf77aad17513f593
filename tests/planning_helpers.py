"""Shared helpers of the planner tests: the brute force and independent path checks."""

import numpy as np
import shapely

from drake_nav.bench.visibility_graph import FullVisibilityGraph


def brute_force(planner):
    """The full visibility graph of the planner's own (inflated, merged) free space."""
    space = planner.free_space
    return FullVisibilityGraph(space.region, space.tau)


def brute_force_length(reference, planner, start, goal) -> float:
    origin = planner.free_space.origin
    return reference.shortest_path(np.asarray(start) - origin, np.asarray(goal) - origin)[0]


def assert_same_length(length, expected):
    assert np.isfinite(length) == np.isfinite(expected), (length, expected)
    if np.isfinite(expected):
        assert abs(length - expected) <= 1e-9 * max(expected, 1.0), (length, expected)


def assert_clear_of(path, obstacles, bounds_min, bounds_max, radius, tol=1e-6):
    """Every segment keeps at least ``radius`` (less ``tol``) from every original
    obstacle polygon and stays in the bounds shrunk by ``radius``: an independent
    check of admissibility that does not use the planner's inflation."""
    w = path.waypoints
    segments = shapely.linestrings(np.stack([w[:-1], w[1:]], axis=1))
    still = np.hypot(*(w[1:] - w[:-1]).T) < 1e-12  # (GEOS divides by its length²)
    segments[still] = shapely.points(w[:-1][still])
    union = shapely.union_all([shapely.Polygon(o) for o in obstacles])
    if not union.is_empty:
        clearance = shapely.distance(segments, union)
        assert np.all(clearance >= radius - tol), clearance.min()
    lo, hi = np.asarray(bounds_min) + radius - tol, np.asarray(bounds_max) - radius + tol
    assert np.all(w >= lo) and np.all(w <= hi)


class FixedPlanner:
    """A planner stand-in with one fixed answer to every query: a Path, or an error to
    raise."""

    def __init__(self, answer):
        self.answer = answer

    def plan(self, start, goal):
        if isinstance(self.answer, Exception):
            raise self.answer
        return self.answer
