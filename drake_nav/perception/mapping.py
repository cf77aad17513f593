"""The obstacles the stack knows: the modelled map plus obstacles detected in scans.

:class:`ObstacleMap` is a value: :meth:`ObstacleMap.update` with one scan returns a
new map (or the same object when the scan taught nothing), never changes the old
one. World frame W, metres and radians throughout.

One update:

1. The returns (:func:`~drake_nav.perception.lidar.scan_points` at the pose
   estimate) closer than the robot's radius are ignored (the robot itself, or an
   obstacle already in contact: no detection may cover the robot's own disk), and so
   is every ``inf`` (no return), and so is a return whose pose-induced uncertainty
   (``u`` below, less its range-noise term) exceeds ``max_uncertainty`` plus 3 σ of the
   filter's resting position deviation (``position_floor``: what a localised robot
   achieves): the estimate is too unsure of where it was taken
   (before the first pose measurements, or far away under a heading error). Mapping
   it would grow the detection by that much for good (detections only grow), and
   could close a passage the robot needs; it is mapped from a later scan, nearer or
   better localised. What is mapped still contains what it saw (below); what is not
   yet mapped is not claimed.
2. A return within ``u + explain_margin`` of a modelled obstacle's boundary, or inside
   one, is explained; ``u = 3 σ_range + 3 σ_position + 3 σ_heading · range`` bounds
   (at 3 σ) how far a measured point lies from the true surface point it saw.
3. The rest are linked to each other and to the points of existing detections when
   closer than the link distance ``link_factor · range · Δα + 6 σ_range + 6 σ_position
   + 6 σ_heading · range + link_floor`` (Δα the beam spacing): scipy's k-d tree and
   connected components. A component becomes a detection; detections it touches are
   merged into it (they persist and grow).
4. Each detection keeps at most one point per ``voxel`` (its points, downsampled),
   each with its own radius (next paragraph), and is drawn as one or more convex
   polygons: the points split recursively at the median of their principal axis
   (pieces overlap by a link distance) until every point of each piece's hull lies
   within ``split_tolerance`` of a return (sampled on a grid of ``split_tolerance /
   2``) and no hull meets the robot's disk at the scan pose, so that an L- or U-shaped
   wall does not fill a doorway or the space round the robot. A piece is the convex
   hull of its points' disks (polygons circumscribing them). Detections whose
   polygons come to overlap merge. A return whose disk the map's pieces already
   contain, or whose voxel's kept disk covers it, teaches nothing and is dropped.

Why a detection contains the part of the obstacle it saw: the true point h_i seen
by a beam is within u_i of the measured point m_i (3 σ). Between two consecutive
hits on one obstacle the true boundary stays within c/2 of the chord h_i h_(i+1)
(c its length) when it is an arc of at most a half circle or has one corner of at
least 90° there (Thales); the chord is within max(u) of the measured chord, and
c ≤ c_measured + 2·3 σ_range (the pose error moves the whole scan rigidly, which
keeps lengths). So the disk of radius ``max(u_i, u_j) + c_measured / 2 + 3 σ_range``
about each end of a linked pair (``u_i`` alone for a lone hit) covers its hit and,
with the other end's, the boundary between them: the hull of the two disks
contains the chord's neighbourhood of that width. A voxel keeps the point of largest
radius and widens it to ``max_j(|m_j − m| + r_j)`` over the voxel's returns, so it
covers their disks (at most a voxel diagonal more). Each point keeps its own radius:
a far, uncertain return grows only its own part of a detection, not the whole.
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math
from collections.abc import Sequence

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from drake_nav import kernels
from drake_nav.geometry import ObstacleSet
from drake_nav.perception.lidar import LidarConfig, scan_points


@dc.dataclass(frozen=True)
class MapperSettings:
    """How scans become detections (see the module docstring for each term).

    ``robot_radius`` (m); ``range_noise`` σ_range (m); ``beam_spacing`` Δα (rad);
    ``range_max`` (m); ``explain_margin`` (m) added to the explain tolerance;
    ``link_factor``, ``link_floor`` (m) of the link distance; ``split_tolerance`` (m);
    ``voxel`` (m); ``quad_segs``: segments per quarter circle of the grown corners;
    ``max_depth`` of the recursive split; ``max_uncertainty`` (m): returns whose
    pose-induced uncertainty exceeds this beyond what a localised robot achieves are
    not mapped (step 1);
    ``position_floor`` (m): that achievable part, the pose filter's resting position
    standard deviation (0: a perfect sensor). The threshold is ``max_uncertainty +
    3 position_floor``: with the Monte Carlo sites' camera (2 cm, half the frames
    lost) the resting 3 σ alone is 4.6 cm, and 3 σ_range + 3 σ_position exceeded the
    bare 8 cm at every range, so nothing was ever mapped and the robot drove into
    the bucket.
    """

    robot_radius: float
    range_noise: float = 0.01
    beam_spacing: float = math.radians(0.5)
    range_max: float = 20.0
    explain_margin: float = 0.03
    link_factor: float = 3.0
    link_floor: float = 0.05
    split_tolerance: float = 0.15
    voxel: float = 0.02
    quad_segs: int = 2
    max_depth: int = 10
    max_uncertainty: float = 0.08
    position_floor: float = 0.0

    @property
    def uncertainty_limit(self) -> float:
        """The largest pose-induced uncertainty (m) of a mapped return (its u less
        the range-noise term)."""
        return self.max_uncertainty + 3.0 * self.position_floor

    def margin_bound(self, range_m: float) -> float:
        """The most (m) a detection seen from ``range_m`` away grows beyond what it saw:
        the largest mapped uncertainty, half a beam's chord, the chord's range noise
        and a voxel diagonal (module docstring)."""
        return (self.uncertainty_limit + 0.5 * range_m * self.beam_spacing
                + 6.0 * self.range_noise + self.voxel * math.sqrt(2))

    def growth_bound(self, range_m: float) -> float:
        """The farthest (m) a detection seen from ``range_m`` away reaches beyond the
        true surface: a mapped return's own error plus the grown margin, as the
        circumscribing buffer applies it."""
        circumscribe = math.cos(math.pi / (4 * self.quad_segs))
        return (self.uncertainty_limit + 3.0 * self.range_noise
                + self.margin_bound(range_m) / circumscribe)

    @classmethod
    def for_lidar(cls, config: LidarConfig, robot_radius: float, **overrides) -> "MapperSettings":
        """Settings for a laser ``config`` and a robot of ``robot_radius`` (m)."""
        return cls(robot_radius=float(robot_radius), range_noise=config.noise_m,
                   beam_spacing=config.spacing, range_max=config.range_max, **overrides)


@dc.dataclass(frozen=True)
class Detection:
    """One detected obstacle: its kept points (n, 2) and their link distances (n,)
    and margins before the voxel term (n,), its voxel keys (n,) (complex kx + i ky),
    the grown margin (m) and its convex ``pieces`` (shapely polygons)."""

    id: int
    points: np.ndarray
    link: np.ndarray
    weight: np.ndarray
    keys: np.ndarray
    margin: float
    pieces: tuple
    box: np.ndarray  # [x_min, y_min, x_max, y_max] of the pieces


class ObstacleMap:
    """The modelled obstacles plus the detections, as an immutable value.

    ``ObstacleMap(modelled_obstacles, settings)`` is the map before any scan. Attributes:
    ``version`` (starts at 0, +1 for every update that changes the detections; equal
    versions of one lineage mean equal detections), ``detections`` (a tuple of
    :class:`Detection`). :meth:`obstacles` lists the detections as
    :class:`~drake_nav.scenario.Obstacle` polygons, :meth:`obstacle_set` is the
    :class:`~drake_nav.geometry.ObstacleSet` of the modelled obstacles and the
    detections, built once per map.
    """

    def __init__(self, modelled_obstacles: Sequence = (), settings: MapperSettings | None = None):
        self.settings = settings if settings is not None else MapperSettings(robot_radius=0.0)
        self.modelled = list(modelled_obstacles)
        self._modelled_set = ObstacleSet(self.modelled)
        self.detections: tuple[Detection, ...] = ()
        self.version = 0
        self._next_id = 0
        self._keys = np.zeros(0, complex)  # every detection's voxel keys, sorted
        self._owner_weight = np.zeros(0)   # the kept point's radius, per key
        self._owner_point = np.zeros((0, 2))  # the kept point, per key
        self._obstacles = None
        self._set = None
        self._pieces_union = None

    # Immutable: copies are the object itself (pydrake copies abstract values).
    def __deepcopy__(self, memo) -> "ObstacleMap":
        return self

    def __copy__(self) -> "ObstacleMap":
        return self

    @property
    def fingerprint(self) -> int:
        """Identifies the detections by value (their polygons)."""
        return hash(tuple(np.asarray(p.exterior.coords).tobytes()
                          for d in self.detections for p in d.pieces))

    def obstacles(self) -> list:
        """The detections as :class:`~drake_nav.scenario.Obstacle` polygons
        (``modelled=False``, named ``detection_K``, K = 0, 1, … in map order), one per
        convex piece."""
        if self._obstacles is None:
            from drake_nav.scenario import Obstacle  # scenario.py imports pydrake
            shapes = [p for d in self.detections for p in d.pieces]
            self._obstacles = [
                Obstacle(polygon=np.asarray(p.exterior.coords)[:-1].tolist(), modelled=False,
                         name=f"detection_{k}") for k, p in enumerate(shapes)]
        return list(self._obstacles)

    def obstacle_set(self) -> ObstacleSet:
        """The modelled obstacles, then the detections (:meth:`obstacles`)."""
        if self._set is None:
            self._set = (self._modelled_set if not self.detections
                         else ObstacleSet(self.modelled + self.obstacles()))
        return self._set

    # ------------------------------------------------------------------
    def update(self, ranges, angles, pose, position_std: float = 0.0,
               heading_std: float = 0.0) -> "ObstacleMap":
        """The map after one scan: ``ranges`` (B,) (m, ``inf`` = no return) along the
        body-frame ``angles`` (B,) (rad), taken at the pose estimate ``pose`` [x, y, θ]
        whose position and heading standard deviations are ``position_std`` (m) and
        ``heading_std`` (rad). Returns ``self`` when nothing new was seen."""
        s = self.settings
        pose = np.asarray(pose, float).reshape(3)
        ranges = np.asarray(ranges, float).reshape(-1)
        # 1. The beams to map, chosen on their ranges before any point is made.
        sp, sh = max(float(position_std), 0.0), max(float(heading_std), 0.0)
        if kernels.mapped_beams is not None:  # the same steps compiled (drake_nav.kernels)
            beams, r, u = kernels.mapped_beams(
                ranges, float(s.robot_radius), float(s.range_max), s.range_noise + sp, sh,
                3.0 * s.range_noise, float(s.uncertainty_limit))
        else:
            beams = np.flatnonzero((ranges >= s.robot_radius) & (ranges <= s.range_max))
            r = ranges[beams]
            u = 3.0 * (s.range_noise + sp + sh * r)
            sure = u - 3.0 * s.range_noise <= s.uncertainty_limit
            beams, r, u = beams[sure], r[sure], u[sure]
        if not len(beams):
            return self
        points, _ = scan_points(pose, angles, ranges, beams)
        # 2. Explained by the modelled map.
        near = self._modelled_set.near(*_bounds(points), margin=float(u.max())
                                       + s.explain_margin)
        if near.size:
            gap = self._modelled_set.min_boundary_distance(points, near)
            free = gap > u + s.explain_margin
            if not free.any():
                return self
            # Inside a modelled obstacle (signed distance <= 0): the crossing rule alone,
            # except for a point whose gap is at rounding level, which may lie on a
            # boundary (distance 0). Only a point in an obstacle's box can be either.
            candidates = np.flatnonzero(free)
            candidates = candidates[_in_boxes(points[candidates], self._modelled_set.boxes[near])]
            if candidates.size:
                inside = self._modelled_set.strictly_inside(points[candidates], near)
                edge = gap[candidates] <= 1e-9
                if edge.any():
                    inside[edge] |= self._modelled_set.subset(near).signed_distance(
                        points[candidates[edge]]).min(axis=1) <= 0.0
                free[candidates[inside]] = False
                if not free.any():
                    return self
            points, beams, r, u = points[free], beams[free], r[free], u[free]
        if kernels.hit_radii is not None:  # the same arithmetic compiled (drake_nav.kernels)
            link, weight = kernels.hit_radii(
                points[:, 0], points[:, 1], beams, r, u, float(s.link_factor),
                float(s.beam_spacing), s.range_noise + sp, sh, float(s.link_floor),
                3.0 * s.range_noise)
        else:
            link = s.link_factor * r * s.beam_spacing + 6.0 * (s.range_noise + sp + sh * r) \
                + s.link_floor
            # Half the chord to each consecutive linked hit.
            chord = np.linalg.norm(np.diff(points, axis=0), axis=1)
            linked = (np.diff(beams) == 1) & (chord <= np.maximum(link[:-1], link[1:]))
            half = np.where(linked, chord / 2.0, 0.0)
            uu = np.maximum(u[:-1], u[1:])
            g = np.zeros(len(points))
            g[:-1] = np.maximum(g[:-1], np.where(linked, half, 0.0))
            g[1:] = np.maximum(g[1:], np.where(linked, half, 0.0))
            ulink = u.copy()
            ulink[:-1] = np.maximum(ulink[:-1], np.where(linked, uu, 0.0))
            ulink[1:] = np.maximum(ulink[1:], np.where(linked, uu, 0.0))
            # The chord's true length exceeds the measured one by at most 2·3 σ_range
            # (the pose error moves a whole scan rigidly).
            weight = ulink + g + np.where(g > 0, 3.0 * s.range_noise, 0.0)
        keys = self._voxel_keys(points)
        # One point per voxel, whose radius covers the voxel's other returns; then drop
        # those the map already holds.
        pick, weight = _one_per_voxel(points, weight, keys)
        if len(self._keys):
            at = np.clip(np.searchsorted(self._keys, keys[pick]), 0, len(self._keys) - 1)
            known = self._keys[at] == keys[pick]
            covered = known & (np.linalg.norm(points[pick] - self._owner_point[at], axis=1)
                               + weight <= self._owner_weight[at] + 1e-12)
            pick, weight = pick[~covered], weight[~covered]
        if len(pick) and self.detections:
            # A return whose disk the detections already contain teaches nothing.
            union, boundary = self._union()
            x, y = points[pick].T
            inside = shapely.contains_xy(union, x, y)
            inside[inside] = shapely.distance(boundary, shapely.points(
                points[pick][inside])) >= weight[inside]
            pick, weight = pick[~inside], weight[~inside]
        if not len(pick):
            return self
        new = (points[pick], link[pick], weight, keys[pick])
        return self._with_new_points(new, pose)

    def _union(self) -> tuple:
        """The union of every detection's pieces and its boundary (built once per map)."""
        if self._pieces_union is None:
            union = shapely.union_all([p for d in self.detections for p in d.pieces])
            shapely.prepare(union)
            self._pieces_union = union, union.boundary
        return self._pieces_union

    # ------------------------------------------------------------------
    def _voxel_keys(self, points: np.ndarray) -> np.ndarray:
        k = np.floor(points / self.settings.voxel)
        return k[:, 0] + 1j * k[:, 1]

    def _with_new_points(self, new, pose) -> "ObstacleMap":
        points, link, weight, keys = new
        reach = float(link.max())
        (x_lo, y_lo), (x_hi, y_hi) = _bounds(points)
        x_lo, y_lo, x_hi, y_hi = x_lo - reach, y_lo - reach, x_hi + reach, y_hi + reach
        near = [d for d in self.detections if d.box[0] <= x_hi + d.margin + reach
                and d.box[2] >= x_lo - d.margin - reach and d.box[1] <= y_hi + d.margin
                + reach and d.box[3] >= y_lo - d.margin - reach]
        far = [d for d in self.detections if not any(d is n for n in near)]
        all_points = np.concatenate([*(d.points for d in near), points])
        all_link = np.concatenate([*(d.link for d in near), link])
        owner = np.concatenate([*(np.full(len(d.points), k) for k, d in enumerate(near)),
                                np.full(len(points), -1)])
        # Pairs with a new point (the old points of a detection are chained below).
        fresh = np.flatnonzero(owner < 0)
        around = cKDTree(all_points).query_ball_point(points, float(all_link.max()))
        counts = np.fromiter(map(len, around), int, len(around))
        pairs = np.c_[np.repeat(fresh, counts),
                      np.fromiter((j for row in around for j in row), int, counts.sum())]
        length = np.linalg.norm(all_points[pairs[:, 0]] - all_points[pairs[:, 1]], axis=1)
        pairs = pairs[length <= np.maximum(all_link[pairs[:, 0]], all_link[pairs[:, 1]])]
        # Each existing detection stays in one piece: chain its points.
        same = np.flatnonzero(owner[:-1] == owner[1:])
        chain = np.c_[same, same + 1][owner[same] >= 0]
        edges = np.concatenate([pairs, chain])
        n = len(all_points)
        if kernels.components is not None:  # scipy's labels, compiled (drake_nav.kernels)
            label = kernels.components(n, edges[:, 0], edges[:, 1])
        else:
            graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
            _, label = connected_components(graph, directed=False)
        changed_labels = np.unique(label[fresh])
        # A detection is in one component (chained): its first point's.
        changed = set(changed_labels.tolist())
        starts = np.cumsum([0, *(len(d.points) for d in near)])[:-1]
        untouched = [d for d, first in zip(near, label[starts].tolist()) if first not in changed]
        next_id = self._next_id
        made = []
        all_weight = np.concatenate([*(d.weight for d in near), weight])
        all_keys = np.concatenate([*(d.keys for d in near), keys])
        for lab in changed_labels:
            members = np.flatnonzero(label == lab)
            olds = np.unique(owner[members][owner[members] >= 0])
            if olds.size:
                ident = min(near[k].id for k in olds)
            else:
                ident, next_id = next_id, next_id + 1
            made.append((ident, all_points[members], all_link[members], all_weight[members],
                         all_keys[members]))
        kept = far + untouched
        detections = [self._detection(*m, pose) for m in made]
        # Detections whose polygons overlap merge (until none do).
        result = list(kept)
        while detections:
            d = detections.pop()
            other = next((o for o in result + detections if _overlap(d, o)), None)
            if other is None:
                result.append(d)
                continue
            if any(o is other for o in result):
                result = [o for o in result if o is not other]
            else:
                detections = [o for o in detections if o is not other]
            detections.append(self._detection(
                min(d.id, other.id), np.r_[d.points, other.points], np.r_[d.link, other.link],
                np.r_[d.weight, other.weight], np.r_[d.keys, other.keys], pose))
        result.sort(key=lambda d: d.id)
        return self._replaced(tuple(result), next_id)

    def _detection(self, ident, points, link, weight, keys, pose) -> Detection:
        s = self.settings
        pick, weight = _one_per_voxel(points, weight, keys)
        points, link, keys = points[pick], link[pick], keys[pick]
        tree = cKDTree(points)
        parts = _split(points, link, s, np.asarray(pose[:2], float), s.max_depth, tree)
        pieces = hulls_of_disks(points, weight, parts, s.quad_segs)
        margin = float(weight.max())
        box = np.array(shapely.total_bounds(np.array(pieces)))
        return Detection(int(ident), points, link, weight, keys, margin, pieces, box)

    def _replaced(self, detections, next_id) -> "ObstacleMap":
        new = object.__new__(ObstacleMap)
        new.settings, new.modelled, new._modelled_set = self.settings, self.modelled, \
            self._modelled_set
        new.detections, new.version, new._next_id = detections, self.version + 1, next_id
        keys = np.concatenate([np.zeros(0, complex), *(d.keys for d in detections)])
        weights = np.concatenate([np.zeros(0), *(d.weight for d in detections)])
        points = np.concatenate([np.zeros((0, 2)), *(d.points for d in detections)])
        order = np.lexsort((keys.imag, keys.real))
        new._keys, new._owner_weight, new._owner_point = keys[order], weights[order], \
            points[order]
        new._obstacles = new._set = new._pieces_union = None
        return new


def hulls_of_disks(points, radius, parts, quad_segs: int) -> tuple:
    """For each index array of ``parts``, the convex hull (shapely polygon) of the disks
    of ``radius`` (m, per point) about those ``points`` (n, 2), each disk as the
    regular 4·``quad_segs``-gon that circumscribes it."""
    disks = points[:, None, :] + np.asarray(radius)[:, None, None] * _unit_polygon(quad_segs)[None]
    return tuple(shapely.convex_hull(np.array(
        [_points(disks[i].reshape(-1, 2)) for i in parts])))


@functools.cache
def _unit_polygon(quad_segs: int) -> np.ndarray:
    """(4·quad_segs, 2) the corners of the regular polygon that circumscribes the unit
    circle, a half step off the x axis (read-only: shared by every call)."""
    corners = 4 * quad_segs
    phase = 2.0 * np.pi * (np.arange(corners) + 0.5) / corners
    unit = np.c_[np.cos(phase), np.sin(phase)] / math.cos(math.pi / corners)
    unit.flags.writeable = False
    return unit


def _one_per_voxel(points, radius, keys) -> tuple[np.ndarray, np.ndarray]:
    """The index of one point per voxel ``keys`` (the one of largest ``radius``, m),
    ascending, and the radius (m) about it that covers every disk of its voxel:
    max(|p_j − p| + r_j)."""
    if kernels.one_per_voxel is not None:  # the same compiled (drake_nav.kernels)
        return kernels.one_per_voxel(points[:, 0], points[:, 1], radius, keys.real, keys.imag)
    order = np.lexsort((-radius, keys.imag, keys.real))
    first = np.r_[True, keys[order][1:] != keys[order][:-1]]
    starts = np.flatnonzero(first)
    kept = order[starts]
    group = np.cumsum(first) - 1
    reach = np.linalg.norm(points[order] - points[kept][group], axis=1) + radius[order]
    ascending = np.argsort(kept)
    return kept[ascending], np.maximum.reduceat(reach, starts)[ascending]


def _bounds(points) -> tuple[list, list]:
    """([x_min, y_min], [x_max, y_max]) of the points (n, 2), as floats, reduced along
    the rows of their (2, n) copy (numpy reduces an (n, 2) array over its first axis up
    to ten times slower)."""
    columns = points.T.copy()
    lo, hi = np.minimum.reduce(columns, axis=1), np.maximum.reduce(columns, axis=1)
    return lo.tolist(), hi.tolist()


def _in_boxes(points, boxes) -> np.ndarray:
    """(P,) whether each point (P, 2) lies in one of the ``boxes`` (K, 4) [x_min, y_min,
    x_max, y_max] widened by 1e-9 m: a point outside them (by more than rounding) is
    neither inside nor on the boundary of their obstacles."""
    if kernels.in_boxes is not None:  # the same comparisons compiled (drake_nav.kernels)
        return kernels.in_boxes(points, boxes)
    x, y = points[:, :1], points[:, 1:]
    return ((x >= boxes[:, 0] - 1e-9) & (x <= boxes[:, 2] + 1e-9) & (y >= boxes[:, 1] - 1e-9)
            & (y <= boxes[:, 3] + 1e-9)).any(axis=1)


def _overlap(a: Detection, b: Detection) -> bool:
    if a.box[0] > b.box[2] or b.box[0] > a.box[2] or a.box[1] > b.box[3] or b.box[1] > a.box[3]:
        return False
    return bool(np.any(shapely.intersects(np.array(a.pieces)[:, None],
                                          np.array(b.pieces)[None, :])))


def _split(points, link, s: MapperSettings, robot, depth, tree) -> list[np.ndarray]:
    """Index arrays of the convex pieces of ``points`` (see the module docstring);
    ``tree`` is the k-d tree of all of the detection's points."""
    index = np.arange(len(points))
    if len(points) <= 1 or depth <= 0:
        return [index]
    mean = np.add.reduce(points, axis=0) / len(points)  # np.mean's sum and division
    centred = points - mean
    _, vectors = np.linalg.eigh(centred.T @ centred)
    local = centred @ vectors  # principal axes: column 1 the major one
    if _hull_fits(local, (robot - mean) @ vectors, s, tree, vectors, mean):
        return [index]
    along = local[:, 1]
    ordered = np.sort(along)  # the median, as np.median computes it
    half = len(ordered) // 2
    cut = float(ordered[half] if len(ordered) % 2 else 0.5 * (ordered[half - 1] + ordered[half]))
    band = float(link.max()) / 2.0
    left, right = index[along <= cut + band], index[along >= cut - band]
    if len(left) == len(points) or len(right) == len(points):
        left, right = index[along <= cut], index[along > cut]
        if not len(left) or not len(right):
            return [index]
    return [part[i] for part in (left, right)
            for i in _split(points[part], link[part], s, robot, depth - 1, tree)]


def _hull_fits(local, robot, s: MapperSettings, tree, vectors, mean) -> bool:
    """Whether every point of the hull of the points ``local`` (in their principal
    frame) is within the split tolerance of a return of the detection (``tree``; on a
    grid of half the tolerance) and the hull keeps off the robot's disk (centre
    ``robot`` in the same frame)."""
    hull = shapely.convex_hull(_points(local))
    (x_lo, y_lo), (x_hi, y_hi) = _bounds(local)
    radius = s.robot_radius
    if radius > 0:
        # The hull lies in its box: only a box that comes near the disk needs the
        # exact distance (the slack keeps the shortcut on the safe side of rounding).
        rx, ry = float(robot[0]), float(robot[1])
        bx, by = max(x_lo - rx, rx - x_hi, 0.0), max(y_lo - ry, ry - y_hi, 0.0)
        if (bx * bx + by * by < (radius + 1e-9) ** 2
                and shapely.distance(hull, shapely.points(robot)) < radius):
            return False
    if not isinstance(hull, shapely.Polygon):
        return True  # collinear: within half the largest link of a point
    h = s.split_tolerance / 2.0
    # Cell centres; a hull thinner than a cell is sampled along its middle line.
    gx, gy = (np.arange(lo + h / 2, hi, h) if hi - lo >= h else np.array([(lo + hi) / 2])
              for lo, hi in ((x_lo, x_hi), (y_lo, y_hi)))
    gx, gy = np.repeat(gx[None], len(gy), axis=0).ravel(), np.repeat(gy, len(gx))
    inside = shapely.intersects_xy(hull, gx, gy)
    if not inside.any():
        return True
    grid = np.empty((np.count_nonzero(inside), 2))
    grid[:, 0], grid[:, 1] = gx[inside], gy[inside]
    grid = grid @ vectors.T + mean
    if kernels.near_all is not None:  # brute force, compiled (drake_nav.kernels)
        near = kernels.near_all(grid, tree.data, s.split_tolerance)
        if near != 2:
            return bool(near)
    gap, _ = tree.query(grid, distance_upper_bound=s.split_tolerance)
    return bool(np.isfinite(gap).all())


def _points(points: np.ndarray):
    """The points (n, 2) as one geometry for their convex hull: a line string through
    them (GEOS builds it ~3 times faster than a multipoint, and hulls the same
    coordinates), a point when there is one."""
    return shapely.linestrings(points) if len(points) > 1 else shapely.multipoints(points)
