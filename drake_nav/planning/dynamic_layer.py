"""The dynamic layer: a static map plus obstacles added at run time (docs/perception.md).

Built from a :class:`~drake_nav.planning.veshp.VeshpPlanner`'s static part without
rebuilding it (docs/replanning.md), all in the static map's local frame (m):

1. the added obstacles are inflated like the modelled ones; the new free space is
   F' = F minus their union, with plugs where its boundary now comes within τ of
   itself (looked for only near the added obstacles: elsewhere F' is F); usually
   only the rings of F that they meet are recomputed (:func:`_local_layer_space`);
2. its nodes are the reflex vertices of F'. Those that are static nodes farther than
   ``MARGIN`` τ from every added obstacle are *clean*: their ring neighbours, hence
   their bitangents, are unchanged. The others (static nodes now on an added
   obstacle, and corners of the added obstacles) are *fresh*;
3. edges: the static edges between clean nodes, re-tested exactly against F' only
   where their bounding box meets an added obstacle; and the bitangent pairs with a
   fresh end, pruned by the static visibility polygon of their static end (F' ⊂ F)
   and decided by the exact segment test in F'.

A static node covered by an added obstacle, or no longer reflex (an added obstacle
merged into its corner), is not a reflex vertex of F' and drops out by itself.
"""

from __future__ import annotations

import copy
import dataclasses as dc
import functools
import heapq
import math

import numpy as np
import shapely
from scipy.sparse import csr_matrix

from drake_nav.planning.free_space import (
    PLUG_HALF_WIDTH,
    FreeSpace,
    _areas,
    _ring_arrays,
    ring_contacts,
)
from drake_nav.planning.inflation import inflate_obstacle, obstacle_label
from drake_nav.planning.static_graph import StaticGraph, reflex_vertices

MARGIN = 100.0  # in units of τ: how near an added obstacle a static node stops being clean


@dc.dataclass(eq=False)
class DynamicLayer:
    """F' and its visibility graph. Node k (local ``nodes[k]``, ring neighbours
    ``prev[k]``/``next[k]``) is static node ``static[k]`` (-1 for none); ``clean[k]``
    see the module docstring; ``edges`` (E, 2) node pairs of lengths ``weights`` (m);
    ``blocked``: the union of the added obstacles inflated (and new plugs), local."""

    space: FreeSpace
    nodes: np.ndarray
    prev: np.ndarray
    next: np.ndarray
    static: np.ndarray
    clean: np.ndarray
    edges: np.ndarray
    weights: np.ndarray
    blocked: shapely.Geometry
    windows: np.ndarray  # (P, 4) bounding boxes of the added parts, grown by the margin

    def __post_init__(self):
        self.where = None  # static node -> clean layer node, or -1 (set by build)
        self._graph = None  # the graph with the source's row (on first use)
        self._bounds = np.asarray(shapely.bounds(self.blocked), float)

    def admits(self, x: float, y: float) -> bool:
        """Whether the local point (x, y) is outside the interior of ``blocked``."""
        return not shapely.contains_xy(self.blocked, x, y)

    @classmethod
    def build(cls, space: FreeSpace, graph: StaticGraph, obstacles, arc_step: float,
              inflated=()):
        """``obstacles``: scenario-like objects (``polygon`` or ``cylinder``, world);
        ``inflated``: the first of them already inflated (by this space's radius, with
        ``arc_step``: another layer's, reused)."""
        first, done = len(space.inflated), len(inflated)
        inflated = list(inflated) + [
            inflate_obstacle(o, space.radius, space.origin, first + k, arc_step)
            for k, o in enumerate(obstacles) if k >= done]
        labels = [obstacle_label(o, first + k) for k, o in enumerate(obstacles)]
        new_space, blocked = _layer_space(space, inflated, labels)
        margin = MARGIN * space.tau
        parts = shapely.get_parts(blocked)
        windows = shapely.bounds(parts).reshape(-1, 4) + np.array([-1, -1, 1, 1]) * margin
        vi = reflex_vertices(new_space)
        nodes = new_space.vertices[vi]
        prev = new_space.vertices[new_space.prev[vi]]
        nxt = new_space.vertices[new_space.next[vi]]
        static = _match(graph.nodes, nodes, graph)
        clean = static >= 0  # and not near an added obstacle (only static ones matter)
        maybe = np.flatnonzero(clean & _in_windows(nodes, nodes, windows))
        if maybe.size:
            clean[maybe] = ~shapely.dwithin(blocked, shapely.points(nodes[maybe]), margin)
        layer = cls(new_space, nodes, prev, nxt, static, clean, np.zeros((0, 2), int),
                    np.zeros(0), blocked, windows)
        layer.where = np.full(len(graph.nodes), -1)
        layer.where[static[clean]] = np.flatnonzero(clean)
        # The static pairs near an added obstacle and the fresh pairs F sees (for sure,
        # or by F's exact test): a segment of F lies in F' iff it avoids the added
        # obstacles' interior, one test (avoids_added) for all of them.
        i, j, test = layer._static_pairs(graph)
        sides, fa, fb, sure = layer._fresh_pairs(graph)
        nodes = layer.nodes
        in_f = sure.copy()
        if not sure.all():
            in_f[~sure] = space.segments_admissible(nodes[fa[~sure]], nodes[fb[~sure]])
        fa, fb = fa[in_f], fb[in_f]
        ok = layer.avoids_added(np.concatenate((nodes[i[test]], nodes[fa])),
                                np.concatenate((nodes[j[test]], nodes[fb])))
        kept = np.ones(len(i), bool)
        kept[test] = ok[:len(test)]
        visible = ok[len(test):]
        layer.edges = np.concatenate((np.stack((i[kept], j[kept]), axis=1), sides,
                                      np.stack((fa[visible], fb[visible]), axis=1)))
        a, b = layer.nodes[layer.edges[:, 0]], layer.nodes[layer.edges[:, 1]]
        layer.weights = np.hypot(*(a - b).T)
        return layer

    def graph_with_source(self, targets: np.ndarray, lengths: np.ndarray) -> csr_matrix:
        """The layer's graph, both directions of each edge, plus a node n = len(nodes)
        with edges to ``targets`` of ``lengths`` (m): for Dijkstra from n.
        (Built once per layer with the source's row holding an edge to every node of
        infinite length, which no path takes; a query copies it with its lengths.)"""
        n = len(self.nodes)
        if self._graph is None:
            rows = np.concatenate((self.edges[:, 0], self.edges[:, 1]))
            order = np.argsort(rows, kind="stable")
            indptr = np.zeros(n + 2, np.int32)
            np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:n + 1])
            indptr[n + 1] = indptr[n] + n
            cols = np.concatenate((self.edges[:, 1], self.edges[:, 0]))[order]
            data = np.concatenate((self.weights, self.weights))[order]
            self._graph = csr_matrix(
                (np.concatenate((data, np.full(n, np.inf))),
                 np.concatenate((cols, np.arange(n))).astype(np.int32), indptr),
                shape=(n + 1, n + 1))
        graph = copy.copy(self._graph)  # shares the structure, not the data
        graph.data = self._graph.data.copy()
        np.minimum.at(graph.data, self._graph.indptr[n] + targets, lengths)
        return graph

    @functools.cached_property
    def fresh_twice(self) -> tuple:
        """(indices, nodes, ring neighbours prev and next) of the fresh nodes, twice
        over (for a query's start and goal at once)."""
        fresh = np.flatnonzero(~self.clean)
        fresh = np.concatenate((fresh, fresh))
        return fresh, self.nodes[fresh], self.prev[fresh], self.next[fresh]

    @functools.cached_property
    def adjacency(self) -> tuple[list, list, list]:
        """(indptr, indices, weights) of the layer's graph, both directions of each
        edge, as Python lists (for :meth:`search`)."""
        n = len(self.nodes)
        rows = np.concatenate((self.edges[:, 0], self.edges[:, 1]))
        order = np.argsort(rows, kind="stable")
        indptr = np.zeros(n + 1, int)
        np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
        cols = np.concatenate((self.edges[:, 1], self.edges[:, 0]))[order]
        data = np.concatenate((self.weights, self.weights))[order]
        return indptr.tolist(), cols.tolist(), data.tolist()

    def search(self, sources, source_lengths, targets, target_lengths, bound: list):
        """(node chain, length (m)) of the shortest path s → sources[i] (at
        source_lengths[i]) → ... → targets[j] → g (target_lengths[j]) in the layer's
        graph, or (None, inf): A* with ``bound`` (per node, a lower bound of its
        length to g: it need not be consistent, nodes reached shorter are reopened)."""
        indptr, indices, weights = self.adjacency
        inf = math.inf
        dist = [inf] * len(bound)
        previous = [-1] * len(bound)
        for v, d in zip(sources.tolist(), source_lengths.tolist()):
            if d < dist[v]:
                dist[v] = d
        cost = {}
        for v, d in zip(targets.tolist(), target_lengths.tolist()):
            if d < cost.get(v, inf):
                cost[v] = d
        heap = [(d + bound[v], d, v) for v, d in enumerate(dist) if d < inf]
        heapq.heapify(heap)
        best, last = inf, -1
        while heap:
            f, d, v = heapq.heappop(heap)
            if f >= best:  # no path left can be shorter (the bounds are lower bounds)
                break
            if d > dist[v]:  # reached shorter since
                continue
            c = cost.get(v)
            if c is not None and d + c < best:
                best, last = d + c, v
            for k in range(indptr[v], indptr[v + 1]):
                u = indices[k]
                nd = d + weights[k]
                if nd < dist[u]:
                    dist[u] = nd
                    previous[u] = v
                    heapq.heappush(heap, (nd + bound[u], nd, u))
        if last < 0:
            return None, inf
        chain = [last]
        while previous[chain[-1]] >= 0:
            chain.append(previous[chain[-1]])
        return chain[::-1], best

    def near_added(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(K,) whether the bounding box of segment p[k]–q[k] meets a window."""
        return _in_windows(np.minimum(p, q), np.maximum(p, q), self.windows)

    def _static_pairs(self, graph: StaticGraph):
        """(i, j, test): the static edges between clean nodes (layer indices), and the
        indices of those whose bounding box meets a window (to test)."""
        i, j = self.where[graph.edge_i], self.where[graph.edge_j]
        keep = np.flatnonzero((i >= 0) & (j >= 0))
        i, j = i[keep], j[keep]
        return i, j, np.flatnonzero(self.near_added(self.nodes[i], self.nodes[j]))

    def avoids_added(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(K,) whether segments p[k]–q[k] (local) avoid the interior of ``blocked``:
        for segments known to lie in F, whether they lie in F'. (Those whose bounding
        box misses blocked's do, and those that miss it; one that meets it avoids its
        interior iff it only touches it: a segment whose boundary meets the interior of a
        polygon meets it with its interior too.)"""
        p, q = np.atleast_2d(p), np.atleast_2d(q)
        if p.shape != q.shape:
            p, q = np.broadcast_arrays(p, q)
        ok = np.ones(len(p), bool)
        b = self._bounds
        test = np.flatnonzero((np.minimum(p, q) <= b[2:]).all(axis=1)
                              & (np.maximum(p, q) >= b[:2]).all(axis=1))
        if not test.size:
            return ok
        p, q = p[test], q[test]
        same = (p == q).all(axis=1)  # zero length: a point
        if same.any():
            ok[test[same]] = ~shapely.contains_xy(self.blocked, p[same, 0], p[same, 1])
            test, p, q = test[~same], p[~same], q[~same]
        lines = shapely.linestrings(np.stack((p, q), axis=1))
        hit = shapely.intersects(self.blocked, lines)  # prepared
        if hit.any():
            hit = np.flatnonzero(hit)
            ok[test[hit]] = shapely.touches(self.blocked, lines[hit])
        return ok

    def _fresh_pairs(self, graph: StaticGraph):
        """(sides, a, b, sure): the bitangent pairs with a fresh end that are a
        detection's own sides (edges of F', (S, 2)), the other ones F may see (a, b),
        and whether F sees them for sure (then only the added obstacles can hide them;
        else the exact test in F')."""
        fresh = np.flatnonzero(~self.clean)
        if not fresh.size:
            none = np.zeros(0, int)
            return np.zeros((0, 2), int), none, none, np.zeros(0, bool)
        band = graph.visibility.band
        nodes, n = self.nodes, len(self.nodes)
        z = nodes[:, 0] + 1j * nodes[:, 1]
        to_prev = self.prev[:, 0] + 1j * self.prev[:, 1]
        to_next = self.next[:, 0] + 1j * self.next[:, 1]
        ring = (to_prev, to_next)  # the neighbours themselves (for the sides)
        to_prev, to_next = to_prev - z, to_next - z
        # Tangent at both ends, (F, N) at once (cross(a, b) = Im(conj(a) b); at the
        # other end the line's direction is reversed, which flips both signs).
        d = np.conj(z[None, :] - z[fresh, None])
        limit = band * np.abs(d)
        ok = _tangent_pair(d * to_prev[fresh, None], d * to_next[fresh, None], limit)
        ok &= _tangent_pair(d * to_prev, d * to_next, limit)
        ok &= self.clean | (fresh[:, None] < np.arange(n))  # each fresh–fresh pair once
        k, b = np.nonzero(ok)
        a = fresh[k]
        # Ring neighbours in F' (a detection's own sides): an edge of F', in it.
        side = (ring[1][a] == z[b]) | (ring[0][a] == z[b])
        sides = np.stack((a[side], b[side]), axis=1)
        other = ~side
        a, b = a[other], b[other]
        # F' ⊂ F: a pair the static visibility polygon of one end rules out is hidden.
        static_b, static_a = self.static[b], self.static[a]
        has_b = static_b >= 0
        end = np.where(has_b, static_b, static_a)
        has = np.flatnonzero(end >= 0)
        status = np.zeros(len(a), np.int8)
        status[has] = graph.visibility.classify(nodes[np.where(has_b, a, b)[has]], end[has])
        keep = status >= 0
        # Seen in F for sure (+1): F' only adds the added obstacles; else: exactly.
        return sides, a[keep], b[keep], status[keep] > 0


def _tangent_pair(to_prev, to_next, limit):
    """:func:`~drake_nav.planning.static_graph.tangent_sides` of the cross products
    Im(``to_prev``), Im(``to_next``) (complex products, see :meth:`_fresh_pairs`)."""
    side_p, side_n = to_prev.imag, to_next.imag
    return ~((side_p * side_n < 0) & (np.minimum(np.abs(side_p), np.abs(side_n)) > limit))


def _in_windows(lo: np.ndarray, hi: np.ndarray, windows: np.ndarray) -> np.ndarray:
    """(K,) whether the boxes lo[k]..hi[k] ((K, 2) each) meet one of ``windows``
    ((P, 4) xmin, ymin, xmax, ymax)."""
    if len(windows) == 1:
        w = windows[0]
        return (lo[:, 0] <= w[2]) & (hi[:, 0] >= w[0]) & (lo[:, 1] <= w[3]) & (hi[:, 1] >= w[1])
    return np.any((lo[:, None, 0] <= windows[:, 2]) & (hi[:, None, 0] >= windows[:, 0])
                  & (lo[:, None, 1] <= windows[:, 3]) & (hi[:, None, 1] >= windows[:, 1]),
                  axis=1)


def _layer_space(space: FreeSpace, inflated: list, labels: list):
    """(F', the union of the inflated added obstacles and plugs), local frame."""
    blocked = inflated[0] if len(inflated) == 1 else shapely.union_all(inflated) \
        if inflated else shapely.Polygon()
    fast = _local_layer_space(space, inflated, labels, blocked)
    if fast is not None:
        return fast
    return _full_layer_space(space, inflated, labels, blocked)


class _LayerSpace(FreeSpace):
    """F' given by its rings (``shell`` and ``holes``: LinearRings, oriented as
    :class:`FreeSpace` keeps them) and their vertex arrays; its region (a polygon) is
    built from them on first use."""

    def __init__(self, space: FreeSpace, inflated: list, labels: list, shell, holes,
                 arrays):
        self.origin, self.lo, self.hi = space.origin, space.lo, space.hi
        self.radius, self.tau, self._origin = space.radius, space.tau, space._origin
        self.inflated, self.labels = space.inflated + inflated, space.labels + labels
        self.vertices, self.prev, self.next = arrays
        self.component = np.zeros(len(self.vertices), int)
        self._shell, self._holes = shell, holes

    @functools.cached_property
    def region(self) -> shapely.Geometry:
        region = shapely.polygons(self._shell, holes=self._holes)
        shapely.prepare(region)
        return region

    @functools.cached_property
    def parts(self) -> list:
        return [self.region]


@dc.dataclass(eq=False)
class _StaticRings:
    """What :func:`_local_layer_space` needs of F (one polygon), kept on it: its rings
    (exterior first), their vertex ranges in F's arrays, the holes as polygons in a
    tree, the exterior as a prepared polygon and a frame about the workspace."""

    rings: np.ndarray
    begin: np.ndarray
    end: np.ndarray
    holes: np.ndarray
    tree: shapely.STRtree
    shell: shapely.Geometry
    frame: shapely.Geometry

    @classmethod
    def of(cls, space: FreeSpace):
        """The rings of ``space`` (cached on it), or None for F of several parts."""
        found = space.__dict__.get("_layer_rings")
        if found is None:
            found = False
            if shapely.get_type_id(space.region) == 3:
                rings = shapely.get_rings(space.region)
                sizes = shapely.get_num_coordinates(rings) - 1
                end = np.cumsum(sizes)
                holes = shapely.polygons(rings[1:])
                shell = shapely.polygons(rings[0])
                shapely.prepare(shell)
                shapely.prepare(rings[0])
                lo, hi = space.lo - 1.0, space.hi + 1.0
                frame = shapely.linearrings([lo, (hi[0], lo[1]), hi, (lo[0], hi[1])])
                if len(end) and end[-1] == len(space.vertices):
                    found = cls(rings, end - sizes, end, holes, shapely.STRtree(holes), shell,
                                frame)
            space.__dict__["_layer_rings"] = found
        return found or None


def _local_layer_space(space: FreeSpace, inflated: list, labels: list, blocked):
    """:func:`_layer_space` for F of one polygon, a detection that does not split it
    and needs no plug, else None: only the rings of F that ``blocked`` meets are
    recomputed (the difference of their polygon and ``blocked``); the others are F's."""
    static = _StaticRings.of(space)
    if static is None or shapely.get_type_id(blocked) != 3:
        return None
    touched = np.sort(static.tree.query(blocked, predicate="intersects")) + 1
    outer = bool(shapely.intersects(static.rings[0], blocked))
    if not outer and not static.shell.contains(blocked):
        return None  # outside the workspace
    local = shapely.polygons(static.rings[0] if outer else static.frame,
                             holes=static.rings[touched])
    piece = _areas(local.difference(blocked))
    if shapely.get_type_id(piece) != 3:
        return None  # F' of several parts
    piece = shapely.orient_polygons(shapely.remove_repeated_points(piece))
    new = shapely.get_rings(piece)
    changed = np.zeros(len(static.rings), bool)
    changed[touched] = True
    changed[0] = outer
    if not outer:
        new = new[1:]  # the frame
    kept = np.flatnonzero(~changed)
    # F's vertex arrays without the changed rings, then the new rings'.
    count = static.end[kept] - static.begin[kept]
    at = np.repeat(static.begin[kept] - np.cumsum(count) + count, count) + np.arange(
        count.sum())
    vertices, prev, nxt, _ = _ring_arrays(new)
    shift = np.full(len(space.vertices), -1)
    shift[at] = np.arange(len(at))
    offset = len(at)
    arrays = (np.concatenate((space.vertices[at], vertices)),
              np.concatenate((shift[space.prev[at]], prev + offset)),
              np.concatenate((shift[space.next[at]], nxt + offset)))
    tau = space.tau
    grow = 10 * tau + PLUG_HALF_WIDTH * tau
    window = shapely.bounds(blocked) + np.array([-1, -1, 1, 1]) * grow
    if not (not blocked.interiors and space.region.contains_properly(shapely.box(*window))
            and shapely.minimum_clearance(blocked) > tau):
        if len(ring_contacts(*arrays, tau, window)):
            return None  # plugs needed: the full construction
    if outer:
        shell, holes = new[0], np.concatenate((static.rings[kept], new[1:]))
    else:
        shell, holes = static.rings[0], np.concatenate((static.rings[kept[1:]], new))
    layer = _LayerSpace(space, inflated, labels, shell, holes, arrays)
    shapely.prepare(blocked)
    return layer, blocked


def _full_layer_space(space: FreeSpace, inflated: list, labels: list, blocked):
    """:func:`_layer_space` in general: F' = F minus ``blocked`` and plugs."""
    tau = space.tau
    region = _areas(space.region.difference(blocked))
    layer = FreeSpace(space.origin, space.lo, space.hi, space.radius, tau, region,
                      space.inflated + inflated, space.labels + labels)
    grow = 10 * tau + PLUG_HALF_WIDTH * tau
    for _ in range(2):  # as FreeSpace.build: plugs can come within τ of an edge
        if blocked.is_empty:
            break
        window = np.asarray(blocked.bounds) + np.array([-1, -1, 1, 1]) * grow
        # With no boundary of F in the window, the boundary of F' there is blocked's.
        # One polygon without holes: its minimum clearance is the least distance from a
        # vertex to an edge not its own; above τ, no near-contact. (Not for several
        # parts: GEOS skips a vertex that another part's edge ends at, a pinch.)
        if blocked.geom_type == "Polygon" and not blocked.interiors and \
                space.region.contains_properly(shapely.box(*window)) and \
                shapely.minimum_clearance(blocked) > tau:
            break
        # The rings of F' in the window (F''s arrays: its vertices as FreeSpace keeps
        # them, no zero-length edges).
        contacts = ring_contacts(layer.vertices, layer.prev, layer.next, tau, window)
        if not len(contacts):
            break
        half = PLUG_HALF_WIDTH * tau
        plugs = shapely.union_all(shapely.box(*(contacts - half).T, *(contacts + half).T))
        region = _areas(layer.region.difference(plugs))
        blocked = shapely.union(blocked, plugs)
        layer = FreeSpace(space.origin, space.lo, space.hi, space.radius, tau, region,
                          space.inflated + inflated, space.labels + labels)
    shapely.prepare(blocked)
    return layer, blocked


def _match(static_nodes: np.ndarray, nodes: np.ndarray, graph=None) -> np.ndarray:
    """(K,) the index of the static node at exactly each of ``nodes``, or -1. (With
    ``graph``, whose nodes they are, their sorted order is kept on it.)"""
    if not len(static_nodes) or not len(nodes):
        return np.full(len(nodes), -1)
    index = None if graph is None else graph.__dict__.get("_dynamic_node_order")
    if index is None:
        z = static_nodes[:, 0] + 1j * static_nodes[:, 1]
        order = np.argsort(z)
        index = (order, z[order])
        if graph is not None:
            graph.__dict__["_dynamic_node_order"] = index
    order, zs = index
    q = nodes[:, 0] + 1j * nodes[:, 1]
    pos = np.minimum(np.searchsorted(zs, q), len(zs) - 1)
    return np.where(zs[pos] == q, order[pos], -1)
