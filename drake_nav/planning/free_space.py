"""The inflated free space of a map, and exact admissibility of points and segments.

Free space F = (workspace bounds shrunk by r) minus the union of the inflated
obstacles (:mod:`drake_nav.planning.inflation`), closed, in a local frame (world
minus ``origin``, m). Decisions:

* **Touching obstacles leave no gap.** The union merges obstacles that overlap or
  share an edge. Where the boundary of F touches itself at a point (two inflated
  obstacles meeting at a corner, an obstacle touching a wall) or comes within the
  tolerance τ of itself, a small square plug (half-width 3τ) is added there, so a
  zero-width gap is never a passage.
* **Visibility is exact.** A segment is admissible iff it lies in the closed set F
  (GEOS's robust predicates on the float vertices; running along an edge or through
  a vertex is allowed). There is deliberately no tolerance here: with segments
  tested against F dilated by τ, every part of an obstacle thinner than 2τ became
  transparent — in particular the sliver of an obstacle's tip next to a plug, so a
  pinch was a passage again — and shortest paths could bend at convex vertices of
  F, which the static graph (reflex nodes, bitangent edges) rightly never uses.
* **Tolerance τ** = 1e-9 × the workspace diagonal (at least a few ulps of the world
  coordinates) is used only to find the near-contacts to plug and to *admit* a query
  point: a start or goal within τ of F (a goal given on an inflated corner up to the
  rounding of far-from-origin world coordinates) is accepted and joined to its
  nearest point of F (:func:`nearest_free_point`), exactly in F, by a segment of at
  most τ.
* The boundary is stored as rings of vertices oriented with the free space on the
  left of every edge (outer rings counter-clockwise, holes clockwise).
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math

import numpy as np
import shapely
import shapely.ops

from drake_nav.planning.errors import (
    InsideObstacleError,
    InvalidGeometryError,
    InvalidQueryError,
    OutsideWorkspaceError,
    format_number,
    format_point,
)
from drake_nav.planning.inflation import (
    DEFAULT_ARC_STEP,
    inflate_obstacle,
    obstacle_label,
)

PLUG_HALF_WIDTH = 3.0  # in units of τ
SMALL_CONTACT_TEST = 40_000  # vertex-edge pairs tested with numpy rather than a tree


@dc.dataclass(eq=False)
class FreeSpace:
    """F in the local frame. ``region``: shapely (Multi)Polygon (prepared);
    ``tolerant``: F ⊕ τ (prepared, for admitting query points only, built on first
    use); ``inflated``/``labels``: each original obstacle inflated, and its name;
    ``vertices`` (V, 2) ring vertices with ``prev``/``next`` indices and ``component``
    (the index of the connected part of F); edge i runs vertices[i] → vertices[next[i]]."""

    origin: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    radius: float
    tau: float
    region: shapely.Geometry
    inflated: list
    labels: list
    vertices: np.ndarray = dc.field(init=False)
    prev: np.ndarray = dc.field(init=False)
    next: np.ndarray = dc.field(init=False)
    component: np.ndarray = dc.field(init=False)

    def __post_init__(self):
        self._origin = (float(self.origin[0]), float(self.origin[1]))
        self.region = shapely.orient_polygons(shapely.remove_repeated_points(self.region))
        parts = shapely.get_parts(self.region)
        parts = parts[~shapely.is_empty(parts)]
        self.parts = list(parts)
        shapely.prepare(self.region)
        # Rings in order (each part's exterior, then its holes): one vectorised call.
        rings, part_of = shapely.get_rings(parts, return_index=True)
        self.vertices, self.prev, self.next, ring_of = _ring_arrays(rings)
        self.component = np.asarray(part_of, int)[ring_of]

    @functools.cached_property
    def tolerant(self) -> shapely.Geometry:
        """F ⊕ τ (prepared): only for admitting query points (built on first use)."""
        tolerant = shapely.buffer(self.region, self.tau, join_style="mitre")
        shapely.prepare(tolerant)
        return tolerant

    @functools.cached_property
    def _inflated_tree(self) -> shapely.STRtree:
        return shapely.STRtree(self.inflated)

    # -- construction -------------------------------------------------------------

    @classmethod
    def build(cls, obstacles, bounds_min, bounds_max, radius: float,
              arc_step: float = DEFAULT_ARC_STEP) -> "FreeSpace":
        """Inflates ``obstacles`` (scenario-like objects with ``polygon`` or
        ``cylinder``, world frame) by ``radius`` and shrinks the bounds by it."""
        lo_w = _finite_point(bounds_min, "bounds.min")
        hi_w = _finite_point(bounds_max, "bounds.max")
        if not np.all(lo_w < hi_w):
            raise InvalidGeometryError(
                f"bounds.min {lo_w.tolist()} must be below bounds.max {hi_w.tolist()}",
                field="bounds")
        radius = float(radius)
        if not (np.isfinite(radius) and radius >= 0):
            raise InvalidGeometryError(f"must be finite and not negative, got {radius}",
                                       field="radius")
        origin = np.round((lo_w + hi_w) / 2)
        lo, hi = lo_w - origin + radius, hi_w - origin - radius
        if not np.all(lo < hi):
            raise InvalidGeometryError(
                f"the workspace {lo_w.tolist()}..{hi_w.tolist()} is narrower than the "
                f"robot's diameter {2 * radius} m", field="bounds")
        diagonal = float(np.linalg.norm(hi_w - lo_w))
        tau = max(1e-9 * diagonal, 8 * float(np.spacing(np.abs(origin).max() + diagonal)))
        inflated = [inflate_obstacle(o, radius, origin, i, arc_step)
                    for i, o in enumerate(obstacles)]
        labels = [obstacle_label(o, i) for i, o in enumerate(obstacles)]
        region = _areas(shapely.box(*lo, *hi).difference(shapely.union_all(inflated)))
        for _ in range(2):  # plugs can themselves come within τ of an edge
            contacts = _self_contacts(region, tau)
            if not len(contacts):
                break
            half = PLUG_HALF_WIDTH * tau
            plugs = shapely.box(*(contacts - half).T, *(contacts + half).T)
            region = _areas(region.difference(shapely.union_all(plugs)))
        return cls(origin, lo, hi, radius, tau, region, inflated, labels)

    # -- queries --------------------------------------------------------------------

    def to_local(self, point_world, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(world, local): a query point as given and in the local frame, after
        checking it is a finite [x, y]."""
        try:
            if isinstance(point_world, (str, bytes)):
                raise TypeError
            x, y = (float(v) for v in point_world)
        except (TypeError, ValueError):
            raise InvalidQueryError(f"expected [x, y], got {point_world!r}"[:100],
                                    field=name) from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise InvalidQueryError(f"must be finite, got {[x, y]}", field=name)
        return np.array((x, y)), np.array((x - self._origin[0], y - self._origin[1]))

    def admitted(self, p: np.ndarray, name: str, reach: float = 0.0) -> np.ndarray:
        """The local point p if it lies in F, else its nearest point of F if that is
        within max(τ, ``reach``) (m); else the typed error of :meth:`check_admissible`."""
        x, y = float(p[0]), float(p[1])
        if shapely.intersects_xy(self.region, x, y):
            return p
        nearest = nearest_free_point(self.region, p, max(self.tau, reach))
        if nearest is not None:
            return nearest
        self.check_admissible(p, name)
        raise InsideObstacleError(f"{format_point(p + self.origin)} cannot be joined to "
                                  f"the free space", field=name)  # not expected

    def check_admissible(self, p: np.ndarray, name: str) -> None:
        """Raises OutsideWorkspaceError / InsideObstacleError unless the local point p
        is in the free space (up to τ); the message names the point and obstacle."""
        x, y = float(p[0]), float(p[1])
        lo, hi, tau = self.lo, self.hi, self.tau
        inside_box = (lo[0] - tau <= x <= hi[0] + tau) and (lo[1] - tau <= y <= hi[1] + tau)
        if inside_box and shapely.intersects_xy(self.tolerant, x, y):
            return
        world = format_point(p + self.origin)
        radius = f"the robot radius {format_number(self.radius)} m"
        if not inside_box:
            raise OutsideWorkspaceError(
                f"{world} is outside the workspace {format_point(lo + self.origin)}.."
                f"{format_point(hi + self.origin)} (the bounds shrunk by {radius})",
                field=name)
        hits = self._inflated_tree.query(shapely.Point(p), predicate="intersects")
        names = ", ".join(self.labels[i] for i in sorted(hits))
        if len(hits) == 1:
            where = f"inside obstacle {names}"
        elif hits.size:
            where = f"inside the merged obstacles {names}"
        else:  # in a plug between obstacles that touch
            near = self._inflated_tree.query(shapely.Point(p), predicate="dwithin",
                                             distance=10 * self.tau)
            names = ", ".join(self.labels[i] for i in sorted(near)) or "and the walls"
            where = f"in the zero-width gap between touching obstacles {names}"
        raise InsideObstacleError(f"{world} is {where} (inflated by {radius})", field=name)

    def segments_admissible(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(K,) whether each segment p[k]–q[k] (local, (K, 2) or (2,)) lies in F
        (exactly: no tolerance, see the module docstring)."""
        p, q = np.broadcast_arrays(np.atleast_2d(p), np.atleast_2d(q))
        ok = shapely.covers(self.region, shapely.linestrings(np.stack([p, q], axis=1)))
        same = (p[:, 0] == q[:, 0]) & (p[:, 1] == q[:, 1])  # zero length: a point
        if same.any():
            ok[same] = shapely.intersects_xy(self.region, *p[same].T)
        return ok

    def segments_admissible_near(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """:meth:`segments_admissible` for many segments at once, each tested only
        against the parts of the complement of F whose bounding box it meets (an
        STRtree): a segment lies in F iff it meets none of their interiors, i.e. every
        one it meets it only touches. (F of several parts: :meth:`segments_admissible`.)"""
        parts = self._blocked_parts
        if parts is None:
            return self.segments_admissible(p, q)
        p, q = np.broadcast_arrays(np.atleast_2d(p), np.atleast_2d(q))
        lines = shapely.linestrings(np.stack([p, q], axis=1))
        same = (p[:, 0] == q[:, 0]) & (p[:, 1] == q[:, 1])
        lines[same] = shapely.points(p[same])
        line, part = self._blocked_tree.query(lines, predicate="intersects")
        ok = np.ones(len(lines), bool)
        ok[line[~shapely.touches(lines[line], parts[part])]] = False
        return ok

    @functools.cached_property
    def _blocked_parts(self):
        """The closed complement of F (one polygon) in a box 1 m round the workspace,
        in parts: F's holes, and the frame between its outer ring and the box (None
        for F of several parts)."""
        if shapely.get_type_id(self.region) != 3:
            return None
        lo, hi = self.lo - 1.0, self.hi + 1.0
        frame = shapely.Polygon([lo, (hi[0], lo[1]), hi, (lo[0], hi[1])],
                                [self.region.exterior.coords])
        parts = np.array([frame, *(shapely.Polygon(r.coords) for r in self.region.interiors)],
                         dtype=object)
        shapely.prepare(parts)
        return parts

    @functools.cached_property
    def _blocked_tree(self) -> shapely.STRtree:
        return shapely.STRtree(self._blocked_parts)

    def segment_admissible(self, p: np.ndarray, q: np.ndarray) -> bool:
        """Whether the one segment p–q (local) lies in F."""
        if p[0] == q[0] and p[1] == q[1]:
            return bool(shapely.intersects_xy(self.region, p[0], p[1]))
        return bool(self.region.covers(shapely.LineString([p, q])))

    def component_of(self, p: np.ndarray) -> int:
        """Index of the connected part of F that holds p (up to τ), or -1."""
        for k, part in enumerate(self.parts):
            if part.distance(shapely.Point(p)) <= self.tau:
                return k
        return -1

    def labels_around(self, component: int) -> list[str]:
        """Names of the obstacles that bound one connected part of F."""
        ring = self.parts[component].boundary
        hits = self._inflated_tree.query(ring, predicate="dwithin", distance=10 * self.tau)
        return [self.labels[i] for i in sorted(hits)]

    def obstacles_world(self) -> list[shapely.Polygon]:
        """The merged, inflated obstacles as shapely polygons in the world frame."""
        blocked = shapely.box(*self.lo, *self.hi).difference(self.region)
        parts = getattr(blocked, "geoms", [blocked])
        return [shapely.transform(g, lambda xy: xy + self.origin) for g in parts
                if not g.is_empty]


def _areas(geometry: shapely.Geometry) -> shapely.Geometry:
    """The polygons of a set operation's result: a zero-width part (a line or point
    left between obstacles that touch) is no free space."""
    if shapely.get_type_id(geometry) == 3 and not shapely.is_empty(geometry):
        return geometry  # one polygon (the usual case)
    parts = [g for g in shapely.get_parts(geometry) if g.geom_type == "Polygon"
             and not g.is_empty]
    return parts[0] if len(parts) == 1 else shapely.MultiPolygon(parts)


def nearest_free_point(region: shapely.Geometry, p, within: float):
    """A point of the closed ``region`` nearest to p ((2,), same frame), exactly in it
    (``intersects``), if one is within ``within``; else None. p itself if it lies in
    the region. The nearest boundary point that GEOS computes can be off the region
    by rounding; it is then moved into it along the normal of the nearest edge, by
    steps from one ulp up (never beyond ``within`` of p)."""
    p = np.asarray(p, float)
    point = shapely.Point(p)
    if region.intersects(point):
        return p
    if not region.distance(point) <= within:
        return None
    q = np.asarray(shapely.ops.nearest_points(region, point)[0].coords[0])
    if region.intersects(shapely.Point(q)):
        return q
    rings = [np.asarray(r.coords) for part in getattr(region, "geoms", [region])
             for r in [part.exterior, *part.interiors]]
    a = np.concatenate([r[:-1] for r in rings])
    e = np.concatenate([np.diff(r, axis=0) for r in rings])
    t = np.clip(np.einsum("ij,ij->i", q - a, e) / np.einsum("ij,ij->i", e, e), 0, 1)
    k = int(np.argmin(np.hypot(*(a + t[:, None] * e - q).T)))
    normal = np.array([-e[k, 1], e[k, 0]]) / np.hypot(*e[k])
    step = float(np.spacing(np.abs(q).max() + 1.0))
    while step <= within:
        for candidate in (q + step * normal, q - step * normal):
            if (np.hypot(*(candidate - p)) <= within
                    and region.intersects(shapely.Point(candidate))):
                return candidate
        step *= 2
    return None


def _self_contacts(region: shapely.Geometry, tau: float, window=None) -> np.ndarray:
    """Points where the boundary of ``region`` comes within ``tau`` of itself, away
    from a vertex's own two edges: a vertex within τ of a non-adjacent edge. (Two
    non-crossing segments are closest at an endpoint of one of them, so this finds
    every near-contact of edges too.) With ``window`` (xmin, ymin, xmax, ymax), only
    the vertices in it and the edges that meet it are looked at."""
    parts = np.array([p for p in shapely.get_parts(region) if not p.is_empty], dtype=object)
    rings = shapely.get_rings(parts)
    if window is not None:  # only the rings whose bounding box meets the window
        lo, hi = np.asarray(window[:2], float), np.asarray(window[2:], float)
        box = shapely.bounds(rings).reshape(-1, 4)
        rings = rings[np.all((box[:, :2] <= hi) & (box[:, 2:] >= lo), axis=1)]
    vertices, prv, nxt, _ = _ring_arrays(rings)
    return ring_contacts(vertices, prv, nxt, tau, window)


def ring_contacts(vertices: np.ndarray, prv: np.ndarray, nxt: np.ndarray, tau: float,
                  window=None) -> np.ndarray:
    """:func:`_self_contacts` of the rings given as arrays (vertices (V, 2), the
    indices of each one's ring neighbours, as :attr:`FreeSpace.vertices`)."""
    if not len(vertices):
        return np.zeros((0, 2))
    index = np.arange(len(vertices))
    vs, es = index, index
    if window is not None:
        lo, hi = np.asarray(window[:2], float), np.asarray(window[2:], float)
        ends = vertices[nxt]
        meets = np.all((np.minimum(vertices, ends) <= hi)
                       & (np.maximum(vertices, ends) >= lo), axis=1)  # bounding boxes
        vs = index[np.all((vertices >= lo) & (vertices <= hi), axis=1)]
        es = index[meets]
    if window is not None and len(vs) * len(es) <= SMALL_CONTACT_TEST:  # a few: numpy
        v, e = np.nonzero(_point_segment_distance(vertices[vs], vertices[es],
                                                  vertices[nxt[es]]) <= tau)
    else:
        edges = shapely.linestrings(np.stack([vertices[es], vertices[nxt[es]]], axis=1))
        tree = shapely.STRtree(edges)
        v, e = tree.query(shapely.points(vertices[vs]), predicate="dwithin", distance=tau)
    v, e = vs[v], es[e]
    contact = (e != v) & (e != prv[v])
    if not contact.any():
        return np.zeros((0, 2))
    return np.unique(vertices[v[contact]], axis=0)


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(P, E) distances from points p (P, 2) to segments a[k]–b[k] (E, 2), as GEOS
    computes them (projection clamped to the segment)."""
    ex, ey = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    wx, wy = p[:, None, 0] - a[:, 0], p[:, None, 1] - a[:, 1]
    length2 = ex * ex + ey * ey
    positive = length2 > 0
    t = np.clip((wx * ex + wy * ey) / np.where(positive, length2, 1.0), 0.0, 1.0)
    t = np.where(positive, t, 0.0)
    return np.hypot(wx - t * ex, wy - t * ey)


def _ring_arrays(rings):
    """(vertices (V, 2), prev, next, ring index) of ``rings`` (shapely LinearRings, in
    order), without the closing vertices."""
    coords, ring_of = shapely.get_coordinates(rings, return_index=True)
    last = np.append(ring_of[1:] != ring_of[:-1], True) if len(ring_of) else \
        ring_of.astype(bool)
    vertices, ring_of = coords[~last], ring_of[~last]
    sizes = np.bincount(ring_of, minlength=len(rings)).astype(int)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int)
    local = np.arange(len(vertices)) - starts[ring_of]
    nxt = starts[ring_of] + (local + 1) % sizes[ring_of]
    prv = starts[ring_of] + (local - 1) % sizes[ring_of]
    return vertices, prv, nxt, ring_of


def _finite_point(value, field: str) -> np.ndarray:
    try:
        p = np.asarray(value, dtype=float).reshape(2)
    except (TypeError, ValueError):
        raise InvalidGeometryError(f"expected [x, y], got {value!r}"[:100], field=field) from None
    if not np.all(np.isfinite(p)):
        raise InvalidGeometryError(f"must be finite, got {p.tolist()}", field=field)
    return p
