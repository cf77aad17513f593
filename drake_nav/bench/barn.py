"""BARN: the navigation benchmark's static worlds (docs/results.md), run on a Dask cluster.

Each world is a :class:`~drake_nav.barn.BarnWorld` (the Jackal, the cylinders exact for
the governor and as polygonal outer approximations for the planner). A run ends when
the true position is within the success radius of the goal (success), when the robot
touches a cylinder (collision) or at the timeout. This is a kinematic simulation: the
worlds and the rules are the challenge's, the physics (Gazebo's) are not.
"""

import math
from pathlib import Path

import numpy as np

from drake_nav.barn import barn_metric, load_barn_worlds, route_clearance
from drake_nav.bench import campaign
from drake_nav.errors import InputError


def add_arguments(parser) -> None:
    parser.add_argument("--worlds", required=True, help="a BARN worlds file (docs/results.md)")
    parser.add_argument("--method", default="veshp+erg")
    parser.add_argument("--limit", type=int, default=None, help="only the first N worlds")
    parser.add_argument("--perception", default="oracle", choices=("lidar", "oracle"),
                        help="oracle (default): the planner and governor get the world; "
                             "lidar: the challenge's rules, no map, only the laser")
    campaign.add_arguments(parser, "worlds")


def run(args) -> dict:
    from diagrams import parse_method

    parse_method(args.method)
    campaign.check_options(args)
    if args.limit is not None and args.limit < 1:
        raise InputError(f"must be at least 1, got {args.limit}", field="--limit")
    _, worlds = load_barn_worlds(args.worlds)
    name = Path(args.worlds).name
    runs = [campaign.Run({"worlds": name, "index": w.index, "method": args.method,
                          "perception": args.perception},
                         {"world": w, "method": args.method, "perception": args.perception})
            for w in worlds[:args.limit]]
    rows = campaign.run_campaign(run_world, runs, args, "barn")
    return {"method": args.method, "perception": args.perception, **summarise(rows),
            "errors": len(rows) - len(
        campaign.ok_rows(rows)), "worlds": rows}


def run_world(world, method: str, perception: str = "oracle") -> dict:
    """One world under the challenge's rules: a row of the JSON (every field of the
    run's summary, and the challenge's). ``lidar``: the robot gets no map, only its
    laser (every cylinder unmodelled); ``oracle``: the planner plans on the world."""
    from drake_nav.simulation import simulate

    scenario = world.scenario
    if perception == "lidar":
        scenario = blind(scenario)
    result = simulate(scenario, method, stop_on_collision=True, stop_when_reached=True,
                      perception=perception)
    summary = result.summary
    success = summary["reached_goal"] and not summary["collision"]
    return {
        **summary,
        "index": world.index,
        "success": success,
        "collision": summary["collision"],
        "timeout": not success and not summary["collision"],
        "time_s": summary["time_s"],
        "metric": barn_metric(success, summary["time_s"], world.reference_path_length),
        "path_length_m": summary["path_length_m"],
        "min_clearance_m": summary["min_clearance_m"],
        "wall_time_s": summary["wall_time_s"],
        "route_clearance_m": route_clearance(world.scenario),
    }


def blind(scenario):
    """The world with no map: every obstacle unmodelled (sensed only)."""
    import dataclasses as dc

    return dc.replace(scenario, obstacles=[dc.replace(o, modelled=False)
                                           for o in scenario.obstacles])


def summarise(rows) -> dict:
    """The rates and the mean metric over the worlds (a world whose run raised counts
    as neither a success nor a collision, and scores 0), and the success rate by the
    widest route's clearance in the true world (``route_clearance_m``)."""
    def mean(key, of=rows):
        return float(np.mean([row.get(key) or 0 for row in of])) if of else 0.0
    by_clearance = {}
    for lo, hi in CLEARANCE_BINS:
        within = [row for row in rows if lo <= (row.get("route_clearance_m") or 0.0) < hi]
        by_clearance[f"{lo:g}-{hi:g}"] = {"worlds": len(within),
                                          "success_rate": mean("success", within)}
    return {"success_rate": mean("success"), "collision_rate": mean("collision"),
            "timeout_rate": mean("timeout"), "mean_metric": mean("metric"),
            "by_route_clearance_m": by_clearance}


#: m: bins of the widest route's clearance (route_clearance_m) for the summary.
CLEARANCE_BINS = ((0.0, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, math.inf))
