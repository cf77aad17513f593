"""Conservative inflation of obstacles by the robot radius (docs/design.md).

The robot is a disk of radius r; planning for its centre needs each obstacle O
replaced by a polygon that contains the Minkowski sum O ⊕ disk(r). Shapely's round
buffer puts its vertices on the circle, so its chords cut inside the sum. Here every
rounded part is instead approximated from *outside*, by lines tangent to the circle:

* a polygon's edges move out by exactly r; at a convex corner that turns by φ, the
  arc between the two moved edges is replaced by k = ⌈φ / ``arc_step``⌉ tangent
  segments, whose corners lie at r / cos(φ / 2k) from the vertex (k = 1 is the
  mitre join). With the default ``arc_step`` = π/8 (22.5°) a square's corner gets
  4 segments and the excess over the circle is at most 2 % of r;
* a cylinder of radius R becomes the regular polygon circumscribed about the circle
  of radius R + r, with sides of at most ``arc_step`` (16 for the default).

``test_planning_inflation.py`` checks the defining property exactly: the original
lies inside the inflated polygon and every point of its boundary is at least r from
the original.

Everything here works in a *local* frame (world minus ``origin``, in metres), so that
coordinates far from the world origin (UTM-like, 5.6e6 m) keep their precision.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from drake_nav.planning.errors import InvalidGeometryError

DEFAULT_ARC_STEP = math.pi / 8  # rad: the largest angle one tangent segment spans


def obstacle_label(obstacle, index: int) -> str:
    """How errors name an obstacle: its ``name``, else ``obstacles[i]``."""
    return getattr(obstacle, "name", "") or f"obstacles[{index}]"


def inflate_obstacle(obstacle, radius: float, origin, index: int = 0,
                     arc_step: float = DEFAULT_ARC_STEP) -> shapely.Polygon:
    """The inflated outer approximation of one obstacle in the local frame.

    ``obstacle`` has either ``polygon`` (vertices [x, y], world frame, m) or
    ``cylinder`` (``center``, ``radius``), like :class:`drake_nav.scenario.Obstacle`.
    Raises :class:`InvalidGeometryError` naming the obstacle for a polygon with fewer
    than 3 vertices, no area, a self-intersection, or a non-finite number.
    """
    label = obstacle_label(obstacle, index)
    origin = np.asarray(origin, float)
    if getattr(obstacle, "cylinder", None) is not None:
        center = _finite(obstacle.cylinder.center, label, "cylinder center", (2,)) - origin
        cylinder_radius = float(obstacle.cylinder.radius)
        if not (math.isfinite(cylinder_radius) and cylinder_radius > 0):
            raise InvalidGeometryError(
                f"cylinder radius must be positive and finite, got {cylinder_radius}",
                field=label)
        n = max(3, math.ceil(2 * math.pi / arc_step - 1e-6))
        circumradius = (cylinder_radius + radius) / math.cos(math.pi / n)
        angles = 2 * math.pi * np.arange(n) / n
        return shapely.polygons(center + circumradius * np.stack((np.cos(angles),
                                                                  np.sin(angles)), axis=1))
    vertices = _finite(obstacle.polygon, label, "polygon", (-1, 2)) - origin
    polygon = validated_polygon(vertices, label)
    if radius == 0:
        return polygon
    return offset_polygon(polygon, radius, arc_step)


def offset_polygon(polygon: shapely.Polygon, radius: float, arc_step: float) -> shapely.Polygon:
    """The outer tangent-segment approximation of ``polygon`` ⊕ disk(radius)."""
    v = shapely.get_coordinates(shapely.get_exterior_ring(
        shapely.orient_polygons(polygon)))[:-1]  # counter-clockwise
    n = len(v)
    after = np.arange(1, n + 1) % n
    e = v[after] - v
    normal = np.stack((e[:, 1], -e[:, 0]), axis=1) / np.hypot(e[:, 0], e[:, 1])[:, None]
    before = normal[after - 2]  # outward normal of the edge that arrives at each vertex
    start = np.arctan2(before[:, 1], before[:, 0])
    turn = np.arctan2(before[:, 0] * normal[:, 1] - before[:, 1] * normal[:, 0],
                      np.einsum("ij,ij->i", before, normal))
    convex = np.flatnonzero(turn > 0)
    # Each convex corner's k tangent segments, all corners at once (one vertex loop
    # of scalars only: the same floating-point operations as corner by corner).
    ks, scales = [], []
    for t in turn[convex].tolist():
        k = max(1, math.ceil(t / arc_step - 1e-6))  # robust to rounding
        ks.append(k)
        scales.append(radius / math.cos(t / (2 * k)))
    ks = np.array(ks, int)
    of = np.repeat(np.arange(len(convex)), ks)
    at = convex[of]
    step = np.arange(len(of)) - np.repeat(np.cumsum(ks) - ks, ks)
    angles = start[at] + (step + 0.5) * turn[at] / ks[of]
    corners = v[at] + np.array(scales)[of, None] * np.stack((np.cos(angles), np.sin(angles)),
                                                           axis=1)
    if not (turn < 0).any():  # convex: the outline itself: each corner's tangent segments, in order
        return shapely.polygons(corners)
    fans = np.split(corners, np.cumsum(ks)[:-1])
    pieces = [polygon]
    pieces += [shapely.Polygon([v[i], v[(i + 1) % len(v)], v[(i + 1) % len(v)] + radius * m,
                                v[i] + radius * m]) for i, m in enumerate(normal)]
    for i, fan in zip(convex, fans):
        pieces.append(shapely.Polygon(np.vstack([v[i], v[i] + radius * before[i], fan,
                                                 v[i] + radius * normal[i]])))
    return shapely.union_all(pieces)


def validated_polygon(vertices: np.ndarray, label: str) -> shapely.Polygon:
    """A simple polygon from its vertices, or an InvalidGeometryError naming ``label``."""
    ordered = vertices[np.lexsort((vertices[:, 1], vertices[:, 0]))]
    distinct = 1 + np.count_nonzero(np.any(ordered[1:] != ordered[:-1], axis=1)) \
        if len(vertices) else 0
    if distinct < 3:
        raise InvalidGeometryError(
            f"a polygon needs at least 3 distinct vertices, got {distinct}", field=label)
    if not shapely.area(shapely.convex_hull(shapely.multipoints(vertices))) > 0:
        raise InvalidGeometryError("the polygon has no area (its vertices are collinear)",
                                   field=label)
    polygon = shapely.remove_repeated_points(shapely.polygons(vertices))
    if not shapely.is_valid(polygon):
        reason = shapely.is_valid_reason(polygon)
        raise InvalidGeometryError(f"the polygon is not simple ({reason})", field=label)
    return polygon


def _finite(values, label: str, what: str, shape) -> np.ndarray:
    try:
        array = np.asarray(values, dtype=float).reshape(shape)
    except (TypeError, ValueError):
        raise InvalidGeometryError(f"{what} must be numbers [x, y], got {values!r}"[:120],
                                   field=label) from None
    if not np.all(np.isfinite(array)):
        raise InvalidGeometryError(f"{what} must be finite, got {array.tolist()}"[:120],
                                   field=label)
    return array
