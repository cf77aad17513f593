"""Perception without Drake: a simulated planar LiDAR (:mod:`.lidar`) and the map of
obstacles detected from its scans (:mod:`.mapping`). Plain numpy, scipy and shapely
(no pydrake import here); the LeafSystems that wrap them are
:class:`drake_nav.systems.LidarSensor` and :class:`drake_nav.systems.ObstacleMapper`.
See ``docs/perception.md``."""

from drake_nav.perception.lidar import LidarConfig, cast_rays, scan_points
from drake_nav.perception.mapping import MapperSettings, ObstacleMap

__all__ = ["LidarConfig", "MapperSettings", "ObstacleMap", "cast_rays", "scan_points"]
