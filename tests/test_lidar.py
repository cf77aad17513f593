"""The LiDAR's ray casting (drake_nav.perception.lidar) against shapely, brute force."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from drake_nav.errors import InputError
from drake_nav.geometry import ObstacleSet
from drake_nav.perception import LidarConfig, cast_rays, scan_points
from drake_nav.scenario import Cylinder, Obstacle


def _reference(pose, angles, obstacles, range_max, range_min=0.0):
    """Per ray, with shapely: the distance from the origin to the ray segment's
    intersection with each polygon; for a cylinder, the hit exists iff shapely's
    distance from the centre to the segment is at most the radius."""
    p = np.asarray(pose, float)
    out = []
    for a in p[2] + np.asarray(angles):
        d = np.array([math.cos(a), math.sin(a)])
        seg = shapely.LineString([p[:2], p[:2] + range_max * d])
        best = math.inf
        for o in obstacles:
            if o.polygon is not None:
                inter = seg.intersection(shapely.Polygon(o.polygon))
                if not inter.is_empty:
                    best = min(best, shapely.distance(shapely.Point(p[:2]), inter))
            else:
                c, r = np.asarray(o.cylinder.center), o.cylinder.radius
                if shapely.distance(shapely.Point(c), seg) <= r:
                    w = c - p[:2]
                    along, h = w @ d, abs(d[0] * w[1] - d[1] * w[0])
                    inside = np.linalg.norm(w) <= r
                    best = min(best, 0.0 if inside else along - math.sqrt(max(r * r - h * h, 0)))
        out.append(best if range_min <= best <= range_max else math.inf)
    return np.array(out)


def _star(center, radii, phase):
    """A simple (star-shaped, often non-convex) polygon."""
    n = len(radii)
    t = phase + 2 * math.pi * np.arange(n) / n
    return (np.asarray(center) + np.c_[radii * np.cos(t), radii * np.sin(t)]).tolist()


coord = st.floats(-6, 6, allow_nan=False, allow_subnormal=False)
cylinders = st.builds(lambda x, y, r: Obstacle(cylinder=Cylinder([x, y], r), modelled=False),
                      coord, coord, st.floats(0.05, 1.5))
convex = st.builds(
    lambda pts: Obstacle(polygon=np.asarray(
        shapely.MultiPoint(pts).convex_hull.exterior.coords)[:-1].tolist()),
    st.lists(st.tuples(coord, coord), min_size=3, max_size=8).filter(
        lambda pts: shapely.MultiPoint(pts).convex_hull.area > 0.05))
stars = st.builds(lambda x, y, radii, phase: Obstacle(
    polygon=_star([x, y], np.array(radii), phase)),
                  coord, coord, st.lists(st.floats(0.2, 2.0), min_size=3, max_size=9),
                  st.floats(0, 6.3))
scenes = st.lists(st.one_of(cylinders, convex, stars), min_size=1, max_size=6)


@settings(max_examples=60, deadline=None)
@given(scenes, st.tuples(coord, coord, st.floats(-4, 4)), st.floats(1.0, 15.0))
def test_ranges_match_shapely_on_random_scenes(obstacles, pose, range_max):
    # A sensor on a boundary (to rounding) is ill-posed: shapely's answer is NaN.
    assume(np.abs(ObstacleSet(obstacles).signed_distance(pose[:2])).min() > 1e-9)
    angles = LidarConfig(fov_deg=360.0, resolution_deg=7.5).angles() + 0.0123
    ranges = cast_rays(pose, angles, obstacles, range_max)
    expected = _reference(pose, angles, obstacles, range_max)
    np.testing.assert_array_equal(np.isinf(ranges), np.isinf(expected))
    hit = np.isfinite(expected)
    np.testing.assert_allclose(ranges[hit], expected[hit], atol=1e-7)
    # The same from an ObstacleSet.
    np.testing.assert_array_equal(
        cast_rays(pose, angles, ObstacleSet(obstacles), range_max), ranges)


@settings(max_examples=30, deadline=None)
@given(scenes, st.floats(-4, 4))
def test_a_ray_from_inside_an_obstacle_or_the_robot_disk(obstacles, heading):
    """From a point inside an obstacle every beam measures 0; obstacles closer than
    the robot's radius (inside its disk) are measured like any other."""
    o = obstacles[0]
    inside = (o.cylinder.center if o.cylinder is not None
              else shapely.Polygon(o.polygon).representative_point().coords[0])
    angles = np.linspace(-3, 3, 31)
    np.testing.assert_array_equal(cast_rays([*inside, heading], angles, obstacles, 10.0), 0.0)
    near = [Obstacle(cylinder=Cylinder([0.3, 0.0], 0.1))]  # 0.2 m away: inside a 0.6 m disk
    assert cast_rays([0.0, 0.0, 0.0], [0.0], near, 10.0)[0] == pytest.approx(0.2)


def test_tangent_rays_and_rays_through_vertices():
    circle = [Obstacle(cylinder=Cylinder([0.0, 1.0], 1.0))]
    assert cast_rays([-5.0, 0.0, 0.0], [0.0], circle, 10.0)[0] == 5.0  # tangent: touches
    assert cast_rays([-5.0, -1e-9, 0.0], [0.0], circle, 10.0)[0] == math.inf
    square = [Obstacle(polygon=[[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]])]
    assert cast_rays([0.0, 0.0, 0.0], [0.0], square, 10.0)[0] == 1.0  # along an edge
    assert cast_rays([0.0, 0.0, 0.0], [math.pi / 4], [Obstacle(
        polygon=[[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]])], 10.0)[0] == pytest.approx(
            math.sqrt(2))  # through a corner
    # A non-convex U: a ray into the notch hits the notch's floor, not the mouth.
    u = [Obstacle(polygon=[[1, -1], [3, -1], [3, 1], [1, 1], [1, 0.5], [2, 0.5], [2, -0.5],
                           [1, -0.5]])]
    assert cast_rays([0.0, 0.0, 0.0], [0.0], u, 10.0)[0] == pytest.approx(2.0)
    assert cast_rays([0.0, 0.0, 0.0], [0.0], u, 1.5)[0] == math.inf  # beyond range_max


def test_far_obstacles_range_min_and_bounds_are_not_walls():
    far = [Obstacle(cylinder=Cylinder([30.0, 0.0], 1.0))]
    assert np.all(np.isinf(cast_rays([0, 0, 0], np.linspace(-1, 1, 9), far, 20.0)))
    near = [Obstacle(cylinder=Cylinder([0.5, 0.0], 0.45)),
            Obstacle(cylinder=Cylinder([3.0, 0], 0.5))]
    # The near cylinder is too close to measure and hides the far one.
    assert cast_rays([0, 0, 0], [0.0], near, 20.0, range_min=0.1)[0] == math.inf
    assert cast_rays([0, 0, 0], [0.0], near, 20.0)[0] == pytest.approx(0.05)
    assert np.all(np.isinf(cast_rays([0, 0, 0], np.linspace(-3, 3, 7), [], 20.0)))


def test_config_angles_and_checks():
    husky = LidarConfig()
    a = husky.angles()
    assert len(a) == husky.beam_count == 541
    assert a[0] == pytest.approx(-math.radians(135)) and a[-1] == pytest.approx(math.radians(135))
    np.testing.assert_allclose(np.diff(a), math.radians(0.5))
    full = LidarConfig(fov_deg=360.0, resolution_deg=1.0).angles()
    assert len(full) == 360 and full[0] == pytest.approx(-math.pi)
    assert LidarConfig(fov_deg=270, resolution_deg=0.3333).beam_count == 811
    for field, value in (("fov_deg", 400.0), ("resolution_deg", 0.0), ("noise_m", -0.1),
                         ("range_min", 30.0), ("rate_hz", math.nan), ("range_max", True)):
        with pytest.raises(InputError) as error:
            LidarConfig(**{field: value}).check()
        assert error.value.field == field


def test_scan_points_are_in_the_world_frame():
    points, index = scan_points([1.0, 2.0, math.pi / 2], [0.0, 0.5, -0.5],
                                [2.0, math.inf, 1.0])
    np.testing.assert_array_equal(index, [0, 2])
    np.testing.assert_allclose(points, [[1.0, 4.0], [1 + math.sin(0.5), 2 + math.cos(0.5)]])


def test_many_cylinders_meet_only_the_beams_they_subtend(monkeypatch):
    """BARN-like: 250 cylinders, 811 beams (the sparse pairs) equal the dense (B, N)
    arrays, and shapely on a sample of beams; a sensor that looks backwards wraps."""
    import drake_nav.perception.lidar as lidar

    rng = np.random.default_rng(7)
    centers = rng.uniform(-10, 10, (250, 2))
    obstacles = [Obstacle(cylinder=Cylinder(list(c), float(r)), modelled=False)
                 for c, r in zip(centers, rng.uniform(0.05, 0.4, 250))
                 if np.linalg.norm(c - [0.5, -0.3]) > 0.5]
    angles = LidarConfig(resolution_deg=0.3333, range_max=25.0).angles()
    assert len(angles) * len(obstacles) > lidar.DENSE_PAIRS
    for heading in (0.3, math.pi - 0.1, -3.0):
        pose = [0.5, -0.3, heading]
        sparse = cast_rays(pose, angles, obstacles, 25.0)
        monkeypatch.setattr(lidar, "DENSE_PAIRS", math.inf)
        dense = cast_rays(pose, angles, obstacles, 25.0)
        monkeypatch.undo()
        np.testing.assert_array_equal(sparse, dense)
        assert np.isfinite(sparse).mean() > 0.5
        sample = slice(None, None, 37)
        np.testing.assert_allclose(sparse[sample], _reference(pose, angles[sample], obstacles,
                                                              25.0), atol=1e-7)


def test_a_world_cast_from_again_gives_the_same_ranges():
    """The subset in range is kept per world between casts: the same ranges as a
    fresh set, whether the obstacles in range change or not."""
    obstacles = [Obstacle(polygon=[[2, -1], [3, -1], [3, 1], [2, 1]]),
                 Obstacle(cylinder=Cylinder([-2.0, 0.5], 0.4)),
                 Obstacle(polygon=[[9, 9], [10, 9], [10, 10]])]
    world = ObstacleSet(obstacles)
    angles = np.linspace(-math.pi, math.pi, 181)
    for pose in ([0, 0, 0.1], [0.2, 0.1, 0.3], [8.5, 8.5, 0.0], [0, 0, 0.1], [2.5, 0, 0]):
        for range_max in (5.0, 20.0):
            np.testing.assert_array_equal(cast_rays(pose, angles, world, range_max),
                                          cast_rays(pose, angles, ObstacleSet(obstacles),
                                                    range_max))


def test_the_compiled_ray_casting_is_the_numpy_one(monkeypatch):
    """cast_rays with Numba (drake_nav.kernels) gives numpy's ranges bit for bit:
    random worlds of cylinders and polygons, poses inside and outside, every beam,
    within its range limits."""
    pytest.importorskip("numba")
    from drake_nav import kernels

    compiled = {name: getattr(kernels, name)
                for name in ("edge_ranges", "cylinder_contacts", "keep_within")}
    rng = np.random.default_rng(12)
    angles = LidarConfig().angles()
    hits = 0
    for _ in range(80):
        world = []
        for _ in range(int(rng.integers(1, 12))):
            center = rng.uniform(-6, 6, 2)
            if rng.random() < 0.4:
                world.append(Obstacle(cylinder=Cylinder(center.tolist(), rng.uniform(0.1, 1.5))))
            else:
                world.append(Obstacle(polygon=_star(center, rng.uniform(0.3, 2.0, 6),
                                                    rng.uniform(0, 6))))
        world = ObstacleSet(world)
        pose = [*rng.uniform(-7, 7, 2), rng.uniform(-4, 4)]
        for name, kernel in compiled.items():
            monkeypatch.setattr(kernels, name, kernel)
        fast = cast_rays(pose, angles, world, 8.0, 0.1)
        for name in compiled:
            monkeypatch.setattr(kernels, name, None)
        slow = cast_rays(pose, angles, world, 8.0, 0.1)
        np.testing.assert_array_equal(fast, slow)
        hits += int(np.isfinite(fast).sum())
    assert hits > 5000
