"""ROS ``map_server`` occupancy grids as conservative obstacle polygons (docs/maps.md).

A grid is a YAML file (``image``, ``resolution``, ``origin`` [x, y, yaw], ``negate``,
``occupied_thresh``, ``free_thresh``, optional ``mode``: ``trinary`` (default),
``scale`` or ``raw``) beside its image (PGM, PNG, ...). :func:`load_occupancy_grid`
returns the blocked cells' polygons in the world frame.

Which cells are blocked (obstacles): every cell that is not free. As in ROS, a pixel
of value v has occupancy p = (255 − v) / 255 (v / 255 with ``negate``), the mean of
the colour channels, and is free when p < ``free_thresh``. Every other cell is an
obstacle: occupied (p ≥ ``occupied_thresh``; ROS says >, the boundary is taken as
occupied here) and unknown alike, which includes, in ``trinary`` mode, the map
saver's unknown value 205 whatever the thresholds say (with the common
``free_thresh: 0.25``, ROS's own loader would read 205 as free), any pixel that is
not opaque, and in ``scale`` mode the cells between the thresholds. In ``raw`` mode
the pixel is the occupancy in percent (0–100; anything else unknown).

Polygons (see docs/maps.md for the proof): the blocked cells' exact union is built
from row runs (axis-aligned, exact: no contour tracing, whose marching squares
would cut cell corners), each ring is simplified (Douglas–Peucker, topology
preserved) with tolerance t = half a cell, and the result is grown by t with mitred
joins beveled at the growth distance. A simplified chain stays within t of the
chain it replaces, so the region between them lies within t of the simplified ring:
the grown polygon contains every blocked cell, and no point of it is farther than
t + √2 t ≈ 1.2 cells from one.
(GEOS's simplifier can exceed its tolerance when it drops a ring's end vertex after
the chains next to it were shortened; the exact union is therefore added back, which
is a no-op wherever the bound held.)
Holes (free space that obstacles enclose, e.g. the whole site inside its outer
wall) stay free: a polygon with holes is cut into hole-free pieces. Holes smaller
than :data:`MIN_HOLE_AREA` are filled (no robot fits; filling only adds obstacle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
import shapely.affinity
import shapely.ops
import yaml

from drake_nav.errors import InputError
from drake_nav.maps.polygons import fill_small_holes, split_holes

#: Free holes smaller than this (m²) are filled: no robot model fits in one.
MIN_HOLE_AREA = 0.25
#: The largest image accepted (cells).
MAX_CELLS = 100_000_000
MODES = ("trinary", "scale", "raw")
KEYS = {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"}
REQUIRED = ("image", "resolution", "origin", "occupied_thresh", "free_thresh")
#: The value the ROS map saver writes for unknown cells.
UNKNOWN_PIXEL = 205


@dataclass
class GridMap:
    """An imported grid: ``polygons`` (shapely Polygons without holes, world frame, m),
    the map's ``extent`` (xmin, ymin, xmax, ymax, world frame: the axis-aligned box
    around the rotated image) and the ``blocked`` cell mask (row 0 at the top of the
    image), with what is needed to place a cell: ``resolution``, ``origin``."""

    polygons: list[shapely.Polygon]
    extent: tuple[float, float, float, float]
    blocked: np.ndarray
    resolution: float
    origin: tuple[float, float, float]

    def cell_boxes(self, mask: np.ndarray | None = None) -> list[shapely.Polygon]:
        """The world-frame squares of the cells in ``mask`` (default: the blocked ones)."""
        rows, cols = np.nonzero(self.blocked if mask is None else mask)
        return [shapely.affinity.affine_transform(shapely.box(c, r, c + 1, r + 1),
                                                  self.grid_to_world)
                for r, c in zip(self._flip(rows), cols)]

    def _flip(self, rows):
        return self.blocked.shape[0] - 1 - rows

    @property
    def grid_to_world(self) -> list[float]:
        """shapely affine parameters [a, b, d, e, xoff, yoff] from grid units (x right
        in columns, y up in rows from the bottom row) to the world frame."""
        x0, y0, yaw = self.origin
        c, s, r = math.cos(yaw), math.sin(yaw), self.resolution
        return [r * c, -r * s, r * s, r * c, x0, y0]


def load_occupancy_grid(path: str | Path) -> GridMap:
    """Reads a ROS map_server YAML and its image; the conservative obstacle polygons.
    Raises InputError (naming the file and field) for a map that cannot be used."""
    path = Path(path)
    source = str(path)
    meta = _read_yaml(path, source)
    image_path = path.parent / meta["image"]
    pixels, alpha = _read_image(image_path, source)
    blocked = blocked_cells(pixels, alpha, meta)
    grid = GridMap([], (0.0, 0.0, 0.0, 0.0), blocked, meta["resolution"],
                   tuple(meta["origin"]))
    polygons = conservative_polygons(blocked)
    world = [shapely.affinity.affine_transform(p, grid.grid_to_world) for p in polygons]
    world = fill_small_holes(shapely.union_all(world), MIN_HOLE_AREA)
    grid.polygons = split_holes(world)
    h, w = blocked.shape
    corners = shapely.affinity.affine_transform(shapely.box(0, 0, w, h), grid.grid_to_world)
    grid.extent = tuple(float(v) for v in corners.bounds)
    return grid


def blocked_cells(pixels: np.ndarray, alpha: np.ndarray | None, meta: dict) -> np.ndarray:
    """The obstacle mask (True: occupied or unknown) of an image (H×W, 0–255)."""
    mode = meta.get("mode", "trinary")
    value = pixels.astype(float)
    if mode == "raw":
        free = (pixels <= 100) & (value < 100 * meta["free_thresh"])
    else:
        p = value / 255.0 if meta.get("negate", 0) else (255.0 - value) / 255.0
        free = p < meta["free_thresh"]
        if mode == "trinary":
            free &= pixels != UNKNOWN_PIXEL
    if alpha is not None:
        free &= alpha == 255
    return ~free


def conservative_polygons(blocked: np.ndarray, tolerance: float = 0.5) -> list[shapely.Polygon]:
    """Polygons (grid units: x = column, y = row counted from the bottom) that contain
    every True cell of ``blocked``: the cells' exact union simplified within
    ``tolerance`` cells, then grown by ``tolerance`` with mitred joins beveled at
    :data:`MITRE_LIMIT` (they contain the round buffer), merged."""
    exact = exact_cell_union(blocked)
    if exact.is_empty:
        return []
    simplified = shapely.simplify(exact, tolerance, preserve_topology=True)
    grown = shapely.buffer(simplified, tolerance * (1 + 1e-9), join_style="mitre",
                           mitre_limit=MITRE_LIMIT)
    # A no-op where the simplifier kept its tolerance; GEOS's ring-endpoint step can
    # exceed it (a chain shortened twice), and this puts those cells back.
    return list(shapely.get_parts(shapely.union_all([shapely.make_valid(grown), exact])))


#: Mitred joins beveled where the mitre would reach farther than this many times the
#: distance: a corner then reaches at most √2 times the distance out, and the
#: polygon still contains the round buffer.
MITRE_LIMIT = 1.0


def exact_cell_union(blocked: np.ndarray) -> shapely.Geometry:
    """The exact union of the True cells (unit squares, y up from the bottom row), from
    maximal vertical stacks of identical row runs."""
    h, w = blocked.shape
    boxes = []
    previous: dict[tuple[int, int], int] = {}  # run (start, end) -> first row (bottom)
    for y in range(h + 1):
        row = blocked[h - 1 - y] if y < h else np.zeros(w, bool)
        padded = np.concatenate(([False], row, [False]))
        edges = np.flatnonzero(padded[1:] != padded[:-1])
        runs = set(zip(edges[0::2].tolist(), edges[1::2].tolist()))
        for run, first in previous.items():
            if run not in runs:
                boxes.append((run[0], first, run[1], y))
        previous = {run: previous.get(run, y) for run in runs}
    if not boxes:
        return shapely.Polygon()
    b = np.array(boxes, dtype=float)
    return shapely.union_all(shapely.box(b[:, 0], b[:, 1], b[:, 2], b[:, 3]))


# -- reading ---------------------------------------------------------------------------


def _read_yaml(path: Path, source: str) -> dict:
    if not path.is_file():
        raise InputError("file not found" if not path.exists() else "not a regular file",
                         source=source)
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8-sig"))
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot be read ({error})", source=source) from None
    except yaml.YAMLError as error:
        raise InputError(f"not valid YAML ({str(error).splitlines()[0]})",
                         source=source) from None
    if not isinstance(meta, dict):
        raise InputError("expected a ROS map_server mapping (image, resolution, origin, "
                         "negate, occupied_thresh, free_thresh, mode)", source=source)
    for key in meta:
        if key not in KEYS:
            raise InputError(f"unknown field (expected one of {', '.join(sorted(KEYS))})",
                             source=source, field=str(key))
    for key in REQUIRED:
        if key not in meta:
            raise InputError("required field is missing", source=source, field=key)
    if not isinstance(meta["image"], str) or not meta["image"]:
        raise InputError(f"expected a file name, got {meta['image']!r}", source=source,
                         field="image")
    resolution = _number(meta, "resolution", source)
    if not resolution > 0:
        raise InputError(f"must be positive, got {resolution}", source=source,
                         field="resolution")
    origin = meta["origin"]
    if not (isinstance(origin, list) and len(origin) == 3):
        raise InputError(f"expected [x, y, yaw], got {origin!r}"[:80], source=source,
                         field="origin")
    meta["origin"] = [_number({"v": v}, "v", source, f"origin[{i}]")
                      for i, v in enumerate(origin)]
    for key in ("occupied_thresh", "free_thresh"):
        value = _number(meta, key, source)
        if not 0.0 <= value <= 1.0:
            raise InputError(f"must be in [0, 1], got {value}", source=source, field=key)
    if not meta["free_thresh"] < meta["occupied_thresh"]:
        raise InputError(f"free_thresh {meta['free_thresh']} must be below occupied_thresh "
                         f"{meta['occupied_thresh']}", source=source, field="free_thresh")
    negate = meta.get("negate", 0)
    if negate not in (0, 1) or isinstance(negate, float):
        raise InputError(f"expected 0 or 1, got {negate!r}", source=source, field="negate")
    mode = meta.setdefault("mode", "trinary")
    if mode not in MODES:
        raise InputError(f"unknown mode {mode!r} (expected one of {', '.join(MODES)})",
                         source=source, field="mode")
    return meta


def _number(meta: dict, key: str, source: str, field: str = "") -> float:
    value = meta[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
            value) or abs(value) > 1e8:
        raise InputError(f"expected a finite number, got {value!r}"[:80], source=source,
                         field=field or key)
    return float(value)


def _read_image(path: Path, source: str) -> tuple[np.ndarray, np.ndarray | None]:
    from PIL import Image, UnidentifiedImageError

    if not path.is_file():
        raise InputError(f"the image {path} is not found" if not path.exists() else
                         f"the image {path} is not a regular file", source=source,
                         field="image")
    try:
        with Image.open(path) as image:
            if image.width * image.height > MAX_CELLS:
                raise InputError(f"the image {path} has more than {MAX_CELLS} cells",
                                 source=source, field="image")
            if image.mode in ("I", "I;16", "F"):
                raise InputError(f"the image {path} is not 8-bit ({image.mode})",
                                 source=source, field="image")
            alpha = np.array(image.getchannel("A")) if "A" in image.getbands() else None
            rgb = image.convert("RGB") if image.mode not in ("L", "LA") else image.convert("L")
            pixels = np.asarray(rgb)
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as error:
        raise InputError(f"the image {path} cannot be read ({error})"[:200], source=source,
                         field="image") from None
    if pixels.ndim == 3:  # ROS: the mean of the colour channels
        pixels = np.rint(pixels.mean(axis=2)).astype(np.uint8)
    if pixels.size == 0:
        raise InputError(f"the image {path} is empty", source=source, field="image")
    return pixels, alpha
