"""The subdivision of the workspace into sub-regions, each with its candidate nodes.

A uniform grid of square cells over the (shrunk) workspace, local frame. For every
cell it stores, in compressed-row form, the nodes whose visibility polygon

* contains the whole cell (``sure``): every point of the cell sees them, no test;
* meets the cell without containing it (``maybe``): a point of the cell is tested
  against their visibility polygons.

Nodes whose visibility polygon misses the cell are not stored: a query point only
ever looks at its own cell's two short lists. A cell is ``maybe`` for a node when
the boundary of the node's visibility polygon crosses it, grown by the test band
(2τ) so that rounding can only add candidates; every other cell lies wholly inside
or wholly outside, and the fast test at its centre tells which.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from drake_nav.planning.visibility import VisibilityPolygons

CELLS_PER_NODE = 8.0
MIN_CELLS, MAX_CELLS = 64, 4096
LARGE_CELLS_PER_NODE = 0.5  # cells per node on a map that would exceed MAX_CELLS
CHUNK = 500_000


@dc.dataclass(eq=False)
class RegionGrid:
    """``lo`` (2,) corner and ``size`` (m) of the cells, ``shape`` (nx, ny); cell
    (ix, iy) has index ix * ny + iy; ``sure_*``/``maybe_*`` are CSR arrays."""

    lo: np.ndarray
    size: float
    shape: np.ndarray
    sure_indptr: np.ndarray
    sure_indices: np.ndarray
    maybe_indptr: np.ndarray
    maybe_indices: np.ndarray

    @classmethod
    def build(cls, lo, hi, visibility: VisibilityPolygons) -> "RegionGrid":
        n_nodes = len(visibility.nodes)
        lo = np.asarray(lo, float)
        extent = np.asarray(hi, float) - lo
        cells = min(max(CELLS_PER_NODE * n_nodes, MIN_CELLS),
                    max(MAX_CELLS, int(LARGE_CELLS_PER_NODE * n_nodes)))
        size = math.sqrt(extent[0] * extent[1] / cells)
        shape = np.maximum(np.ceil(extent / size).astype(int), 1)
        ix, iy = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
        corner = np.asarray(lo, float) + size * np.c_[ix.ravel(), iy.ravel()]
        band = visibility.band
        n_cells = len(corner)
        # Cells that the boundary of a visibility polygon crosses: "maybe".
        points, owner, exact = visibility.rings()
        following = np.arange(len(points)) + 1
        ends = np.flatnonzero(np.r_[owner[1:] != owner[:-1], True]) if len(owner) else \
            np.zeros(0, int)
        following[ends] = np.r_[0, ends[:-1] + 1]  # close each ring
        crossed = crossed_cells(points, points[following], lo, size, shape, band, owner)
        inexact = np.flatnonzero(~exact)  # a degenerate ring: test everywhere
        maybe = np.unique(np.concatenate((crossed, (
            inexact[:, None] * n_cells + np.arange(n_cells)).ravel())))
        # Every other cell of a node's bounding box is inside or outside as a whole: its
        # centre tells which (an uncertain centre makes the cell "maybe" too). Cells
        # outside the box are outside.
        low = np.full((n_nodes, 2), np.inf)
        high = np.full((n_nodes, 2), -np.inf)
        np.minimum.at(low, owner, points)
        np.maximum.at(high, owner, points)
        first = np.clip(np.floor((low - band - lo) / size).astype(int), 0, shape - 1)
        last = np.clip(np.floor((high + band - lo) / size).astype(int), 0, shape - 1)
        span = np.maximum(last - first + 1, 0)
        count = span[:, 0] * span[:, 1]
        count[inexact] = 0
        sure, also = [], []
        cuts = np.searchsorted(np.cumsum(count), np.arange(CHUNK, count.sum(), CHUNK),
                               side="right")
        cuts = np.unique(np.r_[0, np.minimum(cuts, n_nodes), n_nodes])
        for a, b in zip(cuts[:-1], cuts[1:]):
            rows = np.arange(a, b)
            node = np.repeat(rows, count[rows])
            k = np.arange(len(node)) - np.repeat(np.cumsum(count[rows]) - count[rows],
                                                 count[rows])
            cx = first[node, 0] + k // np.maximum(span[node, 1], 1)
            cy = first[node, 1] + k % np.maximum(span[node, 1], 1)
            key = node * n_cells + cx * shape[1] + cy
            at = np.minimum(np.searchsorted(maybe, key), max(len(maybe) - 1, 0))
            fresh = maybe[at] != key if len(maybe) else np.ones(len(key), bool)
            node, key = node[fresh], key[fresh]
            status = visibility.classify(corner[key % n_cells] + size / 2, node)
            sure.append(key[status > 0])
            also.append(key[status == 0])
        sure = np.concatenate(sure) if sure else np.zeros(0, np.int64)
        maybe = np.concatenate([maybe, *also])
        sure_indptr, sure_indices = _csr(sure % n_cells, sure // n_cells, n_cells)
        maybe_indptr, maybe_indices = _csr(maybe % n_cells, maybe // n_cells, n_cells)
        return cls(lo, float(size), shape, sure_indptr, sure_indices,
                   maybe_indptr, maybe_indices)

    def __post_init__(self):
        self._lo = (float(self.lo[0]), float(self.lo[1]))
        self._shape = (int(self.shape[0]), int(self.shape[1]))
        # Both lists of a cell in one block, sure first: cell c owns
        # candidates[indptr[c]:indptr[c + 1]], of which the first n_sure[c] are sure.
        n_sure = np.diff(self.sure_indptr)
        n_maybe = np.diff(self.maybe_indptr)
        self.indptr = np.concatenate([[0], np.cumsum(n_sure + n_maybe)]).astype(np.int64)
        self.n_sure = n_sure
        order = np.argsort(np.r_[np.repeat(np.arange(len(n_sure)), n_sure) * 2,
                                 np.repeat(np.arange(len(n_maybe)), n_maybe) * 2 + 1],
                           kind="stable")
        self.candidates_flat = np.r_[self.sure_indices, self.maybe_indices][order].astype(
            np.int32)

    def cell(self, x) -> int:
        """Index of the cell that holds the local point x (clamped to the grid)."""
        ix = min(max(int((x[0] - self._lo[0]) // self.size), 0), self._shape[0] - 1)
        iy = min(max(int((x[1] - self._lo[1]) // self.size), 0), self._shape[1] - 1)
        return ix * self._shape[1] + iy

    def candidates(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(sure, maybe) node indices for the local point x."""
        c = self.cell(x)
        return (self.sure_indices[self.sure_indptr[c]:self.sure_indptr[c + 1]],
                self.maybe_indices[self.maybe_indptr[c]:self.maybe_indptr[c + 1]])


def crossed_cells(a: np.ndarray, b: np.ndarray, lo: np.ndarray, size: float, shape,
                  grow: float, label: np.ndarray, chunk: int = 40_000) -> np.ndarray:
    """The distinct keys label[k]·(cells) + cell of the cells of the grid (corner ``lo``,
    square cells of ``size`` m, ``shape`` (nx, ny)) whose square grown by ``grow`` (m)
    meets segment a[k]–b[k]. Candidates: the cells of the bounding boxes of pieces of
    the segment no longer than a cell; decided by clipping the segment to the square
    (Liang-Barsky)."""
    found = []
    nx, ny = int(shape[0]), int(shape[1])
    for start in range(0, len(a), chunk):
        p, q = a[start:start + chunk], b[start:start + chunk]
        d = q - p
        pieces = np.maximum(np.ceil(np.hypot(*d.T) / size), 1).astype(int)
        seg = np.repeat(np.arange(len(p)), pieces)
        k = np.arange(len(seg)) - np.repeat(np.cumsum(pieces) - pieces, pieces)
        t0, t1 = (k / pieces[seg])[:, None], ((k + 1) / pieces[seg])[:, None]
        e0, e1 = p[seg] + t0 * d[seg], p[seg] + t1 * d[seg]
        margin = grow + 1e-9 * size
        first = np.floor((np.minimum(e0, e1) - margin - lo) / size).astype(int)
        last = np.floor((np.maximum(e0, e1) + margin - lo) / size).astype(int)
        first, last = np.maximum(first, 0), np.minimum(last, (nx - 1, ny - 1))
        span = np.maximum(last - first + 1, 0)
        count = span[:, 0] * span[:, 1]  # the cells of each piece's bounding box
        piece = np.repeat(np.arange(len(seg)), count)
        k = np.arange(len(piece)) - np.repeat(np.cumsum(count) - count, count)
        ix = first[piece, 0] + k // span[piece, 1]
        iy = first[piece, 1] + k % span[piece, 1]
        key = np.unique(seg[piece] * (nx * ny) + ix * ny + iy)
        s_k, c_k = key // (nx * ny), key % (nx * ny)
        box_lo = lo + size * np.c_[c_k // ny, c_k % ny] - grow
        meets = _segment_meets_box(p[s_k], d[s_k], box_lo, box_lo + size + 2 * grow)
        found.append(np.unique(label[start + s_k[meets]] * (nx * ny) + c_k[meets]))
    return np.unique(np.concatenate(found)) if found else np.zeros(0, np.int64)


def _segment_meets_box(p: np.ndarray, d: np.ndarray, box_lo: np.ndarray,
                       box_hi: np.ndarray) -> np.ndarray:
    """(K,) whether segment p + t·d, t in [0, 1], meets the closed box [lo, hi]."""
    t0, t1 = np.zeros(len(p)), np.ones(len(p))
    ok = np.ones(len(p), bool)
    for axis in (0, 1):
        flat = d[:, axis] == 0
        ok &= ~flat | ((box_lo[:, axis] <= p[:, axis]) & (p[:, axis] <= box_hi[:, axis]))
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = (box_lo[:, axis] - p[:, axis]) / d[:, axis]
            tb = (box_hi[:, axis] - p[:, axis]) / d[:, axis]
        t0 = np.where(flat, t0, np.maximum(t0, np.minimum(ta, tb)))
        t1 = np.where(flat, t1, np.minimum(t1, np.maximum(ta, tb)))
    return ok & (t0 <= t1)


def _csr(rows: np.ndarray, columns: np.ndarray, n_rows: int):
    order = np.lexsort((columns, rows))
    indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=n_rows))])
    return indptr.astype(np.int64), columns[order].astype(np.int64)
