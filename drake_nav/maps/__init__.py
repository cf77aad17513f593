"""Site maps as obstacle polygons (docs/maps.md): ROS occupancy grids
(:mod:`.occupancy_grid`) and BIM models cut at a height (:mod:`.ifc`).

:func:`expand_map` turns a scenario's ``map`` entry into hole-free polygons (each a
vertex list, world frame) and the map's extent; :mod:`.export` writes them as a
plain scenario (``drake-nav import-map``). docs/maps.md explains the choices.
"""

from __future__ import annotations

import functools
from pathlib import Path

from drake_nav.errors import InputError, ScenarioError

#: File suffixes of each kind of map.
GRID_SUFFIXES = (".yaml", ".yml")
IFC_SUFFIXES = (".ifc",)


def load_map_file(path: str | Path, storey=None, cut_height: float | None = None):
    """(polygons as vertex lists, extent (xmin, ymin, xmax, ymax)) of a map file, by its
    suffix: a ROS map_server YAML or an IFC model. Cached by file, size and time."""
    path = Path(path)
    kind = _kind_of(path)
    if kind == "occupancy_grid" and (storey is not None or cut_height is not None):
        raise InputError("storey and cut_height are for IFC models, not occupancy grids",
                         source=str(path))
    try:
        stat = path.stat()
        key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    except OSError:
        key = (str(path), None, None)
    return _load_cached(key, kind, str(path), storey, cut_height)


@functools.lru_cache(maxsize=8)
def _load_cached(key, kind, path, storey, cut_height):
    from drake_nav.maps.polygons import polygon_vertices

    if kind == "occupancy_grid":
        from drake_nav.maps.occupancy_grid import load_occupancy_grid

        imported = load_occupancy_grid(path)
    else:
        from drake_nav.maps.ifc import load_ifc

        imported = load_ifc(path, storey, cut_height)
    polygons = tuple(tuple(map(tuple, polygon_vertices(p))) for p in imported.polygons)
    return polygons, governed_extent(imported.extent)


def _kind_of(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix in GRID_SUFFIXES:
        return "occupancy_grid"
    if suffix in IFC_SUFFIXES:
        return "ifc"
    raise InputError(f"unknown kind of map {suffix or '(no suffix)'!r} (expected a ROS "
                     f"map_server .yaml or an .ifc model)", source=str(path))


def expand_map(source_map, base: Path, source: str):
    """The polygons (lists of [x, y]) and extent of a scenario's ``map`` entry
    (:class:`drake_nav.scenario.MapSource`), its file relative to ``base``. Errors
    name the scenario ``source`` and the map field, then the map file's own."""
    given = [k for k in ("occupancy_grid", "ifc") if getattr(source_map, k) is not None]
    if len(given) != 1:
        raise ScenarioError("needs exactly one of 'occupancy_grid' or 'ifc'", source=source,
                            field="map")
    (kind,) = given
    field = f"map.{kind}"
    if kind == "occupancy_grid":
        for key in ("storey", "cut_height"):
            if getattr(source_map, key) is not None:
                raise ScenarioError("only for an IFC model", source=source,
                                    field=f"map.{key}")
    path = Path(getattr(source_map, kind))
    if not path.is_absolute():
        path = base / path
    if _kind_of_quietly(path) != kind:
        raise ScenarioError(f"{path} is not a {'.yaml' if kind == 'occupancy_grid' else '.ifc'}"
                            f" file", source=source, field=field)
    try:
        polygons, extent = load_map_file(path, source_map.storey, source_map.cut_height)
    except InputError as error:
        raise ScenarioError(str(error), source=source, field=field) from None
    return [[list(v) for v in p] for p in polygons], extent


def _kind_of_quietly(path: Path) -> str | None:
    try:
        return _kind_of(path)
    except InputError:
        return None


def governed_extent(extent, delta_p: float = 0.1):
    """The default bounds (xmin, ymin, xmax, ymax) of a map of ``extent``: grown about
    its centre until the governor's position constraint, the bounds tightened by
    ``delta_p`` × half their range (docs/design.md), still contains the whole map, so
    that every free point of the map is one the governor can drive to."""
    xmin, ymin, xmax, ymax = (float(v) for v in extent)
    cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)
    hx, hy = (0.5 * (xmax - xmin) / (1.0 - delta_p), 0.5 * (ymax - ymin) / (1.0 - delta_p))
    return (cx - hx, cy - hy, cx + hx, cy + hy)
