"""Polygon obstacles as separating half-planes, linearised at a reference trajectory.

The signed distance to a polygon is not smooth (it has kinks on the medial axis and at
the corners) and not convex outside a non-convex polygon, which a gradient-based NLP
solver handles badly. The NMPC instead splits every polygon into convex pieces and,
at each predicted position p̄_k of the warm start, keeps for every piece P the
half-plane

    n_kᵀ p_k ≥ n_kᵀ c_k + d,

where c_k is the point of P closest to p̄_k and n_k = (p̄_k − c_k)/‖p̄_k − c_k‖ the
outward direction: the first-order expansion of the signed distance at p̄_k, exact
there. When p̄_k is inside or on P (a warm start that runs into an obstacle) it has no
such direction: the half-plane of the robot's current position is used instead (the
robot is outside P, and standing still satisfies it), else that of the edge whose line
p̄_k is furthest beyond. Each is a supporting half-plane of P shifted by d, and since P
is convex it contains P's d-neighbourhood in its complement: every p satisfying it is
at least d from P. The constraint is therefore *sound* (conservative) for any warm
start. It is linear, so it costs the solver nothing, and the receding horizon
re-linearises it every control step (the "convex feasible set" scheme of Liu et al.
2017).

Non-convex polygons are split into triangles (``shapely.constrained_delaunay_triangles``);
convex ones are kept whole.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely

from drake_nav.geometry import ObstacleSet
from drake_nav.scenario import Obstacle


def convex_pieces(polygon: Sequence[Sequence[float]]) -> list[np.ndarray]:
    """The polygon (vertices (M, 2)) as convex pieces, each counter-clockwise (K, 2)."""
    shape = shapely.Polygon(polygon)
    if shape.convex_hull.area - shape.area > 1e-9 * max(shape.area, 1e-12):
        pieces = list(shapely.constrained_delaunay_triangles(shape).geoms)
    else:
        pieces = [shape]
    return [np.asarray(shapely.orient_polygons(p).exterior.coords)[:-1] for p in pieces]


class ConvexPieces:
    """The convex pieces of a set of polygons, with their edge lines.

    ``polygons``: vertex lists (world frame, m). :meth:`halfplanes` gives, for each of
    P points and each of the K pieces, the linearised constraint ``a·p ≥ b``.
    """

    def __init__(self, polygons: Sequence[Sequence[Sequence[float]]] = ()):
        self.pieces = [piece for polygon in polygons for piece in convex_pieces(polygon)]
        self._closest = ObstacleSet([Obstacle(polygon=p.tolist()) for p in self.pieces])
        # Edge lines n_j·x ≤ o_j (outward unit normals), padded by repeating edge 0.
        width = max((len(p) for p in self.pieces), default=1)
        self._normals = np.zeros((len(self.pieces), width, 2))
        self._offsets = np.zeros((len(self.pieces), width))
        for k, piece in enumerate(self.pieces):
            edges = np.roll(piece, -1, axis=0) - piece
            normals = np.c_[edges[:, 1], -edges[:, 0]] / np.linalg.norm(edges, axis=1)[:, None]
            offsets = np.einsum("mi,mi->m", normals, piece)
            m = len(piece)
            self._normals[k, :m], self._offsets[k, :m] = normals, offsets
            self._normals[k, m:], self._offsets[k, m:] = normals[0], offsets[0]

    def __len__(self) -> int:
        return len(self.pieces)

    def distance(self, points) -> np.ndarray:
        """(P, K) signed distances from points (P, 2) to each piece (m)."""
        return self._closest.signed_distance(points)

    def halfplanes(self, points, distance: float, fallback=None) -> tuple[np.ndarray, np.ndarray]:
        """(P, K, 2) normals ``a`` and (P, K) offsets ``b`` such that ``a·p ≥ b`` keeps
        p at least ``distance`` (m) from piece k, linearised at ``points`` (P, 2).

        A point inside (or on) a piece has no closest-point direction; if ``fallback``
        [x, y] (the robot's position) is outside that piece, its half-plane is used
        instead (one that the robot satisfies now), else the edge rule."""
        p = np.asarray(points, float).reshape(-1, 2)
        if not self.pieces:
            return np.zeros((len(p), 0, 2)), np.zeros((len(p), 0))
        normal, support, outside = self._supports(p)
        if fallback is not None:
            f_normal, f_support, f_outside = self._supports(np.asarray(fallback, float)[None, :2])
            use = ~outside & f_outside
            normal = np.where(use[..., None], f_normal, normal)
            support = np.where(use, f_support, support)
        return normal, support + distance

    def _supports(self, p) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit normals n (P, K, 2), offsets n·c (P, K) of the supporting lines, and
        whether each point is outside each piece (P, K)."""
        signed, closest = self._closest.signed_distance_and_closest(p)
        offset = p[:, None, :] - closest
        gap = np.linalg.norm(offset, axis=2)
        outside = signed > 1e-9
        # Inside or on a piece: the edge whose line the point is furthest beyond.
        beyond = np.einsum("kmi,pi->pkm", self._normals, p) - self._offsets[None]
        edge = np.argmax(beyond, axis=2)
        edge_normal = np.take_along_axis(self._normals[None], edge[..., None, None], 2)[:, :, 0]
        normal = np.where(outside[..., None], offset / np.maximum(gap, 1e-300)[..., None],
                          edge_normal)
        # c lies on the piece's boundary, so n·c is the supporting line's offset; for an
        # edge normal the same holds for any point of that edge.
        edge_offset = np.take_along_axis(self._offsets[None], edge[..., None], 2)[..., 0]
        support = np.where(outside, np.einsum("pki,pki->pk", normal, closest), edge_offset)
        return normal, support, outside
