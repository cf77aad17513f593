"""Mission time against the time-optimal bound: governed (fast and paper profiles) vs NMPC.

Runs ``construction_site`` and ``--sites`` random construction sites of the Monte Carlo
campaign (:func:`~drake_nav.sitegen.random_construction_site`, seeds ``--seed`` …;
sparse noisy poses) with ``veshp+erg`` under each profile of ``--profiles`` and with
``veshp+nmpc``, on both plants (``kinematic`` and ``realistic``), side by side in one
run. By default the governor knows every obstacle from t = 0 (``--perception oracle``,
as in the paper); ``--perception lidar`` runs the default stack, which senses the
unmodelled obstacles and replans round them (and so does NMPC's planner). A row per
run: ``perception``, ``outcome``, ``time_s``, ``t_bound_s`` (the time-optimal bound
along the executed planned path, :mod:`drake_nav.time_bound`), ``time_ratio``,
``collisions``, ``violations`` (logged samples that break a constraint),
``update_ms_median`` (the controller's per-step wall time) and ``wall_time_s``.
``summary``: per method, profile and plant, the number of runs, failures, collisions
and violations, the median ``time_ratio`` over the random sites it reached, and ``vs_nmpc``: its
median over the sites that ``veshp+nmpc`` reached too (``paired_sites``) over
NMPC's median there, on the same plant, and ``vs_nmpc_time``: the median over
those sites of its mission time over NMPC's (the methods may drive different
paths, so the two ratios differ); the
construction site's time, ratio and real-time factor (simulated seconds per CPU second
of the closed loop), and the median update time. Times are wall-clock on this machine
(shared: compare the rows of one run).
"""

from __future__ import annotations

import numpy as np

from drake_nav.bench import campaign
from drake_nav.options import argument, check_count, check_seed, check_seconds

PLANTS = ("kinematic", "realistic")
ERG, NMPC = "veshp+erg", "veshp+nmpc"


def add_arguments(parser) -> None:
    parser.add_argument("--sites", type=argument(check_count, int), default=8,
                        help="random Monte Carlo sites besides construction_site (default 8)")
    parser.add_argument("--seed", type=argument(check_seed, int), default=0,
                        help="first random site's seed")
    parser.add_argument("--profiles", default="fast,paper",
                        help="comma-separated governor profiles for veshp+erg")
    parser.add_argument("--plants", default=",".join(PLANTS),
                        help="comma-separated plants (kinematic, realistic)")
    parser.add_argument("--no-nmpc", action="store_true", help="skip veshp+nmpc")
    parser.add_argument("--perception", default="oracle", choices=("oracle", "lidar"),
                        help="oracle (default): every obstacle known from t = 0, as in the "
                             "paper; lidar: the default stack, sensing and replanning")
    parser.add_argument("--time-limit", type=argument(check_seconds), default=None,
                        help="simulated seconds per run (default: each scenario's); a run "
                             "still under way then is a timeout")
    campaign.add_arguments(parser)


def run(args) -> dict:
    from drake_nav.errors import InputError
    from drake_nav.governor.parameters import load_profile

    profiles = [p for p in args.profiles.split(",") if p]
    for name in profiles:
        load_profile(name, "--profiles")
    plants = [p for p in args.plants.split(",") if p]
    for plant in plants:
        if plant not in PLANTS:
            raise InputError(f"unknown plant {plant!r} (choose from {', '.join(PLANTS)})",
                             field="--plants")
    sites = ["construction_site", *(args.seed + k for k in range(args.sites))]
    controllers = [(ERG, p) for p in profiles] + ([] if args.no_nmpc else [(NMPC, None)])
    campaign.check_options(args)
    identity = {} if args.perception == "oracle" else {"perception": args.perception}
    runs = [campaign.Run({"site": str(site), "method": method, "profile": profile,
                          "plant": plant, **identity},
                         {"site": site, "method": method, "profile": profile, "plant": plant,
                          "time_limit": args.time_limit, "perception": args.perception})
            for site in sites for plant in plants for method, profile in controllers]
    rows = campaign.ok_rows(campaign.run_campaign(run_one, runs, args, "speed"))
    return {"perception": args.perception, "rows": rows, "summary": summarize(rows),
            "sites": len(sites)}


def run_one(site, method: str, profile: str | None, plant: str,
            time_limit: float | None = None, perception: str = "oracle") -> dict:
    """One run: a row of the JSON. ``site`` is a scenario name or a random site's seed."""
    from drake_nav.scenario import load_scenario
    from drake_nav.simulation import simulate
    from drake_nav.sitegen import random_construction_site

    scenario = load_scenario(site) if isinstance(site, str) else random_construction_site(site)
    result = simulate(scenario, method, plant=plant, seed=0 if isinstance(site, str) else site,
                      perception=perception, profile=profile, time_limit=time_limit)
    s = result.summary
    log = result.controller_log
    return {
        "site": site if isinstance(site, str) else f"montecarlo:{site}",
        "method": method, "profile": profile, "plant": plant, "perception": perception,
        "outcome": s["outcome"], "time_s": round(s["time_s"], 3),
        "t_bound_s": round(s["t_bound_s"], 3),
        "time_ratio": None if s["time_ratio"] is None else round(s["time_ratio"], 4),
        "collisions": int(bool(s["collision"])),
        "violations": int(s["constraint_violations"]),
        "min_clearance_m": round(s["min_clearance_m"], 4),
        "max_abs_v": round(s["max_abs_v"], 3), "max_abs_omega": round(s["max_abs_omega"], 3),
        "update_ms_median": (None if log is None or not len(log)
                             else round(float(np.median(log[:, 0])), 4)),
        "wall_time_s": round(s["wall_time_s"], 3),
        "cpu_time_s": round(s["cpu_time_s"], 3),
    }


def _median(values):
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else None


def _realtime_factor(row) -> float | None:
    """Simulated seconds per CPU second of the run's closed loop (``Simulator.AdvanceTo``)."""
    if row is None or not row["cpu_time_s"] > 0:
        return None
    return round(row["time_s"] / row["cpu_time_s"], 2)


def summarize(rows) -> list[dict]:
    """Per (method, profile, plant): counts, medians, and the ratio to NMPC's median
    time ratio on the same random sites and plant."""
    groups = {}
    for row in rows:
        groups.setdefault((row["method"], row["profile"], row["plant"]), []).append(row)

    def random_sites(group):
        return [r for r in group if r["site"].startswith("montecarlo:")]

    out = []
    for (method, profile, plant), group in groups.items():
        site = next((r for r in group if r["site"] == "construction_site"), None)
        median = _median([r["time_ratio"] for r in random_sites(group)
                          if r["outcome"] == "reached"])
        # NMPC on the same sites: those both reached (a paired comparison).
        nmpc_rows = {r["site"]: r for r in random_sites(groups.get((NMPC, None, plant), []))
                     if r["outcome"] == "reached"}
        paired = [r for r in random_sites(group)
                  if r["outcome"] == "reached" and r["site"] in nmpc_rows]
        mine = _median([r["time_ratio"] for r in paired])
        nmpc = _median([nmpc_rows[r["site"]]["time_ratio"] for r in paired])
        by_time = _median([r["time_s"] / nmpc_rows[r["site"]]["time_s"] for r in paired
                           if nmpc_rows[r["site"]]["time_s"] > 0])
        out.append({
            "method": method, "profile": profile, "plant": plant, "runs": len(group),
            "not_reached": sum(r["outcome"] != "reached" for r in group),
            "collisions": sum(r["collisions"] for r in group),
            "violations": sum(r["violations"] for r in group),
            "construction_site_time_s": site and site["time_s"],
            "construction_site_time_ratio": site and site["time_ratio"],
            "construction_site_realtime_factor": _realtime_factor(site),
            "montecarlo_median_time_ratio": median,
            "paired_sites": len(paired),
            "vs_nmpc": None if mine is None or not nmpc else round(mine / nmpc, 4),
            "vs_nmpc_time": None if by_time is None else round(by_time, 4),
            "update_ms_median": _median([r["update_ms_median"] for r in group]),
        })
    return out
