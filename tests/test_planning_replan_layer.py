"""The dynamic layer's shortcuts against the plain computations they replace: F' from
the rings a detection meets against the difference of all of F, the layer's A*
against scipy's Dijkstra, and the segment test against the complement of the
detections."""

import numpy as np
import pytest
import shapely
from scipy.sparse.csgraph import dijkstra

from drake_nav.bench.maps import random_convex_polygons
from drake_nav.planning import NoPathError, PlanningError, VeshpPlanner
from drake_nav.planning.dynamic_layer import _full_layer_space, _local_layer_space
from drake_nav.planning.inflation import inflate_obstacle
from drake_nav.scenario import Cylinder, Obstacle, load_scenario
from test_planning_replan import SIZE


def _planners():
    yield VeshpPlanner.from_scenario(load_scenario("construction_site"))
    for seed, radius in ((1, 0.0), (2, 0.3), (3, 0.6)):
        yield VeshpPlanner.build(random_convex_polygons(12, seed, SIZE), [0, 0], [SIZE, SIZE],
                                 radius)


def _detections(planner, rng, count):
    """Disks and convex polygons (0.2-1.2 m) anywhere in the workspace, half of them
    centred on vertices of F (on the modelled obstacles and the walls)."""
    space = planner.free_space
    centers = np.concatenate((
        rng.uniform(space.lo, space.hi, (count // 2, 2)),
        space.vertices[rng.integers(0, len(space.vertices), count - count // 2)]))
    found = []
    for center in centers + space.origin:
        size = rng.uniform(0.2, 1.2)
        if rng.random() < 0.5:
            found.append(Obstacle(cylinder=Cylinder(center.tolist(), size / 2)))
        else:
            points = center + rng.uniform(-size / 2, size / 2, (6, 2))
            hull = shapely.MultiPoint(points).convex_hull
            found.append(Obstacle(polygon=np.asarray(hull.exterior.coords)[:-1].tolist()))
    return found


def _edges(vertices, nxt):
    """The directed edges of the rings as a set of coordinate pairs."""
    return {(tuple(a), tuple(b)) for a, b in zip(vertices.tolist(), vertices[nxt].tolist())}


def test_local_layer_space_equals_the_full_difference():
    rng = np.random.default_rng(5)
    local = full = 0
    for planner in _planners():
        space = planner.free_space
        for detection in _detections(planner, rng, 30):
            blocked = inflate_obstacle(detection, space.radius, space.origin,
                                       len(space.inflated), planner.arc_step)
            fast = _local_layer_space(space, [blocked], ["d"], blocked)
            if fast is None:
                full += 1
                continue
            local += 1
            layer, _ = fast
            reference, _ = _full_layer_space(space, [blocked], ["d"], blocked)
            # The same rings (up to their order and first vertex), oriented the same way.
            assert _edges(layer.vertices, layer.next) == _edges(reference.vertices,
                                                                reference.next)
            assert _edges(layer.vertices, layer.prev) == _edges(reference.vertices,
                                                                reference.prev)
            assert layer.region.equals(reference.region)
            assert len(layer.parts) == len(reference.parts) == 1
    assert local > 50, (local, full)


def test_a_detection_that_splits_the_free_space_takes_the_full_difference():
    planner = VeshpPlanner.build([[[4, 0], [6, 0], [6, 9], [4, 9]]], [0, 0], [10, 10])
    space = planner.free_space
    closing = Obstacle(cylinder=Cylinder([5, 9.5], 0.6))
    blocked = inflate_obstacle(closing, 0.0, space.origin, 1, planner.arc_step)
    assert _local_layer_space(space, [blocked], ["d"], blocked) is None
    layer = planner.with_obstacles([closing]).layer
    assert len(layer.space.parts) == 2
    aside = Obstacle(cylinder=Cylinder([5, 9.3], 0.2))  # merges with the obstacle only
    blocked = inflate_obstacle(aside, 0.0, space.origin, 1, planner.arc_step)
    assert _local_layer_space(space, [blocked], ["d"], blocked) is not None


def test_layer_search_equals_dijkstra():
    rng = np.random.default_rng(6)
    compared = no_path = 0
    for planner in _planners():
        space = planner.free_space
        lo, hi = space.lo + space.origin, space.hi + space.origin
        for detection in _detections(planner, rng, 12):
            dynamic = planner.with_obstacles([detection])
            for _ in range(6):
                s, g = rng.uniform(lo, hi, (2, 2)) - space.origin
                try:
                    s = dynamic._admitted(s, "start")
                    g = dynamic._admitted(g, "goal")
                except PlanningError:  # a point in an obstacle: not this test's business
                    continue
                (from_s, ds), (to_g, dg) = planner._query.dynamic_edges(complex(*s),
                                                                         complex(*g))
                (sn, sd), (gn, gd) = dynamic._point_edges(s, from_s, ds, g, to_g, dg)
                bound = dynamic._heuristic(g)
                chain, length = dynamic.layer.search(sn, sd, gn, gd, bound)
                expected_chain, expected = dynamic._dijkstra(sn, sd, gn, gd)
                if expected_chain is None:
                    assert chain is None and length == np.inf
                    no_path += 1
                    continue
                assert length == pytest.approx(expected, rel=1e-12, abs=0)
                # The chain is a path of the layer's graph of that length.
                nodes = dynamic.layer.nodes[chain]
                edges = {tuple(e) for e in dynamic.layer.edges.tolist()}
                assert all((a, b) in edges or (b, a) in edges
                           for a, b in zip(chain[:-1], chain[1:]))
                first = sd[sn == chain[0]].min()
                last = gd[gn == chain[-1]].min()
                walked = first + np.hypot(*np.diff(nodes, axis=0).T).sum() + last
                assert walked == pytest.approx(length, rel=1e-12)
                # The bound is a lower bound of every node's distance to g in the graph.
                to_goal = dijkstra(dynamic.layer.graph_with_source(gn, gd), directed=False,
                                   indices=len(dynamic.layer.nodes))[:-1]
                assert np.all(np.asarray(bound) <= to_goal * (1 + 1e-12))
                compared += 1
    assert compared > 100, compared


def test_a_detection_that_closes_every_path_raises():
    planner = VeshpPlanner.build([[[4, 0], [6, 0], [6, 9], [4, 9]]], [0, 0], [10, 10])
    closing = Obstacle(cylinder=Cylinder([5, 9.5], 0.6))
    with pytest.raises(NoPathError):
        planner.with_obstacles([closing]).plan([1, 5], [9, 5])


def test_segments_avoid_the_detections_as_their_complement_says():
    rng = np.random.default_rng(7)
    checked = 0
    for planner in _planners():
        space = planner.free_space
        for detection in _detections(planner, rng, 8):
            layer = planner.with_obstacles([detection]).layer
            outside = shapely.box(*(space.lo - 1), *(space.hi + 1)).difference(layer.blocked)
            fresh = layer.nodes[~layer.clean]
            ends = np.concatenate((fresh, layer.nodes[rng.integers(0, len(layer.nodes), 20)],
                                   rng.uniform(space.lo, space.hi, (20, 2))))
            p = ends[rng.integers(0, len(ends), 200)]
            q = ends[rng.integers(0, len(ends), 200)]
            q[:10] = p[:10]  # zero length: points
            got = layer.avoids_added(p, q)
            lines = shapely.linestrings(np.stack((p, q), axis=1))
            same = np.all(p == q, axis=1)
            lines[same] = shapely.points(p[same])
            np.testing.assert_array_equal(got, shapely.covers(outside, lines))
            checked += 1
    assert checked > 20
