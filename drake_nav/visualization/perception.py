"""What the LiDAR sees and what the mapper made of it, for any view.

:func:`scan_hits` and :func:`detection_rings` are the plain arrays (world frame W, m)
a live view needs (e.g. a Meshcat point cloud and line strips);
:func:`plot_scan` and :func:`plot_detections` draw them on a matplotlib axis.
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Polygon

from drake_nav.perception.lidar import scan_points
from drake_nav.visualization import style


def scan_hits(pose, angles, ranges) -> np.ndarray:
    """(M, 2) the returns of a scan in W: ``ranges`` (B,) (m, ``inf`` = no return,
    left out) along the body-frame ``angles`` (B,) (rad) from ``pose`` [x, y, θ]."""
    return scan_points(pose, angles, ranges)[0]


def detection_rings(obstacles) -> list[np.ndarray]:
    """Closed rings (K + 1, 2) (first vertex repeated) of the polygon obstacles
    (e.g. ``ObstacleMapper``'s ``detections``); cylinders as 64-gons."""
    return [np.asarray(o.shape().exterior.coords) for o in obstacles]


def plot_scan(ax, pose, angles, ranges, rays: bool = False, color=style.SCAN, **kwargs):
    """Draws a scan's hit points on ``ax`` (and, with ``rays``, a faint line from the
    robot to each); returns the points' artist. ``kwargs`` go to ``ax.plot``."""
    hits = scan_hits(pose, angles, ranges)
    if rays and len(hits):
        x, y = float(pose[0]), float(pose[1])
        segments = np.full((3 * len(hits), 2), np.nan)
        segments[0::3], segments[1::3] = (x, y), hits
        ax.plot(*segments.T, "-", color=color, lw=0.3, alpha=0.3)
    kwargs.setdefault("ms", 2)
    (points,) = ax.plot(hits[:, 0], hits[:, 1], ".", color=color, label="LiDAR returns",
                        **kwargs)
    return points


def plot_detections(ax, obstacles, color=style.DETECTION, alpha: float = 0.35) -> list:
    """Draws detected obstacles (their polygons, filled and outlined) on ``ax``;
    returns the patches."""
    patches = []
    for k, ring in enumerate(detection_rings(obstacles)):
        patch = Polygon(ring[:-1], closed=True, facecolor=(*color, alpha), edgecolor=color,
                        lw=1.0, label="detected obstacles" if k == 0 else None)
        ax.add_patch(patch)
        patches.append(patch)
    return patches
