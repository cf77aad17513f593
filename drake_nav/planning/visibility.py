"""Visibility polygons of the graph nodes, and the fast point-in-visibility-polygon test.

The visibility polygon VP(c) of a node c is star-shaped about c, so it is stored in
polar form: sorted *break angles* and, for the angular interval that starts at each
break, the boundary edge of F whose line bounds VP(c) there (or -1: the interval
points into c's own obstacle, VP is {c} there). It is computed by casting one ray
per interval between consecutive angles of edge ends (the nearest edge cannot change
inside such an interval) against the edges that face c, for all nodes at once and
only against the edges near each (:mod:`.visibility_sweep`), then merging
neighbouring intervals with the same edge.

A point x is then tested against VP(c) with one binary search on the angle of x and
one signed distance to a line. Points within ``band`` (2τ) of the boundary of VP(c),
or whose ray is within ``band`` of a break, are reported *uncertain*, and the caller
decides them with the exact segment test (:meth:`FreeSpace.segments_admissible`): the
fast test is an exact filter, never the last word on a degenerate case.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from drake_nav.planning.free_space import FreeSpace
from drake_nav.planning.visibility_sweep import polar_visibility

TWO_PI = 2 * np.pi
NODE_STRIDE = 20.0  # > 6π: padded angles + 20·node form one sorted array


@dc.dataclass(eq=False)
class VisibilityPolygons:
    """Polar visibility polygons of ``nodes`` (local coordinates (N, 2)).

    Node k owns breaks ``starts[k]:starts[k+1]`` of ``angles`` (ascending, rad, in
    (-π, π]) and ``edges`` (index of the edge of F bounding the interval that begins
    there, -1 for blocked). ``normals``/``offsets`` give each edge's line as
    n·x = h with n the unit normal pointing into the free space.
    """

    nodes: np.ndarray
    starts: np.ndarray
    angles: np.ndarray
    edges: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    band: float

    def __post_init__(self):
        # Flat search arrays: each node's breaks padded with the last break − 2π in
        # front and the first break + 2π behind, so that every angle in [-π, π] falls
        # in an interval [lower, upper) of its own node without wrap-around logic.
        count = np.diff(self.starts)
        last = self.starts[1:] - 1
        padded = np.insert(self.angles, self.starts[:-1], self.angles[last] - TWO_PI)
        head = self.starts[:-1] + np.arange(len(count))  # positions of the front pads
        padded = np.insert(padded, head + count + 1, self.angles[self.starts[:-1]] + TWO_PI)
        edges = np.insert(self.edges, self.starts[:-1], self.edges[last])
        edges = np.insert(edges, head + count + 1, -1)
        owner = np.repeat(np.arange(len(count)), count + 2)
        self._angles, self._edges = padded, edges
        self._keys = padded + NODE_STRIDE * owner
        # One row per padded interval: [lower angle, upper angle, n_x, n_y, h] of its
        # bounding line n·x = h; a blocked interval gets n = 0, h = inf (rejects all).
        normals = np.vstack([self.normals, [0.0, 0.0]])[edges]
        offsets = np.r_[self.offsets, np.inf][edges]
        upper = np.r_[padded[1:], np.inf][:len(padded)]
        self.intervals = np.c_[padded, upper, normals, offsets]
        self.key_offset = NODE_STRIDE * np.arange(len(count), dtype=float)

    @classmethod
    def compute(cls, space: FreeSpace, node_vertices: np.ndarray) -> "VisibilityPolygons":
        """The visibility polygons of the given vertices of F (indices into
        ``space.vertices``), which must be reflex vertices (all at once, each against
        the edges near it: :mod:`.visibility_sweep`)."""
        v = space.vertices
        e = v[space.next] - v
        length = np.hypot(e[:, 0], e[:, 1])
        normals = np.c_[-e[:, 1], e[:, 0]] / np.where(length > 0, length, 1.0)[:, None]
        offsets = np.einsum("ij,ij->i", normals, v)
        starts, angles, edges = polar_visibility(space, node_vertices, normals, offsets)
        return cls(v[node_vertices].copy(), starts, angles, edges, normals, offsets,
                   2 * space.tau)

    # -- the fast test -------------------------------------------------------------

    def classify(self, x: np.ndarray, nodes: np.ndarray) -> np.ndarray:
        """For points x (K, 2) or (2,) and node indices (K,): +1 if x is inside VP of
        the node (by more than ``band``), -1 if outside, 0 if uncertain."""
        x = np.asarray(x, float)
        c = self.nodes[nodes]
        return self.classify_from(x, c[:, 0] - x[..., 0], c[:, 1] - x[..., 1],
                                  self.key_offset[nodes])

    def classify_from(self, x, dx, dy, key_offset) -> np.ndarray:
        """:meth:`classify` given the offsets (dx, dy) = node − x and the nodes'
        ``key_offset``: the query's hot path, which has them precomputed."""
        theta = np.arctan2(-dy, -dx)
        j = np.searchsorted(self._keys, theta + key_offset, side="right") - 1
        row = self.intervals[j]
        distance = (row[:, 2:4] * x).sum(axis=1) - row[:, 4]
        r = np.hypot(dx, dy)
        near = (r * np.minimum(theta - row[:, 0], row[:, 1] - theta) <= self.band) | (
            r <= self.band)
        status = (distance >= self.band).astype(np.int8) - (distance <= -self.band)
        status[near] = 0
        return status

    # -- as polygons (for the sub-region classification) ----------------------------

    def rings(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(points (M, 2), owner (M,), exact (N,)): the boundaries of all VPs as
        :meth:`ring` gives each, node after node (owner: the node of each point)."""
        n = len(self.nodes)
        owner = np.repeat(np.arange(n), np.diff(self.starts))
        c = self.nodes[owner]
        d = np.c_[np.cos(self.angles), np.sin(self.angles)]
        previous = np.arange(len(owner)) - 1
        first = self.starts[:-1][np.diff(self.starts) > 0]
        previous[first] = self.starts[1:][np.diff(self.starts) > 0] - 1  # cyclic
        points, parallel = [], np.zeros(len(owner), bool)
        for bounding in (self.edges[previous], self.edges):
            safe = np.where(bounding < 0, 0, bounding)
            normal = self.normals[safe]
            along = np.einsum("ij,ij->i", normal, d)
            parallel |= (bounding >= 0) & (along >= 0)
            t = (self.offsets[safe] - np.einsum("ij,ij->i", normal, c)) / np.where(
                along < 0, along, -1.0)
            t = np.where(bounding < 0, 0.0, np.maximum(t, 0.0))
            points.append(c + t[:, None] * d)
        exact = np.bincount(owner[parallel], minlength=n) == 0
        return np.stack(points, axis=1).reshape(-1, 2), np.repeat(owner, 2), exact

    def extent(self) -> np.ndarray:
        """(N,) how far (m) each VP reaches from its node (inf for an inexact ring)."""
        points, owner, exact = self.rings()
        far = np.zeros(len(self.nodes))
        np.maximum.at(far, owner, np.hypot(*(points - self.nodes[owner]).T))
        return np.where(exact, far, np.inf)

    def ring(self, k: int) -> tuple[np.ndarray, bool]:
        """The boundary of VP(node k) as an (M, 2) ring (local frame), and whether it
        is exact (False if a break's ray runs parallel to its edge, a degenerate case
        in which the ring is only an approximation)."""
        c = self.nodes[k]
        u = self.angles[self.starts[k]:self.starts[k + 1]]
        ids = self.edges[self.starts[k]:self.starts[k + 1]]
        d = np.c_[np.cos(u), np.sin(u)]
        points, exact = [], True
        for bounding in (np.roll(ids, 1), ids):
            safe = np.where(bounding < 0, 0, bounding)
            n = self.normals[safe]
            along = np.einsum("ij,ij->i", n, d)
            parallel = (bounding >= 0) & (along >= 0)
            exact &= not parallel.any()
            t = (self.offsets[safe] - n @ c) / np.where(along < 0, along, -1.0)
            t = np.where(bounding < 0, 0.0, np.maximum(t, 0.0))
            points.append(c + t[:, None] * d)
        return np.stack(points, axis=1).reshape(-1, 2), exact
