"""Replanning on a static map plus obstacles added at run time (docs/perception.md).

:meth:`VeshpPlanner.with_obstacles` returns a :class:`DynamicVeshpPlanner`: the same
``plan(start_xy, goal_xy) -> Path`` contract (errors, snap) on the map = modelled
obstacles ∪ added ones, inflated the same way, without rebuilding the static graph
(:mod:`.dynamic_layer`; docs/replanning.md). A query:

1. admits start and goal in F' (the typed errors name an added obstacle as
   ``obstacles[i]``, i counted after the modelled ones, or by its ``name``);
2. the segment, if it lies in F';
3. the static answer, if every segment of it lies in F': F' ⊂ F, so no path in F' is
   shorter (static distances are lower bounds: the static path is then optimal);
4. else a search of the layer's graph plus the start's and the goal's edges (the
   static query's candidates that are clean nodes, kept if their segment lies in F',
   and the fresh nodes tested directly): A* in Python with the distance to the goal
   as the bound on a layer of up to ``ASTAR_MAX_NODES`` nodes, else scipy's Dijkstra.

:func:`path_blocked` tells when a path needs this (the trigger for a replan).
"""

from __future__ import annotations

import copy

import numpy as np
import shapely
from scipy.sparse.csgraph import dijkstra

from drake_nav.planning.dynamic_layer import DynamicLayer
from drake_nav.planning.errors import NoPathError
from drake_nav.planning.inflation import DEFAULT_ARC_STEP, inflate_obstacle
from drake_nav.planning.path import Path
from drake_nav.planning.static_graph import tangent_at

#: Layers up to this many nodes are searched with A* in Python (its fixed cost is
#: lower than scipy's Dijkstra's on a CSR copy: 46 vs 107 µs on construction_site's
#: ~100 nodes); larger ones with scipy (about even at 550 nodes, then faster).
ASTAR_MAX_NODES = 300
_FOR_G = np.array([False, True, False, True])  # the batches of _point_edges that are g's


class DynamicVeshpPlanner:
    """``base`` (a :class:`~drake_nav.planning.VeshpPlanner`, shared, not modified)
    plus the obstacles ``added`` (world frame). Immutable: :meth:`with_obstacles` and
    :meth:`with_snap` return new planners. ``free_space`` is F' (local frame)."""

    def __init__(self, base, added, snap: float, arc_step: float, inflated=()):
        self.base, self.added = base, tuple(added)
        self.snap, self.arc_step = float(snap), float(arc_step)
        self.layer = DynamicLayer.build(base.free_space, base.graph, self.added, arc_step,
                                        inflated)
        self.free_space = self.layer.space

    def with_obstacles(self, obstacles) -> "DynamicVeshpPlanner":
        """This map plus more ``obstacles``: the same planner as the base's
        ``with_obstacles`` of all of them (the layer is rebuilt from the static part),
        reusing this layer's inflated polygons of the ones it has."""
        from drake_nav.planning.veshp import _as_obstacle

        more = [_as_obstacle(o) for o in obstacles]
        if not more:
            return self
        mine = self.free_space.inflated[len(self.base.free_space.inflated):]
        return DynamicVeshpPlanner(self.base, self.added + tuple(more), self.snap,
                                   self.arc_step, mine)

    def with_snap(self, snap: float) -> "DynamicVeshpPlanner":
        """This planner (sharing its layer) with another ``snap`` (m), as
        :meth:`VeshpPlanner.with_snap`."""
        view = copy.copy(self)
        view.snap = float(snap)
        return view

    @property
    def radius(self) -> float:
        return self.free_space.radius

    @property
    def obstacles(self) -> list:
        """The merged, inflated obstacles, added ones included (world frame)."""
        return self.free_space.obstacles_world()

    @property
    def nodes(self) -> np.ndarray:
        """(N, 2) the layer's graph nodes, world frame."""
        return self.layer.nodes + self.free_space.origin

    def blocks(self, waypoints, obstacles) -> bool:
        """:func:`path_blocked` with this planner's inflation radius and frame."""
        return self.base.blocks(waypoints, obstacles)

    def plan(self, start_xy, goal_xy) -> Path:
        """As :meth:`VeshpPlanner.plan`, on the map with the added obstacles."""
        from drake_nav.planning.veshp import assemble_path, no_path_reason

        space, base, layer = self.free_space, self.base, self.layer
        start_w, s = space.to_local(start_xy, "start")
        goal_w, g = space.to_local(goal_xy, "goal")
        s = self._admitted(s, "start")
        g = self._admitted(g, "goal")
        origin = space.origin
        # A segment of F lies in F' iff it avoids the added obstacles (a small
        # polygon's test, not F''s); one not in F is not in F' ⊂ F.
        in_f = base.free_space.segment_admissible(s, g)
        if in_f and layer.avoids_added(s, g)[0]:
            return assemble_path(origin, start_w, s, np.zeros((0, 2)), g, goal_w,
                                 float(np.hypot(*(g - s))))
        (from_s, ds), (to_g, dg) = base._query.dynamic_edges(complex(*s), complex(*g))
        # The static answer is a lower bound only if it is F's shortest path: not
        # when the segment (blocked in F') lies in F.
        static = None if in_f else base.graph.shortest(s, g, from_s, ds, to_g, dg)
        if static is not None:
            chain, length = static
            points = np.concatenate([s[None], base.graph.nodes[chain], g[None]])
            # Its segments lie in F (the static query's, the static graph's edges).
            if layer.avoids_added(points[:-1], points[1:]).all():
                return assemble_path(origin, start_w, s, points[1:-1] + origin, g, goal_w,
                                     length)
        (s_nodes, s_d), (g_nodes, g_d) = self._point_edges(s, from_s, ds, g, to_g, dg)
        if len(layer.nodes) <= ASTAR_MAX_NODES:
            chain, length = layer.search(s_nodes, s_d, g_nodes, g_d, self._heuristic(g))
        else:
            chain, length = self._dijkstra(s_nodes, s_d, g_nodes, g_d)
        if chain is None:
            raise NoPathError(no_path_reason(space, s, g), field="goal")
        return assemble_path(origin, start_w, s, layer.nodes[chain] + origin, g, goal_w,
                             length)

    def _dijkstra(self, s_nodes, s_d, g_nodes, g_d):
        """(layer node chain, length (m)) by scipy's Dijkstra from a source node joined
        to ``s_nodes``, or (None, inf)."""
        layer = self.layer
        n = len(layer.nodes)
        distance, previous = dijkstra(layer.graph_with_source(s_nodes, s_d), directed=True,
                                      indices=n, return_predecessors=True)
        total = distance[g_nodes] + g_d if g_nodes.size else np.array([np.inf])
        best = int(np.argmin(total))
        if not np.isfinite(total[best]):
            return None, np.inf
        previous = previous.tolist()
        chain = [int(g_nodes[best])]
        while previous[chain[-1]] != n:
            chain.append(previous[chain[-1]])
        return chain[::-1], float(total[best])

    def _heuristic(self, g) -> list:
        """A lower bound (m) of the length from each layer node to g in F' (for A*):
        the distance |v − g|. (Not the static all-pairs distances: those are the
        bitangent graph's between nodes, and a path of the layer between two static
        nodes, bent at fresh nodes, can be shorter, as can a segment not tangent at its
        ends.)"""
        nodes = self.layer.nodes
        return np.hypot(nodes[:, 0] - g[0], nodes[:, 1] - g[1]).tolist()

    def _admitted(self, p: np.ndarray, name: str) -> np.ndarray:
        """``free_space.admitted``: p itself if it lies in F (the static planner's
        tests) and avoids the added obstacles (a small polygon's), F' not consulted."""
        x, y = float(p[0]), float(p[1])
        base = self.base
        if (base._query.admissible_fast(x, y) or shapely.intersects_xy(
                base.free_space.region, x, y)) and self.layer.admits(x, y):
            return p
        return self.free_space.admitted(p, name, self.snap)

    def _point_edges(self, s, from_s, ds, g, to_g, dg):
        """((layer nodes, distances (m)) of s, the same of g): for each local point,
        the clean ones among the static candidates (tangent, seeing it in F: the
        static query's), if their segment avoids the added obstacles, and the fresh
        nodes tangent to it, if their segment lies in F'. (Both points at once.)"""
        layer = self.layer
        fresh, at_fresh, prev_fresh, next_fresh = layer.fresh_twice
        mine_s, mine_g = layer.where[from_s], layer.where[to_g]
        keep_s, keep_g = mine_s >= 0, mine_g >= 0
        mine_s, mine_g = mine_s[keep_s], mine_g[keep_g]
        # One batch: [static of s, static of g, fresh for s, fresh for g].
        m, counts = len(mine_s) + len(mine_g), (len(mine_s), len(mine_g)) + (len(fresh) // 2,) * 2
        ends = np.concatenate((mine_s, mine_g, fresh))
        x = np.repeat(np.stack((s, g, s, g)), counts, axis=0)
        at = layer.nodes[ends]
        tangent = tangent_at(at_fresh, prev_fresh, next_fresh, x[m:],
                             self.base.graph.visibility.band)
        # In F: the static candidates (the static query's); the fresh ones if F's exact
        # test says so. A segment of F lies in F' iff it avoids the added obstacles.
        fresh_tangent = m + np.flatnonzero(tangent)
        fresh_tangent = fresh_tangent[self.base.free_space.segments_admissible(
            x[fresh_tangent], at[fresh_tangent])]
        tested = np.concatenate((np.arange(m), fresh_tangent))
        good = tested[layer.avoids_added(x[tested], at[tested])]
        length = np.concatenate((ds[keep_s], dg[keep_g], np.hypot(*(at_fresh - x[m:]).T)))
        for_g = np.repeat(_FOR_G, counts)[good]
        to_s, to_g = good[~for_g], good[for_g]
        return (ends[to_s], length[to_s]), (ends[to_g], length[to_g])


def path_blocked(waypoints, obstacles, radius: float, *, origin=None,
                 arc_step: float = DEFAULT_ARC_STEP) -> bool:
    """Whether some segment of the polyline ``waypoints`` ((P, 2) world, m, or a
    :class:`Path`) enters the interior of one of ``obstacles`` (Obstacle objects,
    (K, 2) vertex arrays or shapely polygons, world) inflated by ``radius`` (m) as the
    planner inflates them: exactly when the path stops being admissible on the map
    plus these obstacles (touching an inflated boundary is allowed). ``origin``: the
    local frame's origin (default: the first waypoint rounded) for precision."""
    from drake_nav.planning.veshp import _as_obstacle

    w = np.asarray(getattr(waypoints, "waypoints", waypoints), float).reshape(-1, 2)
    obstacles = [_as_obstacle(o) for o in obstacles]
    if not len(w) or not obstacles:
        return False
    origin = np.round(w[0]) if origin is None else np.asarray(origin, float)
    inflated = np.array([inflate_obstacle(o, radius, origin, k, arc_step)
                         for k, o in enumerate(obstacles)], dtype=object)
    local = w - origin
    if len(local) == 1:
        pieces = shapely.points(local)
    else:
        pieces = shapely.linestrings(np.stack([local[:-1], local[1:]], axis=1))
        still = np.all(local[1:] == local[:-1], axis=1)
        pieces[still] = shapely.points(local[:-1][still])
    piece, obstacle = shapely.STRtree(pieces).query(inflated, predicate="intersects")[::-1]
    if not piece.size:
        return False
    return bool(np.any(~shapely.touches(pieces[piece], inflated[obstacle])))
