"""Drawing a scan and the detections (drake_nav.visualization.perception) on Agg."""

import math

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from drake_nav.perception import LidarConfig, MapperSettings, ObstacleMap, cast_rays
from drake_nav.scenario import Cylinder, Obstacle
from drake_nav.visualization import style
from drake_nav.visualization.perception import (
    detection_rings, plot_detections, plot_scan, scan_hits)


def test_scan_and_detections_are_drawn():
    config = LidarConfig()
    post = Obstacle(cylinder=Cylinder([0.0, 3.0], 0.3), modelled=False)
    pose, angles = [0.0, 0.0, math.pi / 2], config.angles()
    ranges = cast_rays(pose, angles, [post], config.range_max)
    m = ObstacleMap([], MapperSettings.for_lidar(config, 0.6)).update(ranges, angles, pose)
    figure = Figure()
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    points = plot_scan(ax, pose, angles, ranges, rays=True)
    patches = plot_detections(ax, m.obstacles())
    figure.canvas.draw()
    hits = scan_hits(pose, angles, ranges)
    assert len(hits) == np.isfinite(ranges).sum() > 10
    np.testing.assert_allclose(np.c_[points.get_xdata(), points.get_ydata()], hits)
    assert matplotlib.colors.to_rgb(points.get_color()) == style.SCAN
    assert len(patches) == len(m.obstacles()) >= 1
    rings = detection_rings(m.obstacles())
    assert all(np.array_equal(r[0], r[-1]) for r in rings)
    np.testing.assert_allclose(patches[0].get_xy()[:-1], rings[0][:-1])
    image = np.asarray(figure.canvas.buffer_rgba())[..., :3]
    assert (np.abs(image / 255.0 - style.DETECTION).sum(axis=2) < 0.05).any()  # drawn
    # Nothing to draw is fine too.
    plot_scan(ax, pose, angles, np.full(len(angles), np.inf))
    assert plot_detections(ax, []) == []
