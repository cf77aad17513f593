"""Replanning with run-time detections vs a full rebuild (``drake-nav bench replan``).

For each case on a map: plan a path, put one detection (a disk or a small convex
polygon, 0.3-0.6 m across) on it, and replan from a point of the path before it to
the same goal, three ways side by side: the dynamic layer
(``planner.with_obstacles([detection]).plan``, layer construction included), a full
rebuild (``VeshpPlanner.build`` on the map plus the detection, then ``plan``), and,
on the first ``--brute-force`` cases, the brute-force full visibility graph on the
rebuilt free space. Reported per map: median and 95th-percentile replan time (ms)
of ``--rounds`` back-to-back rounds over the cases (after one warm-up replan), the
same taken in turns with the rebuilds (``_interleaved``: cold caches), the rebuild's
median, their ratios, the same in CPU time of this process (``_cpu``: less
sensitive to a busy machine), and the largest relative length difference (must be
≤ 1e-9). Maps: ``construction_site`` (the scenario's robot radius) and
random maps of convex polygons (the generator of ``bench planner``, a point robot).
The machine may be shared: read the ratios.
"""

from __future__ import annotations

import time

import numpy as np
import shapely
from tqdm import tqdm

from drake_nav.bench.maps import random_convex_polygons
from drake_nav.bench.planner import AGREEMENT, SIZE, _relative_difference
from drake_nav.bench.visibility_graph import FullVisibilityGraph
from drake_nav.planning import NoPathError, PlanningError, VeshpPlanner
from drake_nav.scenario import Cylinder, Obstacle, load_scenario

TARGET_REPLAN_MS, TARGET_SPEEDUP = 20.0, 50.0
MIN_PATH_M = 6.0  # a case's path is at least this long
LEAD_M = 1.5  # the replan starts this far (along the path) before the detection


def add_arguments(parser) -> None:
    parser.add_argument("--polygons", type=int, nargs="+", default=[120],
                        help="polygon counts of the random maps (default: 120)")
    parser.add_argument("--random-maps", type=int, default=2,
                        help="random maps per polygon count (default 2)")
    parser.add_argument("--cases", type=int, default=20, help="replans per map (default 20)")
    parser.add_argument("--brute-force", type=int, default=3,
                        help="cases per map also checked with the brute force (default 3)")
    parser.add_argument("--rounds", type=int, default=3,
                        help="rounds of back-to-back replans of all cases (default 3)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run: construction_site and one 12-polygon map, "
                             "2 cases each, 1 brute-force check")


def run(args) -> dict:
    counts, n_maps, cases, brute = args.polygons, args.random_maps, args.cases, args.brute_force
    rounds = max(1, args.rounds)
    if args.quick:
        counts, n_maps, cases, brute, rounds = [12], 1, 2, 1, 1
    maps = [("construction_site", _scenario_map("construction_site"))]
    maps += [(f"random_{n}_seed{args.seed + k}", _random_map(n, args.seed + k))
             for n in counts for k in range(n_maps)]
    progress = tqdm(total=len(maps) * cases, unit="replan", desc="replan", leave=False,
                    disable=None)
    rows = [_bench_map(name, m, cases, brute, args.seed, rounds, progress)
            for name, m in maps]
    progress.close()
    return {"rows": rows, "all_exact": all(r["outcome"] == "exact" for r in rows),
            "goal": {"target_replan_ms_median": TARGET_REPLAN_MS,
                     "target_speedup": TARGET_SPEEDUP,
                     "met": all(r["goal_met"] for r in rows)}}


def _scenario_map(name: str) -> dict:
    scenario = load_scenario(name)
    return {"obstacles": list(scenario.modelled_obstacles), "lo": scenario.bounds.min,
            "hi": scenario.bounds.max, "radius": scenario.robot_model.radius,
            "planner": VeshpPlanner.from_scenario(scenario)}


def _random_map(count: int, seed: int) -> dict:
    polygons = random_convex_polygons(count, seed, SIZE)
    return {"obstacles": polygons, "lo": [0.0, 0.0], "hi": [SIZE, SIZE], "radius": 0.0,
            "planner": VeshpPlanner.build(polygons, [0.0, 0.0], [SIZE, SIZE])}


def _bench_map(name: str, m: dict, cases: int, brute: int, seed: int, rounds: int,
               progress) -> dict:
    planner = m["planner"]
    rng = np.random.default_rng(seed + 7)
    found = _cases(planner, m, cases, rng)
    _length(lambda: planner.with_obstacles([found[0][2]]), *found[0][:2])  # warm-up
    interleaved, rebuild_ms, rebuild_cpu, brute_ms = [], [], [], []
    dynamic, rebuilt, reference = [], [], []
    for k, (start, goal, detection) in enumerate(found):
        started = time.perf_counter()
        dynamic.append(_length(lambda: planner.with_obstacles([detection]), start, goal))
        interleaved.append(1e3 * (time.perf_counter() - started))
        rebuild = [None]

        def build():
            rebuild[0] = VeshpPlanner.build(m["obstacles"] + [detection], m["lo"], m["hi"],
                                            m["radius"])
            return rebuild[0]
        started, cpu = time.perf_counter(), time.process_time()
        rebuilt.append(_length(build, start, goal))
        rebuild_ms.append(1e3 * (time.perf_counter() - started))
        rebuild_cpu.append(1e3 * (time.process_time() - cpu))
        if k < brute:
            started = time.perf_counter()
            space = rebuild[0].free_space
            graph = FullVisibilityGraph(space.region, space.tau)
            reference.append(graph.shortest_path(start - space.origin, goal - space.origin)[0])
            brute_ms.append(1e3 * (time.perf_counter() - started))
        progress.update()
    replan_ms, replan_cpu = [], []
    for _ in range(rounds):  # back to back, as the usual benchmark loop
        for start, goal, detection in found:
            started, cpu = time.perf_counter(), time.process_time()
            _length(lambda: planner.with_obstacles([detection]), start, goal)
            replan_ms.append(1e3 * (time.perf_counter() - started))
            replan_cpu.append(1e3 * (time.process_time() - cpu))
    dynamic, rebuilt = np.array(dynamic), np.array(rebuilt)
    difference = _relative_difference(dynamic, rebuilt)
    brute_difference = _relative_difference(dynamic[:len(reference)], np.array(reference))
    median = float(np.median(replan_ms))
    speedup = float(np.median(rebuild_ms)) / median
    exact = max(difference, brute_difference) <= AGREEMENT
    ms = (lambda values: round(float(np.median(values)), 3))
    return {
        "map": name, "obstacles": len(m["obstacles"]), "static_nodes": len(planner.nodes),
        "cases": len(found), "no_path_cases": int(np.sum(np.isinf(rebuilt))),
        "replan_ms_median": round(median, 3),
        "replan_ms_p95": round(float(np.percentile(replan_ms, 95)), 3),
        "replan_ms_median_interleaved": ms(interleaved),
        "rebuild_ms_median": ms(rebuild_ms),
        "speedup": round(speedup, 1),
        "speedup_interleaved": round(float(np.median(rebuild_ms) / np.median(interleaved)), 1),
        "replan_cpu_ms_median": ms(replan_cpu), "rebuild_cpu_ms_median": ms(rebuild_cpu),
        "speedup_cpu": round(float(np.median(rebuild_cpu) / np.median(replan_cpu)), 1),
        "max_length_rel_diff": difference,
        "brute_force_cases": len(reference),
        "brute_force_ms_median": ms(brute_ms) if brute_ms else None,
        "max_length_rel_diff_brute_force": brute_difference,
        "outcome": "exact" if exact else "mismatch",
        "goal_met": bool(exact and median <= TARGET_REPLAN_MS and speedup >= TARGET_SPEEDUP),
    }


def _cases(planner, m: dict, count: int, rng):
    """(replan start, goal, detection) triples: a detection centred on a planned path
    at least MIN_PATH_M long, and the point LEAD_M before it along the path."""
    lo, hi = np.asarray(m["lo"], float), np.asarray(m["hi"], float)
    found, tries = [], 0
    while len(found) < count and tries < 200 * count:
        tries += 1
        start, goal = rng.uniform(lo, hi, (2, 2))
        try:
            path = planner.plan(start, goal)
        except PlanningError:
            continue
        if path.length < MIN_PATH_M:
            continue
        line = shapely.LineString(path.waypoints)
        at = rng.uniform(LEAD_M + 0.5, line.length - 1.0)
        center = np.asarray(line.interpolate(at).coords[0])
        replan_from = np.asarray(line.interpolate(at - LEAD_M).coords[0])
        detection = _detection(center, rng)
        try:  # the replan must start and end outside the detection's margin
            planner.with_obstacles([detection]).plan(replan_from, goal)
        except NoPathError:
            pass
        except PlanningError:
            continue
        found.append((replan_from, goal, detection))
    return found


def _detection(center: np.ndarray, rng) -> Obstacle:
    """A disk or a convex polygon 0.3-0.6 m across centred at ``center`` (world, m)."""
    size = rng.uniform(0.3, 0.6)
    if rng.random() < 0.5:
        return Obstacle(cylinder=Cylinder(center.tolist(), size / 2), name="detection")
    angles = np.sort(rng.uniform(0, 2 * np.pi, 6))
    points = center + size / 2 * np.c_[np.cos(angles), np.sin(angles)]
    hull = shapely.MultiPoint(points).convex_hull
    return Obstacle(polygon=np.asarray(hull.exterior.coords)[:-1].tolist(), name="detection")


def _length(make, start, goal) -> float:
    planner = make()
    try:
        return planner.plan(start, goal).length
    except NoPathError:
        return float("inf")
