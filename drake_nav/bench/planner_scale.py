"""VESHP on building-sized maps: ``drake-nav bench planner --sizes 120 1000 5000``.

Maps of ``count`` random convex polygons at the density of the 120-polygon map in
20 × 20 m (a square of side 20·√(count/120) m), a point robot. Each size runs in a
fresh process (``multiprocessing`` spawn) so that its peak memory is its own:
``peak_rss_mb`` is that process's peak resident size (VmHWM of /proc/self/status:
imports, map, build and queries; MiB), ``baseline_rss_mb`` its resident size before
the build (after the imports and the map). Reported: preprocessing time (wall and CPU),
the static graph's arrays (``graph_mb``) and whether it keeps the all-pairs table,
median and 95th-percentile query time, and exactness: the lengths of the
``--check`` shortest queries (start and goal at most ``CHECK_DISTANCE_M`` apart)
against the brute-force visibility graph of the free space clipped to the box
around the ellipse |s−v| + |v−g| ≤ 1.001·length (every path no longer than that lies
in it, so the clipped problem has the same answer; the whole map's brute force
is out of reach at these sizes). The peers are not run here.
"""

from __future__ import annotations

import math
import multiprocessing
import resource
import time

import numpy as np
import shapely

from drake_nav.bench.maps import random_convex_polygons, random_queries

DENSITY_POLYGONS, DENSITY_SIDE = 120, 20.0  # the reference density: 120 polygons in 20 m
CHECK_DISTANCE_M = 12.0
AGREEMENT = 1e-9


def side(count: int) -> float:
    """The side (m) of the square with ``count`` polygons at the reference density."""
    return DENSITY_SIDE * math.sqrt(count / DENSITY_POLYGONS)


def run_sizes(counts, queries: int, seed: int, check: int) -> list[dict]:
    """One row per polygon count, each measured in a fresh process."""
    context = multiprocessing.get_context("spawn")
    rows = []
    for count in counts:
        with context.Pool(1) as pool:
            rows.append(pool.apply(measure, (count, queries, seed, check)))
    return rows


def measure(count: int, n_queries: int, seed: int, check: int) -> dict:
    """The row of one map (run in its own process)."""
    from drake_nav.planning import PlanningError, VeshpPlanner

    length = side(count)
    polygons = random_convex_polygons(count, seed, length)
    queries = random_queries(n_queries, seed + 1000, polygons, length)
    baseline = _rss_mb()
    started, cpu = time.perf_counter(), time.process_time()
    planner = VeshpPlanner.build(polygons, [0.0, 0.0], [length, length])
    preprocess, preprocess_cpu = time.perf_counter() - started, time.process_time() - cpu
    planner.plan(*queries[0])  # first use: the search's graph (and its compiled code)
    times, lengths = [], []
    for start, goal in queries:
        started = time.perf_counter()
        try:
            lengths.append(planner.plan(start, goal).length)
        except PlanningError:
            lengths.append(float("inf"))
        times.append(time.perf_counter() - started)
    t = 1e3 * np.array(times)
    difference, checked = _check(planner, polygons, length, check, seed)
    return {
        "polygons": len(polygons), "side_m": round(length, 1),
        "vertices": int(sum(len(p) for p in polygons)), "nodes": len(planner.nodes),
        "edges": len(planner.graph.edge_i), "all_pairs_table": planner.graph.dense,
        "preprocess_s": round(preprocess, 2), "preprocess_cpu_s": round(preprocess_cpu, 2),
        "graph_mb": round(planner.graph.nbytes() / 1e6, 1),
        "baseline_rss_mb": round(baseline, 1), "peak_rss_mb": round(_rss_mb(peak=True), 1),
        "queries": len(queries), "failed_queries": int(np.sum(~np.isfinite(lengths))),
        "median_query_ms": round(float(np.median(t)), 4),
        "p95_query_ms": round(float(np.percentile(t, 95)), 4),
        "checked_queries": checked, "max_relative_length_difference": difference,
        "lengths_agree": bool(difference <= AGREEMENT),
    }


def _check(planner, polygons, length: float, count: int, seed: int) -> tuple[float, int]:
    """(largest relative length difference, queries checked) against the clipped brute
    force, on ``count`` queries with start and goal at most CHECK_DISTANCE_M apart."""
    from drake_nav.bench.visibility_graph import FullVisibilityGraph
    from drake_nav.planning import NoPathError

    space, origin = planner.free_space, planner.free_space.origin
    rng = np.random.default_rng(seed + 2000)
    pool = random_queries(max(20, int(2 * count * (length / CHECK_DISTANCE_M) ** 2)),
                          seed + 3000, polygons, length)
    near = pool[np.hypot(*(pool[:, 0] - pool[:, 1]).T) <= CHECK_DISTANCE_M]
    worst, done = 0.0, 0
    for start, goal in near[rng.permutation(len(near))[:count]]:
        try:
            got = planner.plan(start, goal).length
        except NoPathError:
            continue  # (the brute force of a clipped map cannot tell no path)
        s, g = start - origin, goal - origin
        box = shapely.box(*_ellipse_box(s, g, 1.001 * got + 10 * space.tau))
        clipped = shapely.intersection(space.region, box)
        expected = FullVisibilityGraph(clipped, space.tau).shortest_path(s, g)[0]
        worst = max(worst, abs(got - expected) / max(expected, 1.0))
        done += 1
    return worst, done


def _ellipse_box(s: np.ndarray, g: np.ndarray, total: float):
    """(xmin, ymin, xmax, ymax) of the ellipse |x−s| + |x−g| ≤ total."""
    a = total / 2
    c = np.hypot(*(g - s)) / 2
    b = math.sqrt(max(a * a - c * c, 0.0))
    angle = math.atan2(*(g - s)[::-1])
    half = np.array([math.hypot(a * math.cos(angle), b * math.sin(angle)),
                     math.hypot(a * math.sin(angle), b * math.cos(angle))])
    centre = (s + g) / 2
    return (*(centre - half), *(centre + half))


def _rss_mb(peak: bool = False) -> float:
    """This process's peak resident size (MiB: VmHWM, which starts afresh with the
    process's own image, unlike ``ru_maxrss``, which keeps the high-water mark of the
    process that forked it), or the current one (VmRSS)."""
    key = "VmHWM:" if peak else "VmRSS:"
    try:
        with open("/proc/self/status") as stream:
            for line in stream:
                if line.startswith(key):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
