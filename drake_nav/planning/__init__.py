"""Global planning: paths, planners and their errors (SPEC §5, §10)."""

from drake_nav.planning.path import Path, PlanningError, StraightLinePlanner

__all__ = ["Path", "PlanningError", "StraightLinePlanner"]
