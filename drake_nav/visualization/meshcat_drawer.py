"""A navigation run in Drake's Meshcat, seen from above (paper Fig. 9).

Use it in a diagram through ``MakeNavigationDiagram(..., meshcat=meshcat)`` or add it
yourself; :mod:`drake_nav.visualization.meshcat_view` starts Meshcat, records a run
and saves its replay.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Cylinder, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.perception import PointCloud
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_nav.planning import Path
from drake_nav.scenario import Scenario
from drake_nav.visualization import style
from drake_nav.visualization.meshcat_geometry import (
    arrow_mesh, circle_points, flat_mesh, prism_mesh, ribbon_mesh, ring_points)
from drake_nav.visualization.outlines import inflated_outlines
from drake_nav.visualization.perception import scan_hits

# Heights (m) that stack the layers as seen from above: the robot stays visible even
# where a baseline drives it through an obstacle.
OBSTACLE_HEIGHT = 0.3
Z_INFLATED, Z_BOUNDS, Z_GOALS, Z_DETECTIONS = 0.002, 0.004, 0.006, 0.008
Z_SCAN = 0.2  # the laser's plane, below the path
Z_PATH, Z_TRAIL = 0.31, 0.32
ROBOT_BOTTOM, ROBOT_TOP = 0.05, 0.40
Z_MARKERS = 0.45  # the reference q_v and the local goal, on top of everything
TRAIL_WIDTH = 0.06  # m
TRAIL_CHUNK = 8  # trail points per mesh (see MeshcatNavigationDrawer)
TRAIL_STEP = 0.005  # m: the robot must move this far to extend its trail
VIEW_MARGIN = 1.5  # m of site around the obstacles, start and goals in the 2D view


def _rgba(rgb, alpha: float = 1.0) -> Rgba:
    return Rgba(*rgb, alpha)


def _pose_transform(pose) -> RigidTransform:
    """X_WB of a planar pose [x, y, θ] (m, rad)."""
    return RigidTransform(RotationMatrix.MakeZRotation(pose[2]), [pose[0], pose[1], 0.0])


class MeshcatNavigationDrawer(LeafSystem):
    """Draws the site, the plan, the robot and its references in Meshcat.

    Input ports, all in the world frame (m, rad); an unconnected one is not drawn:

    * ``pose`` [x, y, θ]: the robot, as its footprint box (yellow, the robot model's
      length × width) with a heading arrow and the outline of its collision disk; it
      leaves its trajectory as a red trail.
    * ``path`` (abstract :class:`~drake_nav.planning.Path`, from the ``planner``): its
      waypoints as blue points joined by a thin blue line; a new path hides the old.
    * ``reference`` [x_v, y_v, θ_v]: the applied reference q_v the stabilizer tracks
      (a purple arrow).
    * ``local_goal`` [x, y, θ]: the current local goal r (a green ring and arrow).
    * ``detections`` (abstract list of :class:`~drake_nav.scenario.Obstacle`, from the
      ``obstacle_mapper``): the detected obstacles, flat and outlined; a changed set
      hides the old one (a replay shows the map growing).
    * ``scan`` (B ranges, m, ``inf`` = no return; needs ``lidar_angles``, the beams'
      angles in the robot frame): the last scan's returns as a point cloud, seen from
      ``pose`` (live only: a replay keeps the last scan).

    The static scene is drawn on the first publish after initialization: the workspace
    bounds, the obstacles extruded to ``OBSTACLE_HEIGHT`` (modelled ones slate grey,
    unmodelled ones orange), their outlines inflated by the robot's radius
    (:func:`~drake_nav.visualization.outlines.inflated_outlines`, faded fill and
    outline), the bounds shrunk by the radius (faint) and the goals (green).
    With ``view_2d`` the camera is orthographic, looking down −z at the site, and the
    scene is lit by ambient light only (flat colours; this changes Meshcat's lights).

    Publishes every ``publish_period`` s (20 Hz: smooth to watch, the cheapest rate in
    20-30 Hz) and on ``ForcedPublish``: at most three transforms (a marker that stays
    put sends nothing) and one small mesh, so simulations stay fast. Every transform and
    visibility change carries the simulation time, so a run between
    ``meshcat.StartRecording()`` and ``PublishRecording()``
    (:func:`~drake_nav.visualization.meshcat_view.recording`) replays as an animation. In a
    replay, each trail piece of ``TRAIL_CHUNK`` points appears whole when it starts
    (it leads the robot by at most 7 publish periods).

    Like Drake's ``MeshcatVisualizer``, the drawer keeps what it has drawn (the trail,
    the last path) in itself: one drawer draws one simulation at a time, and
    initialization clears it.
    """

    def __init__(self, meshcat: Meshcat, scenario: Scenario, *, publish_period: float = 1 / 20,
                 prefix: str = "navigation", view_2d: bool = True, lidar_angles=None):
        super().__init__()
        self._meshcat, self._scenario = meshcat, scenario
        self._angles = None if lidar_angles is None else np.asarray(lidar_angles, float)
        self._prefix, self._view_2d = prefix.rstrip("/"), view_2d
        self._pose = self.DeclareVectorInputPort("pose", 3)
        self._path = self.DeclareAbstractInputPort(
            "path", AbstractValue.Make(Path(np.zeros((1, 2)))))
        self._reference = self.DeclareVectorInputPort("reference", 3)
        self._local_goal = self.DeclareVectorInputPort("local_goal", 3)
        self._detections = self.DeclareAbstractInputPort("detections", AbstractValue.Make([]))
        self._scan = (self.DeclareVectorInputPort("scan", len(self._angles))
                      if self._angles is not None else None)
        self.DeclareInitializationPublishEvent(self._initialize)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)
        self._reset()

    @property
    def prefix(self) -> str:
        """The Meshcat path under which everything is drawn."""
        return self._prefix

    def _reset(self) -> None:
        self._scene_drawn = False
        self._paths_drawn: list[Path] = []
        self._detections_drawn: list[tuple] = []  # the detection sets drawn
        self._trail: list[np.ndarray] = []  # points of the current trail chunk
        self._chunks = 0
        self._placed: dict[str, tuple[np.ndarray, float]] = {}  # marker -> (pose, time)

    def _initialize(self, context):
        self._meshcat.Delete(self._prefix)
        self._reset()
        return self._publish(context)

    def _publish(self, context):
        if not self._scene_drawn:
            self._draw_scene(context)
        t = context.get_time()
        if self._pose.HasValue(context):
            pose = self._pose.Eval(context)
            self._move("robot", pose, t)
            self._extend_trail(pose[:2], t)
        if self._path.HasValue(context):
            self._draw_path(self._path.Eval(context), t)
        for port, name in ((self._reference, "reference"), (self._local_goal, "local_goal")):
            if port.HasValue(context):
                self._move(name, port.Eval(context), t)
        if self._detections.HasValue(context):
            self._draw_detections(self._detections.Eval(context), t)
        if self._scan is not None and self._scan.HasValue(context) and self._pose.HasValue(
                context):
            self._draw_scan(self._pose.Eval(context), self._scan.Eval(context))
        return EventStatus.Succeeded()

    def _draw_detections(self, detections, t: float) -> None:
        key = tuple(detections)  # by value; the same objects while the map is unchanged
        if key == (self._detections_drawn[-1] if self._detections_drawn else ()):
            return
        p = self._prefix
        if self._detections_drawn:
            self._meshcat.SetProperty(f"{p}/detections/{len(self._detections_drawn) - 1}",
                                      "visible", False, t)
        here = f"{p}/detections/{len(self._detections_drawn)}"
        self._detections_drawn.append(key)
        for k, obstacle in enumerate(detections):
            shape = obstacle.shape()
            self._meshcat.SetTriangleMesh(f"{here}/{k}/fill", *flat_mesh(shape, Z_DETECTIONS),
                                          _rgba(style.DETECTION, 0.45))
            self._meshcat.SetLine(f"{here}/{k}/outline",
                                  ring_points(shape.exterior.coords, Z_DETECTIONS), 2.0,
                                  _rgba(style.DETECTION))
        self._appear(here, t)

    def _draw_scan(self, pose, ranges) -> None:
        hits = scan_hits(pose, self._angles, ranges)
        cloud = PointCloud(len(hits))
        cloud.mutable_xyzs()[:] = np.c_[hits, np.full(len(hits), Z_SCAN)].T
        self._meshcat.SetObject(f"{self._prefix}/scan", cloud, 0.06, _rgba(style.SCAN))

    def _move(self, name: str, pose: np.ndarray, t: float) -> None:
        """Puts the marker ``name`` at ``pose`` at time ``t``, sending nothing while it
        stays put; a recording then holds it still and jumps when it moves (rather than
        sliding from its last keyframe)."""
        last = self._placed.get(name)
        if last is not None and np.array_equal(last[0], pose):
            self._placed[name] = (last[0], t)
            return
        path = f"{self._prefix}/{name}"
        if last is not None and last[1] < t:
            self._meshcat.SetTransform(path, _pose_transform(last[0]), last[1])
        self._meshcat.SetTransform(path, _pose_transform(pose), t)
        self._placed[name] = (np.array(pose), t)

    # -- visibility that a recording replays ------------------------------------------

    def _appear(self, path: str, t: float) -> None:
        """Shows ``path`` from time ``t`` on: at once live; in a recording, hidden
        before ``t`` (the two calls cancel out live)."""
        if t > 0.0:
            self._meshcat.SetProperty(path, "visible", False, 0.0)
            self._meshcat.SetProperty(path, "visible", True, t)

    # -- the static scene -------------------------------------------------------------

    def _draw_scene(self, context) -> None:
        meshcat, p, scenario = self._meshcat, self._prefix, self._scenario
        robot = scenario.robot_model
        lo, hi = np.asarray(scenario.bounds.min), np.asarray(scenario.bounds.max)
        corners = [lo, [hi[0], lo[1]], hi, [lo[0], hi[1]], lo]
        meshcat.SetLine(f"{p}/bounds", ring_points(corners, Z_BOUNDS), 2.0,
                        _rgba(style.BOUNDS))
        inner = [lo + robot.radius, [hi[0] - robot.radius, lo[1] + robot.radius],
                 hi - robot.radius, [lo[0] + robot.radius, hi[1] - robot.radius],
                 lo + robot.radius]
        meshcat.SetLine(f"{p}/bounds_inflated", ring_points(inner, Z_BOUNDS), 1.0,
                        _rgba(style.BOUNDS, 0.3))
        for i, obstacle in enumerate(scenario.obstacles):
            color = style.MODELLED if obstacle.modelled else style.UNMODELLED
            path = f"{p}/obstacles/{i}"
            if obstacle.cylinder is not None:
                c = obstacle.cylinder
                meshcat.SetObject(path, Cylinder(c.radius, OBSTACLE_HEIGHT), _rgba(color))
                meshcat.SetTransform(path, RigidTransform([*c.center, OBSTACLE_HEIGHT / 2]))
            else:
                meshcat.SetTriangleMesh(path, *prism_mesh(obstacle.shape(), OBSTACLE_HEIGHT),
                                        _rgba(color))
        for kind, modelled, color in (("modelled", True, style.MODELLED),
                                      ("unmodelled", False, style.UNMODELLED)):
            group = [o for o in scenario.obstacles if o.modelled == modelled]
            for j, outline in enumerate(inflated_outlines(group, robot.radius)):
                path = f"{p}/inflated/{kind}/{j}"
                meshcat.SetTriangleMesh(f"{path}/fill", *flat_mesh(outline, Z_INFLATED),
                                        _rgba(color, style.INFLATED_ALPHA))
                for k, ring in enumerate((outline.exterior, *outline.interiors)):
                    meshcat.SetLine(f"{path}/outline_{k}", ring_points(ring.coords, Z_INFLATED),
                                    1.0, _rgba(color))
        for i, goal in enumerate(scenario.goals):
            meshcat.SetObject(f"{p}/goals/{i}", Cylinder(max(scenario.goal_tolerance, 0.15), 0.01),
                              _rgba(style.LOCAL_GOAL, 0.5))
            meshcat.SetTransform(f"{p}/goals/{i}", RigidTransform([*goal, Z_GOALS]))
        if self._pose.HasValue(context):
            self._draw_robot(robot)
        if self._reference.HasValue(context):
            meshcat.SetTriangleMesh(f"{p}/reference/arrow", *arrow_mesh(0.4, 0.3, Z_MARKERS),
                                    _rgba(style.REFERENCE))
            meshcat.SetObject(f"{p}/reference/dot", Sphere(0.06), _rgba(style.REFERENCE))
            meshcat.SetTransform(f"{p}/reference/dot", RigidTransform([0.0, 0.0, Z_MARKERS]))
        if self._local_goal.HasValue(context):
            meshcat.SetLine(f"{p}/local_goal/ring", circle_points((0, 0), 0.25, Z_MARKERS), 2.0,
                            _rgba(style.LOCAL_GOAL))
            meshcat.SetTriangleMesh(f"{p}/local_goal/arrow", *arrow_mesh(0.3, 0.2, Z_MARKERS),
                                    _rgba(style.LOCAL_GOAL))
        if self._view_2d:
            self._set_top_view()
        self._scene_drawn = True

    def _draw_robot(self, robot) -> None:
        meshcat, p = self._meshcat, self._prefix
        length, width = robot.footprint if all(robot.footprint) else (robot.radius,) * 2
        height = ROBOT_TOP - ROBOT_BOTTOM
        meshcat.SetObject(f"{p}/robot/body", Box(length, width, height), _rgba(style.ROBOT))
        meshcat.SetTransform(f"{p}/robot/body",
                             RigidTransform([0.0, 0.0, ROBOT_BOTTOM + height / 2]))
        meshcat.SetTriangleMesh(f"{p}/robot/heading",
                                *arrow_mesh(0.6 * length, 0.6 * width, ROBOT_TOP + 0.005),
                                _rgba(style.ROBOT_HEADING))
        meshcat.SetLine(f"{p}/robot/disk", circle_points((0, 0), robot.radius, ROBOT_TOP), 2.0,
                        _rgba(style.ROBOT_HEADING, 0.6))

    def _set_top_view(self) -> None:
        """An orthographic camera above the site that fits the obstacles, the start and
        the goals (with ``VIEW_MARGIN``), within the bounds. Meshcat keeps the vertical
        extent and the left edge when the window's aspect changes, so the extent is
        made square: a square or landscape window shows all of it."""
        s = self._scenario
        shapes = [o.shape().bounds for o in s.obstacles]
        xy = np.array([*s.goals, s.start[:2], *[b[:2] for b in shapes], *[b[2:] for b in shapes]])
        lo = np.maximum(xy.min(axis=0) - VIEW_MARGIN, np.asarray(s.bounds.min) - 0.5)
        hi = np.minimum(xy.max(axis=0) + VIEW_MARGIN, np.asarray(s.bounds.max) + 0.5)
        center, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
        # Camera frame C: +Cx = +Wx (right), +Cy = −Wz (the view direction), +Cz = +Wy (up).
        X_WC = RigidTransform(RotationMatrix.MakeXRotation(-math.pi / 2), [0.0, 0.0, 10.0])
        self._meshcat.Set2dRenderMode(X_WC, center[0] - half, center[0] + half,
                                      center[1] - half, center[1] + half)
        # Flat colours, as in a plot: ambient light only, at the intensity that renders
        # a colour as given (three.js divides diffuse light by π).
        for light in ("PointLightNegativeX", "PointLightPositiveX", "FillLight"):
            self._meshcat.SetProperty(f"/Lights/{light}", "visible", False)
        self._meshcat.SetProperty("/Lights/AmbientLight/<object>", "intensity", math.pi)

    # -- what changes ---------------------------------------------------------------

    def _draw_path(self, path: Path, t: float) -> None:
        if self._paths_drawn and path == self._paths_drawn[-1]:
            return
        meshcat, p = self._meshcat, self._prefix
        if self._paths_drawn:
            meshcat.SetProperty(f"{p}/path/{len(self._paths_drawn) - 1}", "visible", False, t)
        here = f"{p}/path/{len(self._paths_drawn)}"
        self._paths_drawn.append(path)
        waypoints = path.waypoints
        if len(waypoints) >= 2:
            meshcat.SetLine(f"{here}/line", ring_points(waypoints, Z_PATH), 1.0,
                            _rgba(style.WAYPOINTS))
        for i, waypoint in enumerate(waypoints):
            meshcat.SetObject(f"{here}/waypoint_{i}", Sphere(0.09), _rgba(style.WAYPOINTS))
            meshcat.SetTransform(f"{here}/waypoint_{i}", RigidTransform([*waypoint, Z_PATH]))
        self._appear(here, t)

    def _extend_trail(self, xy: np.ndarray, t: float) -> None:
        """The trail is drawn in pieces of ``TRAIL_CHUNK`` points (each piece starts at
        the end of the last), so that a publish sends a small mesh, not the whole
        trajectory."""
        if self._trail and np.linalg.norm(xy - self._trail[-1]) < TRAIL_STEP:
            return
        if len(self._trail) >= TRAIL_CHUNK:
            self._trail, self._chunks = [self._trail[-1]], self._chunks + 1
        self._trail.append(np.array(xy, dtype=float))
        path = f"{self._prefix}/trajectory/{self._chunks:05d}"
        if len(self._trail) == 2:
            self._appear(path, t)
        if len(self._trail) >= 2:
            self._meshcat.SetTriangleMesh(
                path, *ribbon_mesh(np.array(self._trail), TRAIL_WIDTH, Z_TRAIL),
                _rgba(style.TRAJECTORY))
