"""The planner's typed errors: each names the point (or obstacle) and the reason.

All are :class:`~drake_nav.planning.PlanningError`, hence
:class:`~drake_nav.errors.InputError` (the CLI reports them in one line, exit 2).
"""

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
