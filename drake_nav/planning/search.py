"""Query-time shortest paths over the static graph, for maps too large for a table.

Instead of all-pairs distances (12·N² bytes), a query searches the graph from the
nodes that see the start (at their distances) to those that see the goal; no path
at all is known at once from the graph's connected components. Two exact searches:

* A* with the Euclidean distance to the goal as the heuristic (admissible: a
  lower bound of any path), compiled with Numba when it is installed: it expands
  about the nodes v with d(s, v) + |v−g| ≤ the answer, a thin ellipse;
* without Numba, scipy's Dijkstra restricted to the ellipse |s−v| + |v−g| ≤ U:
  every node of a path of length ≤ U lies in it, so a path of length ≤ U found
  there is the shortest of the whole graph. U starts a little above |s−g| and
  grows (its excess over |s−g| quadrupled) until such a path is found. Scipy has no
  goal-directed search; this one builds the ellipse's subgraph each query, so it is
  several times slower.
"""

from __future__ import annotations

import heapq

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

FIRST_SLACK = 0.1  # U = |s−g| + max(FIRST_SLACK·|s−g|, 2 mean edge lengths) at first
GROWTH = 4.0


class GraphSearch:
    """Shortest paths in the graph of ``nodes`` (N, 2) and undirected edges
    edge_i[k]–edge_j[k] (Euclidean lengths, m), kept in compressed-row form."""

    def __init__(self, nodes: np.ndarray, edge_i: np.ndarray, edge_j: np.ndarray):
        n = len(nodes)
        self.nodes = nodes
        rows = np.concatenate((edge_i, edge_j))
        cols = np.concatenate((edge_j, edge_i))
        weights = np.hypot(*(nodes[rows] - nodes[cols]).T)
        order = np.lexsort((cols, rows))
        self.indptr = np.concatenate(([0], np.cumsum(np.bincount(rows, minlength=n))))
        self.indices, self.weights = cols[order], weights[order]
        graph = csr_matrix((self.weights, self.indices, self.indptr), shape=(n, n))
        self.component = connected_components(graph, directed=False)[1] if n else \
            np.zeros(0, int)
        self.step = float(weights.mean()) if len(weights) else 0.0

    def shortest(self, s, g, sources, ds, targets, dg, method: str | None = None):
        """(node chain, length (m)) of the shortest path s → sources[i] (ds[i]) → ... →
        targets[j] → g (dg[j]) over the graph, or None if there is none. ``method``:
        "astar" (needs Numba), "ellipse", or the fastest available (None)."""
        if not (len(sources) and len(targets)) or not np.isin(
                self.component[sources], self.component[targets]).any():
            return None
        method = method or ("astar" if _astar is not None else "ellipse")
        if method == "astar":
            if _astar is None:
                raise RuntimeError("A* needs Numba (pip install numba)")
            cost = np.full(len(self.nodes), np.inf)
            np.minimum.at(cost, targets, dg)
            previous = np.full(len(self.nodes), -1, np.int64)
            start = np.full(len(self.nodes), np.inf)
            np.minimum.at(start, sources, ds)
            last, length = _astar(self.indptr, self.indices, self.weights, self.nodes,
                                  float(g[0]), float(g[1]), start, cost, previous)
            if last < 0:
                return None
            chain = [int(last)]
            while previous[chain[-1]] >= 0:
                chain.append(int(previous[chain[-1]]))
            return chain[::-1], float(length)
        return self._ellipse(s, g, sources, ds, targets, dg)

    def _ellipse(self, s, g, sources, ds, targets, dg):
        """:meth:`shortest` by Dijkstra in growing ellipses (see the module docstring)."""
        to_s = np.hypot(*(self.nodes - s).T)
        to_g = np.hypot(*(self.nodes - g).T)
        around = to_s + to_g
        direct = float(np.hypot(*(np.asarray(g) - s)))
        slack = max(FIRST_SLACK * direct, 2 * self.step, 1e-9)
        while True:
            bound = direct + slack
            inside = around <= bound * (1 + 1e-9)
            found = self._search(inside, sources, ds, targets, dg, bound)
            if found is not None and (found[1] <= bound or inside.all()):
                return found
            if inside.all():
                return None
            slack *= GROWTH

    def _search(self, inside, sources, ds, targets, dg, bound):
        """The shortest path in the subgraph of the nodes ``inside``, or None."""
        idx = np.flatnonzero(inside)
        k = len(idx)
        local = np.full(len(inside), -1)
        local[idx] = np.arange(k)
        begin, count = self.indptr[idx], np.diff(self.indptr)[idx]
        at = np.repeat(begin - np.cumsum(count) + count, count) + np.arange(count.sum())
        cols = local[self.indices[at]]
        rows = np.repeat(np.arange(k), count)
        keep = cols >= 0
        s_local = local[sources]
        mine = s_local >= 0
        rows = np.concatenate((rows[keep], np.full(int(mine.sum()), k)))
        cols = np.concatenate((cols[keep], s_local[mine]))
        data = np.concatenate((self.weights[at][keep], ds[mine]))
        indptr = np.concatenate(([0], np.cumsum(np.bincount(rows, minlength=k + 1))))
        graph = csr_matrix((data, cols, indptr), shape=(k + 1, k + 1))
        distance, previous = dijkstra(graph, directed=True, indices=k,
                                      return_predecessors=True, limit=bound * (1 + 1e-9)
                                      if not inside.all() else np.inf)
        t_local = local[targets]
        ok = t_local >= 0
        if not ok.any():
            return None
        total = np.where(ok, distance[np.where(ok, t_local, 0)] + dg, np.inf)
        best = int(np.argmin(total))
        if not np.isfinite(total[best]):
            return None
        chain = [int(t_local[best])]
        while previous[chain[-1]] != k:
            chain.append(int(previous[chain[-1]]))
        return idx[chain[::-1]].tolist(), float(total[best])


def _astar_loop(indptr, indices, weights, nodes, gx, gy, start, cost, previous):
    """(last node, length) of A* from the nodes with a finite ``start`` (their
    distance from s) to g through a node with a finite ``cost`` (its distance to g),
    or (-1, inf); ``previous`` (N,) receives the chain (-1 before the first node).
    Nodes are reopened when reached shorter, so rounding cannot make it inexact."""
    n = len(start)
    dist = start.copy()
    heap = [(0.0, 0.0, np.int64(0))]
    heap.pop()
    for v in range(n):
        if dist[v] < np.inf:
            h = np.hypot(nodes[v, 0] - gx, nodes[v, 1] - gy)
            heapq.heappush(heap, (dist[v] + h, dist[v], np.int64(v)))
    best, best_node = np.inf, np.int64(-1)
    while heap:
        f, d, v = heapq.heappop(heap)
        if f >= best:  # no path left to try can be shorter (h is a lower bound)
            break
        if d > dist[v]:  # reached shorter since
            continue
        if d + cost[v] < best:
            best, best_node = d + cost[v], v
        for k in range(indptr[v], indptr[v + 1]):
            u = indices[k]
            nd = d + weights[k]
            if nd < dist[u]:
                dist[u] = nd
                previous[u] = v
                h = np.hypot(nodes[u, 0] - gx, nodes[u, 1] - gy)
                heapq.heappush(heap, (nd + h, nd, np.int64(u)))
    return best_node, best


try:
    import numba
except ImportError:  # the ellipse search is used instead
    _astar = None
else:
    _astar = numba.njit(cache=True)(_astar_loop)
