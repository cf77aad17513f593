"""The static sub-graph of VESHP (offline, once per map; paper §3, docs/design.md).

Nodes are the reflex vertices of the free space F (the free-space-convex corners of
the inflated obstacles: a shortest path bends only there). Two nodes are joined
when they see each other and the line through them is *bitangent* (tangent to the
boundary at both ends: both ring neighbours of each node lie on one side of it),
since a shortest path can only turn around a corner, never into it; the candidate
pairs of a node are those listed in its sub-region's cell (:mod:`.regions`). Up to
``DENSE_MAX_NODES`` nodes, all-pairs shortest distances and predecessors over this
graph (scipy's Dijkstra) make an online query a table look-up; above, the table
(12·N² bytes) is not kept and a query searches the graph (:mod:`.search`).
"""

from __future__ import annotations

import dataclasses as dc
import functools

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import shortest_path

from drake_nav.planning.free_space import FreeSpace
from drake_nav.planning.regions import RegionGrid
from drake_nav.planning.search import GraphSearch
from drake_nav.planning.visibility import VisibilityPolygons

DENSE_MAX_NODES = 2500  # 12·N² bytes of all-pairs table: 75 MB at this size


def reflex_vertices(space: FreeSpace) -> np.ndarray:
    """Indices of the vertices of F where the free space turns right (interior angle
    above 180°, with the free space on the left of every edge), and those that are
    straight within the rounding of the cross product: a vertex that is reflex by
    less than that would otherwise be missed, and an extra node is harmless."""
    v = space.vertices
    incoming = v - v[space.prev]
    outgoing = v[space.next] - v
    left, right = incoming[:, 0] * outgoing[:, 1], incoming[:, 1] * outgoing[:, 0]
    rounding = 8 * np.finfo(float).eps * (np.abs(left) + np.abs(right))
    return np.flatnonzero(left - right < rounding)


def tangent_at(node, neighbours_prev, neighbours_next, other, band: float = 0.0) -> np.ndarray:
    """(K,) whether the line through ``node`` (K, 2) and ``other`` (K, 2) is tangent
    to the boundary at ``node``: its two ring neighbours lie on one side of the line
    (a neighbour within ``band`` of the line counts as on it)."""
    d = other - node
    p, n = neighbours_prev - node, neighbours_next - node
    side_p = d[:, 0] * p[:, 1] - d[:, 1] * p[:, 0]
    side_n = d[:, 0] * n[:, 1] - d[:, 1] * n[:, 0]
    return tangent_sides(side_p, side_n, np.hypot(d[:, 0], d[:, 1]), band)


def tangent_sides(side_p, side_n, length, band: float) -> np.ndarray:
    """Tangency from the two cross products (neighbour sides × ``length`` of the line
    direction): not strictly on opposite sides, beyond ``band`` of the line."""
    limit = band * length
    return ~((side_p * side_n < 0) & (np.abs(side_p) > limit) & (np.abs(side_n) > limit))


@dc.dataclass(eq=False)
class StaticGraph:
    """Nodes (local frame), their ring neighbours, the bitangent visibility edges
    (``edge_i`` < ``edge_j``), all-pairs ``distances`` (m, inf between separate parts
    of F) and ``predecessors`` (-9999 for none) when there are at most
    ``DENSE_MAX_NODES`` nodes (else both (0, 0): a query searches the graph,
    :mod:`.search`), the visibility polygons and the sub-region grid."""

    node_vertices: np.ndarray
    nodes: np.ndarray
    node_prev: np.ndarray
    node_next: np.ndarray
    edge_i: np.ndarray
    edge_j: np.ndarray
    distances: np.ndarray
    predecessors: np.ndarray
    visibility: VisibilityPolygons
    regions: RegionGrid

    @classmethod
    def build(cls, space: FreeSpace, dense_max_nodes: int | None = None) -> "StaticGraph":
        """``dense_max_nodes``: the largest graph given the all-pairs table (default
        ``DENSE_MAX_NODES``)."""
        limit = DENSE_MAX_NODES if dense_max_nodes is None else dense_max_nodes
        node_vertices = reflex_vertices(space)
        nodes = space.vertices[node_vertices]
        prev = space.vertices[space.prev[node_vertices]]
        nxt = space.vertices[space.next[node_vertices]]
        visibility = VisibilityPolygons.compute(space, node_vertices)
        regions = RegionGrid.build(space.lo, space.hi, visibility)
        edge_i, edge_j = _visible_bitangent_pairs(space, node_vertices, nodes, prev, nxt,
                                                  visibility, regions)
        n = len(nodes)
        distances, predecessors = np.zeros((0, 0)), np.zeros((0, 0), np.int32)
        if 0 < n <= limit:
            weights = np.linalg.norm(nodes[edge_i] - nodes[edge_j], axis=1)
            graph = coo_matrix((weights, (edge_i, edge_j)), shape=(n, n)).tocsr()
            distances, predecessors = shortest_path(graph, method="D", directed=False,
                                                    return_predecessors=True)
        return cls(node_vertices, nodes, prev, nxt, edge_i, edge_j, distances,
                   predecessors.astype(np.int32), visibility, regions)

    @property
    def dense(self) -> bool:
        """Whether the all-pairs table is kept (else queries search the graph)."""
        return self.distances.shape == (len(self.nodes), len(self.nodes))

    @functools.cached_property
    def search(self) -> GraphSearch:
        return GraphSearch(self.nodes, self.edge_i, self.edge_j)

    def shortest(self, s, g, from_s, ds, to_g, dg):
        """(node chain, length (m)) of the shortest path from the local point s to g
        through the nodes ``from_s`` that see s (at distances ``ds``) and ``to_g`` that
        see g (``dg``), or None when there is none."""
        if not (from_s.size and to_g.size):
            return None
        if not self.dense:
            return self.search.shortest(s, g, from_s, ds, to_g, dg)
        total = self.distances[from_s][:, to_g]
        total += ds[:, None]
        total += dg
        i, j = divmod(int(np.argmin(total)), len(to_g))
        if not np.isfinite(total[i, j]):
            return None
        return self.node_path(int(from_s[i]), int(to_g[j])), float(total[i, j])

    def node_path(self, i: int, j: int) -> list[int]:
        """The nodes of the shortest static path from node i to node j, both included
        (with the all-pairs table)."""
        chain = [j]
        while chain[-1] != i:
            chain.append(int(self.predecessors[i, chain[-1]]))
        return chain[::-1]

    def nbytes(self) -> int:
        """The size (bytes) of the arrays this graph keeps (visibility polygons and
        sub-regions included; the search's graph once built)."""
        arrays = [getattr(self, f.name) for f in dc.fields(self)][:8]
        arrays += [getattr(self.visibility, k) for k in ("starts", "angles", "edges",
                                                         "normals", "offsets", "intervals",
                                                         "_keys", "key_offset")]
        arrays += [getattr(self.regions, k) for k in ("sure_indptr", "sure_indices",
                                                      "maybe_indptr", "maybe_indices",
                                                      "indptr", "candidates_flat")]
        return int(sum(np.asarray(a).nbytes for a in arrays))


def _visible_bitangent_pairs(space, node_vertices, nodes, prev, nxt, visibility, regions,
                             chunk: int = 2000):
    """The pairs (i < j) of mutually visible nodes whose line is bitangent. Node j can
    only be seen by the nodes listed in its sub-region's cell (their visibility
    polygons meet it), so only those pairs are tested."""
    n = len(nodes)
    found_i, found_j = [], []
    component = space.component[node_vertices]
    cells = np.array([regions.cell(x) for x in nodes], int) if n else np.zeros(0, int)
    for start in range(0, n, chunk):
        j = np.arange(start, min(n, start + chunk))
        begin, count = regions.indptr[cells[j]], np.diff(regions.indptr)[cells[j]]
        at = np.repeat(begin - np.cumsum(count) + count, count) + np.arange(count.sum())
        i, j = regions.candidates_flat[at], np.repeat(j, count)
        keep = (i < j) & (component[i] == component[j])
        i, j = i[keep], j[keep]
        keep = tangent_at(nodes[i], prev[i], nxt[i], nodes[j], visibility.band)
        keep &= tangent_at(nodes[j], prev[j], nxt[j], nodes[i], visibility.band)
        i, j = i[keep], j[keep]
        # The fast test rules out the clearly hidden pairs; the exact test decides.
        status = visibility.classify(nodes[j], i)
        i, j = i[status >= 0], j[status >= 0]
        visible = space.segments_admissible_near(nodes[i], nodes[j])
        found_i.append(i[visible])
        found_j.append(j[visible])
    if not found_i:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    i, j = np.concatenate(found_i).astype(np.int64), np.concatenate(found_j).astype(np.int64)
    order = np.lexsort((j, i))
    return i[order], j[order]
