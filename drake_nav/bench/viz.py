"""The cost of watching: a simulation with the Meshcat drawer (recording a replay) against
the same simulation without it, run alternately in one process."""

from __future__ import annotations

import statistics
import sys
import time

from tqdm import tqdm

from diagrams import METHODS
from drake_nav.options import argument, check_count
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate
from drake_nav.visualization.meshcat_view import start_meshcat


def add_arguments(parser) -> None:
    parser.add_argument("--scenario", default="construction_site")
    parser.add_argument("--method", default="pd", choices=METHODS)
    parser.add_argument("--repeats", type=argument(check_count, int),
                        default=7)


def run(args) -> dict:
    scenario = load_scenario(args.scenario)
    meshcat = start_meshcat()
    walls = {"plain": [], "meshcat": []}
    html_s = []
    for _ in tqdm(range(args.repeats), disable=not sys.stderr.isatty(), desc="viz"):
        walls["plain"].append(simulate(scenario, args.method).summary["wall_time_s"])
        walls["meshcat"].append(
            simulate(scenario, args.method, meshcat=meshcat).summary["wall_time_s"])
        started = time.perf_counter()
        meshcat.StaticHtml()
        html_s.append(time.perf_counter() - started)
    plain, drawn = (statistics.median(walls[k]) for k in ("plain", "meshcat"))
    return {
        "scenario": scenario.name, "method": args.method, "repeats": args.repeats,
        "simulate_s_median": plain, "simulate_with_meshcat_s_median": drawn,
        "meshcat_overhead_ratio": drawn / plain,
        "static_html_s_median": statistics.median(html_s),
    }
