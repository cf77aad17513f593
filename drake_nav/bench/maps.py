"""Seeded random polygon maps and queries for the planner benchmark and tests.

All maps lie in a square workspace [0, size]² (m). Obstacles are lists of (K, 2)
vertex arrays, counter-clockwise.
"""

from __future__ import annotations

import numpy as np
import shapely


def random_convex_polygons(count: int, seed: int, size: float = 20.0, *,
                           min_gap: float = 0.05, radius=(0.3, 0.9),
                           vertices=(3, 8)) -> list[np.ndarray]:
    """``count`` disjoint random convex polygons (convex hulls of random points around
    random centres), at least ``min_gap`` apart and from the walls."""
    rng = np.random.default_rng(seed)
    polygons, shapes = [], []
    cell = 2 * radius[1] + min_gap  # a neighbour closer than min_gap is in the 3 × 3 cells
    grid: dict[tuple[int, int], list[int]] = {}
    for _ in range(200 * count):
        if len(polygons) == count:
            break
        r = rng.uniform(*radius)
        center = rng.uniform(r + min_gap, size - r - min_gap, 2)
        k = int(rng.integers(vertices[0], vertices[1] + 1))
        angles = np.sort(rng.uniform(0, 2 * np.pi, k))
        points = center + r * rng.uniform(0.5, 1.0, (k, 1)) * np.c_[np.cos(angles),
                                                                    np.sin(angles)]
        hull = shapely.MultiPoint(points).convex_hull
        if hull.geom_type != "Polygon" or hull.area < 0.05 * r * r:
            continue
        ix, iy = int(center[0] // cell), int(center[1] // cell)
        near = [k for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                for k in grid.get((ix + dx, iy + dy), ())]
        if any(hull.distance(shapes[k]) < min_gap for k in near):
            continue
        grid.setdefault((ix, iy), []).append(len(shapes))
        shapes.append(hull)
        polygons.append(np.asarray(shapely.orient_polygons(hull).exterior.coords)[:-1])
    return polygons


def random_rectangles(count: int, seed: int, size: float = 20.0, *, touching: bool = False,
                      length=(0.4, 3.0), width=(0.2, 1.0)) -> list[np.ndarray]:
    """``count`` randomly rotated rectangles that may overlap. With ``touching``, every
    other one is placed so that it touches the previous one exactly (a shared corner
    or a corner on an edge)."""
    rng = np.random.default_rng(seed)
    rectangles = []
    for i in range(count):
        a, b = rng.uniform(*length) / 2, rng.uniform(*width) / 2
        angle = rng.uniform(0, np.pi)
        u = np.array([np.cos(angle), np.sin(angle)])
        w = np.array([-u[1], u[0]])
        corners = np.array([-a * u - b * w, a * u - b * w, a * u + b * w, -a * u + b * w])
        if touching and i % 2 == 1:
            previous = rectangles[-1]
            anchor = previous[rng.integers(4)]  # touch at one of its corners
            outward = anchor - previous.mean(axis=0)
            outward /= np.linalg.norm(outward)
            # Put our corner with the most negative projection on the anchor.
            k = int(np.argmin(corners @ outward))
            corners = corners - corners[k] + anchor
        else:
            margin = a + b
            corners = corners + rng.uniform(margin, size - margin, 2)
        rectangles.append(corners)
    return [r for r in rectangles if np.all((r >= 0) & (r <= size))]


def random_queries(count: int, seed: int, obstacles, size: float = 20.0,
                   clearance: float = 0.0) -> np.ndarray:
    """(count, 2, 2) start/goal pairs in free space (at least ``clearance`` from every
    obstacle and wall)."""
    rng = np.random.default_rng(seed)
    blocked = shapely.union_all([shapely.Polygon(p) for p in obstacles])
    free = shapely.box(clearance, clearance, size - clearance, size - clearance)
    free = free.difference(blocked.buffer(clearance)) if clearance > 0 else \
        free.difference(blocked)
    shapely.prepare(free)
    points = []
    while len(points) < 2 * count:
        p = rng.uniform(0, size, (4 * count, 2))
        points += list(p[shapely.contains_xy(free, p[:, 0], p[:, 1])])
    return np.array(points[:2 * count]).reshape(count, 2, 2)
