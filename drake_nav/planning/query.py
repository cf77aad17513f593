"""The online phase's hot path: the dynamic sub-graph of one start and one goal.

A query is dominated by the fixed cost of each numpy call, not by arithmetic (a
sub-region holds a few dozen candidates), and after other work the caches are cold,
so every call counts. Hence the sub-regions' candidate lists in one flat array,
per-node tables gathered by it, 2-D vectors as complex numbers (cross(a, b) =
Im(conj(a)·b), n·x = Re(conj(n)·x)), and start and goal processed in one batch.
"""

from __future__ import annotations

import numpy as np
import shapely

from drake_nav.planning.free_space import FreeSpace
from drake_nav.planning.static_graph import StaticGraph, tangent_sides


class QueryTables:
    """Arrays for :meth:`dynamic_edges`, derived from a free space and a static graph."""

    def __init__(self, space: FreeSpace, graph: StaticGraph):
        self.space, self.graph = space, graph
        regions, visibility = graph.regions, graph.visibility
        self.band = visibility.band
        self.indptr = regions.indptr
        # Per candidate only its node and whether it is a "maybe" (5 bytes: a large map
        # has millions); the rest per node, gathered at query time.
        self.node = regions.candidates_flat
        at = graph.nodes
        self.z = at[:, 0] + 1j * at[:, 1]
        self.key = visibility.key_offset
        prev, nxt = graph.node_prev - at, graph.node_next - at
        self.neighbours = np.c_[prev[:, 0] + 1j * prev[:, 1], nxt[:, 0] + 1j * nxt[:, 1]]
        cell_of = np.repeat(np.arange(len(regions.n_sure)), np.diff(regions.indptr))
        rank = np.arange(len(self.node)) - regions.indptr[cell_of]
        self.maybe = rank >= regions.n_sure[cell_of]
        iv = visibility.intervals
        self.keys = visibility._keys
        # Per padded interval: [lower + i·upper angle, normal n, offset h].
        self.rows = np.c_[iv[:, 0] + 1j * np.where(np.isinf(iv[:, 1]), 1e300, iv[:, 1]),
                          iv[:, 2] + 1j * iv[:, 3], iv[:, 4]]
        # Cells that lie wholly inside the free space (grown by the band): a point
        # there needs no point-in-polygon test.
        lo, size, shape = regions.lo, regions.size, regions.shape
        ix, iy = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
        corner = lo + size * np.c_[ix.ravel(), iy.ravel()]
        boxes = shapely.box(*(corner - self.band).T, *(corner + size + self.band).T)
        shapely.prepare(space.region)
        self.free_cell = shapely.contains_properly(space.region, boxes)
        self._lo, self._size = (float(lo[0]), float(lo[1])), float(size)
        self._shape = (int(shape[0]), int(shape[1]))

    def dynamic_edges(self, s: complex, g: complex):
        """((nodes seeing s, distances), (nodes seeing g, distances)) for local points
        given as complex numbers; only nodes whose line to the point is tangent at the
        node are kept (a shortest path turns around a corner, never into it). A point
        on a node is no special case: the node sees it at distance 0, the other nodes
        are decided by the exact test (it lies on the boundary of their polygons)."""
        band = self.band
        a1, b1, a2, b2 = self._span(s) + self._span(g)
        k1 = b1 - a1
        span = np.concatenate((np.arange(a1, b1), np.arange(a2, b2)))
        idx = self.node[span]  # the candidates' nodes
        x = np.full(len(idx), g)
        x[:k1] = s
        d = self.z[idx] - x
        r = np.abs(d)
        sides = (np.conj(d)[:, None] * self.neighbours[idx]).imag
        ok = tangent_sides(sides[:, 0], sides[:, 1], r, band)
        m = np.flatnonzero(ok & self.maybe[span])
        if m.size:
            xm, rm = x[m], r[m]
            theta = np.angle(-d[m])
            row = self.rows[np.searchsorted(self.keys, theta + self.key[idx[m]],
                                            side="right") - 1]
            distance = (np.conj(row[:, 1]) * xm).real - row[:, 2].real
            near = rm * np.minimum(theta - row[:, 0].real, row[:, 0].imag - theta) <= band
            inside = distance >= band
            unsure = near | (~inside & (distance > -band))
            ok[m] = inside & ~near
            if unsure.any():
                u = m[unsure]
                p = x[u].view(float).reshape(-1, 2)  # [real, imag] pairs
                q = self.z[idx[u]].view(float).reshape(-1, 2)
                ok[u] = self.space.segments_admissible(p, q)
        keep = np.flatnonzero(ok)
        split = int(np.searchsorted(keep, k1))
        return [(idx[part], r[part]) for part in (keep[:split], keep[split:])]

    def _span(self, z: complex) -> tuple[int, int]:
        cell = self.graph.regions.cell((z.real, z.imag))
        return int(self.indptr[cell]), int(self.indptr[cell + 1])

    def admissible_fast(self, x: float, y: float) -> bool:
        """True when (x, y) (local) lies in a cell wholly inside the free space (False
        means: not known, ask the exact test)."""
        ix = (x - self._lo[0]) // self._size
        iy = (y - self._lo[1]) // self._size
        if not (0 <= ix < self._shape[0] and 0 <= iy < self._shape[1]):
            return False
        return bool(self.free_cell[int(ix) * self._shape[1] + int(iy)])
