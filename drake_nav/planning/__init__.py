"""Global planning: paths, planners and their errors (SPEC §5, §10).

:class:`VeshpPlanner` is the exact shortest-path planner (paper §3);
:class:`StraightLinePlanner` is the "planner" of the methods without one;
:class:`FallbackPlanner` tries several clearances, widest first.
"""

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
]
