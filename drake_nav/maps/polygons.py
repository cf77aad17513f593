"""Shared polygon clean-up of the map importers: holes filled or cut out."""

from __future__ import annotations

import numpy as np
import shapely
import shapely.affinity
import shapely.ops


def fill_small_holes(geometry: shapely.Geometry, min_area: float) -> shapely.Geometry:
    """``geometry`` with every hole of area below ``min_area`` filled."""
    polygons = []
    for polygon in shapely.get_parts(geometry):
        if polygon.geom_type != "Polygon" or polygon.is_empty:
            continue
        holes = [r for r in polygon.interiors if shapely.Polygon(r).area >= min_area]
        polygons.append(shapely.Polygon(polygon.exterior, holes))
    return shapely.union_all(polygons) if polygons else shapely.Polygon()


def split_holes(geometry: shapely.Geometry) -> list[shapely.Polygon]:
    """Hole-free polygons whose union is ``geometry`` (a polygon or a collection): a
    polygon with holes is cut by a vertical line through its first hole, recursively
    (each cut leaves every piece with fewer holes). Pieces share their cut edges."""
    done, todo = [], [p for p in shapely.get_parts(geometry) if p.geom_type == "Polygon"]
    while todo:
        polygon = todo.pop()
        if polygon.is_empty or polygon.area <= 0:
            continue
        if not polygon.interiors:
            done.append(shapely.Polygon(polygon.exterior))
            continue
        hole = shapely.Polygon(polygon.interiors[0])
        x = hole.representative_point().x
        _, ymin, _, ymax = polygon.bounds
        cut = shapely.LineString([(x, ymin - 1.0), (x, ymax + 1.0)])
        pieces = [p for p in shapely.get_parts(shapely.ops.split(polygon, cut))
                  if p.geom_type == "Polygon"]
        if len(pieces) < 2:  # cannot happen for a proper hole; never loop forever
            done.append(shapely.Polygon(polygon.exterior))
            continue
        todo.extend(pieces)
    return [shapely.orient_polygons(p) for p in done]


def polygon_vertices(polygon: shapely.Polygon) -> list[list[float]]:
    """A hole-free polygon's vertices, each once (no closing vertex, no repeats)."""
    coords = np.asarray(polygon.exterior.coords)[:-1]
    keep = np.r_[True, np.any(np.diff(coords, axis=0) != 0, axis=1)]
    return coords[keep].tolist()
