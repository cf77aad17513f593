"""ObstacleSet's exact signed distances against shapely."""

import numpy as np
import pytest
import shapely

from drake_nav import geometry
from drake_nav.geometry import ObstacleSet
from drake_nav.scenario import Cylinder, Obstacle


def _random_obstacles(rng, count=12):
    obstacles = []
    for _ in range(count):
        center = rng.uniform(-8, 8, 2)
        if rng.random() < 0.3:
            obstacles.append(Obstacle(cylinder=Cylinder(center.tolist(), rng.uniform(0.1, 1.0))))
            continue
        # Star-shaped, generally non-convex polygons.
        angles = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 9)))
        radii = rng.uniform(0.3, 1.5, angles.size)
        vertices = center + np.c_[radii * np.cos(angles), radii * np.sin(angles)]
        if shapely.Polygon(vertices).is_valid and shapely.Polygon(vertices).area > 1e-3:
            obstacles.append(Obstacle(polygon=vertices.tolist()))
    return obstacles


def test_signed_distance_and_closest_points_match_shapely():
    rng = np.random.default_rng(3)
    obstacles = _random_obstacles(rng)
    points = rng.uniform(-10, 10, (400, 2))
    distance, closest = ObstacleSet(obstacles).signed_distance_and_closest(points)
    for j, obstacle in enumerate(obstacles):
        if obstacle.cylinder is not None:
            c, r = np.array(obstacle.cylinder.center), obstacle.cylinder.radius
            expected = np.linalg.norm(points - c, axis=1) - r
        else:
            polygon = obstacle.shape()
            boundary = polygon.exterior
            expected = shapely.distance(boundary, shapely.points(points))
            expected = np.where(shapely.contains(polygon, shapely.points(points)), -expected,
                                expected)
        np.testing.assert_allclose(distance[:, j], expected, atol=1e-9)
        # The closest point is on the boundary, at |distance| from the point.
        np.testing.assert_allclose(np.linalg.norm(closest[:, j] - points, axis=1),
                                   np.abs(expected), atol=1e-9)


def test_clearance_of_a_disk():
    cube = Obstacle(polygon=[[-1, -1], [1, -1], [1, 1], [-1, 1]])
    pillar = Obstacle(cylinder=Cylinder([5.0, 0.0], 0.5))
    obstacles = ObstacleSet([cube, pillar])
    clearance = obstacles.clearance([[3.0, 0.0], [1.6, 0.0], [0.0, 0.0]], radius=0.6)
    # nearest: the pillar (1.5 m) for the first point, the cube for the others.
    np.testing.assert_allclose(clearance, [0.9, 0.0, -1.6], atol=1e-12)


def test_no_obstacles_means_infinite_clearance():
    assert ObstacleSet([]).clearance([[0.0, 0.0]], 0.5)[0] == np.inf


@pytest.mark.parametrize("point, expected", [([0.0, 0.0], -1.0), ([1.0, 0.5], 0.0),
                                             ([3.0, 0.0], 2.0)])
def test_polygon_sign(point, expected):
    square = ObstacleSet([Obstacle(polygon=[[-1, -1], [1, -1], [1, 1], [-1, 1]])])
    assert square.signed_distance([point])[0, 0] == pytest.approx(expected)


def test_fast_paths_match_the_exact_distances(monkeypatch):
    """The governor's fast paths: prefilter, subsets, unsigned minimum, one-point
    distance and normal."""
    rng = np.random.default_rng(5)
    obstacles = _random_obstacles(rng, 16)
    full = ObstacleSet(obstacles)
    points = rng.uniform(-10, 10, (200, 2))
    distance, closest = full.signed_distance_and_closest(points)
    indices = [5, 0, 3, 11]
    np.testing.assert_allclose(full.subset(indices).signed_distance(points),
                               distance[:, indices], atol=1e-12)
    np.testing.assert_allclose(full.min_boundary_distance(points, indices),
                               np.abs(distance[:, indices]).min(axis=1), atol=1e-12)
    many = ObstacleSet(_random_obstacles(rng, 60))  # above PRUNE_COUNT: pruned by box
    pruned = many.min_boundary_distance(points)
    np.testing.assert_allclose(pruned, np.abs(many.signed_distance(points)).min(axis=1),
                               atol=1e-12)
    monkeypatch.setattr(geometry, "PRUNE_COUNT", len(many))
    assert np.array_equal(pruned, many.min_boundary_distance(points))  # the same numbers
    for k, (x, y) in enumerate(points[:40]):
        for i in range(len(full)):
            d, nx, ny = full.distance_and_normal_at(x, y, i)
            assert d == pytest.approx(distance[k, i], abs=1e-9)
            np.testing.assert_allclose(np.array([x, y]) - closest[k, i],
                                       abs(d) * np.sign(d) * np.array([nx, ny]), atol=1e-9)
    # near(): every obstacle within the margin of the box is listed.
    box_min, box_max, margin = np.array([-1.0, -1.0]), np.array([1.0, 0.5]), 1.5
    near = set(full.near(box_min, box_max, margin).tolist())
    probe = np.array([[x, y] for x in np.linspace(-1, 1, 21) for y in np.linspace(-1, 0.5, 16)])
    within = np.flatnonzero(np.abs(full.signed_distance(probe)).min(axis=0) < margin)
    assert set(within.tolist()) <= near


def test_the_box_distance_bounds_the_segment_distance_from_below():
    """box_distance of a segment's bounding box, less BOX_SLACK, is at most the
    segment's exact distance as computed (the navigation field's clear_way skips the
    exact distance on it): segments far, near, touching and inside."""
    rng = np.random.default_rng(17)
    for _ in range(30):
        obstacles = ObstacleSet(_random_obstacles(rng, 10))
        for _ in range(40):
            a = rng.uniform(-9, 9, 2)
            b = a + rng.normal(0, rng.choice([0.1, 2.0, 8.0]), 2)
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            for i in range(len(obstacles)):
                bound = obstacles.box_distance(i, lo, hi) - geometry.BOX_SLACK
                assert bound <= obstacles.segment_distance(*a, *b, i)


def test_min_signed_distance_is_the_subsets_signed_distance():
    # The same numbers as the array code, not only close ones: the governor's and the
    # LiDAR's inside tests use it in place of subset(...).signed_distance(...).min().
    for seed in range(40):
        rng = np.random.default_rng(seed)
        obstacles = ObstacleSet(_random_obstacles(rng, 14))
        for _ in range(40):
            point = rng.uniform(-9, 9, 2)
            indices = obstacles.containing_boxes(point)
            if not len(indices) or rng.random() < 0.5:
                indices = rng.choice(len(obstacles), rng.integers(1, len(obstacles) + 1),
                                     replace=False)
            expected = obstacles.subset(indices).signed_distance([point]).min()
            assert obstacles.min_signed_distance(point, indices) == expected


def test_signed_distances_at_a_point_are_the_arrays_numbers():
    # Bit for bit: the navigation field takes its goal clearances from them in place
    # of signed_distance([goal])[0].
    for seed in range(40):
        rng = np.random.default_rng(seed)
        obstacles = ObstacleSet(_random_obstacles(rng, int(rng.integers(1, 40))))
        for _ in range(20):
            point = rng.uniform(-9, 9, 2)
            indices = rng.permutation(len(obstacles))
            expected = obstacles.signed_distance([point])[0, indices].tolist()
            assert obstacles.signed_distances_at(point, indices) == expected
    assert ObstacleSet([]).signed_distances_at((0.0, 0.0), range(0)) == []


def test_strictly_inside_is_the_signed_distance_sign_off_the_boundaries():
    for seed in range(40):
        rng = np.random.default_rng(seed)
        obstacles = ObstacleSet(_random_obstacles(rng, 14))
        points = rng.uniform(-9, 9, (100, 2))
        indices = rng.choice(len(obstacles), rng.integers(1, len(obstacles) + 1),
                             replace=False)
        expected = obstacles.subset(indices).signed_distance(points).min(axis=1) <= 0.0
        assert np.array_equal(obstacles.strictly_inside(points, indices), expected)


def test_the_compiled_boundary_distance_is_the_numpy_one(monkeypatch):
    """min_boundary_distance with Numba (drake_nav.kernels) gives numpy's numbers bit
    for bit: random sets of cylinders and polygons, every selection size up to the
    boxes' pruning, points near and far (and a NaN point: NaN in both)."""
    pytest.importorskip("numba")
    from drake_nav import kernels

    compiled = kernels.boundary_distance
    rng = np.random.default_rng(11)
    checked = 0
    for trial in range(60):
        world = ObstacleSet(_random_obstacles(rng, count=int(rng.integers(1, 14))))
        points = rng.uniform(-10, 10, (int(rng.integers(1, 45)), 2))
        if trial % 10 == 0:
            points[0] = np.nan
        for indices in (None, rng.choice(len(world), int(rng.integers(1, len(world) + 1)),
                                         replace=False)):
            monkeypatch.setattr(kernels, "boundary_distance", compiled)
            fast = world.min_boundary_distance(points, indices)
            monkeypatch.setattr(kernels, "boundary_distance", None)
            slow = world.min_boundary_distance(points, indices)
            np.testing.assert_array_equal(fast, slow)
            checked += 1
    assert checked == 120


def test_the_compiled_pruning_by_boxes_is_numpys(monkeypatch):
    """min_boundary_distance of more than PRUNE_COUNT polygons with Numba
    (kernels.pruned_boundary_distance) gives the numpy pruning's numbers bit for bit,
    with and without cylinders among them, points in boxes and far off, a NaN point."""
    pytest.importorskip("numba")
    from drake_nav import kernels

    compiled = kernels.pruned_boundary_distance
    rng = np.random.default_rng(29)
    for trial in range(30):
        world = ObstacleSet(_random_obstacles(rng, count=int(rng.integers(20, 60))))
        points = rng.uniform(-10, 10, (int(rng.integers(1, 60)), 2))
        if trial % 5 == 0:
            points[-1] = np.nan
        polygons = np.flatnonzero([o.polygon is not None for o in world.obstacles])
        for indices in (None, polygons, rng.permutation(len(world))[:20]):
            assert world._selection(indices)[3] is not None  # pruned by box
            answers = []
            for kernel in (compiled, None):
                monkeypatch.setattr(kernels, "pruned_boundary_distance", kernel)
                answers.append(world.min_boundary_distance(points, indices))
            np.testing.assert_array_equal(*answers)


def test_the_compiled_box_prefilter_is_numpys(monkeypatch):
    """near and containing_boxes with Numba give numpy's indices (and dtype)."""
    pytest.importorskip("numba")
    from drake_nav import kernels

    compiled = kernels.boxes_near
    rng = np.random.default_rng(13)
    for trial in range(100):
        world = ObstacleSet(_random_obstacles(rng, count=int(rng.integers(0, 14))))
        lo = rng.uniform(-10, 10, 2)
        if len(world) and trial % 2:  # on a box's corner: the comparisons' equality
            lo = world.boxes[rng.integers(len(world)), [[0, 1], [2, 3], [0, 3]][trial % 3]]
        hi = lo + rng.uniform(0, 4, 2) * (trial % 3 > 0)
        margin = rng.choice([0.0, 0.5, 3.0])
        answers = []
        for kernel in (compiled, None):
            monkeypatch.setattr(kernels, "boxes_near", kernel)
            answers.append((world.near(lo, hi, margin), world.containing_boxes(lo)))
        for fast, slow in zip(*answers):
            assert fast.dtype == slow.dtype
            np.testing.assert_array_equal(fast, slow)


def _probe_points(rng, world):
    """Points [x, y] anywhere in the world, on polygons' vertices and on their edges."""
    points = rng.uniform(-9, 9, (30, 2)).tolist()
    for o in world.obstacles:
        if o.polygon is not None:
            a, b = np.asarray(o.polygon[:2], float)
            points += [a.tolist(), (0.5 * (a + b)).tolist()]
    return points


def _normals(world, x, y):
    return [c for i in range(len(world)) for c in world.distance_and_normal_at(x, y, i)]


def _signed(world, x, y):
    return world.signed_distances_at((x, y), range(len(world)))


@pytest.mark.parametrize("name, query", [("polygon_normal", _normals),
                                         ("polygon_distance", _signed)])
def test_the_compiled_scalar_distances_are_the_python_ones(monkeypatch, name, query):
    """distance_and_normal_at (drake_nav.kernels.polygon_normal) and
    signed_distances_at (polygon_distance) with Numba give the Python loops' numbers
    bit for bit: points near and far, inside, on vertices and on edges."""
    pytest.importorskip("numba")
    from drake_nav import kernels

    compiled = getattr(kernels, name)
    rng = np.random.default_rng(19)
    checked = 0
    for _ in range(40):
        world = ObstacleSet(_random_obstacles(rng, 12))
        for x, y in _probe_points(rng, world):
            answers = []
            for kernel in (compiled, None):
                monkeypatch.setattr(kernels, name, kernel)
                answers.append(query(world, x, y))
            assert answers[0] == answers[1]
            assert all(type(c) is float for c in answers[0] + answers[1])
            checked += len(world)
    assert checked > 5000
