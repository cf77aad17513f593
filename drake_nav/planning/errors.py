"""The planner's typed errors: each names the point (or obstacle) and the reason.

All are :class:`~drake_nav.planning.PlanningError`, hence
:class:`~drake_nav.errors.InputError` (the CLI reports them in one line, exit 2).
"""

import numpy as np

from drake_nav.planning.path import PlanningError


class InvalidGeometryError(PlanningError):
    """The map cannot be planned on: a degenerate or self-intersecting polygon, a
    non-finite number, or a workspace that the robot does not fit in."""


class InvalidQueryError(PlanningError):
    """A start or goal that is not a finite point [x, y]."""


class OutsideWorkspaceError(PlanningError):
    """A start or goal outside the workspace bounds shrunk by the robot radius."""


class InsideObstacleError(PlanningError):
    """A start or goal inside an (inflated) obstacle."""


class NoPathError(PlanningError):
    """Start and goal lie in free regions that no admissible path joins."""


class PlannerFileError(PlanningError):
    """A saved static graph that cannot be loaded (wrong format, or another map)."""


def format_number(value: float) -> str:
    """A length or coordinate (m) for a message: to the nanometre, at most 12
    significant digits (0.5999999999999996 -> 0.6, 5600000.3000000007 -> 5600000.3,
    3 -> 3.0)."""
    text = f"{round(float(value), 9) + 0.0:.12g}"
    return text if any(c in text for c in ".einf") else text + ".0"


def format_point(xy) -> str:
    """A point [x, y] (m) for a message, numbers as :func:`format_number`."""
    return "[" + ", ".join(format_number(v) for v in np.ravel(xy)) + "]"
