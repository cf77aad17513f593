"""The planner interface: ``plan(start_xy, goal_xy) -> Path`` or a PlanningError."""

from __future__ import annotations

import dataclasses as dc
import functools
import math

import numpy as np

from drake_nav.errors import InputError


class PlanningError(InputError):
    """A query the planner cannot answer: bad start or goal, bad map, or no path."""


def heading_changes(headings) -> np.ndarray:
    """|Δ| (rad, in [0, π]) between consecutive segment headings (rad): the turning
    angle at each interior waypoint."""
    return np.abs(np.remainder(np.diff(headings) + np.pi, 2 * np.pi) - np.pi)


@dc.dataclass(frozen=True, eq=False)
class Path:
    """A polyline in the world frame: ``waypoints`` (N, 2) from start to goal (m).

    ``exact_length`` (m), if given, is the length as the planner computed it in its
    local frame: far from the world origin (UTM-like coordinates) the world
    waypoints are rounded to ~1e-9 m, and so is a length summed from them."""

    waypoints: np.ndarray
    exact_length: float | None = dc.field(default=None, repr=False)

    def __post_init__(self):
        waypoints = np.array(self.waypoints, dtype=float).reshape(-1, 2)
        waypoints.setflags(write=False)
        object.__setattr__(self, "waypoints", waypoints)

    @property
    def length(self) -> float:
        """Total Euclidean length (m)."""
        if self.exact_length is not None:
            return float(self.exact_length)
        return float(np.sum(np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1)))

    @property
    def turning(self) -> float:
        """Total turning (rad): the sum of |heading change| at the interior waypoints.
        A taut path round obstacles inflated by a clearance c lengthens at this rate
        with c (its arcs, of radius r + c, turn through it)."""
        step = np.diff(self.waypoints, axis=0)
        step = step[np.any(step != 0.0, axis=1)]
        return float(np.sum(heading_changes(np.arctan2(step[:, 1], step[:, 0]))))

    @functools.cached_property
    def bisectors(self) -> np.ndarray:
        """(N − 2, 2): at each interior waypoint, the sum of the unit directions of the
        segments arriving and leaving it (a zero-length one counts as zero), the normal
        of the line that halves the turn there; computed once (read-only)."""
        step = np.diff(self.waypoints, axis=0)
        length = np.hypot(step[:, 0], step[:, 1])[:, None]
        unit = np.divide(step, length, out=np.zeros_like(step), where=length > 0)
        bisectors = unit[:-1] + unit[1:]
        bisectors.setflags(write=False)
        return bisectors

    @functools.cached_property
    def arrival_headings(self) -> tuple:
        """Per waypoint, the heading (rad, world frame) of the last segment of non-zero
        length that ends at it or before it (None if there is none); computed once."""
        headings, heading = [None], None
        for dx, dy in np.diff(self.waypoints, axis=0).tolist():
            if dx or dy:
                heading = math.atan2(dy, dx)
            headings.append(heading)
        return tuple(headings)

    def __eq__(self, other) -> bool:
        return other is self or (isinstance(other, Path)
                                 and np.array_equal(self.waypoints, other.waypoints))

    def __hash__(self):
        return hash(self.waypoints.tobytes())

    # Immutable (frozen, read-only waypoints): pydrake deep-copies abstract state at
    # every update (the waypoint selector's (path, index), 40 Hz).
    def __deepcopy__(self, memo) -> "Path":
        return self

    def __copy__(self) -> "Path":
        return self


class StraightLinePlanner:
    """The planner of the methods without one (``pd``, ``erg``): straight to the goal."""

    def plan(self, start_xy, goal_xy) -> Path:
        return Path(np.array([start_xy, goal_xy], dtype=float))

    def with_obstacles(self, obstacles) -> "StraightLinePlanner":
        """Itself: a straight line knows no obstacles, run-time ones included (the
        governor downstream keeps the robot clear of them)."""
        return self
