"""Polar visibility polygons of many nodes at once, with spatial culling (large maps).

The state is one flat table of intervals (node, start angle, bounding edge,
resolved), sorted by node and angle. Each round takes the open intervals (at first
one full turn per node), asks an STRtree for the edges that meet their sector out
to the round's reach, splits each at the angles of those edges' ends inside it,
casts one ray per piece against those edges, all nodes at once, and marks a piece
resolved when its boundary is closer than the reach at both of its rays (an edge
farther away cannot hide any of it). Only the edges a node faces (it lies strictly
on their free side) can be hit, and the nearest of them changes only at their ends,
so only those ends (and the node's own two edges, the bounds of the cone into its
obstacle) give breaks. The reach starts at ``REACH_SPACINGS`` mean vertex spacings
and doubles each round, so the work per node depends on the density, not the size
of the map; nodes go in batches of ``NODES_PER_BATCH`` to bound the memory.
Intervals and their angles are those of :mod:`.visibility` (breaks in (-π, π],
merged where the edge does not change).
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from drake_nav.planning.free_space import FreeSpace

TWO_PI = 2 * np.pi
MIN_INTERVAL = 1e-12  # rad: vertex angles closer than this are one break
REACH_SPACINGS = 4.0  # the first round's reach, in mean vertex spacings
PAIRS_PER_CHUNK = 250_000  # (ray, edge) pairs tested at once
REACH_GROWTH = 2.0  # the reach's factor from round to round
NODES_PER_BATCH = 1000  # nodes swept together (bounds the memory of the tables)
PIECE_FRACTION = 2.0  # the wedges' pieces are this many first reaches long (or wider)
ANGLE_STEP = np.pi / 4  # rad: the widest piece of a sector asked of the tree at once


def polar_visibility(space: FreeSpace, node_vertices: np.ndarray, normals: np.ndarray,
                     offsets: np.ndarray):
    """(starts (N + 1,), break angles, edge ids) of the nodes at ``node_vertices``
    (reflex vertices of F), as :class:`~.visibility.VisibilityPolygons` stores them;
    ``normals``/``offsets`` of F's edges (n·x = h, n into F)."""
    sweep, vi = _Sweep(space, normals, offsets), np.asarray(node_vertices, int)
    parts = [sweep.run(vi[k:k + NODES_PER_BATCH]) for k in range(0, len(vi), NODES_PER_BATCH)]
    if not parts:
        return np.zeros(1, np.int64), np.zeros(0), np.zeros(0, np.int64)
    counts = np.concatenate([np.diff(p[0]) for p in parts])
    return (np.concatenate(([0], np.cumsum(counts))).astype(np.int64),
            np.concatenate([p[1] for p in parts]), np.concatenate([p[2] for p in parts]))


class _Sweep:
    """The rounds of :func:`polar_visibility` for one batch of nodes at a time."""

    def __init__(self, space: FreeSpace, normals, offsets):
        v = space.vertices
        self.space, self.normals, self.offsets = space, normals, offsets
        self.a, self.b = v, v[space.next]
        self.tree = shapely.STRtree(shapely.linestrings(np.stack([self.a, self.b], axis=1)))
        extent = np.ptp(v, axis=0) if len(v) else np.ones(2)
        self.whole = 1.01 * float(np.hypot(*extent))
        spacing = math.sqrt(extent[0] * extent[1] / max(len(v), 1))
        self.first = min(self.whole, REACH_SPACINGS * spacing)

    def run(self, vi: np.ndarray):
        """(starts, angles, ids) of the nodes at the vertices ``vi``."""
        space, n = self.space, len(vi)
        self.c = space.vertices[vi]
        self.vi = vi
        self.e1 = space.vertices[space.next[vi]] - self.c
        self.e2 = space.vertices[space.prev[vi]] - self.c
        if not n:
            return np.zeros(1, np.int64), np.zeros(0), np.zeros(0, np.int64)
        reach = self.first
        node, edge = self.tree.query(shapely.points(self.c), predicate="dwithin",
                                     distance=reach)
        node, edge = self._same(node, edge)
        # The first sectors: a full turn from each node's smallest end angle.
        theta = self._angles(node, edge)
        start = np.full(n, np.inf)
        finite = np.isfinite(theta)
        np.minimum.at(start, np.repeat(node, 2)[finite.ravel()], theta[finite])
        start[~np.isfinite(start)] = np.pi  # no edge at all (not expected)
        sectors = (np.arange(n), start, start + TWO_PI)
        state = self._split(sectors, node, edge, theta,
                            np.inf if reach >= self.whole else reach)
        while not state[3].all():
            reach = min(REACH_GROWTH * reach, self.whole)
            sectors = _open_sectors(*state)
            pieces, owner = _wedges(self.c[sectors[0]], sectors[1], sectors[2], reach,
                                    PIECE_FRACTION * self.first)
            piece, edge = self.tree.query(pieces, predicate="intersects")
            key = np.unique(owner[piece] * len(self.a) + edge)
            sector, edge = key // len(self.a), key % len(self.a)
            sector, edge = self._same(sector, edge, sectors[0])
            theta = self._angles(sectors[0][sector], edge)
            new = self._split(sectors, sector, edge, theta,
                              np.inf if reach >= self.whole else reach)
            keep = np.flatnonzero(state[3])
            state = tuple(np.concatenate((s[keep], t)) for s, t in zip(state, new))
            order = np.lexsort((state[1], state[0]))
            state = tuple(s[order] for s in state)
        return _merged(n, *state[:3])

    def _same(self, owner, edge, node_of=None):
        """The (owner, edge) pairs whose edge lies in the owner's node's part of F."""
        node = owner if node_of is None else node_of[owner]
        component = self.space.component
        keep = component[edge] == component[self.vi[node]]
        return owner[keep], edge[keep]

    def _angles(self, node, edge):
        """(P, 2) angles in (-π, π] from each pair's node of its edge's two ends (inf
        for an end at the node itself)."""
        ends = np.stack((self.a[edge], self.b[edge]), axis=1) - self.c[node][:, None]
        theta = np.arctan2(ends[..., 1], ends[..., 0])
        theta = np.where(theta == -np.pi, np.pi, theta)
        return np.where(np.all(ends == 0, axis=-1), np.inf, theta)

    def _split(self, sectors, sector, edge, theta, reach):
        """The intervals (node, start, edge id, resolved) of the ``sectors`` (node, lo,
        hi), split at the angles ``theta`` (P, 2) of the ends of the edges of the pairs
        (sector, edge) inside them, decided against those edges."""
        s_node, s_lo, s_hi = sectors
        k = len(s_node)
        # Only the edges the node is strictly on the free side of can be hit, and the
        # nearest of them changes only at their ends; the node's own two edges give
        # the bounds of the cone into its obstacle.
        node = s_node[sector]
        w = self.a[edge] - self.c[node]
        ev = self.b[edge] - self.a[edge]
        facing = _cross(ev[:, 0], ev[:, 1], -w[:, 0], -w[:, 1]) > 0
        own = (edge == self.vi[node]) | (edge == self.space.prev[self.vi[node]])
        # Breaks: each sector's start and the end angles strictly inside it.
        owner = np.repeat(sector[facing | own], 2)
        angle = theta[facing | own].ravel()
        sector, edge = sector[facing], edge[facing]
        ok = np.isfinite(angle)
        owner, angle = owner[ok], angle[ok]
        unwrapped = np.where(angle < s_lo[owner], angle + TWO_PI, angle)
        inside = (unwrapped - s_lo[owner] > MIN_INTERVAL) & (s_hi[owner] - unwrapped >
                                                             MIN_INTERVAL)
        owner = np.concatenate((np.arange(k), owner[inside]))
        angle = np.concatenate((s_lo, angle[inside]))
        unwrapped = np.concatenate((s_lo, unwrapped[inside]))
        order = np.lexsort((unwrapped, owner))
        owner, angle, unwrapped = owner[order], angle[order], unwrapped[order]
        first = np.r_[True, owner[1:] != owner[:-1]]
        keep = first | np.r_[True, np.diff(unwrapped) > MIN_INTERVAL]
        owner, angle, unwrapped = owner[keep], angle[keep], unwrapped[keep]
        last = np.r_[owner[1:] != owner[:-1], True]
        upper = np.where(last, s_hi[owner], np.r_[unwrapped[1:], 0.0])
        ids, resolved = self._cast(s_node[owner], owner, unwrapped, upper, k, sector,
                                   s_node[sector], edge, reach)
        return s_node[owner], angle, ids, resolved

    def _cast(self, node, owner, lo, hi, k, sector, sector_node, edge, reach):
        """(edge ids, resolved) of intervals [lo, hi) (unwrapped) of ``node``, each
        tested against the edges of its sector ``owner`` (of ``k``; the pairs (sector,
        edge) of edges facing the node, ``sector_node`` the node of each)."""
        mids = 0.5 * (lo + hi)
        dx, dy = np.cos(mids), np.sin(mids)
        e1, e2 = self.e1[node], self.e2[node]
        # Rays into the node's own obstacle: the cone from (next - c) clockwise to (prev - c).
        blocked = (_cross(e1[:, 0], e1[:, 1], dx, dy) < 0) & (_cross(dx, dy, e2[:, 0],
                                                                     e2[:, 1]) < 0)
        w = self.a[edge] - self.c[sector_node]
        ev = self.b[edge] - self.a[edge]
        order = np.argsort(sector, kind="stable")
        sector, edge, w, ev = sector[order], edge[order], w[order], ev[order]
        counts = np.bincount(sector, minlength=k)
        begin = np.concatenate(([0], np.cumsum(counts)))
        rows = np.flatnonzero(~blocked)
        ids = np.full(len(lo), -1)
        per = counts[owner[rows]]
        cuts = np.searchsorted(np.cumsum(per), np.arange(0, per.sum() + PAIRS_PER_CHUNK,
                                                          PAIRS_PER_CHUNK), side="right")
        cuts = np.unique(np.r_[0, np.minimum(cuts, len(rows)), len(rows)])
        for a, b in zip(cuts[:-1], cuts[1:]):
            part = rows[a:b]
            count = per[a:b]
            ray = np.repeat(part, count)
            j = np.repeat(begin[owner[part]] - np.cumsum(count) + count, count) + np.arange(
                count.sum())
            rdx, rdy = dx[ray], dy[ray]
            denom = _cross(rdx, rdy, ev[j, 0], ev[j, 1])  # > 0 when the ray enters
            s_num = _cross(w[j, 0], w[j, 1], rdx, rdy)
            with np.errstate(divide="ignore", invalid="ignore"):
                hit = (denom > 0) & (s_num >= 0) & (s_num <= denom)
                t = np.where(hit, _cross(w[j, 0], w[j, 1], ev[j, 0], ev[j, 1]) / denom,
                             np.inf)
            some = count > 0
            best = np.minimum.reduceat(t, (np.cumsum(count) - count)[some]) if t.size \
                else t
            win = np.flatnonzero(np.isfinite(t) & (t == np.repeat(best, count[some])))
            win = win[np.r_[True, ray[win][1:] != ray[win][:-1]]] if win.size else win
            ids[ray[win]] = edge[j[win]]
        hit = ~blocked & (ids >= 0)
        resolved = blocked | hit
        if not np.isfinite(reach):
            return ids, np.ones(len(lo), bool)
        # A hit interval's boundary (a piece of its edge's line) is farthest from the
        # node at one of its two rays: resolved if both are closer than the reach.
        k = np.flatnonzero(hit)
        n = self.normals[ids[k]]
        h = self.offsets[ids[k]] - np.einsum("ij,ij->i", n, self.c[node[k]])
        for angles in (lo[k], hi[k]):
            along = n[:, 0] * np.cos(angles) + n[:, 1] * np.sin(angles)
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(along < 0, h / np.where(along < 0, along, -1.0), np.inf)
            resolved[k[~(t < reach * (1 - 1e-6))]] = False
        return ids, resolved


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def _open_sectors(node, start, ids, resolved):
    """(node, lo, hi) of the runs of neighbouring open intervals of one node."""
    hi = _upper(node, start)
    open_ = ~resolved
    begins = open_ & np.r_[True, ~open_[:-1] | (node[1:] != node[:-1])]
    ends = open_ & np.r_[~open_[1:] | (node[1:] != node[:-1]), True]
    return node[begins], start[begins], hi[ends]


def _upper(node: np.ndarray, start: np.ndarray) -> np.ndarray:
    """The upper angle of each interval (the next start of its node, or its node's
    first start + 2π), for a table sorted by node and start."""
    last = np.r_[node[1:] != node[:-1], True]
    first_of = np.flatnonzero(np.r_[True, node[1:] != node[:-1]])
    head = np.repeat(start[first_of], np.diff(np.r_[first_of, len(node)]))
    return np.where(last, head + TWO_PI, np.r_[start[1:], 0.0])


def _wedges(c: np.ndarray, lo: np.ndarray, hi: np.ndarray, reach: float, piece: float):
    """(polygons, index of their sector) that together cover the circular sectors
    [lo, hi] about c (K, 2) of radius ``reach``, widened by a little: each sector cut
    into angles of at most ``ANGLE_STEP``, each of those into trapezoids ``piece`` (m)
    long or as long as they are wide, so that their bounding boxes (what a tree query
    looks at) stay small."""
    widen = 1e-9
    parts = np.maximum(np.ceil((hi - lo) / ANGLE_STEP).astype(int), 1)
    sector = np.repeat(np.arange(len(lo)), parts)
    k = np.arange(len(sector)) - np.repeat(np.cumsum(parts) - parts, parts)
    width = np.repeat((hi - lo) / parts, parts)
    start = lo[sector] + k * width - widen
    span = width + 2 * widen
    count = np.ceil(1.01 * reach / np.maximum(piece, reach * span)).astype(int)
    sector, start, span = (np.repeat(x, count) for x in (sector, start, span))
    k = np.arange(len(sector)) - np.repeat(np.cumsum(count) - count, count)
    step = np.repeat(1.01 * reach / count, count)
    inner, outer = k * step, (k + 1) * step / np.cos(span / 2)
    d1 = np.stack((np.cos(start), np.sin(start)), axis=-1)
    d2 = np.stack((np.cos(start + span), np.sin(start + span)), axis=-1)
    quads = c[sector, None] + np.stack((inner[:, None] * d1, outer[:, None] * d1,
                                        outer[:, None] * d2, inner[:, None] * d2), axis=1)
    return shapely.polygons(quads), sector


def _merged(n: int, node: np.ndarray, start: np.ndarray, ids: np.ndarray):
    """(starts, angles, ids) with each node's breaks where its edge changes (the
    table sorted by node and angle; a node keeps at least its first break)."""
    first = np.r_[True, node[1:] != node[:-1]]
    last = np.r_[node[1:] != node[:-1], True]
    previous = np.r_[0, ids[:-1]]
    previous[first] = ids[last]  # cyclic: a node's first interval follows its last
    change = ids != previous
    none = np.bincount(node[change], minlength=n) == 0
    change |= first & none[node]
    node, start, ids = node[change], start[change], ids[change]
    starts = np.concatenate(([0], np.cumsum(np.bincount(node, minlength=n))))
    return starts.astype(np.int64), start, ids.astype(np.int64)
