"""The obstacles as the planner sees them: grown by the robot's radius (docs/design.md).

The views draw what :func:`inflated_outlines` returns; it is the one place to point at
the planner's own inflation (``drake_nav.planning``) once that exists, so that what is
drawn is exactly what is planned around.
"""

from __future__ import annotations

import math

import shapely

QUAD_SEGS = 8  # segments per quarter circle of a rounded corner


def inflated_outlines(obstacles, radius: float) -> list[shapely.Polygon]:
    """``obstacles`` (scenario :class:`~drake_nav.scenario.Obstacle` s) grown by
    ``radius`` (m), merged where they overlap or touch, as polygons in the world frame.

    A conservative outer approximation of the Minkowski sum with a disk: shapely's round
    buffer puts its vertices on the circle and cuts the arcs inside it, so the buffer
    distance is scaled by 1 / cos(π / (4 · QUAD_SEGS)), which puts every chord outside.
    """
    if not obstacles:
        return []
    scale = 1.0 / math.cos(math.pi / (4 * QUAD_SEGS))
    grown = []
    for obstacle in obstacles:
        if obstacle.cylinder is not None:  # from the exact circle, not its polygon
            c = obstacle.cylinder
            shape = shapely.Point(c.center).buffer((c.radius + radius) * scale, QUAD_SEGS)
        else:
            shape = obstacle.shape().buffer(radius * scale, QUAD_SEGS)
        grown.append(shape)
    merged = shapely.union_all(grown)
    return list(getattr(merged, "geoms", [merged]))
