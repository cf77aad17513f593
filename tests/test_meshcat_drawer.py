"""The Meshcat drawer in Drake's style: fixed inputs, a forced publish, then the scene."""

import math

import numpy as np
import pytest
from meshcat_scene import color, mesh_vertices, prop, rgb_bytes, scene_object, transform
from pydrake.geometry import Meshcat, MeshcatParams

from drake_nav.planning import Path
from drake_nav.scenario import load_scenario
from drake_nav.visualization import style
from drake_nav.visualization.meshcat_drawer import (
    OBSTACLE_HEIGHT, TRAIL_CHUNK, MeshcatNavigationDrawer)

P = "navigation"
WAYPOINTS = [[-8.0, -6.0], [-4.6, 2.4], [7.0, -2.0]]


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat(MeshcatParams(host="localhost"))


@pytest.fixture
def site(meshcat):
    """A drawer of the construction site with every input fixed, published once."""
    meshcat.Delete(P)
    scenario = load_scenario("construction_site")
    drawer = MeshcatNavigationDrawer(meshcat, scenario)
    context = drawer.CreateDefaultContext()
    drawer.GetInputPort("pose").FixValue(context, [1.0, 2.0, 0.5])
    drawer.GetInputPort("path").FixValue(context, Path(WAYPOINTS))
    drawer.GetInputPort("reference").FixValue(context, [1.5, 2.5, -0.3])
    drawer.GetInputPort("local_goal").FixValue(context, [-4.6, 2.4, 1.2])
    drawer.ForcedPublish(context)
    return scenario, drawer, context


def planar_pose(X: np.ndarray) -> list[float]:
    return [X[0, 3], X[1, 3], math.atan2(X[1, 0], X[0, 0])]


def test_obstacles_in_their_colours(site, meshcat):
    scenario, _, _ = site
    for i, obstacle in enumerate(scenario.obstacles):
        path = f"{P}/obstacles/{i}"
        expected = style.MODELLED if obstacle.modelled else style.UNMODELLED
        assert color(meshcat, path) == rgb_bytes(expected), obstacle.name
    assert not scenario.obstacles[7].modelled  # the concrete bucket: orange
    # A polygon is extruded: its top face at OBSTACLE_HEIGHT covers its area.
    wall = mesh_vertices(meshcat, f"{P}/obstacles/0")
    assert wall[:, 2].max() == pytest.approx(OBSTACLE_HEIGHT)
    assert wall[:, 0].min() == pytest.approx(-4.3) and wall[:, 1].max() == pytest.approx(1.8)
    # A cylinder is a cylinder, standing on the ground at its centre.
    column = scene_object(meshcat, f"{P}/obstacles/6")
    assert column["geometries"][0]["type"] == "CylinderGeometry"
    assert transform(meshcat, f"{P}/obstacles/6")[:3, 3] == pytest.approx(
        [-6.5, 4.0, OBSTACLE_HEIGHT / 2])


def test_inflated_outlines_grow_by_the_robot_radius(site, meshcat):
    scenario, _, _ = site
    radius = scenario.robot_model.radius
    bucket = mesh_vertices(meshcat, f"{P}/inflated/unmodelled/0/outline_0")
    distance = np.linalg.norm(bucket[:, :2] - [-1.5, 0.8], axis=1)
    assert distance.min() >= 0.3 + radius - 1e-5  # outside the exact grown circle
    assert distance.max() <= (0.3 + radius) * 1.01
    assert color(meshcat, f"{P}/inflated/unmodelled/0/fill") == rgb_bytes(style.UNMODELLED)
    assert scene_object(meshcat, f"{P}/inflated/modelled/0/fill")["materials"][0][
        "opacity"] == pytest.approx(style.INFLATED_ALPHA)


def test_robot_is_its_footprint_at_the_pose(site, meshcat):
    scenario, _, _ = site
    assert planar_pose(transform(meshcat, f"{P}/robot")) == pytest.approx([1.0, 2.0, 0.5])
    box = scene_object(meshcat, f"{P}/robot/body")["geometries"][0]
    length, width = scenario.robot_model.footprint
    assert (box["width"], box["height"]) == pytest.approx((length, width))
    assert color(meshcat, f"{P}/robot/body") == rgb_bytes(style.ROBOT)
    heading = mesh_vertices(meshcat, f"{P}/robot/heading")
    assert heading[:, 0].argmax() == 0 and heading[0, 1] == 0  # the arrow points along +x
    disk = mesh_vertices(meshcat, f"{P}/robot/disk")
    assert np.linalg.norm(disk[:, :2], axis=1) == pytest.approx(scenario.robot_model.radius)


def test_waypoints_reference_and_local_goal(site, meshcat):
    for i, waypoint in enumerate(WAYPOINTS):
        path = f"{P}/path/0/waypoint_{i}"
        assert transform(meshcat, path)[:2, 3] == pytest.approx(waypoint)
        assert color(meshcat, path) == rgb_bytes(style.WAYPOINTS)
    assert not meshcat.HasPath(f"{P}/path/0/waypoint_3")
    assert planar_pose(transform(meshcat, f"{P}/reference")) == pytest.approx([1.5, 2.5, -0.3])
    assert planar_pose(transform(meshcat, f"{P}/local_goal")) == pytest.approx([-4.6, 2.4, 1.2])
    assert color(meshcat, f"{P}/reference/arrow") == rgb_bytes(style.REFERENCE)
    assert color(meshcat, f"{P}/local_goal/ring") == rgb_bytes(style.LOCAL_GOAL)


def test_top_down_orthographic_view(site, meshcat):
    X_WC = transform(meshcat, "/Cameras/default")
    # The camera looks along its +y: straight down the world's -z, with +x to the right.
    assert X_WC[:3, 1] == pytest.approx([0.0, 0.0, -1.0])
    assert X_WC[:3, 0] == pytest.approx([1.0, 0.0, 0.0])
    assert prop(meshcat, "/Grid", "visible") is False


def test_a_new_path_replaces_the_old(site, meshcat):
    _, drawer, context = site
    context.SetTime(2.0)
    drawer.GetInputPort("path").FixValue(context, Path([[1.0, 2.0], [7.0, -2.0]]))
    drawer.ForcedPublish(context)
    assert prop(meshcat, f"{P}/path/0", "visible") is False
    assert prop(meshcat, f"{P}/path/1", "visible") is True
    assert transform(meshcat, f"{P}/path/1/waypoint_1")[:2, 3] == pytest.approx([7.0, -2.0])
    drawer.ForcedPublish(context)  # the same path again: nothing new
    assert not meshcat.HasPath(f"{P}/path/2")


def test_trail_follows_the_robot_in_pieces(site, meshcat):
    _, drawer, context = site
    xs = np.linspace(1.0, 3.0, TRAIL_CHUNK + 3)
    for k, x in enumerate(xs):
        context.SetTime(0.05 * (k + 1))
        drawer.GetInputPort("pose").FixValue(context, [x, 2.0, 0.0])
        drawer.ForcedPublish(context)
    first = mesh_vertices(meshcat, f"{P}/trajectory/00000")
    second = mesh_vertices(meshcat, f"{P}/trajectory/00001")
    assert len(first) == 2 * TRAIL_CHUNK  # a band: two vertices per trail point
    assert first[:, 0].min() == pytest.approx(1.0) and second[:, 0].max() == pytest.approx(3.0)
    assert first[:, 0].max() == pytest.approx(second[:, 0].min())  # pieces join up
    assert np.ptp(first[:, 1]) == pytest.approx(0.06, abs=1e-6)  # TRAIL_WIDTH, centred on y
    assert color(meshcat, f"{P}/trajectory/00000") == rgb_bytes(style.TRAJECTORY)


def test_unconnected_inputs_are_not_drawn(meshcat):
    meshcat.Delete(P)
    drawer = MeshcatNavigationDrawer(meshcat, load_scenario("lab_single_cube"))
    context = drawer.CreateDefaultContext()
    drawer.GetInputPort("pose").FixValue(context, [0.0, 0.0, 0.0])
    drawer.ForcedPublish(context)
    assert meshcat.HasPath(f"{P}/robot/body") and meshcat.HasPath(f"{P}/obstacles/0")
    for absent in ("reference", "local_goal", "path"):
        assert not meshcat.HasPath(f"{P}/{absent}"), absent
