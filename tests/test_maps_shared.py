"""The real site maps of shared/maps (issue 15, item 4): the KIT FZK-Haus IFC and the
Nav2 depot grid. Skipped when ``../shared/maps`` is not beside the repository (users
have no shared/; tests/test_maps.py covers the importers on synthetic maps).

Paths are checked against the source data independently of the planner
(:mod:`drake_nav.bench.site_maps`): each segment keeps the robot's radius from the
IFC elements' section polygons, or from the grid's non-free cells read straight from
the image. ``drake-nav bench site_maps`` runs more pairs and simulations."""

import time

import pytest

from drake_nav import MODELS_DIR
from drake_nav.bench import site_maps

MAPS = MODELS_DIR.parent.parent / "shared" / "maps"
HOUSE = MAPS / "AC20-FZK-Haus.ifc"
DEPOT = MAPS / "depot.yaml"
pytestmark = pytest.mark.skipif(not (HOUSE.is_file() and DEPOT.is_file()),
                                reason="shared/maps is not beside the repo")


@pytest.fixture(scope="module")
def house():
    return site_maps.house_plans(HOUSE, "Erdgeschoss", 0.3, robot="jackal")


@pytest.fixture(scope="module")
def depot():
    return site_maps.grid_plans(DEPOT, pairs=12, seed=0, robot="husky_a200")


@pytest.mark.parametrize("load", ["grid", "ifc"])
def test_import_takes_at_most_5_s(load):
    """CPU time, the machine's share of which varies (wall time is reported by the
    bench)."""
    from drake_nav.maps.ifc import load_ifc
    from drake_nav.maps.occupancy_grid import load_occupancy_grid

    started = time.process_time()
    if load == "grid":
        assert load_occupancy_grid(DEPOT).polygons
    else:
        assert load_ifc(HOUSE, "Erdgeschoss", 0.3).polygons
    assert time.process_time() - started <= 5.0


def test_jackal_plans_between_the_rooms_of_the_ground_storey(house):
    report = house.report()
    assert report["pairs"] == 15  # six rooms on the ground storey (the gallery is upstairs)
    assert report["planned"] >= 1 and report["all_admissible"]
    for row in report["rows"]:
        assert "length_m" in row or row.get("why"), row


def test_the_husky_does_not_fit_through_the_houses_doors():
    report = site_maps.house_plans(HOUSE, "Erdgeschoss", 0.3, robot="husky_a200").report()
    unreachable = [r for r in report["rows"] if "error" in r]
    assert unreachable and report["all_admissible"]
    assert all("narrower than the robot (1.200 m)" in r["why"] for r in unreachable)


def test_husky_plans_between_random_points_of_the_depot(depot):
    report = depot.report()
    assert report["planned"] == report["pairs"] == 12
    assert report["all_admissible"], [r for r in report["rows"] if not r.get("admissible")]


@pytest.mark.parametrize("site", ["house", "depot"])
def test_veshp_erg_drives_on_the_imported_maps(site, house, depot):
    plans = house if site == "house" else depot
    pairs = plans.roomy_pairs()
    if site == "depot":  # two of the shorter ones: a depot run is ~100 s of CPU
        pairs = sorted(pairs, key=lambda p: sum((a - b) ** 2 for a, b in zip(*p)))[:2]
    for row in site_maps.simulate_pairs(plans.scenario, pairs[:2]):
        assert row["reached_goal"] and not row["collision"], row
        assert row["constraint_violations"] == 0, row
