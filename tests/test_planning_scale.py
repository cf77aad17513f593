"""The large-map code path (docs/design.md, "Scale"): no all-pairs table (a query searches
the graph), visibility polygons against the edges near each node. Forced on small maps
here (``DENSE_MAX_NODES`` 0, a first reach of one vertex spacing, so that every node is
refined several times) and checked against the brute force; the memory of the static
graph grows sub-quadratically with the map."""

import numpy as np
import pytest

from drake_nav.bench.maps import random_convex_polygons, random_queries, random_rectangles
from drake_nav.planning import NoPathError, VeshpPlanner, search, static_graph
from drake_nav.planning import visibility_sweep as sweep
from planning_helpers import assert_clear_of, assert_same_length, brute_force, brute_force_length
from test_planning_replan import check_against_rebuild, random_detections

SIZE = 20.0
MAPS = {
    "convex": lambda seed: random_convex_polygons(18, seed, SIZE),
    "rotated_rectangles": lambda seed: random_rectangles(18, seed, SIZE),
    "touching": lambda seed: random_rectangles(18, seed, SIZE, touching=True),
}
METHODS = ["astar", "ellipse"] if search._astar is not None else ["ellipse"]


@pytest.fixture
def large_map_path(monkeypatch):
    monkeypatch.setattr(static_graph, "DENSE_MAX_NODES", 0)
    monkeypatch.setattr(sweep, "REACH_SPACINGS", 1.0)


def _length(planner, start, goal):
    try:
        return planner.plan(start, goal).length
    except NoPathError:
        return float("inf")


@pytest.mark.parametrize("radius", [0.0, 0.35])
@pytest.mark.parametrize("kind", sorted(MAPS))
@pytest.mark.parametrize("seed", [0, 1])
def test_the_search_equals_the_brute_force(large_map_path, kind, seed, radius):
    obstacles = MAPS[kind](seed)
    planner = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], radius)
    assert not planner.graph.dense
    reference = brute_force(planner)
    for start, goal in random_queries(12, seed + 50, obstacles, SIZE, clearance=radius + 0.05):
        expected = brute_force_length(reference, planner, start, goal)
        assert_same_length(_length(planner, start, goal), expected)
        s, g = start - planner.free_space.origin, goal - planner.free_space.origin
        (from_s, ds), (to_g, dg) = planner._query.dynamic_edges(complex(*s), complex(*g))
        lengths = [planner.graph.search.shortest(s, g, from_s, ds, to_g, dg, method=m)
                   for m in METHODS]  # each search on its own (no direct segment here)
        lengths = [np.inf if r is None else r[1] for r in lengths]
        if not planner.free_space.segment_admissible(s, g):
            for length in lengths:
                assert_same_length(length, expected)
    path = planner.plan(*random_queries(1, seed, obstacles, SIZE, clearance=radius + 0.05)[0])
    assert_clear_of(path, obstacles, [0, 0], [SIZE, SIZE], radius)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_visibility_polygons_do_not_depend_on_the_first_reach(monkeypatch, seed):
    obstacles = random_rectangles(18, seed, SIZE, touching=True)
    built = {}
    for reach in (0.5, 1e9):
        monkeypatch.setattr(sweep, "REACH_SPACINGS", reach)
        built[reach] = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], 0.2).graph
    near, whole = built[0.5], built[1e9]
    for name in ("starts", "angles", "edges"):
        assert np.array_equal(getattr(near.visibility, name), getattr(whole.visibility, name))
    assert np.array_equal(near.edge_i, whole.edge_i)
    assert np.array_equal(near.edge_j, whole.edge_j)


def test_a_closed_off_goal_has_no_path(large_map_path):
    ring = [[[4, 4], [16, 4], [16, 5], [4, 5]], [[4, 15], [16, 15], [16, 16], [4, 16]],
            [[4, 5], [5, 5], [5, 15], [4, 15]], [[15, 5], [16, 5], [16, 15], [15, 15]]]
    planner = VeshpPlanner.build(ring + random_convex_polygons(6, 3, 3.5), [0, 0],
                                 [SIZE, SIZE])
    with pytest.raises(NoPathError):
        planner.plan([18.0, 18.0], [10.0, 10.0])
    assert planner.plan([18.0, 2.0], [2.0, 18.0]).length > np.hypot(16, 16)


@pytest.mark.parametrize("seed", [0, 1])
def test_replanning_on_the_large_map_path(large_map_path, seed):
    obstacles = random_convex_polygons(18, seed, SIZE)
    detections = random_detections(np.random.default_rng(100 + seed), 3)
    queries = random_queries(10, seed + 50, obstacles, SIZE, clearance=0.05)
    assert check_against_rebuild(obstacles, detections, 0.0, queries) > 0


def test_a_saved_planner_without_the_table_loads(large_map_path, tmp_path):
    obstacles = random_rectangles(15, 5, SIZE)
    planner = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], 0.3)
    planner.save(tmp_path / "site.npz")
    loaded = VeshpPlanner.load(tmp_path / "site.npz")
    assert not loaded.graph.dense
    for start, goal in random_queries(10, 6, obstacles, SIZE, clearance=0.35):
        assert np.array_equal(loaded.plan(start, goal).waypoints,
                              planner.plan(start, goal).waypoints)


def test_the_static_graph_grows_sub_quadratically(large_map_path):
    """Bytes of the stored arrays at two map sizes of the same density: about linear
    (the all-pairs table alone would grow as the square)."""
    sizes, nodes = [], []
    for count in (40, 160):
        side = SIZE * np.sqrt(count / 120)
        graph = VeshpPlanner.build(random_convex_polygons(count, 0, side), [0, 0],
                                   [side, side]).graph
        sizes.append(graph.nbytes())
        nodes.append(len(graph.nodes))
    exponent = np.log(sizes[1] / sizes[0]) / np.log(nodes[1] / nodes[0])
    assert exponent < 1.4, (sizes, nodes)
