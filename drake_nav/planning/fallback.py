"""A planner that prefers a wide clearance and falls back to narrower ones.

The governor's speed near an obstacle is bounded by its obstacle margin (κ_o times
the clearance less the safety margins), so a path that keeps the governor's cruise
clearance from every modelled obstacle is driven at full speed, and a path that hugs
the inflated corners is crawled along. But a wide clearance closes narrow passages
(a doorway, BARN's gaps). :class:`FallbackPlanner` plans with the first clearance that
has a path: each query tries the clearances in order, widest first, and answers with
the first path found; the planners for the narrower clearances are built only when a
query first needs them (their static graph costs a preprocessing each).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from drake_nav.planning.errors import InsideObstacleError, NoPathError, OutsideWorkspaceError
from drake_nav.planning.path import Path, PlanningError


class FallbackPlanner:
    """``plan(start_xy, goal_xy)`` with the first of ``clearances`` (m, widest first)
    that has a path; ``make(clearance)`` builds the planner for one clearance.

    Only a missing path (:class:`~drake_nav.planning.errors.NoPathError`) or a start
    or goal inside a wider margin moves on to the next clearance; the last
    clearance's error is raised as it is. :attr:`last_clearance` is the clearance of
    the last path returned."""

    def __init__(self, make: Callable[[float], object], clearances: Sequence[float]):
        if not clearances:
            raise ValueError("need at least one clearance")
        self.clearances = [float(c) for c in clearances]
        self._make = make
        self._planners: dict[float, object] = {}
        self.last_clearance: float | None = None

    def planner(self, clearance: float):
        """The planner for one of the clearances (built on first use)."""
        if clearance not in self._planners:
            self._planners[clearance] = self._make(clearance)
        return self._planners[clearance]

    def with_obstacles(self, obstacles) -> "FallbackPlanner":
        """The same clearances on the map plus ``obstacles`` (world frame): each
        clearance's planner ``with_obstacles`` (built on first use, as here; the
        static parts are shared with this planner's)."""
        obstacles = list(obstacles)
        return FallbackPlanner(lambda c: self.planner(c).with_obstacles(obstacles),
                               self.clearances)

    def plan(self, start_xy, goal_xy) -> Path:
        for k, clearance in enumerate(self.clearances):
            try:
                path = self.planner(clearance).plan(start_xy, goal_xy)
            except PlanningError as error:
                if k == len(self.clearances) - 1 or not _narrower_may_help(error):
                    raise
                continue
            self.last_clearance = clearance
            return path
        raise AssertionError("unreachable")


class FreeStartPlanner:
    """``snapped`` (a planner that joins a start or goal inside its margin to the free
    space), but only for a start outside that margin: a start inside it raises the
    ``strict`` planner's error (for :class:`FallbackPlanner` to try a narrower
    clearance). Joined to the nearest free point, a robot parked 0.25 m from a cube was
    sent 0.3 m backwards first, turned round on the spot and then went round the cube;
    a goal inside the margin costs only a last short segment.

    After :meth:`with_obstacles` (a replan round run-time detections), a start that
    the map *without* the detections admits (``base``) is joined too: only a detection
    that grew round it (the map only grows) put it inside the margin, and planning the
    whole detour at the start's own narrower clearance made each replan, from a
    reference a little closer to the growing detection, hug it more tightly, until
    the path went round it at δ_m, at the pace of the obstacle margin."""

    def __init__(self, strict, snapped, base=None):
        self.strict, self.snapped, self.base = strict, snapped, base

    def with_obstacles(self, obstacles) -> "FreeStartPlanner":
        """Both planners on the map plus ``obstacles``; when ``snapped`` is ``strict``
        with a snap (one static part), the layer is built once and shared."""
        obstacles = list(obstacles)
        strict = self.strict.with_obstacles(obstacles)
        base = self.base or self.strict
        if _one_map(self.strict, self.snapped):
            return FreeStartPlanner(strict, strict.with_snap(self.snapped.snap), base)
        return FreeStartPlanner(strict, self.snapped.with_obstacles(obstacles), base)

    def plan(self, start_xy, goal_xy) -> Path:
        try:
            return self.strict.plan(start_xy, goal_xy)
        except (InsideObstacleError, OutsideWorkspaceError) as error:
            if error.field == "start" and not self._free_without_detections(start_xy):
                raise
        return self.snapped.plan(start_xy, goal_xy)

    def _free_without_detections(self, start_xy) -> bool:
        """Whether the map without the run-time detections admits ``start_xy``."""
        if self.base is None:
            return False
        try:
            self.base.plan(start_xy, start_xy)
        except PlanningError:
            return False
        return True


def _one_map(a, b) -> bool:
    """Whether planners a and b differ only in their snap (one static part or layer)."""
    key_a = getattr(a, "layer", None) or getattr(a, "graph", None)
    key_b = getattr(b, "layer", None) or getattr(b, "graph", None)
    return key_a is not None and key_a is key_b and hasattr(a, "with_snap")


def _narrower_may_help(error: PlanningError) -> bool:
    """A narrower clearance opens passages and frees points near obstacles; it does
    not fix a malformed query or map."""
    return isinstance(error, (NoPathError, InsideObstacleError, OutsideWorkspaceError))
