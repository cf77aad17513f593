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
import shapely

from drake_nav.planning.visibility import VisibilityPolygons

CELLS_PER_NODE = 8.0
MIN_CELLS, MAX_CELLS = 64, 4096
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
        extent = np.asarray(hi, float) - np.asarray(lo, float)
        cells = min(max(CELLS_PER_NODE * n_nodes, MIN_CELLS), MAX_CELLS)
        size = math.sqrt(extent[0] * extent[1] / cells)
        shape = np.maximum(np.ceil(extent / size).astype(int), 1)
        ix, iy = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
        corner = np.asarray(lo, float) + size * np.c_[ix.ravel(), iy.ravel()]
        band = visibility.band
        boxes = shapely.box(*(corner - band).T, *(corner + size + band).T)
        # Cells that the boundary of a visibility polygon crosses: "maybe".
        rings, exact = zip(*(visibility.ring(k) for k in range(n_nodes))) if n_nodes \
            else ((), ())
        sizes = np.array([len(r) for r in rings], int)
        owner = np.repeat(np.arange(n_nodes), sizes)
        points = np.concatenate(rings) if n_nodes else np.zeros((0, 2))
        ends = np.cumsum(sizes)
        following = np.arange(len(points)) + 1
        following[ends - 1] = ends - sizes  # close each ring
        segments = shapely.linestrings(np.stack([points, points[following]], axis=1))
        segment, cell_m = shapely.STRtree(boxes).query(segments, predicate="intersects")
        n_cells = len(boxes)
        maybe = np.zeros((n_nodes, n_cells), bool)
        maybe[owner[segment], cell_m] = True
        maybe[~np.array(exact, bool)] = True  # a degenerate ring: test everywhere
        # Every other cell is inside or outside as a whole: its centre tells which
        # (an uncertain centre makes the cell "maybe" too).
        centers = corner + size / 2
        sure = np.zeros_like(maybe)
        block = max(1, CHUNK // max(n_cells, 1))
        for a in range(0, n_nodes, block):
            rows = slice(a, a + block)
            node, cell = np.nonzero(~maybe[rows])
            node += a
            status = visibility.classify(centers[cell], node)
            sure[node[status > 0], cell[status > 0]] = True
            maybe[node[status == 0], cell[status == 0]] = True
        sure_indptr, sure_indices = _csr(*np.nonzero(sure.T), n_cells)
        maybe_indptr, maybe_indices = _csr(*np.nonzero(maybe.T), n_cells)
        return cls(np.asarray(lo, float), float(size), shape, sure_indptr, sure_indices,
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
        self.candidates_flat = np.r_[self.sure_indices, self.maybe_indices][order]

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


def _csr(rows: np.ndarray, columns: np.ndarray, n_rows: int):
    order = np.lexsort((columns, rows))
    indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=n_rows))])
    return indptr.astype(np.int64), columns[order].astype(np.int64)
