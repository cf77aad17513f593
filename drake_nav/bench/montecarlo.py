"""Monte Carlo safety campaign: random construction sites, sparse poses, a lagged base.

Each run is a :func:`~drake_nav.sitegen.random_construction_site` (seeded by the run's
index and ``--seed``): walls, containers, pallets and columns, a start and a goal with a
path, and one unmodelled bucket on that path; half the 60 Hz pose measurements are lost
(2 cm, 0.02 rad of noise), and the robot is the realistic plant (velocity lag and
acceleration limits). Counts successes, collisions, violated constraints and timeouts,
and each run's ``outcome`` among the sites with a route in the true map
(``route_exists``: ``reached`` is right there) and among the others (``blocked``).

``--sweep FILE.yaml`` (:mod:`drake_nav.bench.sweep`) crosses parameter values (sensor,
plant, robot model, ...) with the ``--runs`` seeds; the runs go to a Dask cluster and
stream to ``--results`` (:mod:`drake_nav.bench.campaign`).
"""

import dataclasses as dc

import numpy as np

from drake_nav import options
from drake_nav.bench import campaign, sweep
from drake_nav.errors import InputError


def add_arguments(parser) -> None:
    parser.add_argument("--runs", type=int, default=200, help="seeds (per sweep combination)")
    parser.add_argument("--method", default="veshp+erg")
    parser.add_argument("--seed", type=int, default=0, help="first site's seed")
    parser.add_argument("--sweep", default=None, metavar="FILE.yaml",
                        help="parameter values to cross with the seeds (docs/campaigns.md)")
    parser.add_argument("--time-limit", type=options.argument(options.check_seconds),
                        default=None, help="simulated seconds per run (default: the site's)")
    parser.add_argument("--profile", default=None,
                        help="the governor's parameter profile (default fast; paper)")
    campaign.add_arguments(parser)


def run(args) -> dict:
    from diagrams import parse_method

    from drake_nav.governor.parameters import DEFAULT_PROFILE, load_profile

    parse_method(args.method)
    profile = args.profile or DEFAULT_PROFILE
    load_profile(profile, "--profile")
    if args.runs < 1:
        raise InputError(f"must be at least 1, got {args.runs}", field="--runs")
    values = sweep.load_sweep(args.sweep) if args.sweep is not None else {}
    time_limit = args.time_limit
    runs = []
    fixed = {} if "profile" in values or args.profile is None else {"profile": profile}
    for params in sweep.combinations(values):
        params = {**fixed, **params}
        for k in range(args.runs):
            seed = args.seed + k
            identity = {"method": args.method, "seed": seed, "time_limit": time_limit,
                        **params}
            runs.append(campaign.Run(identity, {"seed": seed, "method": args.method,
                                                "time_limit": time_limit, **params}))
    rows = campaign.run_campaign(run_site, runs, args, "montecarlo")
    done = campaign.ok_rows(rows)
    counts = {key: int(sum(row[key] for row in done))
              for key in ("success", "collision", "violation", "timeout", "stuck")}
    ratios = [row["time_ratio"] for row in rows if row["success"] and row["time_ratio"]]
    return {"method": args.method, "profile": profile, "runs": len(rows), **counts,
            "time_ratio_median": float(np.median(ratios)) if ratios else None,
            "success_rate": counts["success"] / len(rows),
            **outcome_counts(done),
            "constraint_violations": int(sum(row["constraint_violations"] for row in done)),
            "min_clearance_m": float(np.min([row["min_clearance_m"] for row in done]))
            if done else None,
            "errors": len(rows) - len(done), "sweep": values, "sites": rows}


OUTCOMES = ("reached", "blocked", "stuck", "timeout", "collision")


def outcome_counts(rows) -> dict:
    """``outcomes``: how many runs ended in each outcome (docs/perception.md); ``with_route``
    and ``without_route``: the same among the runs whose site has a route in the true
    map (:func:`~drake_nav.sitegen.route_exists`: there the right outcome is
    ``reached``) and among the others (``blocked``); ``reached_rate_with_route`` and
    ``blocked_rate_without_route`` (None without such runs)."""
    def count(selected):
        return {o: int(sum(row.get("outcome") == o for row in selected)) for o in OUTCOMES}
    with_route = [row for row in rows if row.get("route_exists")]
    without = [row for row in rows if not row.get("route_exists")]
    return {"outcomes": count(rows), "with_route": count(with_route),
            "without_route": count(without),
            "reached_rate_with_route": (count(with_route)["reached"] / len(with_route)
                                        if with_route else None),
            "blocked_rate_without_route": (count(without)["blocked"] / len(without)
                                           if without else None)}


def run_site(seed: int, method: str, time_limit=None, **params) -> dict:
    """One random site, with a sweep's ``params`` applied: a row of the JSON (every
    field of the run's summary, and the campaign's own)."""
    from drake_nav.simulation import simulate
    from drake_nav.sitegen import random_construction_site, route_exists

    site, sensor, keywords = sweep.split(params)
    scenario = random_construction_site(seed, **site)
    if sensor:
        scenario = dc.replace(scenario, sensor=dc.replace(scenario.sensor, **sensor))
    keywords = {"plant": "realistic", **keywords}
    result = simulate(scenario, method, seed=seed, time_limit=time_limit, **keywords)
    summary = result.summary
    violation = summary["constraint_violations"] > 0
    success = summary["reached_goal"] and not violation
    return {
        **summary,
        "seed": seed,
        "outcome": summary["outcome"],
        # Whether the true map has a route (the right outcome is then ``reached``,
        # else ``blocked``).
        "route_exists": bool(route_exists(scenario)),
        "success": success,
        "collision": summary["collision"],
        "violation": violation,
        "timeout": not summary["reached_goal"],
        "stuck": result.stuck,  # the governor stopped the run (safe, at rest)
        "constraint_violations": summary["constraint_violations"],
        "time_s": summary["time_s"],
        "t_bound_s": summary["t_bound_s"],
        "time_ratio": summary["time_ratio"],
        "path_length_m": summary["path_length_m"],
        "planned_length_m": summary["planned_length_m"],
        "min_clearance_m": summary["min_clearance_m"],
        "max_estimation_error_m": summary["max_estimation_error_m"],
    }
