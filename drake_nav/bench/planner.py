"""VESHP against its peers on random polygon maps (``drake-nav bench planner``).

Side by side in one run, on seeded maps of random disjoint convex polygons in a
20 × 20 m square (a point robot, so every planner sees the same polygons): VESHP,
extremitypathfinder 2.7.2 run as its authors recommend (installed with its ``numba``
extra, which JIT-compiles its angle and visibility kernels; the compilation is
warmed up on a small map before anything is timed, and ``extremitypathfinder_numba``
in the result says whether Numba was in use) and a shapely + networkx full
visibility graph. For each map: preprocessing time, median and 95th-percentile query time, and
the largest relative difference of the path lengths to VESHP's (they must agree to
1e-9). Query times are measured two ways, both side by side in one run:

* ``median_query_ms``: each planner answers all the queries back to back (the usual
  benchmark loop, warm caches); the planners take turns over ``--rounds`` rounds so
  that a busy machine slows all of them alike;
* ``median_query_ms_interleaved``: the planners take turns query by query, so each
  query starts with caches cold from the other planners' work — as on a robot,
  where a plan is asked for now and then. Fixed per-call costs weigh more here.

The ratios are what to read; the machine may be shared.

``--sizes`` adds building-sized maps (by default 120, 1000 and 5000 polygons at the
density of the 120-polygon map), VESHP alone with its peak memory
(:mod:`.planner_scale`).
"""

from __future__ import annotations

import time

import numpy as np
from tqdm import tqdm

from drake_nav.bench.maps import random_convex_polygons, random_queries
from drake_nav.bench.planner_scale import run_sizes
from drake_nav.bench.visibility_graph import FullVisibilityGraph
from drake_nav.planning import PlanningError, VeshpPlanner

SIZE = 20.0
AGREEMENT = 1e-9


def add_arguments(parser) -> None:
    parser.add_argument("--polygons", type=int, nargs="+", default=[30, 60, 120],
                        help="polygon counts of the maps (default: 30 60 120)")
    parser.add_argument("--queries", type=int, default=200, help="queries per map")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rounds", type=int, default=3,
                        help="turns of back-to-back queries per planner (default 3)")
    parser.add_argument("--sizes", type=int, nargs="*", default=[120, 1000, 5000],
                        help="polygon counts of the building-sized maps, at the density of "
                             "120 polygons in 20 m, VESHP alone, each in its own process "
                             "with its peak memory (default: 120 1000 5000; none: skip)")
    parser.add_argument("--check", type=int, default=10,
                        help="queries per building-sized map checked against the clipped "
                             "brute force (default 10)")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke run: maps of 8 and 16 polygons, 10 queries, "
                             "sizes 30 and 60")


def run(args) -> dict:
    counts, queries = args.polygons, args.queries
    if args.quick:
        counts, queries = [8, 16], 10
    rounds = 1 if args.quick else max(1, args.rounds)
    sizes = [30, 60] if args.quick else args.sizes
    numba = _warm_up_extremitypathfinder()
    maps = [_bench_map(n, queries, args.seed + k, rounds) for k, n in enumerate(counts)]
    scale = run_sizes(sizes, queries, args.seed, 2 if args.quick else args.check)
    largest = maps[-1]
    return {
        "size_m": SIZE,
        "extremitypathfinder_numba": numba,
        "maps": maps,
        "scale": {"note": "VESHP alone (the peers take too long at these sizes); "
                          "peak_rss_mb: VmHWM of a fresh process per size; exactness "
                          "against the brute force clipped round each checked query",
                  "rows": scale},
        "all_lengths_agree": all(m["lengths_agree"] for m in maps + scale),
        "goal": {
            "median_speedup_vs_extremitypathfinder_on_largest": largest[
                "median_speedup_vs_extremitypathfinder"],
            "median_speedup_vs_extremitypathfinder_on_largest_interleaved": largest[
                "median_speedup_vs_extremitypathfinder_interleaved"],
            "target_speedup": 100.0,
            "veshp_preprocess_s_on_largest": largest["veshp"]["preprocess_s"],
        },
    }


def extremitypathfinder_uses_numba() -> bool:
    """Whether extremitypathfinder's kernels are Numba-compiled (its ``numba`` extra is
    installed) rather than its pure-Python stand-ins."""
    from extremitypathfinder import utils_numba

    return getattr(utils_numba, "using_numba", True) and hasattr(
        utils_numba._compute_repr_n_dist, "signatures")


def _warm_up_extremitypathfinder() -> bool:
    """Compiles (or loads from Numba's cache) extremitypathfinder's kernels on a small
    map, so that no timed call pays for it; whether Numba is in use."""
    from extremitypathfinder import PolygonEnvironment

    polygons = random_convex_polygons(4, 12345, SIZE)
    environment = PolygonEnvironment()
    environment.store([(0.0, 0.0), (SIZE, 0.0), (SIZE, SIZE), (0.0, SIZE)],
                      [p[::-1].tolist() for p in polygons], validate=False)
    for start, goal in random_queries(3, 12346, polygons, SIZE):
        environment.find_shortest_path(tuple(start), tuple(goal))
    return extremitypathfinder_uses_numba()


def _bench_map(count: int, n_queries: int, seed: int, rounds: int) -> dict:
    from extremitypathfinder import PolygonEnvironment

    polygons = random_convex_polygons(count, seed, SIZE)
    queries = random_queries(n_queries, seed + 1000, polygons, SIZE)
    planners, preprocess = {}, {}

    started = time.perf_counter()
    planners["veshp"] = VeshpPlanner.build(polygons, [0.0, 0.0], [SIZE, SIZE])
    preprocess["veshp"] = time.perf_counter() - started

    started = time.perf_counter()
    environment = PolygonEnvironment()
    boundary = [(0.0, 0.0), (SIZE, 0.0), (SIZE, SIZE), (0.0, SIZE)]  # counter-clockwise
    environment.store(boundary, [p[::-1].tolist() for p in polygons], validate=False)
    planners["extremitypathfinder"] = environment
    preprocess["extremitypathfinder"] = time.perf_counter() - started

    started = time.perf_counter()
    planners["visibility_graph"] = FullVisibilityGraph.from_polygons(polygons, [0, 0],
                                                                     [SIZE, SIZE])
    preprocess["visibility_graph"] = time.perf_counter() - started

    times = {name: [] for name in planners}
    interleaved = {name: [] for name in planners}
    lengths = {name: [] for name in planners}
    progress = tqdm(total=(rounds + 1) * len(queries) * len(planners), unit="query",
                    desc=f"{count} polygons", leave=False, disable=None)
    for turn in range(rounds):
        for name, planner in planners.items():
            for start, goal in queries:
                started = time.perf_counter()
                length = _query(name, planner, start, goal)
                times[name].append(time.perf_counter() - started)
                if turn == 0:
                    lengths[name].append(length)
                progress.update()
    for start, goal in queries:
        for name, planner in planners.items():
            started = time.perf_counter()
            _query(name, planner, start, goal)
            interleaved[name].append(time.perf_counter() - started)
            progress.update()
    progress.close()

    reference = np.array(lengths["veshp"])
    result = {"polygons": len(polygons), "vertices": int(sum(len(p) for p in polygons)),
              "queries": len(queries), "veshp_nodes": len(planners["veshp"].nodes)}
    agree = True
    for name in planners:
        t = np.array(times[name]) * 1e3
        values = np.array(lengths[name])
        difference = _relative_difference(values, reference)
        agree &= bool(difference <= AGREEMENT)
        result[name] = {
            "preprocess_s": round(preprocess[name], 4),
            "median_query_ms": round(float(np.median(t)), 4),
            "p95_query_ms": round(float(np.percentile(t, 95)), 4),
            "median_query_ms_interleaved": round(float(np.median(interleaved[name])) * 1e3, 4),
            "max_relative_length_difference": float(difference),
            "failed_queries": int(np.sum(~np.isfinite(values))),
        }
    result["lengths_agree"] = agree
    for name in ("extremitypathfinder", "visibility_graph"):
        for suffix in ("", "_interleaved"):
            result[f"median_speedup_vs_{name}{suffix}"] = round(
                result[name][f"median_query_ms{suffix}"]
                / result["veshp"][f"median_query_ms{suffix}"], 1)
    return result


def _query(name: str, planner, start, goal) -> float:
    try:
        if name == "veshp":
            return planner.plan(start, goal).length
        if name == "extremitypathfinder":
            _, length = planner.find_shortest_path(tuple(start), tuple(goal))
            return float("inf") if length is None else float(length)
        return planner.shortest_path(start, goal)[0]
    except (PlanningError, ValueError):
        return float("inf")


def _relative_difference(values: np.ndarray, reference: np.ndarray) -> float:
    both_inf = np.isinf(values) & np.isinf(reference)
    with np.errstate(invalid="ignore"):
        difference = np.abs(values - reference) / np.maximum(np.abs(reference), 1.0)
    difference = np.where(both_inf, 0.0, difference)
    return float(np.nanmax(np.where(np.isnan(difference), np.inf, difference), initial=0.0))
