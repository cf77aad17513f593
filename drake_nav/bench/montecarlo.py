"""Monte Carlo safety campaign: random construction sites, sparse poses, a lagged base.

Each run is a :func:`~drake_nav.sitegen.random_construction_site` (seeded by the run's
index and ``--seed``): walls, containers, pallets and columns, a start and a goal with a
path, and one unmodelled bucket on that path; half the 60 Hz pose measurements are lost
(2 cm, 0.02 rad of noise), and the robot is the realistic plant (velocity lag and
acceleration limits). Counts successes, collisions, violated constraints and timeouts.
"""

import numpy as np

from drake_nav.bench.parallel import default_jobs, map_parallel
from drake_nav.errors import InputError


def add_arguments(parser) -> None:
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--method", default="veshp+erg")
    parser.add_argument("--seed", type=int, default=0, help="first site's seed")
    parser.add_argument("--profile", default=None,
                        help="the governor's parameter profile (default fast; paper)")
    parser.add_argument("--jobs", type=int, default=default_jobs(),
                        help="runs simulated at once (default: one per core)")


def run(args) -> dict:
    from diagrams import parse_method

    from drake_nav.governor.parameters import DEFAULT_PROFILE, load_profile

    parse_method(args.method)
    profile = args.profile or DEFAULT_PROFILE
    load_profile(profile, "--profile")
    if args.runs < 1:
        raise InputError(f"must be at least 1, got {args.runs}", field="--runs")
    rows = map_parallel(run_site, [(args.seed + k, args.method, profile)
                                   for k in range(args.runs)],
                        args.jobs, "montecarlo")
    counts = {key: int(sum(row[key] for row in rows))
              for key in ("success", "collision", "violation", "timeout", "stuck")}
    ratios = [row["time_ratio"] for row in rows if row["success"] and row["time_ratio"]]
    return {"method": args.method, "profile": profile, "runs": len(rows), **counts,
            "time_ratio_median": float(np.median(ratios)) if ratios else None,
            "success_rate": counts["success"] / len(rows),
            "constraint_violations": int(sum(row["constraint_violations"] for row in rows)),
            "min_clearance_m": float(np.min([row["min_clearance_m"] for row in rows])),
            "sites": rows}


def run_site(seed: int, method: str, profile: str | None = None) -> dict:
    """One random site: a row of the JSON."""
    from drake_nav.simulation import simulate
    from drake_nav.sitegen import random_construction_site

    result = simulate(random_construction_site(seed), method, plant="realistic", seed=seed,
                      profile=profile)
    summary = result.summary
    violation = summary["constraint_violations"] > 0
    success = summary["reached_goal"] and not violation
    return {
        "seed": seed,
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
