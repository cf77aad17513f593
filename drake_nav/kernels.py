"""Loops compiled with Numba (when it is installed) for the per-scan and per-update
geometry: the laser's ray casting (:func:`drake_nav.perception.lidar.cast_rays`), the
range limits of its returns, the governor's distances to the obstacles' boundaries
(:meth:`drake_nav.geometry.ObstacleSet.min_boundary_distance`) and the boxes' prefilter
(:meth:`~drake_nav.geometry.ObstacleSet.near`, ``containing_boxes``), and the mapper's
choice of the beams to map, their hits' radii, one point per voxel
(``drake_nav.perception.mapping._one_per_voxel``), connected components (scipy's,
in ``ObstacleMap._with_new_points``), its box test and the nearest-return test of its
hulls (``_hull_fits``).

The numpy code stays where it is, the reference and the fallback without Numba; each
kernel here is its elementwise arithmetic in the same order (the same IEEE operations
on the same operands: no fused multiply-adds, Numba's default, no reassociation),
followed by the same minimum, so it gives the same numbers bit for bit (tests in
``tests/test_lidar.py``, ``tests/test_geometry.py`` and ``tests/test_obstacle_map.py``).
Only the arrays numpy would build are not built. The trigonometric functions stay
numpy's (its cos and sin may differ from the C library's in the last bit), computed by
the callers.

``cache=True``: compiled once per machine (about a second each), loaded from
``__pycache__`` afterwards; :func:`load` loads them up front.
"""

from __future__ import annotations

import math

import numpy as np

try:
    import numba
except ImportError:  # the numpy code is used instead
    numba = None

#: The edge parameter's tolerance of :func:`~drake_nav.perception.lidar.cast_rays`.
EDGE_EPS = 1e-12


def _edge_ranges(px, py, dx, dy, ax, ay, ex, ey, first):
    """``first`` (B,) lowered to each ray's first hit on the edges a + u e (u ∈ [0, 1]
    within EDGE_EPS): the ray p + t d, t = (w × e)/(d × e), u = (w × d)/(d × e) with
    w = a − p, as ``cast_rays`` computes them on its (E, B) arrays."""
    upper = 1.0 + EDGE_EPS
    for e in range(ax.shape[0]):
        wx = ax[e] - px
        wy = ay[e] - py
        exe = ex[e]
        eye = ey[e]
        for b in range(dx.shape[0]):
            den = dx[b] * eye - dy[b] * exe
            if den != 0.0:
                t = (wx * eye - wy * exe) / den
                u = (wx * dy[b] - wy * dx[b]) / den
                if u >= -EDGE_EPS and u <= upper and t >= 0.0 and t < first[b]:
                    first[b] = t


def _cylinder_ranges(dx, dy, ox, oy, q, first):
    """``first`` (B,) lowered to each ray's first contact with the cylinders (origin
    outside all of them): b = d·(p − c), disc = b² − q, t = −b − √max(disc, 0), as
    ``_cylinder_ranges``'s dense (N, B) arrays."""
    for n in range(ox.shape[0]):
        oxn = ox[n]
        oyn = oy[n]
        qn = q[n]
        for k in range(dx.shape[0]):
            b = dx[k] * oxn + dy[k] * oyn
            disc = b * b - qn
            # np.maximum(disc, 0.0): disc itself when disc >= 0 or NaN
            root = -b - math.sqrt(disc if (disc >= 0.0 or disc != disc) else 0.0)
            if disc >= 0.0 and root >= 0.0 and root < first[k]:
                first[k] = root


def _boundary_distance(px, py, cx, cy, cr, ax, ay, abx, aby, inv, best):
    """``best`` (P,) lowered to each point's unsigned distance to the cylinders'
    circles (|hypot(p − c) − r|) and, as the squared gap's square root, to the edges
    a + t ab (t = clip((p − a)·ab / |ab|², 0, 1)): ``min_boundary_distance``'s
    arithmetic without its arrays."""
    for i in range(px.shape[0]):
        x = px[i]
        y = py[i]
        low = best[i]
        # Minima as numpy's (a NaN wins), the clip as np.maximum / np.minimum.
        for n in range(cx.shape[0]):
            d = abs(np.hypot(x - cx[n], y - cy[n]) - cr[n])
            if d < low or d != d:
                low = d
        if ax.shape[0]:
            gap2 = math.inf
            for e in range(ax.shape[0]):
                dx = x - ax[e]
                dy = y - ay[e]
                t = (dx * abx[e] + dy * aby[e]) * inv[e]
                t = t if not t < 0.0 else 0.0
                t = t if not t > 1.0 else 1.0
                dx -= t * abx[e]
                dy -= t * aby[e]
                g = dx * dx + dy * dy
                if g < gap2 or g != g:
                    gap2 = g
            gap = math.sqrt(gap2)
            if gap < low or gap != gap:
                low = gap
        best[i] = low


def _boxes_near(x0, y0, x1, y1, lo_x, lo_y, hi_x, hi_y):
    """The indices of the boxes [x0, x1] × [y0, y1] that meet [lo_x, hi_x] × [lo_y,
    hi_y]: ``ObstacleSet.near``'s four comparisons and ``np.flatnonzero``."""
    count = 0
    for i in range(x0.shape[0]):
        if x0[i] <= hi_x and x1[i] >= lo_x and y0[i] <= hi_y and y1[i] >= lo_y:
            count += 1
    out = np.empty(count, np.int64)
    count = 0
    for i in range(x0.shape[0]):
        if x0[i] <= hi_x and x1[i] >= lo_x and y0[i] <= hi_y and y1[i] >= lo_y:
            out[count] = i
            count += 1
    return out


if numba is not None:
    boxes_near = numba.njit(cache=True)(_boxes_near)
    edge_ranges = numba.njit(cache=True)(_edge_ranges)
    cylinder_ranges = numba.njit(cache=True)(_cylinder_ranges)
    boundary_distance = numba.njit(cache=True)(_boundary_distance)
else:
    edge_ranges = cylinder_ranges = boundary_distance = boxes_near = None


def load():
    """Loads (or compiles, the first time on a machine) the kernels now rather than at
    their first call: a simulation's loop then does not pay it."""
    if numba is None or edge_ranges.signatures:
        return
    one, out = np.zeros(1), np.full(1, np.inf)
    boxes_near(one, one, one, one, 0.0, 0.0, 0.0, 0.0)
    edge_ranges(0.0, 0.0, one + 1.0, one, one + 1.0, one - 1.0, one, one + 2.0, out)
    # The cylinders' centres: columns of an (N, 2) array, strided, or for one
    # contiguous.
    for centers in (np.full((1, 2), 2.0), np.full((2, 2), 2.0)):
        cylinder_contacts(0.0, 0.0, one + 1.0, one, centers[:, 0], centers[:, 1],
                          np.ones(len(centers)), out)
    keep_within(out, 0.0, 1.0)
    near_all(np.zeros((1, 2)), np.zeros((1, 2)), 0.1)
    in_boxes(np.zeros((1, 2)), np.zeros((1, 4)))
    # min_boundary_distance passes its points' columns: strided, or for one point
    # contiguous (two compiled versions).
    for points in (np.zeros((1, 2)), np.zeros((2, 2))):
        boundary_distance(points[:, 0], points[:, 1], one + 3.0, one, one + 1.0, one + 1.0,
                          one, one, one + 1.0, one + 1.0, np.full(len(points), np.inf))
        # The mapper's voxels: its points' and keys' columns, likewise.
        keys = points[:, 0] + 1j * points[:, 1]
        one_per_voxel(points[:, 0], points[:, 1], np.ones(len(points)), keys.real, keys.imag)
        # The mapper's links: the columns of its (E, 2) edges, likewise.
        edges = np.zeros((len(points), 2), np.int64)
        components(1, edges[:, 0], edges[:, 1])
        beams, r, u = mapped_beams(np.ones(len(points)), 0.5, 2.0, 0.01, 0.001, 0.03, 0.08)
        hit_radii(points[:, 0], points[:, 1], beams, r, u, 3.0, 0.01, 0.01, 0.001, 0.05, 0.03)


def _one_per_voxel(px, py, radius, kx, ky):
    """:func:`drake_nav.perception.mapping._one_per_voxel` on the points' and the voxel
    keys' columns: the voxels in (kx, ky) order (stable sorts, as its lexsort), in each
    the first point of largest radius and the greatest |p_j − p| + r_j (numpy's norm:
    the root of dx² + dy²), returned in ascending point order."""
    order = np.argsort(ky, kind="mergesort")
    order = order[np.argsort(kx[order], kind="mergesort")]
    kept = np.empty(len(order), np.int64)
    group = np.empty(len(order), np.int64)
    count = -1
    for n in range(len(order)):
        i = order[n]
        if n == 0 or kx[i] != kx[order[n - 1]] or ky[i] != ky[order[n - 1]]:
            count += 1
            kept[count] = i
        elif radius[i] > radius[kept[count]]:
            kept[count] = i
        group[i] = count
    kept = kept[:count + 1]
    reach = np.full(len(kept), -np.inf)
    for i in range(len(order)):
        g = group[i]
        dx = px[i] - px[kept[g]]
        dy = py[i] - py[kept[g]]
        value = math.sqrt(dx * dx + dy * dy) + radius[i]
        if value > reach[g] or value != value:  # np.maximum's (a NaN wins)
            reach[g] = value
    ascending = np.argsort(kept)
    return kept[ascending], reach[ascending]


one_per_voxel = numba.njit(cache=True)(_one_per_voxel) if numba is not None else None


def _components(n, heads, tails):
    """(n,) the connected component of each node of the undirected graph with the edges
    (heads[e], tails[e]), numbered in the order of each component's first node, as
    ``scipy.sparse.csgraph.connected_components(directed=False)`` numbers them (its
    depth-first search starts from each node not yet labelled, in order): a union-find
    whose roots are each component's smallest node."""
    parent = np.arange(n)
    for e in range(len(heads)):
        a = heads[e]
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        b = tails[e]
        while parent[b] != b:
            parent[b] = parent[parent[b]]
            b = parent[b]
        if a < b:
            parent[b] = a
        elif b < a:
            parent[a] = b
    label = np.empty(n, np.int32)
    count = 0
    for v in range(n):
        root = v
        while parent[root] != root:
            root = parent[root]
        if root == v:
            label[v] = count
            count += 1
        else:
            label[v] = label[root]
    return label


components = numba.njit(cache=True)(_components) if numba is not None else None


def _mapped_beams(ranges, low, high, base, slope, offset, limit):
    """``ObstacleMap.update``'s first step on a scan's ``ranges`` (B,): the beams whose
    range r lies in [low, high] and whose uncertainty u = 3 (base + slope r), less
    ``offset``, is at most ``limit``, as (beams, r, u)."""
    beams = np.empty(len(ranges), np.int64)
    r = np.empty(len(ranges))
    u = np.empty(len(ranges))
    count = 0
    for b in range(len(ranges)):
        x = ranges[b]
        if x >= low and x <= high:
            y = 3.0 * (base + slope * x)
            if y - offset <= limit:
                beams[count] = b
                r[count] = x
                u[count] = y
                count += 1
    return beams[:count], r[:count], u[:count]


mapped_beams = numba.njit(cache=True)(_mapped_beams) if numba is not None else None


def _hit_radii(px, py, beams, r, u, factor, spacing, base, slope, floor, noise3):
    """``ObstacleMap.update``'s link distances and radii of a scan's unexplained hits
    (points px, py, along ``beams``, ranges r, uncertainties u): link = factor r
    spacing + 6 (base + slope r) + floor; consecutive beams are linked when their chord
    is at most the larger link; a hit's radius is the largest u of its links plus half
    its longest linked chord, plus ``noise3`` where that half is positive. As (link,
    radius)."""
    n = len(px)
    link = np.empty(n)
    for i in range(n):
        link[i] = factor * r[i] * spacing + 6.0 * (base + slope * r[i]) + floor
    ulink = u.copy()
    g = np.zeros(n)
    for i in range(n - 1):
        dx = px[i + 1] - px[i]
        dy = py[i + 1] - py[i]
        chord = math.sqrt(dx * dx + dy * dy)
        linked = beams[i + 1] - beams[i] == 1 and chord <= max(link[i], link[i + 1])
        half = chord / 2.0 if linked else 0.0
        uu = max(u[i], u[i + 1]) if linked else 0.0
        g[i] = max(g[i], half)
        g[i + 1] = max(g[i + 1], half)
        ulink[i] = max(ulink[i], uu)
        ulink[i + 1] = max(ulink[i + 1], uu)
    radius = np.empty(n)
    for i in range(n):
        radius[i] = ulink[i] + g[i] + (noise3 if g[i] > 0 else 0.0)
    return link, radius


hit_radii = numba.njit(cache=True)(_hit_radii) if numba is not None else None


def _keep_within(ranges, low, high):
    """``ranges`` (B,) outside [low, high] (or NaN) set to ``inf``, in place:
    ``ranges[~((ranges >= low) & (ranges <= high))] = inf``."""
    for b in range(len(ranges)):
        if not (ranges[b] >= low and ranges[b] <= high):
            ranges[b] = math.inf


keep_within = numba.njit(cache=True)(_keep_within) if numba is not None else None


def _cylinder_contacts(px, py, dx, dy, cx, cy, radius, first):
    """``first`` (B,) lowered to each ray's first contact with the cylinders (centres
    cx, cy): o = p − c and q = |o|² − r² as ``_cylinder_ranges`` computes them, then
    :func:`cylinder_ranges`; 0 for every ray from inside (or on) a cylinder (q ≤ 0)."""
    ox = px - cx
    oy = py - cy
    q = ox * ox + oy * oy - radius * radius
    for n in range(len(q)):
        if q[n] <= 0.0:
            first[:] = 0.0
            return
    cylinder_ranges(dx, dy, ox, oy, q, first)


cylinder_contacts = numba.njit(cache=True)(_cylinder_contacts) if numba is not None else None


def _near_all(queries, points, bound):
    """Whether each of the ``queries`` (Q, 2) has one of the ``points`` (n, 2) closer
    than ``bound`` (m), as ``cKDTree.query(distance_upper_bound=bound)`` finds one (a
    squared distance dx² + dy² below bound²), by brute force: 1 yes, 0 no, 2 undecided
    (a nearest squared distance within 1e-9, relative, of bound², where the tree's
    pruning bounds, summed with rounding, could decide otherwise: the caller asks the
    tree)."""
    limit = bound * bound
    below = limit * (1.0 - 1e-9)
    above = limit * (1.0 + 1e-9)
    result = 1
    for i in range(len(queries)):
        best = math.inf
        for j in range(len(points)):
            dx = points[j, 0] - queries[i, 0]
            dy = points[j, 1] - queries[i, 1]
            d = dx * dx + dy * dy
            if d < best:
                best = d
                if best < below:
                    break
        if not best < above:
            return 0
        if not best < below:
            result = 2
    return result


near_all = numba.njit(cache=True)(_near_all) if numba is not None else None


def _in_boxes(points, boxes):
    """(P,) whether each of the ``points`` (P, 2) lies in one of the ``boxes`` (K, 4)
    [x_min, y_min, x_max, y_max] widened by 1e-9: ``mapping._in_boxes``'s comparisons
    without its (P, K) arrays."""
    out = np.zeros(len(points), np.bool_)
    for i in range(len(points)):
        x = points[i, 0]
        y = points[i, 1]
        for k in range(len(boxes)):
            if (x >= boxes[k, 0] - 1e-9 and x <= boxes[k, 2] + 1e-9
                    and y >= boxes[k, 1] - 1e-9 and y <= boxes[k, 3] + 1e-9):
                out[i] = True
                break
    return out


in_boxes = numba.njit(cache=True)(_in_boxes) if numba is not None else None


# -- The governor's geometry --------------------------------------------------------------
# ObstacleSet's paths that the navigation field and the safety margin take at every
# update. ``polygon_normal_loop`` (the scalar distance and normal) and
# ``polygon_distance_loop`` (the scalar signed distance) are, unlike the kernels above,
# the only copies of their arithmetic: the Python function is the fallback (given
# lists) and Numba compiles the same source (given arrays).
# ``pruned_boundary_distance`` is, as above, numpy code's numbers compiled (the boxes'
# pruning of ``min_boundary_distance``). The tests compare each with its fallback bit
# for bit.


def polygon_normal_loop(x, y, edges):
    """(signed distance, n_x, n_y) of the point (x, y) to a polygon, n the outward unit
    normal (:meth:`~drake_nav.geometry.ObstacleSet.distance_and_normal_at`): ``edges``
    (E, 5) are the rows (a_x, a_y, ab_x, ab_y, 1/|ab|²) of its valid edges a + t ab."""
    best, ex, ey, crossings = math.inf, 0.0, 0.0, 0
    for ax, ay, abx, aby, inv in edges:
        dx, dy = x - ax, y - ay
        t = (dx * abx + dy * aby) * inv
        t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
        fx, fy = dx - t * abx, dy - t * aby
        gap2 = fx * fx + fy * fy
        if gap2 < best:
            best, ex, ey = gap2, fx, fy
        if (ay > y) != (ay + aby > y) and x < ax + (y - ay) * abx / aby:
            crossings += 1
    gap = math.sqrt(best)
    sign = -1.0 if crossings % 2 else 1.0
    if gap == 0.0:
        return 0.0, 1.0, 0.0
    return sign * gap, sign * ex / gap, sign * ey / gap


def polygon_distance_loop(x, y, edges):
    """The signed distance (m) of the point (x, y) to a polygon, with the array code's
    arithmetic (:meth:`~drake_nav.geometry.ObstacleSet.signed_distances_at`): ``edges``
    (E, 6) are the rows (a_x, a_y, ab_x, ab_y, |ab|², b_y) of its valid edges a → b."""
    gap, crossings = math.inf, 0
    for ax, ay, abx, aby, ab2, by in edges:
        t = ((x - ax) * abx + (y - ay) * aby) / ab2
        t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
        fx, fy = x - (ax + t * abx), y - (ay + t * aby)
        g = math.sqrt(fx * fx + fy * fy)
        if g < gap:
            gap = g
        if (ay > y) != (by > y) and x < ax + (y - ay) * abx / (by - ay):
            crossings += 1
    return -gap if crossings % 2 == 1 else gap


def _pruned_boundary_distance(px, py, cx, cy, cr, ax, ay, abx, aby, inv, x0, y0, x1, y1,
                              start, slack, best):
    """:func:`_boundary_distance` of many polygons, polygon k's edges ``start[k]`` to
    ``start[k + 1]`` of the edge arrays and its box [x0, x1] × [y0, y1]: for each point
    the polygon of the nearest box first, then only those whose box comes nearer than
    the distance so far plus ``slack`` (a box's distance bounds its polygon's from
    below). The same numbers as without the pruning, as ``min_boundary_distance``'s
    numpy pruning: a polygon left out cannot be the nearest."""
    none = cx[:0]
    boundary_distance(px, py, cx, cy, cr, none, none, none, none, none, best)
    bound = np.empty(x0.shape[0])
    for i in range(px.shape[0]):
        x = px[i]
        y = py[i]
        nearest = 0
        for k in range(x0.shape[0]):
            bound[k] = np.hypot(max(x0[k] - x, x - x1[k], 0.0), max(y0[k] - y, y - y1[k], 0.0))
            if bound[k] < bound[nearest]:
                nearest = k
        for j in range(-1, x0.shape[0]):  # the nearest (j = -1), then the others
            k = nearest if j < 0 else j
            if j >= 0 and (k == nearest or not bound[k] < best[i] + slack):
                continue
            s, e = start[k], start[k + 1]
            boundary_distance(px[i:i + 1], py[i:i + 1], none, none, none, ax[s:e], ay[s:e],
                              abx[s:e], aby[s:e], inv[s:e], best[i:i + 1])


if numba is not None:
    polygon_normal = numba.njit(cache=True)(polygon_normal_loop)
    polygon_distance = numba.njit(cache=True)(polygon_distance_loop)
    pruned_boundary_distance = numba.njit(cache=True)(_pruned_boundary_distance)
else:
    polygon_normal = polygon_distance = pruned_boundary_distance = None


def load_governor():
    """:func:`load` for this section's kernels."""
    if polygon_normal is None or polygon_normal.signatures:
        return
    polygon_normal(0.0, 0.0, np.ones((1, 5)))
    polygon_distance(0.0, 0.0, np.ones((1, 6)))
    one, start = np.ones(1), np.array([0, 1])
    for points in (np.zeros((1, 2)), np.zeros((2, 2))):  # as boundary_distance's
        pruned_boundary_distance(points[:, 0], points[:, 1], one, one, one, one, one, one,
                                 one, one, one, one, one, one, start, 1e-9,
                                 np.full(len(points), np.inf))
