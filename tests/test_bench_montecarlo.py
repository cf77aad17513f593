"""The Monte Carlo campaign: one random site run as the benchmark runs it, and its
typed errors."""

import math
from argparse import Namespace

import pytest

from drake_nav.bench.montecarlo import run, run_site
from drake_nav.errors import InputError


def test_one_site_is_run_on_the_realistic_plant_and_scored():
    row = run_site(2, "veshp+erg")
    assert row["seed"] == 2
    assert not row["collision"] and not row["violation"] and row["constraint_violations"] == 0
    assert row["success"] == (not row["timeout"]) and row["success"], row
    assert not row["stuck"] and row["min_clearance_m"] > 0
    assert row["outcome"] == "reached" and row["route_exists"] is True
    # The robot drove to the goal: at least the straight distance (the planned
    # length sums every path planned, replans included: the bucket is sensed now).
    from drake_nav.sitegen import random_construction_site

    site = random_construction_site(2)
    assert row["path_length_m"] >= 0.99 * math.dist(site.start[:2], site.goals[0])


@pytest.mark.parametrize("change, field", [({"runs": 0}, "--runs"),
                                           ({"method": "teleport"}, "--method"),
                                           ({"jobs": 0}, "--jobs"),
                                           ({"resume": True}, "--resume")])
def test_bad_options_are_typed_errors(change, field):
    args = Namespace(**{"runs": 1, "method": "veshp+erg", "seed": 0, "jobs": 1, "sweep": None,
                        "time_limit": None, "scheduler": None, "results": None, "profile": None,
                        "resume": False, **change})
    with pytest.raises(InputError, match=field):
        run(args)


def test_outcomes_are_counted_among_the_sites_with_and_without_a_route():
    """``reached`` is right where the true map has a route, ``blocked`` where it has
    none: each is counted among its own sites."""
    from drake_nav.bench.montecarlo import outcome_counts

    rows = [{"outcome": "reached", "route_exists": True},
            {"outcome": "stuck", "route_exists": True},
            {"outcome": "blocked", "route_exists": False},
            {"outcome": "timeout", "route_exists": False}]
    counts = outcome_counts(rows)
    assert counts["outcomes"] == {"reached": 1, "blocked": 1, "stuck": 1, "timeout": 1,
                                  "collision": 0}
    assert counts["with_route"]["reached"] == 1 and counts["with_route"]["stuck"] == 1
    assert counts["without_route"]["blocked"] == 1
    assert counts["reached_rate_with_route"] == 0.5
    assert counts["blocked_rate_without_route"] == 0.5
    assert outcome_counts([])["reached_rate_with_route"] is None
