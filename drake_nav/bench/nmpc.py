"""NMPC baseline: per-step compute time, success, path length, clearance and failures.

Runs each NMPC method (``nmpc`` and ``veshp+nmpc``) on the lab scenarios and the
construction site (with and without its unmodelled obstacle), to the scenario's time limit or every
goal. Per run: the referee's summary
and :func:`~drake_nav.systems.nmpc_controller.step_statistics` of the controller's
per-step log; overall: the median and p95 of every step of every run
(``nmpc_step_ms_median``, ``nmpc_step_ms_p95``). Times are wall-clock on this
machine: compare them with peers measured in the same run (``drake-nav bench erg``).
"""

from __future__ import annotations

import sys

import numpy as np
from tqdm import tqdm

from diagrams import METHODS
from drake_nav.options import argument, check_seconds
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate
from drake_nav.systems.nmpc_controller import SOLVE_INFO, step_statistics

#: (scenario, include the unmodelled obstacles)
RUNS = (("lab_single_cube", True), ("lab_two_cubes", True),
        ("construction_site", True), ("construction_site", False))
SUMMARY_FIELDS = ("reached_goal", "collision", "constraint_violations", "path_length_m",
                  "time_s", "min_clearance_m", "max_abs_v", "max_abs_omega", "wall_time_s")


def add_arguments(parser) -> None:
    parser.add_argument("--time-limit", type=argument(check_seconds), default=None,
                        help="simulated seconds per run (default: each scenario's)")


def nmpc_methods() -> list[str]:
    return [m for m in METHODS if m.rpartition("+")[2] == "nmpc"]


def run(args) -> dict:
    jobs = [(m, name, unmodelled) for m in nmpc_methods() for name, unmodelled in RUNS]
    rows, logs = [], []
    for method, name, unmodelled in tqdm(jobs, desc="nmpc", disable=not sys.stderr.isatty()):
        result = simulate(load_scenario(name), method, include_unmodelled=unmodelled,
                          time_limit=args.time_limit, perception="oracle")
        logs.append(result.controller_log)
        rows.append({"scenario": name, "method": method, "unmodelled": unmodelled,
                     **{k: result.summary[k] for k in SUMMARY_FIELDS},
                     **step_statistics(result.controller_log)})
    overall = step_statistics(np.vstack(logs)) if logs else {}
    return {
        "nmpc_step_ms_median": overall.get("step_ms_median"),
        "nmpc_step_ms_p95": overall.get("step_ms_p95"),
        "nmpc_solve_ms_median": overall.get("solve_ms_median"),
        "nmpc_solve_ms_p95": overall.get("solve_ms_p95"),
        "steps": overall.get("steps", 0),
        "success_rate": float(np.mean([r["reached_goal"] for r in rows])) if rows else None,
        "collisions": sum(r["collision"] for r in rows),
        "solve_info": list(SOLVE_INFO),
        "runs": rows,
    }
