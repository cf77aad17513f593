"""Exact, vectorised distances from points to obstacles (world frame W, metres).

:class:`ObstacleSet` holds cylinders and simple polygons (convex or not) as numpy
arrays, so that the signed distance and the closest point of P query points to N
obstacles is a handful of array operations, not a Python loop over obstacles. It is
what the referee (collision, clearance), the governor's prediction and the
navigation field use, so all three agree on the same exact shapes.

Signed distance: positive outside, negative inside (minus the depth to the
boundary), zero on the boundary.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


class ObstacleSet:
    """Cylinders and polygons; ``obstacles`` are :class:`drake_nav.scenario.Obstacle`."""

    def __init__(self, obstacles: Sequence = ()):
        self.obstacles = list(obstacles)
        cylinders = [o for o in self.obstacles if o.cylinder is not None]
        polygons = [o for o in self.obstacles if o.polygon is not None]
        # Results are reported in the order of ``obstacles``.
        self._order = np.argsort(
            [i for i, o in enumerate(self.obstacles) if o.cylinder is not None]
            + [i for i, o in enumerate(self.obstacles) if o.polygon is not None],
            kind="stable",
        )
        self.centers = np.array([o.cylinder.center for o in cylinders], float).reshape(-1, 2)
        self.radii = np.array([o.cylinder.radius for o in cylinders], float)
        # Polygon edges a -> b, padded to the largest vertex count; padded edges are
        # masked out of the minimum and of the crossing count.
        width = max((len(o.polygon) for o in polygons), default=1)
        self._a = np.zeros((len(polygons), width, 2))
        self._b = np.zeros((len(polygons), width, 2))
        self._valid = np.zeros((len(polygons), width), bool)
        for k, o in enumerate(polygons):
            v = np.asarray(o.polygon, float)
            n = len(v)
            self._a[k, :n], self._b[k, :n], self._valid[k, :n] = v, np.roll(v, -1, 0), True
            self._a[k, n:], self._b[k, n:] = v[0], v[1]
        self._ab = self._b - self._a
        self._ab2 = np.maximum(np.einsum("kmi,kmi->km", self._ab, self._ab), 1e-300)

    def __len__(self) -> int:
        return len(self.obstacles)

    def signed_distance(self, points) -> np.ndarray:
        """(P, N) signed distances from points (P, 2) to each obstacle (m)."""
        return self.signed_distance_and_closest(points)[0]

    def signed_distance_and_closest(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(P, N) signed distances and (P, N, 2) closest boundary points."""
        p = np.asarray(points, float).reshape(-1, 2)
        # Cylinders.
        offset = p[:, None, :] - self.centers[None]
        norm = np.linalg.norm(offset, axis=2)
        direction = np.where(
            norm[..., None] > 0, offset / np.maximum(norm, 1e-300)[..., None], [1.0, 0.0]
        )
        d_cyl = norm - self.radii
        c_cyl = self.centers + self.radii[:, None] * direction
        # Polygons: nearest point on every edge, then the nearest edge.
        ap = p[:, None, None, :] - self._a[None]
        t = np.clip(np.einsum("pkmi,kmi->pkm", ap, self._ab) / self._ab2, 0.0, 1.0)
        foot = self._a[None] + t[..., None] * self._ab[None]
        gap = np.linalg.norm(p[:, None, None, :] - foot, axis=3)
        gap = np.where(self._valid, gap, np.inf)
        nearest = np.argmin(gap, axis=2)
        d_poly = np.take_along_axis(gap, nearest[..., None], 2)[..., 0]
        c_poly = np.take_along_axis(foot, nearest[..., None, None], 2)[:, :, 0]
        # Crossing number for inside/outside.
        ay, by = self._a[None, ..., 1], self._b[None, ..., 1]
        py, px = p[:, None, None, 1], p[:, None, None, 0]
        straddle = (ay > py) != (by > py)
        x_cross = self._a[None, ..., 0] + (py - ay) * self._ab[None, ..., 0] / np.where(
            straddle, by - ay, 1.0)
        crossings = np.sum(straddle & (px < x_cross) & self._valid, axis=2)
        d_poly = np.where(crossings % 2 == 1, -d_poly, d_poly)
        distance = np.concatenate([d_cyl, d_poly], axis=1)[:, self._order]
        closest = np.concatenate([c_cyl, c_poly], axis=1)[:, self._order]
        return distance, closest

    def clearance(self, points, radius: float = 0.0) -> np.ndarray:
        """(P,) distance from a disk of ``radius`` at each point to the nearest obstacle
        (m); negative when the disk overlaps an obstacle, +inf with no obstacles."""
        if not self.obstacles:
            return np.full(len(np.asarray(points).reshape(-1, 2)), np.inf)
        return self.signed_distance(points).min(axis=1) - radius
