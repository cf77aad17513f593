"""A planar LiDAR: its configuration and exact, vectorised ray casting.

Frames and units: a pose is [x, y, θ] in the world frame W (m, rad); beam angles are
in the robot's body frame (rad, 0 = straight ahead, counter-clockwise positive), so
beam b points along θ + angles[b] in W. Ranges are metres from the robot's centre
(the laser is taken to sit there).

A range is the distance to the first point of the ray that lies in an obstacle
(its closed shape: a ray that starts inside or on an obstacle measures 0), exact for
cylinders and polygons. **No return is ``inf``**: nothing within ``range_max``, or the
first obstacle closer than ``range_min`` (a real laser cannot measure that close; the
obstacle still hides what lies behind it). The workspace bounds are not walls: they
constrain where the robot may go, they do not reflect.
"""

import dataclasses as dc
import math
import weakref

import numpy as np

from drake_nav import kernels
from drake_nav.errors import InputError
from drake_nav.geometry import ObstacleSet

#: The most beams a configuration may have (a 360° laser at 0.0036°).
MAX_BEAMS = 100_000
#: The fastest scan rate (Hz), as for the pose sensor.
MAX_RATE_HZ = 1000.0


@dc.dataclass
class LidarConfig:
    """A planar laser scanner (the ``lidar:`` block of a robot-model or scenario file).

    ``fov_deg`` field of view (degrees, centred on the heading), ``resolution_deg``
    nominal angle between beams (degrees), ``range_max`` / ``range_min`` (m),
    ``rate_hz`` scans per second, ``noise_m`` 1-σ Gaussian range noise (m).
    """

    fov_deg: float = 270.0
    resolution_deg: float = 0.5
    range_max: float = 20.0
    rate_hz: float = 20.0
    noise_m: float = 0.01
    range_min: float = 0.0

    @property
    def beam_count(self) -> int:
        """B: the beams span the field of view end to end (``fov/resolution + 1``
        beams, rounded), or the full circle without repeating its first beam."""
        steps = round(self.fov_deg / self.resolution_deg)
        return max(1, steps if self.fov_deg >= 360.0 else steps + 1)

    @property
    def spacing(self) -> float:
        """The actual angle between consecutive beams (rad): the field of view split
        evenly, within rounding of ``resolution_deg``."""
        b = self.beam_count
        if self.fov_deg >= 360.0:
            return 2 * math.pi / b
        return math.radians(self.fov_deg) / max(b - 1, 1)

    @property
    def period(self) -> float:
        """1 / rate_hz (s)."""
        return 1.0 / self.rate_hz

    def angles(self) -> np.ndarray:
        """(B,) beam angles in the body frame (rad), increasing, centred on 0."""
        b = self.beam_count
        if self.fov_deg >= 360.0:
            return -math.pi + self.spacing * np.arange(b)
        return (np.arange(b) - (b - 1) / 2.0) * self.spacing

    def check(self) -> "LidarConfig":
        """Raises :class:`~drake_nav.errors.InputError` (``field`` = the bad field)
        unless every value is usable; returns self."""
        for key in ("fov_deg", "resolution_deg", "range_max", "rate_hz", "noise_m",
                    "range_min"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise InputError(f"must be a finite number, got {value!r}", field=key)
        for key in ("fov_deg", "resolution_deg", "range_max", "rate_hz"):
            if getattr(self, key) <= 0:
                raise InputError(f"must be positive, got {getattr(self, key)}", field=key)
        if self.fov_deg > 360.0:
            raise InputError(f"must be at most 360, got {self.fov_deg}", field="fov_deg")
        if self.rate_hz > MAX_RATE_HZ:
            raise InputError(f"must be at most {MAX_RATE_HZ:g}, got {self.rate_hz}",
                             field="rate_hz")
        if self.fov_deg / self.resolution_deg > MAX_BEAMS:
            raise InputError(f"{self.fov_deg} / {self.resolution_deg} gives more than "
                             f"{MAX_BEAMS} beams", field="resolution_deg")
        for key in ("noise_m", "range_min"):
            if getattr(self, key) < 0:
                raise InputError(f"must not be negative, got {getattr(self, key)}", field=key)
        if self.range_min >= self.range_max:
            raise InputError(f"must be below range_max ({self.range_max}), got "
                             f"{self.range_min}", field="range_min")
        return self


def cast_rays(pose, angles_body, obstacles, range_max: float,
              range_min: float = 0.0) -> np.ndarray:
    """(B,) exact ranges (m) of the rays from ``pose`` [x, y, θ] (W) along θ +
    ``angles_body`` (rad) to ``obstacles`` (an :class:`ObstacleSet` or a list of
    :class:`~drake_nav.scenario.Obstacle`); ``inf`` where there is no return (see the
    module docstring; ``range_min`` as there).

    Obstacles whose bounding box lies farther than ``range_max`` are dropped first;
    then every ray meets every cylinder (a quadratic) and every polygon edge (a 2×2
    solve) at once, as (B, N) and (B, E) arrays: no Python loop over rays or edges.
    With many cylinders (more than :data:`DENSE_PAIRS` pairs), each meets only the
    beams within its angular extent, as flat arrays of (beam, cylinder) pairs.
    """
    p = np.asarray(pose, float).reshape(3)
    alpha = p[2] + np.asarray(angles_body, float).reshape(-1)
    first = np.full(alpha.shape, np.inf)  # each ray's first contact so far
    if not isinstance(obstacles, ObstacleSet):
        obstacles = ObstacleSet(obstacles)
    near = obstacles.near(p[:2], p[:2], margin=range_max)
    if alpha.size == 0 or near.size == 0:
        return first
    s, (ax, ay, ex, ey) = _prepared(obstacles, near)
    dx, dy = np.cos(alpha), np.sin(alpha)
    if s.radii.size:
        _cylinder_ranges(p, alpha, dx, dy, s.centers, s.radii, first)
    if s._a.size and kernels.edge_ranges is not None:
        # The same arithmetic compiled (drake_nav.kernels), without the (E, B) arrays.
        kernels.edge_ranges(p[0], p[1], dx, dy, ax, ay, ex, ey, first)
    elif s._a.size:
        # Edges a + u e, u in [0, 1]; ray p + t d: t = (w × e)/(d × e), u = (w × d)/(d × e).
        # (E, B) arrays, the beams contiguous: numpy reduces over the edges (axis 0)
        # an order of magnitude faster than along a short last axis.
        wx, wy = (ax - p[0])[:, None], (ay - p[1])[:, None]
        ex, ey = ex[:, None], ey[:, None]
        den = dx * ey - dy * ex
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (wx * ey - wy * ex) / den
            u = (wx * dy - wy * dx) / den
        eps = 1e-12
        hit = (den != 0.0) & (u >= -eps) & (u <= 1.0 + eps) & (t >= 0.0)
        np.minimum(first, np.where(hit, t, np.inf).min(axis=0), out=first)
    if s._a.size:
        # A ray from inside (or on) a polygon returns 0 (only a polygon whose box
        # holds the origin can).
        boxes = s.containing_boxes(p[:2])
        if boxes.size:
            polygons = boxes[~s._is_cylinder[boxes]]
            if polygons.size and s.min_signed_distance(p[:2], polygons) <= 0.0:
                first[:] = 0.0
    keep_within(first, range_min, range_max)
    return first


def keep_within(ranges, range_min: float, range_max: float) -> None:
    """Sets the ``ranges`` (B,) (m) outside [range_min, range_max] to ``inf`` (no
    return), in place."""
    if kernels.keep_within is not None:  # the same test compiled (drake_nav.kernels)
        kernels.keep_within(ranges, float(range_min), float(range_max))
    else:
        ranges[~((ranges >= range_min) & (ranges <= range_max))] = np.inf


#: Per world (an ObstacleSet, immutable), the subsets within range last cast from.
_PREPARED = weakref.WeakKeyDictionary()


def _prepared(obstacles: ObstacleSet, near: np.ndarray):
    """The subset ``near`` of ``obstacles`` and its valid polygon edges (a_x, a_y, e_x,
    e_y), kept while the same obstacles are within range (a static world: every scan
    from nearby reuses them)."""
    key = near.tobytes()
    cached = _PREPARED.get(obstacles)
    if cached is None or cached[0] != key:
        s = obstacles.subset(near)
        valid = s._valid.ravel()
        edges = (s._a[..., 0].ravel()[valid], s._a[..., 1].ravel()[valid],
                 s._ab[..., 0].ravel()[valid], s._ab[..., 1].ravel()[valid])
        cached = (key, s, edges)
        _PREPARED[obstacles] = cached
    return cached[1], cached[2]


#: Above this many (beam, cylinder) pairs, each cylinder meets only the beams within
#: its angular extent (BARN: 811 beams × 250 cylinders).
DENSE_PAIRS = 20_000


def _cylinder_ranges(p, alpha, dx, dy, centers, radii, first) -> None:
    """``first`` (B,) lowered to each ray's first contact with the cylinders:
    |p + t d - c|² = r², t² + 2 b t + q = 0 with b = d·(p - c), q = |p - c|² - r²."""
    if len(alpha) * len(radii) <= DENSE_PAIRS and kernels.cylinder_contacts is not None:
        # The same arithmetic compiled (drake_nav.kernels), without the (N, B) arrays.
        kernels.cylinder_contacts(p[0], p[1], dx, dy, centers[:, 0], centers[:, 1], radii,
                                  first)
        return
    ox, oy = p[0] - centers[:, 0], p[1] - centers[:, 1]
    q = ox * ox + oy * oy - radii ** 2
    if (q <= 0.0).any():
        first[:] = 0.0  # the origin is inside (or on) a cylinder
        return
    if len(alpha) * len(radii) <= DENSE_PAIRS:
        # (N, B) arrays, reduced over the cylinders (axis 0: see cast_rays).
        beam, cyl = slice(None), slice(None)
        b = dx * ox[:, None] + dy * oy[:, None]
        q = q[:, None]
    else:
        # The beams within each cylinder's angular extent (widened by 1e-9 rad: the
        # quadratic decides), found on the sorted beam angles, over three turns.
        wrapped = np.mod(alpha + math.pi, 2 * math.pi) - math.pi
        order = np.argsort(wrapped)
        sorted_angles = wrapped[order]
        bearing = np.arctan2(-oy, -ox)
        half = np.arcsin(np.minimum(radii / np.sqrt(q + radii ** 2), 1.0)) + 1e-9
        starts, counts = [], []
        for turn in (-2 * math.pi, 0.0, 2 * math.pi):
            lo = np.searchsorted(sorted_angles, bearing - half + turn, "left")
            hi = np.searchsorted(sorted_angles, bearing + half + turn, "right")
            starts.append(lo)
            counts.append(np.maximum(hi - lo, 0))
        starts, counts = np.concatenate(starts), np.concatenate(counts)
        cyl = np.tile(np.arange(len(radii)), 3).repeat(counts)
        offsets = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        beam = order[np.repeat(starts, counts) + offsets]
        b = dx[beam] * ox[cyl] + dy[beam] * oy[cyl]
        q = q[cyl]
    disc = b * b - q
    near_root = -b - np.sqrt(np.maximum(disc, 0.0))
    t = np.where((disc >= 0.0) & (near_root >= 0.0), near_root, np.inf)
    if isinstance(beam, slice):
        np.minimum(first, t.min(axis=0), out=first)
    else:
        np.minimum.at(first, beam, t)


def scan_points(pose, angles_body, ranges, beams=None) -> tuple[np.ndarray, np.ndarray]:
    """The returns of a scan as points in W: ((M, 2) points, (M,) indices of the beams
    with a finite range, or the given ``beams``), from ``pose`` [x, y, θ]."""
    p = np.asarray(pose, float).reshape(3)
    r = np.asarray(ranges, float).reshape(-1)
    index = np.flatnonzero(np.isfinite(r)) if beams is None else beams
    alpha = p[2] + np.asarray(angles_body, float).reshape(-1)[index]
    r = r[index]
    # p + r (cos α, sin α), a column at a time (numpy broadcasts over an (M, 2) array
    # several times slower).
    x, y = np.cos(alpha), np.sin(alpha)
    x *= r
    x += p[0]
    y *= r
    y += p[1]
    points = np.empty((len(index), 2))
    points[:, 0], points[:, 1] = x, y
    return points, index
