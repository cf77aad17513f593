"""ObstacleMap (drake_nav.perception.mapping): detections contain what the scans saw,
do not fill free space, persist, grow and merge; modelled returns are explained."""

import math
import time

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from drake_nav.perception import LidarConfig, MapperSettings, ObstacleMap, cast_rays, scan_points
from drake_nav.scenario import Cylinder, Obstacle

LIDAR = LidarConfig()  # the Husky's: 270°, 0.5°, 20 m, 1 cm
RADIUS = 0.6


def _map(modelled=(), **overrides):
    return ObstacleMap(list(modelled), MapperSettings.for_lidar(LIDAR, RADIUS, **overrides))


def _union(obstacle_map):
    return shapely.union_all([shapely.Polygon(o.polygon) for o in obstacle_map.obstacles()])


def _rectangle(cx, cy, length, width, angle):
    c, s = math.cos(angle), math.sin(angle)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [length / 2, width / 2]
    return Obstacle(polygon=(corners @ [[c, s], [-s, c]] + [cx, cy]).tolist(), modelled=False)


def _seen_boundary(pose, obstacle, world, factor=8):
    """The noise-free hits of the scan on ``obstacle`` (M, 2), and the visible boundary
    between consecutive beams that both hit it, closer together than the noise-free
    link distance (see drake_nav.perception.mapping): the hits of a ``factor`` times
    finer scan between them."""
    s = MapperSettings.for_lidar(LIDAR, RADIUS)
    angles = LIDAR.angles()
    ranges = cast_rays(pose, angles, world, LIDAR.range_max)
    points, beams = scan_points(pose, angles, ranges)
    on = np.abs(_distance(obstacle, points)) < 1e-6
    hits = points[on]
    everywhere = np.full((len(angles), 2), np.nan)
    everywhere[beams[on]] = points[on]
    chord = np.linalg.norm(np.diff(everywhere, axis=0), axis=1)
    link = s.link_factor * ranges[:-1] * s.beam_spacing + s.link_floor
    linked = np.r_[chord <= link, False]  # beam k and k + 1 both hit it, close enough
    fine = np.linspace(angles[0], angles[-1], (len(angles) - 1) * factor + 1)
    fine_points, fine_beams = scan_points(pose, fine, cast_rays(pose, fine, world,
                                                                LIDAR.range_max))
    return hits, fine_points[linked[fine_beams // factor]]


def _distance(obstacle, points):
    from drake_nav.geometry import ObstacleSet
    return ObstacleSet([obstacle]).signed_distance(points)[:, 0]


def _inside(geometry, points):
    return shapely.covers(geometry, shapely.points(points))


shapes = st.one_of(
    st.builds(lambda x, y, r: Obstacle(cylinder=Cylinder([x, y], r), modelled=False),
              st.floats(-6, 6), st.floats(-6, 6), st.floats(0.1, 1.0)),
    st.builds(_rectangle, st.floats(-6, 6), st.floats(-6, 6), st.floats(0.2, 5.0),
              st.floats(0.1, 2.0), st.floats(0, math.pi)))


@settings(max_examples=40, deadline=None)
@given(shapes, st.floats(-math.pi, math.pi), st.booleans())
def test_a_detection_contains_what_it_saw(obstacle, heading, noisy):
    """Every noise-free hit, and the visible boundary between consecutive hits, lies in
    the detections, also with every error at 3 σ (ranges, position and heading of the
    estimate)."""
    pose = np.array([0.0, -8.0, heading])
    world = [obstacle]
    if _distance(obstacle, pose[:2])[0] < RADIUS + 0.05:
        return
    angles = LIDAR.angles()
    ranges = cast_rays(pose, angles, world, LIDAR.range_max)
    sp, sh = (0.05, 0.005) if noisy else (0.0, 0.0)
    estimate = pose.copy()
    if noisy:  # the worst case the margin allows: every error at 3 σ
        rng = np.random.default_rng(int(abs(heading) * 1e6))
        ranges = ranges + rng.choice([-3.0, 3.0], len(ranges)) * LIDAR.noise_m
        way = rng.uniform(0, 2 * math.pi)
        estimate += [3 * sp * math.cos(way), 3 * sp * math.sin(way), rng.choice([-3, 3]) * sh]
    m = _map(max_uncertainty=math.inf).update(ranges, angles, estimate, sp, sh)
    hits, between = _seen_boundary(pose, obstacle, world)
    if not len(hits):
        assert m.version == 0 and not m.obstacles()
        return
    union = _union(m)
    assert np.all(_inside(union, hits))
    assert np.all(_inside(union, between))
    assert not union.intersects(shapely.Point(pose[:2]))
    for o in m.obstacles():
        assert o.modelled is False and o.name.startswith("detection_")
        polygon = shapely.Polygon(o.polygon)
        assert polygon.is_valid and polygon.convex_hull.area - polygon.area < 1e-9


def test_each_point_needs_its_whole_radius():
    """The bound is not loose: with the errors at 3 σ, the hull of all of a
    detection's points' disks shrunk to 0.7 of their radii misses some of the
    boundary it saw of a cylinder or a box 3–6 m away (their full radii cover it all)."""
    from drake_nav.perception.mapping import hulls_of_disks

    missed = []
    for k, obstacle in enumerate([Obstacle(cylinder=Cylinder([0.0, -4.0], 0.4), modelled=False),
                                  _rectangle(0.5, -2.5, 2.0, 0.6, 0.3)]):
        pose = np.array([0.0, -8.0, math.pi / 2])
        angles = LIDAR.angles()
        ranges = cast_rays(pose, angles, [obstacle], LIDAR.range_max)
        # Every range 3 σ long and the estimate 3 σ farther from the obstacle: the
        # measured face lies 3 σ_range + 3 σ_position behind the true one.
        ranges = ranges + 3.0 * LIDAR.noise_m
        estimate = pose + [0.0, 3 * 0.05, 0.0]
        m = _map(max_uncertainty=math.inf).update(ranges, angles, estimate, 0.05, 0.0)
        hits, between = _seen_boundary(pose, obstacle, [obstacle])
        seen = np.r_[hits, between]
        full = shapely.union_all([hulls_of_disks(d.points, d.weight, [np.arange(len(d.points))],
                                                 2)[0] for d in m.detections])
        shrunk = shapely.union_all([hulls_of_disks(d.points, 0.7 * d.weight,
                                                   [np.arange(len(d.points))], 2)[0]
                                    for d in m.detections])
        assert np.all(_inside(_union(m), seen)) and np.all(_inside(full, seen))
        missed.append(not np.all(_inside(shrunk, seen)))
    assert any(missed)


def test_modelled_returns_are_explained_and_close_returns_ignored():
    box = Obstacle(polygon=[[2, -1], [3, -1], [3, 1], [2, 1]])
    wall = Obstacle(cylinder=Cylinder([0, 3], 0.5))
    angles = LIDAR.angles()
    ranges = cast_rays([0, 0, 0], angles, [box, wall], LIDAR.range_max)
    rng = np.random.default_rng(1)
    m = _map([box, wall])
    for _ in range(10):
        noisy = ranges + rng.normal(0, LIDAR.noise_m, ranges.shape)
        pose = [0.0, 0.0, 0.0] + rng.normal(0, [0.01, 0.01, 0.002])
        assert m.update(noisy, angles, pose, 0.01, 0.002) is m  # nothing new
    assert m.version == 0 and m.obstacles() == [] and len(m.obstacle_set()) == 2
    # An unmodelled obstacle inside the robot's disk is ignored (the robot's own body).
    close = cast_rays([0, 0, 0], angles, [Obstacle(cylinder=Cylinder([0.4, 0], 0.1))], 20.0)
    assert np.isfinite(close).any() and _map().update(close, angles, [0, 0, 0]).version == 0


def test_an_l_or_u_shaped_wall_does_not_fill_free_space():
    """The hull of an L around the robot would cover the robot and the room: the
    split keeps each piece within the tolerance of the returns."""
    l_wall = Obstacle(polygon=[[-3, 2], [3, 2], [3, -3], [2.9, -3], [2.9, 1.9], [-3, 1.9]],
                      modelled=False)
    u_room = Obstacle(polygon=[[-3, 2], [3, 2], [3, -2], [2.9, -2], [2.9, 1.9], [-2.9, 1.9],
                               [-2.9, -2], [-3, -2]], modelled=False)
    angles = LIDAR.angles()
    for wall in (l_wall, u_room):
        pose = [0.0, 0.0, math.pi / 2 if wall is u_room else math.pi / 4]
        m = _map().update(cast_rays(pose, angles, [wall], 20.0), angles, pose, 0.01, 0.001)
        union = _union(m)
        assert not union.intersects(shapely.Point(pose[:2]).buffer(RADIUS))
        assert not union.contains(shapely.Point(1.5, 0.5))  # the room stays free
        assert union.difference(wall.shape().buffer(0.15 + 0.1)).area < 0.05
        assert len(m.obstacles()) > 1


def test_a_doorway_between_two_walls_stays_open():
    left = Obstacle(polygon=[[-4, 3], [-0.5, 3], [-0.5, 3.1], [-4, 3.1]], modelled=False)
    right = Obstacle(polygon=[[0.5, 3], [4, 3], [4, 3.1], [0.5, 3.1]], modelled=False)
    angles = LIDAR.angles()
    pose = [0.0, 0.0, math.pi / 2]
    m = _map().update(cast_rays(pose, angles, [left, right], 20.0), angles, pose)
    assert len(m.detections) == 2
    assert _union(m).distance(shapely.Point(0.0, 3.05)) > 0.3


def test_detections_persist_grow_and_merge():
    wall = Obstacle(polygon=[[-4, 3], [4, 3], [4, 3.2], [-4, 3.2]], modelled=False)
    angles = LIDAR.angles()
    narrow = np.abs(angles) < math.radians(20)  # a laser that sees a sector only
    m = _map()
    seen = []
    for x, heading in ((-2.5, math.pi / 2), (2.5, math.pi / 2)):
        pose = [x, 0.0, heading]
        ranges = np.where(narrow, cast_rays(pose, angles, [wall], 20.0), np.inf)
        seen.append(scan_points(pose, angles, ranges)[0])
        m = m.update(ranges, angles, pose)
    assert len(m.detections) == 2 and m.version == 2
    union = _union(m)
    assert np.all(_inside(union, np.concatenate(seen)))  # the first detection persisted
    # The middle, seen from between, joins the two into one detection.
    pose = [0.0, 0.0, math.pi / 2]
    middle = m.update(cast_rays(pose, angles, [wall], 20.0), angles, pose)
    assert len(middle.detections) == 1 and middle.version == 3
    assert np.all(_inside(_union(middle), np.concatenate(seen)))
    assert middle.detections[0].id == 0
    # The old map is unchanged (a value), and the same scan again teaches nothing.
    assert len(m.detections) == 2 and m.version == 2
    again = middle.update(cast_rays(pose, angles, [wall], 20.0), angles, pose)
    assert again is middle and again.fingerprint == middle.fingerprint
    # One point per voxel: the point set stays bounded under noise.
    rng = np.random.default_rng(0)
    ranges = cast_rays(pose, angles, [wall], 20.0)
    for _ in range(50):
        middle = middle.update(ranges + rng.normal(0, 0.01, ranges.shape), angles, pose)
    d = middle.detections[0]
    assert len(np.unique(d.keys)) == len(d.keys) < 8.5 / 0.02 * 4


def test_obstacle_set_lists_modelled_then_detections():
    box = Obstacle(polygon=[[2, -1], [3, -1], [3, 1], [2, 1]])
    stranger = Obstacle(cylinder=Cylinder([0.5, 2.0], 0.3), modelled=False)
    angles = LIDAR.angles()
    m = _map([box]).update(cast_rays([0, 0, 0], angles, [box, stranger], 20.0), angles,
                           [0, 0, 0])
    names = [o.name for o in m.obstacle_set().obstacles]
    assert names == ["", "detection_0"] and m.obstacle_set() is m.obstacle_set()
    seen = np.array([0.5, 2.0]) * (1 - 0.3 / math.hypot(0.5, 2.0))  # the nearest hit
    assert m.obstacle_set().signed_distance(seen)[0, 1] < -0.03


def test_update_time_of_a_541_beam_scan(capsys):
    """Steady state (an unmodelled pallet and a modelled wall in view, noise on the
    ranges and the estimate): the update is fast. Measured, reported, loosely bounded
    (the test machine is shared)."""
    wall = Obstacle(polygon=[[-5, 4], [5, 4], [5, 4.2], [-5, 4.2]])
    pallet = _rectangle(2.0, 1.0, 1.2, 0.8, 0.3)
    post = Obstacle(cylinder=Cylinder([-2.0, 1.5], 0.15), modelled=False)
    angles = LIDAR.angles()
    truth = cast_rays([0, 0, math.pi / 2], angles, [wall, pallet, post], 20.0)
    rng = np.random.default_rng(3)
    m = _map([wall])
    wall_times, cpu_times, changed = [], [], []
    for k in range(300):
        ranges = truth + rng.normal(0, 0.01, truth.shape)
        pose = [0, 0, math.pi / 2] + rng.normal(0, [0.01, 0.01, 0.002])
        start, cpu = time.perf_counter(), time.thread_time()
        new = m.update(ranges, angles, pose, 0.01, 0.002)
        wall_times.append(time.perf_counter() - start)
        cpu_times.append(time.thread_time() - cpu)
        changed.append(new is not m)
        m = new
    wall, cpu, changed = (np.array(x[100:]) for x in (wall_times, cpu_times, changed))
    with capsys.disabled():
        print(f"\nObstacleMap.update, 541 beams, scans 100-299: wall median "
              f"{np.median(wall) * 1e3:.2f} ms, p90 {np.percentile(wall, 90) * 1e3:.2f} ms; "
              f"CPU median {np.median(cpu) * 1e3:.2f} ms, of a scan that changes the map "
              f"{np.median(cpu[changed]) * 1e3 if changed.any() else 0:.2f} ms "
              f"({changed.mean():.0%} of scans); {len(m.detections)} detections, "
              f"version {m.version}")
    assert len(m.detections) == 2
    assert np.median(wall) < 10.0e-3


def test_the_perception_package_does_not_import_drake():
    import subprocess
    import sys

    code = ("import sys, drake_nav.perception, drake_nav.perception.mapping; "
            "assert 'pydrake' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_drive_past_the_construction_site_bucket():
    """Noisy scans from a noisy estimate along a 4.5 m drive: every modelled return is
    explained (no detection away from the unmodelled bucket), and the bucket's side
    that was seen is in the detections."""
    from drake_nav.scenario import load_scenario

    site = load_scenario("construction_site")
    bucket = next(o for o in site.obstacles if not o.modelled)
    angles = LIDAR.angles()
    rng = np.random.default_rng(11)
    m = ObstacleMap(site.modelled_obstacles, MapperSettings.for_lidar(LIDAR, RADIUS))
    hits = []
    for y in np.linspace(-2.0, 2.5, 60):
        pose = np.array([-3.2 + 0.05 * y, y, math.pi / 2])
        truth = cast_rays(pose, angles, site.obstacles, LIDAR.range_max)
        points, _ = scan_points(pose, angles, truth)
        hits.append(points[np.abs(_distance(bucket, points)) < 1e-6])
        estimate = pose + rng.normal(0, [0.01, 0.01, 0.002])
        m = m.update(truth + rng.normal(0, LIDAR.noise_m, truth.shape), angles, estimate,
                     0.01, 0.002)
    union = _union(m)
    assert len(m.detections) == 1
    assert union.difference(bucket.shape().buffer(0.3)).is_empty
    assert np.all(_inside(union, np.concatenate(hits)))


@settings(max_examples=25, deadline=None)
@given(st.lists(shapes, min_size=1, max_size=4),
       st.lists(st.tuples(st.floats(-9, 9), st.floats(-9, 9), st.floats(-math.pi, math.pi)),
                min_size=2, max_size=5), st.booleans())
def test_what_every_scan_saw_stays_in_the_map(obstacles, poses, noisy):
    """Scans from several poses (merges, re-splits, growth), also with every error at
    3 σ: every hit and the boundary between consecutive linked hits of every scan is
    still in the final map, and no detection covers a place the robot scanned from
    (farther from the obstacles than the margins, with noise)."""
    from drake_nav.geometry import ObstacleSet

    world = ObstacleSet(obstacles)
    poses = [np.array(p) for p in poses if world.clearance(p[:2])[0] > RADIUS]
    angles = LIDAR.angles()
    sp, sh = (0.05, 0.005) if noisy else (0.0, 0.0)
    rng = np.random.default_rng(len(poses))
    m = _map(max_uncertainty=math.inf)
    seen = []
    for pose in poses:
        ranges = cast_rays(pose, angles, world, LIDAR.range_max)
        way = rng.uniform(0, 2 * math.pi)
        estimate = pose + [3 * sp * math.cos(way), 3 * sp * math.sin(way),
                           rng.choice([-3, 3]) * sh]
        ranges = ranges + rng.choice([-3.0, 3.0], len(ranges)) * LIDAR.noise_m * noisy
        m = m.update(ranges, angles, estimate, sp, sh)
        for obstacle in obstacles:
            seen.extend(_seen_boundary(pose, obstacle, obstacles))
    assume(sum(map(len, seen)) > 0)
    union = _union(m)
    assert np.all(_inside(union, np.concatenate(seen)))
    # With 5 cm and 5 mrad of σ, a detection reaches ~0.6 m beyond the surface it saw.
    free = [p for p in poses if world.clearance(p[:2])[0] > RADIUS + (0.6 if noisy else 0.0)]
    assert not any(union.contains(shapely.Point(p[:2])) for p in free)


def test_detections_whose_polygons_overlap_merge():
    """Two posts 10 cm apart: with a short link distance their returns are not linked,
    but their grown polygons overlap, so they become one detection."""
    a = Obstacle(cylinder=Cylinder([-0.25, 3.0], 0.15), modelled=False)
    b = Obstacle(cylinder=Cylinder([0.15, 3.0], 0.15), modelled=False)
    angles = LIDAR.angles()
    pose = [0.0, 0.0, math.pi / 2]
    ranges = cast_rays(pose, angles, [a, b], 20.0)
    short = _map(link_factor=0.5, link_floor=0.0)
    one_at_a_time = short.update(np.where(angles > 0, ranges, np.inf), angles, pose)
    assert len(one_at_a_time.detections) == 1
    both = one_at_a_time.update(ranges, angles, pose)
    assert len(both.detections) == 1 and both.detections[0].id == 0
    assert np.all(_inside(_union(both), _seen_boundary(pose, a, [a, b])[0]))
    assert np.all(_inside(_union(both), _seen_boundary(pose, b, [a, b])[0]))
    # With the default link distance they are linked directly: the same one detection.
    assert len(_map().update(ranges, angles, pose).detections) == 1


def test_returns_the_estimate_is_unsure_of_are_left_for_a_better_scan():
    """A scan from a pose whose heading is uncertain (3 σ_h · range above
    ``max_uncertainty``) maps nothing far away; the same scan, well localised, maps it."""
    post = Obstacle(cylinder=Cylinder([4.0, 0.0], 0.3), modelled=False)
    pose = np.array([0.0, 0.0, 0.0])
    angles = LIDAR.angles()
    ranges = cast_rays(pose, angles, [post], LIDAR.range_max)
    unsure = _map().update(ranges, angles, pose, 0.0, 0.02)  # 3 · 0.02 · 3.7 m > 8 cm
    assert unsure.obstacles() == []
    sure = unsure.update(ranges, angles, pose, 0.0, 0.002)
    assert len(sure.obstacles()) >= 1
    grown = max(shapely.distance(shapely.points(np.asarray(o.shape().exterior.coords)),
                                 post.shape()).max() for o in sure.obstacles())
    assert grown <= sure.settings.growth_bound(3.7) + 1e-9


def test_the_compiled_mapping_is_the_numpy_one(monkeypatch):
    """The mapper's Numba kernels (drake_nav.kernels) give the numpy and scipy results
    bit for bit: _one_per_voxel on random clouds with shared voxels and tied radii,
    the connected components' labels on random graphs, near_all's answer (when
    decided) as the k-d tree's on random clouds with points at the bound, _in_boxes
    with points on and just off the boxes' corners, and a whole map (its beams chosen
    and their radii too, some of them too unsure to map)."""
    pytest.importorskip("numba")
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    from drake_nav import kernels
    from drake_nav.perception import mapping

    compiled = {name: getattr(kernels, name)
                for name in ("mapped_beams", "hit_radii", "one_per_voxel", "components",
                                 "near_all", "in_boxes")}
    rng = np.random.default_rng(5)
    for trial in range(400):
        n = int(rng.integers(1, 80))
        points = rng.normal(size=(n, 2)) * rng.choice([0.01, 0.05, 1.0])
        radius = rng.choice([0.01, 0.02], n) if trial % 2 else rng.uniform(0.0, 0.1, n)
        k = np.floor(points / 0.02)
        keys = k[:, 0] + 1j * k[:, 1]
        fast = mapping._one_per_voxel(points, radius, keys)
        monkeypatch.setattr(kernels, "one_per_voxel", None)
        slow = mapping._one_per_voxel(points, radius, keys)
        monkeypatch.setattr(kernels, "one_per_voxel", compiled["one_per_voxel"])
        np.testing.assert_array_equal(fast[0], slow[0])
        assert fast[1].tobytes() == slow[1].tobytes()
        edges = rng.integers(0, n, (int(rng.integers(1, 2 * n + 2)), 2))
        graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
        labels = kernels.components(n, edges[:, 0], edges[:, 1])
        expected = connected_components(graph, directed=False)[1]
        assert labels.dtype == expected.dtype and np.array_equal(labels, expected)
        queries = points[rng.integers(0, n, int(rng.integers(1, 30)))] + rng.normal(
            size=(1, 2)) * rng.choice([0.01, 0.1])
        if trial % 3 == 0:  # a point at exactly the bound from a query, or just inside
            points[0] = queries[0] + [0.15, 0.0] if trial % 2 else queries[0] + [0.0, 0.1499]
        gap, _ = cKDTree(points).query(queries, distance_upper_bound=0.15)
        near = kernels.near_all(queries, points, 0.15)
        assert near == 2 or near == np.isfinite(gap).all()
        corners = rng.normal(size=(int(rng.integers(1, 6)), 2))
        boxes = np.c_[corners, corners + rng.uniform(0.0, 0.5, corners.shape)]
        edge = np.r_[points, boxes[:, 2:] + rng.choice([0.0, 1e-9, 2e-9])]  # on a corner
        fast = mapping._in_boxes(edge, boxes)
        monkeypatch.setattr(kernels, "in_boxes", None)
        assert np.array_equal(fast, mapping._in_boxes(edge, boxes))
        monkeypatch.setattr(kernels, "in_boxes", compiled["in_boxes"])
    wall = _rectangle(0.0, 3.0, 4.0, 0.2, 0.1)
    post = Obstacle(cylinder=Cylinder([1.5, 2.0], 0.2), modelled=False)
    angles = LIDAR.angles()
    poses = [[x, 0.0, math.pi / 2] for x in np.linspace(-1.0, 1.0, 5)]
    scans = [cast_rays(pose, angles, [wall, post], 20.0) + rng.normal(0, 0.01, len(angles))
             for pose in poses]
    maps = []
    for kernel in (compiled, dict.fromkeys(compiled)):
        for name, value in kernel.items():
            monkeypatch.setattr(kernels, name, value)
        m = _map()
        for k, (pose, ranges) in enumerate(zip(poses, scans)):
            m = m.update(ranges, angles, pose, 0.01, 0.004 if k % 2 else 0.001)
        maps.append(m)
    fast, slow = ([np.asarray(p.exterior.coords).tobytes() for d in m.detections for p in d.pieces]
                  for m in maps)
    assert fast == slow and len(maps[0].detections) == 2
