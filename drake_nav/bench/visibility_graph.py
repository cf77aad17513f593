"""The reference peer: a full visibility graph (shapely) searched with Dijkstra (networkx).

Every vertex of the free space is a node; two points are joined when the segment
between them lies in the closed free space (``shapely.covers`` on a prepared
polygon, exactly: no tolerance, so that no obstacle sliver is transparent and a
plugged pinch stays closed). A query adds the start and the goal, joins them to
every vertex they see, and runs Dijkstra. A start or goal within ``tau`` of the free
space but not in it is first joined to its nearest free point, as the planner does
(:func:`drake_nav.planning.free_space.nearest_free_point`, the definition of the
query). It knows nothing of VESHP's reflex nodes, bitangents, visibility polygons or
regions, so the tests use it as the brute force that VESHP must equal, and the
benchmark as the straightforward peer.
"""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import shapely

from drake_nav.planning.free_space import nearest_free_point


class FullVisibilityGraph:
    """Shortest paths in ``free_space`` (a shapely (Multi)Polygon, closed); ``tau``
    (m): how far outside it a start or goal is still accepted."""

    def __init__(self, free_space: shapely.Geometry, tau: float = 0.0):
        self.free_space = free_space
        self.tau = float(tau)
        shapely.prepare(self.free_space)
        rings = []
        for part in getattr(free_space, "geoms", [free_space]):
            rings += [np.asarray(r.coords)[:-1] for r in [part.exterior, *part.interiors]]
        self.vertices = np.unique(np.concatenate(rings), axis=0) if rings else np.zeros((0, 2))
        self.graph = nx.Graph()
        self.graph.add_nodes_from(range(len(self.vertices)))
        pairs = np.array(list(itertools.combinations(range(len(self.vertices)), 2)), int)
        if len(pairs):
            visible = self._visible(self.vertices[pairs[:, 0]], self.vertices[pairs[:, 1]])
            for (i, j) in pairs[visible]:
                self.graph.add_edge(int(i), int(j), weight=self._length(i, j))

    @classmethod
    def from_polygons(cls, polygons, bounds_min, bounds_max, tau_relative: float = 1e-9):
        """The free space of disjoint obstacle polygons in a box (a point robot)."""
        box = shapely.box(*bounds_min, *bounds_max)
        free = box.difference(shapely.union_all([shapely.Polygon(p) for p in polygons]))
        diagonal = float(np.linalg.norm(np.subtract(bounds_max, bounds_min)))
        return cls(shapely.orient_polygons(free), tau_relative * diagonal)

    def shortest_path(self, start, goal) -> tuple[float, np.ndarray]:
        """(length, waypoints (N, 2)); length is inf when the goal cannot be reached
        (or start or goal is farther than ``tau`` from the free space)."""
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        s = nearest_free_point(self.free_space, start, self.tau)
        g = nearest_free_point(self.free_space, goal, self.tau)
        if s is None or g is None:
            return float("inf"), np.zeros((0, 2))
        joins = np.linalg.norm(s - start) + np.linalg.norm(g - goal)
        points = np.vstack([self.vertices, s, g])
        S, G = len(self.vertices), len(self.vertices) + 1
        graph = self.graph.copy()
        for name, p in ((S, s), (G, g)):
            graph.add_node(name)
            others = np.arange(len(self.vertices))
            visible = self._visible(np.broadcast_to(p, (len(others), 2)), self.vertices)
            for i in others[visible]:
                graph.add_edge(name, int(i), weight=float(np.linalg.norm(self.vertices[i] - p)))
        if self._visible(s[None], g[None])[0]:
            graph.add_edge(S, G, weight=float(np.linalg.norm(g - s)))
        try:
            length, nodes = nx.single_source_dijkstra(graph, S, G, weight="weight")
        except nx.NetworkXNoPath:
            return float("inf"), np.zeros((0, 2))
        waypoints = np.vstack([start, points[nodes], goal])
        repeated = np.all(waypoints[1:] == waypoints[:-1], axis=1)
        return float(length + joins), np.vstack([waypoints[:1], waypoints[1:][~repeated]])

    def _visible(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        lines = shapely.linestrings(np.stack([p, q], axis=1))
        return shapely.covers(self.free_space, lines)

    def _length(self, i, j) -> float:
        return float(np.linalg.norm(self.vertices[i] - self.vertices[j]))
