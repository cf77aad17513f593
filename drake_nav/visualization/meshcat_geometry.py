"""Triangle meshes for Meshcat from planar shapes (world frame, metres).

Each function returns ``(vertices, faces)`` as Meshcat's ``SetTriangleMesh`` takes
them: a 3×N float array of points and a 3×M int32 array of vertex indices.
"""

from __future__ import annotations

import numpy as np
import shapely


def _triangles(polygon: shapely.Polygon) -> np.ndarray:
    """(M, 3, 2): a constrained Delaunay triangulation of ``polygon`` (holes respected)."""
    pieces = shapely.constrained_delaunay_triangles(polygon).geoms
    return np.array([np.asarray(t.exterior.coords)[:3] for t in pieces]).reshape(-1, 3, 2)


def _mesh(points_xy: np.ndarray, z, faces: np.ndarray):
    z = np.broadcast_to(np.asarray(z, dtype=float), (len(points_xy),))
    vertices = np.column_stack([points_xy, z]).T
    return np.asfortranarray(vertices), np.asfortranarray(faces.T.astype(np.int32))


def flat_mesh(polygon: shapely.Polygon, z: float):
    """``polygon`` (holes allowed) filled at height ``z``."""
    triangles = _triangles(polygon)
    faces = np.arange(3 * len(triangles)).reshape(-1, 3)
    return _mesh(triangles.reshape(-1, 2), z, faces)


def prism_mesh(polygon: shapely.Polygon, height: float):
    """``polygon`` extruded from z = 0 to ``height``: its top face and its side walls
    (no bottom face: the site is seen from above)."""
    top = _triangles(polygon).reshape(-1, 2)
    points, heights = [top], [np.full(len(top), height)]
    faces = [np.arange(len(top)).reshape(-1, 3)]
    offset = len(top)
    for ring in (polygon.exterior, *polygon.interiors):
        coords = np.asarray(ring.coords)
        a, b = coords[:-1], coords[1:]
        n = len(a)
        # Per edge a→b, four vertices: a at 0, b at 0, b at height, a at height.
        points.append(np.stack([a, b, b, a], axis=1).reshape(-1, 2))
        heights.append(np.tile([0.0, 0.0, height, height], n))
        base = offset + 4 * np.arange(n)[:, None]
        faces.append(np.concatenate([base + [0, 1, 2], base + [0, 2, 3]]))
        offset += 4 * n
    return _mesh(np.concatenate(points), np.concatenate(heights), np.concatenate(faces))


def ribbon_mesh(points_xy: np.ndarray, width: float, z: float):
    """A flat band of ``width`` (m) along the polyline ``points_xy`` (N ≥ 2, no
    repeated consecutive points), at height ``z``: a line WebGL draws wider than 1 px."""
    p = np.asarray(points_xy, dtype=float)
    d = np.diff(p, axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    normals = np.column_stack([-d[:, 1], d[:, 0]])
    # At each vertex, the mean of the normals of the segments that meet there.
    n = np.concatenate([normals[:1], normals[:-1] + normals[1:], normals[-1:]])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    half = 0.5 * width * n
    vertices = np.stack([p + half, p - half], axis=1).reshape(-1, 2)  # left_i, right_i
    base = 2 * np.arange(len(p) - 1)[:, None]
    faces = np.concatenate([base + [0, 1, 3], base + [0, 3, 2]])
    return _mesh(vertices, z, faces)


def arrow_mesh(length: float, width: float, z: float):
    """A flat arrowhead pointing along +x of its frame, centred on the origin."""
    tip = np.array([[0.5 * length, 0.0], [-0.5 * length, 0.5 * width],
                    [-0.25 * length, 0.0], [-0.5 * length, -0.5 * width]])
    return _mesh(tip, z, np.array([[0, 1, 2], [0, 2, 3]]))


def circle_points(center, radius: float, z: float, segments: int = 64) -> np.ndarray:
    """3×(segments + 1) points of a closed circle, for ``SetLine``."""
    angle = np.linspace(0.0, 2 * np.pi, segments + 1)
    return ring_points(np.column_stack([center[0] + radius * np.cos(angle),
                                        center[1] + radius * np.sin(angle)]), z)


def ring_points(coords_xy, z: float) -> np.ndarray:
    """3×N points of a polyline at height ``z``, for ``SetLine``."""
    xy = np.asarray(coords_xy, dtype=float).reshape(-1, 2)
    return np.asfortranarray(np.column_stack([xy, np.full(len(xy), z)]).T)
