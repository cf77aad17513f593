"""Random construction sites: seeded, valid, and solvable around the bucket."""

import math

import numpy as np
import pytest
import shapely

import dataclasses as dc

from drake_nav.geometry import ObstacleSet
from drake_nav.scenario import Cylinder, Obstacle, load_scenario
from drake_nav.sitegen import (MIN_START_GOAL, proof_planner, random_construction_site,
                               route_exists)


@pytest.fixture(scope="module")
def sites():
    return [random_construction_site(seed) for seed in range(6)]


def test_the_same_seed_gives_the_same_site(sites):
    assert random_construction_site(3) == sites[3]
    assert sites[0] != sites[1]


def test_sites_are_cluttered_and_have_one_unmodelled_bucket(sites):
    for site in sites:
        unmodelled = [o for o in site.obstacles if not o.modelled]
        assert len(unmodelled) == 1 and unmodelled[0].cylinder is not None
        names = {o.name.split("_")[0] for o in site.modelled_obstacles}
        assert {"wall", "container", "pallets"} <= names
        assert site.sensor.arrival_probability == 0.5


def test_start_and_goal_are_apart_clear_and_connected(sites):
    for site in sites:
        start, goal = site.start[:2], site.goals[0]
        assert math.dist(start, goal) >= MIN_START_GOAL
        radius = site.robot_model.radius
        assert (ObstacleSet(site.obstacles).clearance([start, goal], radius) > 0).all()
        # Reachable round the modelled obstacles (the bucket may close the way).
        path = proof_planner(site, 0.3).plan(start, goal)
        assert path.length >= math.dist(start, goal) - 1e-9


def test_the_bucket_blocks_the_planners_path(sites):
    for site in sites:
        (bucket,) = [o for o in site.obstacles if not o.modelled]
        path = proof_planner(site, 0.3).plan(site.start[:2], site.goals[0])
        distance = shapely.LineString(path.waypoints).distance(
            shapely.Point(bucket.cylinder.center))
        assert distance < 1e-6  # centred on the path: the planner drives into it
        assert np.all(np.isfinite(path.waypoints))


def test_route_exists_tells_a_bucket_that_closes_the_only_passage():
    """two_rooms has one 2.2 m doorway: a drum in it closes the way, one beside the
    straight line does not (the true map decides, unmodelled obstacles included)."""
    rooms = load_scenario("two_rooms")
    assert route_exists(rooms)
    plug = Obstacle(cylinder=Cylinder([0.0, 0.0], 0.6), modelled=False, name="plug")
    assert not route_exists(dc.replace(rooms, obstacles=rooms.obstacles + [plug]))
    assert route_exists(rooms.without_unmodelled())
