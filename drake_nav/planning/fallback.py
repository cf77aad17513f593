"""A planner that prefers a wide clearance and falls back to narrower ones.

The governor's speed near an obstacle is bounded by its obstacle margin (κ_o times
the clearance less the safety margins), so a path that keeps the governor's cruise
clearance from every modelled obstacle is driven at full speed, and a path that hugs
the inflated corners is crawled along. But a wide clearance closes narrow passages
(a doorway, BARN's gaps). :class:`FallbackPlanner` plans with the first clearance that
has a path: each query tries the clearances in order, widest first, and answers with
the first path found; the planners for the narrower clearances are built only when a
query first needs them (their static graph costs a preprocessing each).

Given a ``speed`` model it compares *routes* instead (docs/design.md, "Cruise
clearance"): a wider clearance that closes a passage a narrower one keeps open sends
its first path a long way round (construction_site with the sensed bucket: 2 cm more
clearance, 4.1 m more path). A path's *route length* is its length less what its
clearance c added over the narrowest one's, ½ (Θ + Θ_n)(c − c_n) (a taut path round
inflated obstacles lengthens at the rate of its total turning Θ), so one route scores
about the same at every clearance (to 0.2 % on the sites measured) and only another
route scores differently. Its estimated time is that length over ``speed(c)``; the
widest clearance whose estimate is within :data:`ROUTE_TOLERANCE` of the best any
path could do (the narrowest path's length at the widest clearance's speed) wins,
else the widest within it of the quickest. A clearance whose margin holds the start
competes with the start joined to its free space (:func:`_joined`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from drake_nav.planning.errors import InsideObstacleError, NoPathError, OutsideWorkspaceError
from drake_nav.planning.path import Path, PlanningError

#: A path whose estimated time is within this fraction of the best possible is on the
#: quickest route (or as quick): the route length's spread over one route was at most
#: 0.5 % where measured, the smallest difference between two routes 2.4 %.
ROUTE_TOLERANCE = 0.01


class FallbackPlanner:
    """``plan(start_xy, goal_xy)`` with the first of ``clearances`` (m, widest first)
    that has a path; ``make(clearance)`` builds the planner for one clearance.

    With ``speed`` (clearance (m) → the reference's speed along a path keeping it,
    m/s, non-decreasing with the clearance), the path of the quickest route at the
    widest clearance that keeps it (module docstring); the narrowest clearance is
    then always planned, and the others down from the widest until one is quick
    enough.

    Only a missing path (:class:`~drake_nav.planning.errors.NoPathError`) or a start
    or goal inside a wider margin moves on to the next clearance; the last
    clearance's error is raised as it is. :attr:`last_clearance` is the clearance of
    the last path returned."""

    def __init__(self, make: Callable[[float], object], clearances: Sequence[float],
                 speed: Callable[[float], float] | None = None):
        if not clearances:
            raise ValueError("need at least one clearance")
        self.clearances = [float(c) for c in clearances]
        self.speed = speed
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
                               self.clearances, self.speed)

    def wider_than(self, clearance: float) -> "FallbackPlanner":
        """The same planner with only the clearances wider than ``clearance`` (m),
        sharing the planners already built; its narrowest joins a start inside its
        margin to the free space (a :class:`FreeStartPlanner`'s ``snapped``), as the
        narrowest of a whole ladder does. A NoPathError if there is none."""
        kept = [c for c in self.clearances if c > clearance + 1e-9]
        if not kept:
            raise NoPathError(f"no clearance wider than {clearance:.3f} m is planned")

        def make(c):
            planner = self.planner(c)
            joins = c == kept[-1] and isinstance(planner, FreeStartPlanner)
            return planner.snapped if joins else planner
        return FallbackPlanner(make, kept, self.speed)

    def plan(self, start_xy, goal_xy) -> Path:
        compare = self.speed is not None and len(self.clearances) > 1
        if compare and self.speed(self.clearances[0]) > 0:
            clearance, path = self._quickest(start_xy, goal_xy)
        else:
            clearance, path = self._first(start_xy, goal_xy)
        self.last_clearance = clearance
        return path

    def _first(self, start_xy, goal_xy) -> tuple[float, Path]:
        for k, clearance in enumerate(self.clearances):
            try:
                return clearance, self.planner(clearance).plan(start_xy, goal_xy)
            except PlanningError as error:
                if k == len(self.clearances) - 1 or not _narrower_may_help(error):
                    raise
        raise AssertionError("unreachable")

    def _quickest(self, start_xy, goal_xy) -> tuple[float, Path]:
        narrowest = self.clearances[-1]
        shortest = self.planner(narrowest).plan(start_xy, goal_xy)  # no path: none at all
        enough = (1.0 + ROUTE_TOLERANCE) * shortest.length / self.speed(self.clearances[0])
        found = []  # (estimated time, clearance, path), widest first
        for clearance in self.clearances:
            try:
                path = (shortest if clearance == narrowest
                        else self.planner(clearance).plan(start_xy, goal_xy))
            except PlanningError as error:
                if not _narrower_may_help(error):
                    raise
                path = _joined(self.planner(clearance), start_xy, goal_xy)
                if path is None:
                    continue
            route = path.length - 0.5 * (path.turning + shortest.turning) * (clearance - narrowest)
            speed = self.speed(clearance)
            time = route / speed if speed > 0 else math.inf
            if time <= enough:
                return clearance, path
            found.append((time, clearance, path))
        quickest = (1.0 + ROUTE_TOLERANCE) * min(time for time, _, _ in found)
        return next((clearance, path) for time, clearance, path in found if time <= quickest)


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


def _joined(planner, start_xy, goal_xy) -> Path | None:
    """A start inside ``planner``'s margin joined to its free space (a
    :class:`FreeStartPlanner`'s ``snapped``), for the speed model to weigh against a
    narrower clearance's path from the start itself: from a reference in a pocket
    within every wider margin, that path hugs every corner at a clearance where the
    reference crawls. None if ``planner`` does not join starts, or cannot."""
    if not isinstance(planner, FreeStartPlanner):
        return None
    try:
        return planner.snapped.plan(start_xy, goal_xy)
    except PlanningError:
        return None


def _one_map(a, b) -> bool:
    """Whether planners a and b differ only in their snap (one static part or layer)."""
    key_a = getattr(a, "layer", None) or getattr(a, "graph", None)
    key_b = getattr(b, "layer", None) or getattr(b, "graph", None)
    return key_a is not None and key_a is key_b and hasattr(a, "with_snap")


def _narrower_may_help(error: PlanningError) -> bool:
    """A narrower clearance opens passages and frees points near obstacles; it does
    not fix a malformed query or map."""
    return isinstance(error, (NoPathError, InsideObstacleError, OutsideWorkspaceError))
