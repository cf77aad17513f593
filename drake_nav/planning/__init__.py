"""Global planning: paths, planners and their errors (docs/design.md, docs/cli.md).

:class:`VeshpPlanner` is the exact shortest-path planner (paper §3);
:class:`StraightLinePlanner` is the "planner" of the methods without one;
:class:`FallbackPlanner` tries several clearances, widest first (or the quickest route's widest);
``planner.with_obstacles(obstacles)`` (:class:`DynamicVeshpPlanner`) adds obstacles
detected at run time without rebuilding the static graph, and :func:`path_blocked`
tells when a path needs a replan (docs/perception.md).
"""

from drake_nav.planning.dynamic import DynamicVeshpPlanner, path_blocked
from drake_nav.planning.errors import (
    InsideObstacleError,
    InvalidGeometryError,
    InvalidQueryError,
    NoPathError,
    OutsideWorkspaceError,
    PlannerFileError,
)
from drake_nav.planning.fallback import FallbackPlanner, FreeStartPlanner
from drake_nav.planning.path import Path, PlanningError, StraightLinePlanner
from drake_nav.planning.veshp import VeshpPlanner

__all__ = [
    "DynamicVeshpPlanner",
    "FallbackPlanner",
    "FreeStartPlanner",
    "InsideObstacleError",
    "InvalidGeometryError",
    "InvalidQueryError",
    "NoPathError",
    "OutsideWorkspaceError",
    "Path",
    "PlannerFileError",
    "PlanningError",
    "StraightLinePlanner",
    "VeshpPlanner",
    "path_blocked",
]
