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

import math
from collections.abc import Sequence

import numpy as np
import shapely
from scipy.spatial import cKDTree

from drake_nav import kernels


#: Above this many polygons, :meth:`ObstacleSet.min_boundary_distance` prunes by box.
PRUNE_COUNT = 8
#: How many selections of obstacles :meth:`ObstacleSet.min_boundary_distance` keeps
#: (the memo starts over when full).
SELECTION_MEMO = 64
#: What (m) a distance bound by boxes is lowered by to stay below the exact distance
#: as computed (both are rounded; their errors are orders of magnitude smaller).
BOX_SLACK = 1e-9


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
            self._a[k, :n], self._valid[k, :n] = v, True
            self._b[k, :n - 1], self._b[k, n - 1] = v[1:], v[0]  # np.roll(v, -1, 0)'s
            self._a[k, n:], self._b[k, n:] = v[0], v[1]
        self._ab = self._b - self._a
        self._ab2 = np.maximum(np.einsum("kmi,kmi->km", self._ab, self._ab), 1e-300)
        # Axis-aligned boxes [x_min, y_min, x_max, y_max] (N, 4), in obstacle order,
        # to discard obstacles that cannot matter before any exact distance.
        cyl_boxes = np.c_[self.centers - self.radii[:, None], self.centers + self.radii[:, None]]
        padded = np.where(self._valid[..., None], self._a, np.nan)
        poly_boxes = np.c_[np.nanmin(padded, axis=1), np.nanmax(padded, axis=1)].reshape(-1, 4)
        self.boxes = np.concatenate([cyl_boxes.reshape(-1, 4), poly_boxes])[self._order]
        self._is_cylinder = np.array([o.cylinder is not None for o in self.obstacles], bool)
        # Position of each obstacle in the cylinder or in the polygon arrays.
        self._rank = np.where(self._is_cylinder, np.cumsum(self._is_cylinder),
                              np.cumsum(~self._is_cylinder)) - 1
        self._split_components()
        self._scalar = None  # per-obstacle numbers, built on first use
        self._exact = None  # the same, for signed_distances_at
        self._selections = None  # min_boundary_distance's memo, per indices
        self._columns = None  # the boxes' columns, for near
        self._rows = None  # the boxes as Python floats, for box_rows
        #: Identifies the set by value (a copy has the same one), for caches.
        self.fingerprint = hash((self.centers.tobytes(), self.radii.tobytes(),
                                 self._a.tobytes(), self._valid.tobytes(),
                                 self._order.tobytes()))

    def __deepcopy__(self, memo) -> "ObstacleSet":
        """The set itself: it is immutable (its arrays are never written after
        construction; the per-obstacle scalar cache only grows), so a copy would equal
        it. pydrake deep-copies a Python value each time an abstract port's cache is
        refreshed — at every step for a ``ConstantValueSource`` — which cost 3.5 ms per
        copy for BARN's 250 cylinders (two thirds of a BARN run's wall time)."""
        return self

    def __copy__(self) -> "ObstacleSet":
        return self

    def close_pairs(self, max_gap: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The pairs of obstacles whose shapes are less than ``max_gap`` (m) apart:
        arrays (i, j, gap) with i < j in obstacle order, gap ≥ 0 the exact distance
        between the two shapes (0 where they touch or overlap). Cylinder pairs from a
        k-d tree of the centres, pairs with a polygon from shapely's STRtree of the
        polygons (a cylinder as its centre at ``max_gap`` + its radius), then exact."""
        cylinders = np.flatnonzero(self._is_cylinder)
        polygons = np.flatnonzero(~self._is_cylinder)
        found = [np.zeros((0, 3))]
        if len(cylinders) > 1:
            reach = max_gap + 2.0 * float(self.radii.max())
            ab = cKDTree(self.centers).query_pairs(reach, output_type="ndarray").reshape(-1, 2)
            gap = (np.linalg.norm(self.centers[ab[:, 0]] - self.centers[ab[:, 1]], axis=1)
                   - self.radii[ab[:, 0]] - self.radii[ab[:, 1]])
            found.append(np.c_[cylinders[ab], np.maximum(gap, 0.0)])
        if len(polygons):
            shapes = np.array([shapely.Polygon(self.obstacles[i].polygon) for i in polygons])
            points = shapely.points(self.centers)
            tree = shapely.STRtree(shapes)
            # Polygon-polygon pairs (each once), then cylinder-polygon pairs.
            query, hit = tree.query(shapes, predicate="dwithin", distance=max_gap)
            keep = query < hit
            gap = shapely.distance(shapes[query[keep]], shapes[hit[keep]])
            found.append(np.c_[polygons[query[keep]], polygons[hit[keep]], gap])
            if len(cylinders):
                query, hit = tree.query(points, predicate="dwithin",
                                        distance=max_gap + self.radii)
                gap = shapely.distance(points[query], shapes[hit]) - self.radii[query]
                found.append(np.c_[cylinders[query], polygons[hit], np.maximum(gap, 0.0)])
        pairs = np.concatenate(found)
        pairs = pairs[pairs[:, 2] < max_gap]
        i, j = pairs[:, 0].astype(int), pairs[:, 1].astype(int)
        return np.minimum(i, j), np.maximum(i, j), pairs[:, 2]

    def _split_components(self) -> None:
        """x and y components of the polygon edges, for the fast distance."""
        self._ax, self._ay = self._a[..., 0], self._a[..., 1]
        self._abx, self._aby = self._ab[..., 0], self._ab[..., 1]
        self._inv_ab2 = 1.0 / self._ab2

    def __len__(self) -> int:
        return len(self.obstacles)

    def near(self, box_min, box_max, margin: float = 0.0) -> np.ndarray:
        """Indices of the obstacles whose box comes within ``margin`` (m) of the box
        [box_min, box_max]: every obstacle closer than ``margin`` to a point of the box
        is among them (a conservative prefilter, no exact distance)."""
        # Scalar bounds and the boxes' contiguous columns: the same comparisons, with
        # fewer numpy calls (the governor, the field, the LiDAR and the mapper ask it
        # at every update).
        lo_x, lo_y = float(box_min[0]) - margin, float(box_min[1]) - margin
        hi_x, hi_y = float(box_max[0]) + margin, float(box_max[1]) + margin
        if self._columns is None:
            self._columns = tuple(np.ascontiguousarray(self.boxes[:, k]) for k in range(4))
        x0, y0, x1, y1 = self._columns
        if kernels.boxes_near is not None:  # the same comparisons compiled
            return kernels.boxes_near(x0, y0, x1, y1, lo_x, lo_y, hi_x, hi_y)
        inside = x0 <= hi_x
        inside &= x1 >= lo_x
        inside &= y0 <= hi_y
        inside &= y1 >= lo_y
        return np.flatnonzero(inside)

    def subset(self, indices) -> "ObstacleSet":
        """The obstacles ``indices`` (into this set, in that order) as a new set, made
        by slicing the arrays (no per-obstacle Python work)."""
        indices = np.asarray(indices, int).reshape(-1)
        sub = object.__new__(ObstacleSet)
        sub.obstacles = [self.obstacles[i] for i in indices]
        is_cyl = self._is_cylinder[indices]
        cyl, poly = self._rank[indices[is_cyl]], self._rank[indices[~is_cyl]]
        sub._order = np.argsort(np.r_[np.flatnonzero(is_cyl), np.flatnonzero(~is_cyl)],
                                kind="stable")
        sub.centers, sub.radii = self.centers[cyl], self.radii[cyl]
        for name in ("_a", "_b", "_valid", "_ab", "_ab2"):
            setattr(sub, name, getattr(self, name)[poly])
        sub.boxes, sub._is_cylinder = self.boxes[indices], is_cyl
        sub._scalar = sub._exact = sub._selections = sub._columns = sub._rows = None
        sub.fingerprint = hash((self.fingerprint, indices.tobytes()))
        sub._rank = np.where(is_cyl, np.cumsum(is_cyl), np.cumsum(~is_cyl)) - 1
        sub._split_components()
        return sub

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

    def min_signed_distance(self, point, indices) -> float:
        """The smallest signed distance (m) from one point [x, y] to the obstacles
        ``indices`` (+inf for none): ``self.subset(indices).signed_distance([point]).min()``
        (:meth:`signed_distances_at`'s numbers), on the few obstacles whose box holds
        one point: the inside tests of the governor and the LiDAR, at every update."""
        best = math.inf
        for distance in self.signed_distances_at(point, indices):
            if distance < best:
                best = distance
        return best

    def signed_distances_at(self, point, indices) -> list[float]:
        """The signed distance (m) from one point [x, y] to each of the obstacles
        ``indices``: ``signed_distance([point])[0, indices]`` with the same arithmetic
        (the same numbers: every operation is the array code's own, element by
        element), in plain ``math`` (a polygon's loop compiled with Numba), without the
        arrays' set-up."""
        if self._exact is None:
            self._exact = {}
        x, y = float(point[0]), float(point[1])
        distances = []
        for index in np.asarray(indices, int).reshape(-1).tolist():
            shape = self._exact.get(index)
            if shape is None:
                shape = self._exact[index] = self._exact_shape(index)
            if isinstance(shape, tuple):  # a cylinder
                cx, cy, r = shape
                dx, dy = x - cx, y - cy
                distances.append(math.sqrt(dx * dx + dy * dy) - r)
                continue
            if kernels.polygon_distance is not None:  # the same loop compiled
                distances.append(kernels.polygon_distance(x, y, shape))
            else:
                distances.append(kernels.polygon_distance_loop(x, y, shape.tolist()))
        return distances

    def strictly_inside(self, points, indices) -> np.ndarray:
        """(P,) whether each point (P, 2) lies inside one of the obstacles ``indices``
        by :meth:`signed_distance`'s own rule and arithmetic (a cylinder: distance to
        its centre less its radius ≤ 0; a polygon: an odd crossing number), without
        the distances. Unlike ``signed_distance(points).min(axis=1) <= 0`` it does
        not count a point lying exactly on a polygon's boundary (distance 0, even
        crossing number): callers ask it of points off every boundary."""
        p = np.asarray(points, float).reshape(-1, 2)
        indices = np.asarray(indices, int).reshape(-1)
        kind = self._is_cylinder[indices]
        inside = np.zeros(len(p), bool)
        if kind.any():
            cyl = self._rank[indices[kind]]
            norm = np.linalg.norm(p[:, None, :] - self.centers[cyl][None], axis=2)
            inside |= ((norm - self.radii[cyl]) <= 0.0).any(axis=1)
        if not kind.all():
            poly = self._rank[indices[~kind]]
            a, ab, valid = self._a[poly], self._ab[poly], self._valid[poly]
            ay, by = a[None, ..., 1], self._b[poly][None, ..., 1]
            py, px = p[:, None, None, 1], p[:, None, None, 0]
            straddle = (ay > py) != (by > py)
            x_cross = a[None, ..., 0] + (py - ay) * ab[None, ..., 0] / np.where(
                straddle, by - ay, 1.0)
            crossings = np.sum(straddle & (px < x_cross) & valid, axis=2)
            inside |= (crossings % 2 == 1).any(axis=1)
        return inside

    def _exact_shape(self, index: int):
        """Obstacle ``index``'s numbers as the array code reads them: (x, y, r) of a
        cylinder, the (E, 6) rows (a_x, a_y, ab_x, ab_y, |ab|², b_y) of a polygon's valid
        edges (:func:`~drake_nav.kernels.polygon_distance_loop`'s)."""
        k = int(self._rank[index])
        if self._is_cylinder[index]:
            return (float(self.centers[k, 0]), float(self.centers[k, 1]), float(self.radii[k]))
        rows = np.concatenate((self._a[k], self._ab[k], self._ab2[k][:, None],
                               self._b[k, :, 1:]), axis=1)
        return rows[self._valid[k]]

    def min_boundary_distance(self, points, indices=None) -> np.ndarray:
        """(P,) unsigned distance from each point (P, 2) to the nearest boundary among
        the obstacles ``indices`` (default: all), +inf if there are none (m).

        The signed distance's magnitude, without the inside test or closest points:
        the governor's prediction needs only this (see
        :mod:`drake_nav.governor.safety_margin`), on few points and obstacles, so it
        works on x and y arrays separately, and on the valid edges only (the padded
        ones repeat the first edge: they never changed the minimum). The selection's
        arrays are kept per ``indices`` (a memo on this immutable set: the governor
        and the mapper ask of the same few obstacles update after update)."""
        p = np.asarray(points, float).reshape(-1, 2)
        cylinders, edges, rank, boxes, flat = self._selection(indices)
        best = np.empty(len(p))
        best.fill(np.inf)  # np.full's, without its Python wrapper (0.8 us a call)
        # The same numbers compiled (drake_nav.kernels), without the arrays.
        if boxes is None and kernels.boundary_distance is not None:
            kernels.boundary_distance(p[:, 0], p[:, 1], *flat, best)
            return best
        if boxes is not None and kernels.pruned_boundary_distance is not None:
            kernels.pruned_boundary_distance(p[:, 0], p[:, 1], *flat, BOX_SLACK, best)
            return best
        # Arrays are (obstacles or edges, P), the points contiguous, and reduced over
        # axis 0: numpy reduces along a short last axis an order of magnitude slower.
        px, py = p[:, 0], p[:, 1]
        if cylinders is not None:
            cx, cy, cr = cylinders
            d = np.abs(np.hypot(px - cx, py - cy) - cr)
            best = np.minimum(best, d.min(axis=0))
        if edges is not None:
            if boxes is None:
                return np.minimum(best, np.sqrt(_edge_gap2(px, py, edges)))
            # Many polygons (a detection split into small pieces): the exact distance
            # to each point's nearest box first, then only to the polygons whose box
            # comes nearer than that to some point (a box's distance bounds its
            # polygon's from below; the slack keeps rounding on the safe side).
            bx = np.maximum(np.maximum(boxes[0] - px, px - boxes[2]), 0.0)
            by = np.maximum(np.maximum(boxes[1] - py, py - boxes[3]), 0.0)
            bound = np.hypot(bx, by)
            first = np.unique(bound.argmin(axis=0))
            gap = np.sqrt(_edge_gap2(px, py, self._edges(rank[first])))
            rest = np.flatnonzero((bound < gap + BOX_SLACK).any(axis=1))
            rest = rest[~np.isin(rest, first)]
            if rest.size:
                gap = np.minimum(gap, np.sqrt(_edge_gap2(px, py, self._edges(rank[rest]))))
            best = np.minimum(best, gap)
        return best

    def _selection(self, indices):
        """(cylinders (x, y, r) as (C, 1) arrays or None, the polygons' valid edges
        (:meth:`_edges`) or None, the polygons' ranks, their boxes as (4, K, 1) when
        there are more than PRUNE_COUNT of them, else None, and the compiled loops'
        arrays: the cylinders' and the valid edges' flat, with boxes also the boxes'
        columns and where each polygon's edges start) of the obstacles ``indices``
        (None: all), memoised per ``indices``."""
        key = None if indices is None else np.asarray(indices, int).reshape(-1).tobytes()
        if self._selections is None:
            self._selections = {}
        found = self._selections.get(key)
        if found is not None:
            return found
        if indices is None:
            indices = np.arange(len(self.obstacles))
        indices = np.asarray(indices, int).reshape(-1)
        kind = self._is_cylinder[indices]
        cyl, rank = self._rank[indices[kind]], self._rank[indices[~kind]]
        cylinders = edges = boxes = None
        if cyl.size:
            cylinders = (self.centers[cyl, 0][:, None], self.centers[cyl, 1][:, None],
                         self.radii[cyl][:, None])
        if rank.size:
            if len(rank) <= PRUNE_COUNT:
                edges = self._edges(rank)
            else:
                edges = ()
                boxes = self.boxes[np.flatnonzero(~self._is_cylinder)[rank]].T[:, :, None]
        if len(self._selections) >= SELECTION_MEMO:
            self._selections.clear()
        empty = np.empty(0)
        polygons = edges or (empty,) * 5
        if boxes is not None:
            polygons = (*self._edges(rank), *boxes,
                        np.r_[0, np.cumsum(self._valid[rank].sum(axis=1))])
        flat = tuple(np.ascontiguousarray(a.reshape(-1)) for a in (
            *(cylinders or (empty,) * 3), *polygons))
        found = self._selections[key] = (cylinders, edges, rank, boxes, flat)
        return found

    def _edges(self, rank):
        """(a_x, a_y, ab_x, ab_y, 1/|ab|²), each (E, 1), of the valid edges of the
        polygons ``rank`` (positions in the polygon arrays)."""
        valid = self._valid[rank]
        return tuple(a[rank][valid][:, None] for a in (
            self._ax, self._ay, self._abx, self._aby, self._inv_ab2))

    def distance_and_normal_at(self, x: float, y: float, index: int):
        """(signed distance, n_x, n_y) of the point (x, y) to obstacle ``index``, n the
        outward unit normal: the direction from the closest boundary point to the
        point (an exact gradient of the distance). Plain ``math`` on one obstacle: for
        the navigation field, which looks at the few obstacles near one point."""
        shape = self._scalar_shape(index)
        if isinstance(shape, tuple):  # a cylinder
            cx, cy, r = shape
            dx, dy = x - cx, y - cy
            norm = math.hypot(dx, dy)
            if norm == 0.0:
                return -r, 1.0, 0.0
            return norm - r, dx / norm, dy / norm
        if kernels.polygon_normal is not None:  # the same loop compiled
            return kernels.polygon_normal(x, y, shape)
        return kernels.polygon_normal_loop(x, y, shape.tolist())

    def segment_distance(self, x0: float, y0: float, x1: float, y1: float, index: int) -> float:
        """Distance (m) from the segment (x0, y0)–(x1, y1) to obstacle ``index``:
        0 where they meet (or the segment lies inside), else the smallest distance
        between the two. Plain ``math`` on one obstacle, like
        :meth:`distance_and_normal_at`: for the navigation field, which asks it of the
        few obstacles near the reference (is this obstacle in the way?)."""
        shape = self._scalar_shape(index)
        if isinstance(shape, tuple):  # a cylinder
            cx, cy, r = shape
            return max(0.0, _point_segment_distance(cx, cy, x0, y0, x1, y1) - r)
        best = math.inf
        ux, uy = x1 - x0, y1 - y0
        crossings = 0
        for ax, ay, abx, aby, _ in shape.tolist():
            if _segments_cross(x0, y0, ux, uy, ax, ay, abx, aby):
                return 0.0
            best = min(best, _point_segment_distance(ax, ay, x0, y0, x1, y1))
            if (ay > y0) != (ay + aby > y0) and x0 < ax + (y0 - ay) * abx / aby:
                crossings += 1
        if crossings % 2:  # the start lies inside
            return 0.0
        # No edge crosses the segment and it starts outside: it lies outside, and the
        # nearest pair is a vertex and the segment or an end point and an edge.
        for x, y in ((x0, y0), (x1, y1)):
            best = min(best, abs(self.distance_and_normal_at(x, y, index)[0]))
        return best

    def box_distance(self, index: int, box_min, box_max) -> float:
        """The distance (m) between obstacle ``index``'s bounding box and the box
        [``box_min``, ``box_max``]: at most that between the obstacle and any point of
        the box (0 where the two boxes meet)."""
        x0, y0, x1, y1 = self.box_rows()[index]
        dx = max(x0 - box_max[0], box_min[0] - x1, 0.0)
        dy = max(y0 - box_max[1], box_min[1] - y1, 0.0)
        return math.hypot(dx, dy)

    def box_rows(self) -> list:
        """The boxes as lists [x_min, y_min, x_max, y_max] of Python floats (m),
        memoised: for the scalar tests of the navigation field."""
        if self._rows is None:
            self._rows = self.boxes.tolist()
        return self._rows

    def _scalar_shape(self, index: int):
        """Obstacle ``index``'s numbers for the scalar paths, memoised: (x, y, r) of a
        cylinder, the (E, 5) rows (a_x, a_y, ab_x, ab_y, 1/|ab|²) of a polygon's valid
        edges (:func:`~drake_nav.kernels.polygon_normal_loop`'s)."""
        if self._scalar is None:
            self._scalar = {}
        shape = self._scalar.get(index)
        if shape is None:
            k = int(self._rank[index])
            if self._is_cylinder[index]:
                shape = (float(self.centers[k, 0]), float(self.centers[k, 1]),
                         float(self.radii[k]))
            else:
                valid = self._valid[k]
                shape = np.stack([a[k][valid] for a in (
                    self._ax, self._ay, self._abx, self._aby, self._inv_ab2)], axis=1)
            self._scalar[index] = shape
        return shape

    def containing_boxes(self, point) -> np.ndarray:
        """Indices of the obstacles whose bounding box contains ``point`` [x, y]."""
        x, y = float(point[0]), float(point[1])
        if kernels.boxes_near is not None:  # the same comparisons compiled (near's)
            if self._columns is None:
                self._columns = tuple(np.ascontiguousarray(self.boxes[:, k]) for k in range(4))
            return kernels.boxes_near(*self._columns, x, y, x, y)
        b = self.boxes
        return np.flatnonzero((b[:, 0] <= x) & (x <= b[:, 2]) & (b[:, 1] <= y) & (y <= b[:, 3]))

    def clearance(self, points, radius: float = 0.0) -> np.ndarray:
        """(P,) distance from a disk of ``radius`` at each point to the nearest obstacle
        (m); negative when the disk overlaps an obstacle, +inf with no obstacles."""
        if not self.obstacles:
            return np.full(len(np.asarray(points).reshape(-1, 2)), np.inf)
        return self.signed_distance(points).min(axis=1) - radius


def _edge_gap2(px, py, edges) -> np.ndarray:
    """(P,) squared distance from each point (``px``, ``py``: (P,)) to the nearest of
    ``edges`` (:meth:`ObstacleSet._edges`), on (E, P) arrays."""
    ax, ay, abx, aby, inv = edges
    dx = px - ax
    dy = py - ay
    t = (dx * abx + dy * aby) * inv
    np.minimum(np.maximum(t, 0.0, out=t), 1.0, out=t)  # np.clip's numbers, cheaper
    dx -= t * abx
    dy -= t * aby
    gap2 = dx * dx + dy * dy
    return gap2.min(axis=0)


def _point_segment_distance(px, py, x0, y0, x1, y1) -> float:
    """Distance (m) from the point (px, py) to the segment (x0, y0)–(x1, y1)."""
    ux, uy = x1 - x0, y1 - y0
    length2 = ux * ux + uy * uy
    t = 0.0 if length2 == 0.0 else max(0.0, min(1.0, ((px - x0) * ux + (py - y0) * uy) / length2))
    return math.hypot(px - x0 - t * ux, py - y0 - t * uy)


def _segments_cross(x0, y0, ux, uy, ax, ay, vx, vy) -> bool:
    """Whether the segments p + s u and a + t v (s, t ∈ [0, 1]) meet (touching counts)."""
    denominator = ux * vy - uy * vx
    wx, wy = ax - x0, ay - y0
    if denominator == 0.0:  # parallel: collinear overlaps are caught by the distances
        return False
    s = (wx * vy - wy * vx) / denominator
    t = (wx * uy - wy * ux) / denominator
    return 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0
