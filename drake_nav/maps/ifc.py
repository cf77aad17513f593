"""BIM models (IFC) cut at a height as obstacle polygons (docs/maps.md).

:func:`load_ifc` opens the model with ifcopenshell, picks a storey (by name, or by
index in order of elevation), and cuts every element that stands in the plane
z = storey elevation + ``cut_height`` (world frame, m): the element's triangulated
mesh (ifcopenshell.geom, world coordinates) is intersected with the plane triangle
by triangle (vectorised), the segments are noded and polygonized, and the faces
inside the mesh (odd crossing parity) are the element's section; the sections of
the element's openings (``IfcOpeningElement``, cut the same way) are subtracted
from it in the plane, which is exact and far faster than ifcopenshell's 3D
booleans. Doorways are therefore open exactly where the model has openings, as
wide as the opening.

Elements cut (:data:`EXCLUDED` are not): every ``IfcElement`` — walls, columns,
furniture, stairs, railings, proxies, members, plates, beams, coverings,
windows (glass down to the cut is a barrier), distribution elements — except doors
(they open), slabs (the floor), openings and virtual elements; ``IfcSpace`` is not
an element. Holes in the union (a room closed all round) stay free, as in the
occupancy grids. A missing storey or a cut that meets no element is an InputError.
"""

from __future__ import annotations

import math
import multiprocessing
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import shapely

from drake_nav.errors import InputError
from drake_nav.maps.polygons import split_holes

#: IfcElement types that are not obstacles in the cut plane (and their subtypes).
EXCLUDED = ("IfcDoor", "IfcSlab", "IfcFeatureElement", "IfcVirtualElement")
#: Default cut height above the storey's floor (m): below windows' sills, above skirting.
DEFAULT_CUT_HEIGHT = 0.3
#: The default bounds are the section's bounding box grown by this (m).
BOUNDS_MARGIN = 1.0
#: ifcopenshell's geometry kernel: CGAL for simple (planar, extruded) solids and
#: Open CASCADE for the rest; twice as fast as Open CASCADE alone on the FZK-Haus walls.
GEOMETRY_LIBRARY = "hybrid-cgal-simple-opencascade"
#: Section loops are closed by snapping points to this grid (m).
SNAP = 1e-7


@dataclass
class Storey:
    """An ``IfcBuildingStorey``: its index (in order of elevation), name and elevation
    (m, world frame z of its placement)."""

    index: int
    name: str
    elevation: float
    entity: object = field(repr=False, default=None)


@dataclass
class IfcSection:
    """A model cut at ``height`` (world z, m): ``polygons`` (hole-free, merged, world
    frame), the ``sections`` of each element ({GlobalId: (ifc type, name, geometry)}),
    the ``storey`` and the default ``extent`` (xmin, ymin, xmax, ymax)."""

    polygons: list[shapely.Polygon]
    sections: dict
    storey: Storey
    height: float
    extent: tuple[float, float, float, float]


def storeys(model) -> list[Storey]:
    """The model's storeys in order of elevation (then name)."""
    import ifcopenshell.util.placement
    import ifcopenshell.util.unit

    scale = ifcopenshell.util.unit.calculate_unit_scale(model)
    found = []
    for entity in model.by_type("IfcBuildingStorey"):
        if entity.ObjectPlacement is not None:
            z = float(ifcopenshell.util.placement.get_local_placement(
                entity.ObjectPlacement)[2, 3]) * scale
        else:
            z = float(entity.Elevation or 0.0) * scale
        found.append((z, entity.Name or "", entity))
    found.sort(key=lambda s: (s[0], s[1]))
    return [Storey(i, name, z, entity) for i, (z, name, entity) in enumerate(found)]


def find_storey(model, wanted: str | int | None, source: str) -> Storey:
    """The storey named ``wanted`` (its Name or LongName), or of that index; the
    lowest when ``wanted`` is None."""
    available = storeys(model)
    if not available:
        raise InputError("the model has no IfcBuildingStorey", source=source, field="storey")
    if wanted is None:
        return available[0]
    for storey in available:
        names = {storey.name, getattr(storey.entity, "LongName", None) or ""}
        if isinstance(wanted, str) and wanted in names:
            return storey
    text = str(wanted).strip()
    if not isinstance(wanted, bool) and (isinstance(wanted, int) or text.lstrip("-").isdigit()):
        index = int(text)
        if 0 <= index < len(available):
            return available[index]
    listing = ", ".join(f"{s.index} {s.name!r} at {s.elevation:.2f} m" for s in available)
    raise InputError(f"no storey {wanted!r} in the model (storeys: {listing})",
                     source=source, field="storey")


def open_model(path: str | Path):
    """ifcopenshell's model of an IFC file; InputError if it cannot be read."""
    import ifcopenshell

    path = Path(path)
    if not path.is_file():
        raise InputError("file not found" if not path.exists() else "not a regular file",
                         source=str(path))
    try:
        return ifcopenshell.open(str(path))
    except Exception as error:  # noqa: BLE001 - ifcopenshell raises several kinds
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise InputError(f"not a readable IFC file ({reason})"[:200],
                         source=str(path)) from None


def load_ifc(path: str | Path, storey: str | int | None = None,
             cut_height: float | None = None) -> IfcSection:
    """The obstacle polygons of an IFC model cut ``cut_height`` (m, default
    :data:`DEFAULT_CUT_HEIGHT`) above the floor of ``storey``."""
    source = str(path)
    cut_height = DEFAULT_CUT_HEIGHT if cut_height is None else float(cut_height)
    if not (math.isfinite(cut_height) and 0 < cut_height < 1e3):
        raise InputError(f"must be a positive height in metres, got {cut_height}",
                         source=source, field="cut_height")
    model = open_model(path)
    chosen = find_storey(model, storey, source)
    height = chosen.elevation + cut_height
    sections = cut_elements(model, height)
    if not sections:
        raise InputError(f"the cut at {cut_height} m above storey {chosen.name!r} "
                         f"(z = {height:.3f} m) meets no wall or other element", source=source,
                         field="cut_height")
    merged = shapely.union_all([geometry for _, _, geometry in sections.values()])
    xmin, ymin, xmax, ymax = merged.bounds
    m = BOUNDS_MARGIN
    return IfcSection(split_holes(merged), sections, chosen, height,
                      (xmin - m, ymin - m, xmax + m, ymax + m))


def element_meshes(model, elements, *, subtract_openings: bool = True):
    """(element, vertices (N, 3), faces (M, 3)) in world coordinates, metres. With
    ``subtract_openings=False`` the elements' openings are left in (much faster: no
    3D booleans)."""
    import ifcopenshell.geom

    if not elements:
        return
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)
    settings.set("disable-opening-subtractions", not subtract_openings)
    iterator = ifcopenshell.geom.iterator(
        settings, model, max(1, min(2, multiprocessing.cpu_count())), include=elements,
        geometry_library=GEOMETRY_LIBRARY)
    if not iterator.initialize():
        return
    while True:
        shape = iterator.get()
        geometry = shape.geometry
        vertices = np.asarray(geometry.verts, dtype=float).reshape(-1, 3)
        faces = np.asarray(geometry.faces, dtype=np.int64).reshape(-1, 3)
        yield model.by_id(shape.id), vertices, faces
        if not iterator.next():
            break


def cut_elements(model, height: float, elements=None) -> dict:
    """{GlobalId: (type, name, section geometry)} of the elements (default: every
    IfcElement not :data:`EXCLUDED`) whose mesh meets the plane z = ``height``.

    Openings are subtracted in the plane, not in 3D: the section of an element less
    its openings is the element's section less theirs (each opening only from the
    element it voids, ``IfcRelVoidsElement``). Meshing without the 3D booleans is
    about six times faster (FZK-Haus: 0.6 s of CPU instead of 3.8 s)."""
    if elements is None:
        elements = [e for e in model.by_type("IfcElement")
                    if not any(e.is_a(kind) for kind in EXCLUDED)]
    wanted = {e.id() for e in elements}
    hosts = {}  # opening id -> the GlobalId of the element it voids
    for relation in model.by_type("IfcRelVoidsElement"):
        if relation.RelatingBuildingElement.id() in wanted:
            hosts[relation.RelatedOpeningElement.id()] = \
                relation.RelatingBuildingElement.GlobalId
    openings = [model.by_id(i) for i in hosts]
    sections, holes = {}, {}
    for element, vertices, faces in element_meshes(model, list(elements) + openings,
                                                   subtract_openings=False):
        geometry = section_of_mesh(vertices, faces, height)
        if geometry.is_empty:
            continue
        if element.id() in hosts:
            holes.setdefault(hosts[element.id()], []).append(geometry)
        else:
            sections[element.GlobalId] = (element.is_a(), element.Name or "", geometry)
    for key, cut in holes.items():
        if key in sections:
            kind, name, geometry = sections[key]
            geometry = geometry.difference(shapely.union_all(cut))
            if geometry.is_empty:
                del sections[key]
            else:
                sections[key] = (kind, name, geometry)
    return sections


def section_of_mesh(vertices: np.ndarray, faces: np.ndarray, height: float) -> shapely.Geometry:
    """The section of a closed triangle mesh by the plane z = ``height``: the faces of
    the noded segments that lie inside the mesh (odd parity)."""
    segments = plane_segments(vertices, faces, height)
    if len(segments) == 0:
        return shapely.Polygon()
    lines = shapely.linestrings(segments)
    noded = shapely.union_all(lines)
    faces_2d = shapely.get_parts(shapely.polygonize(shapely.get_parts(noded)))
    inside = [f for f in faces_2d if f.area > 0 and _odd_parity(
        segments, f.representative_point())]
    return shapely.union_all(inside) if inside else shapely.Polygon()


def plane_segments(vertices: np.ndarray, faces: np.ndarray, height: float) -> np.ndarray:
    """(K, 2, 2) segments where the triangles cross z = ``height``. A vertex on the
    plane counts as above it, so each triangle crosses it on 0 or 2 edges; each edge's
    crossing is computed from its endpoints in a fixed order, so that the two
    triangles sharing an edge give the same point (the loops close)."""
    if len(faces) == 0:
        return np.zeros((0, 2, 2))
    tri = vertices[faces]  # (M, 3, 3)
    above = tri[:, :, 2] >= height
    count = above.sum(axis=1)
    tri = tri[(count == 1) | (count == 2)]
    above = above[(count == 1) | (count == 2)]
    points = []
    for i, j in ((0, 1), (1, 2), (2, 0)):
        a, b = tri[:, i], tri[:, j]
        crosses = above[:, i] != above[:, j]
        # Canonical order: the endpoint below the plane first.
        low = np.where(above[:, i:i + 1], b, a)
        high = np.where(above[:, i:i + 1], a, b)
        rise = np.where(crosses, high[:, 2] - low[:, 2], 1.0)
        s = (height - low[:, 2]) / rise
        xy = low[:, :2] + s[:, None] * (high[:, :2] - low[:, :2])
        points.append(np.where(crosses[:, None], xy, np.nan))
    points = np.stack(points, axis=1)  # (M, 3 edges, 2)
    valid = ~np.isnan(points[:, :, 0])
    pairs = points[valid].reshape(-1, 2, 2)
    pairs = np.round(pairs / SNAP) * SNAP
    keep = np.any(pairs[:, 0] != pairs[:, 1], axis=1)
    return pairs[keep]


def _odd_parity(segments: np.ndarray, point: shapely.Point) -> bool:
    """Whether a ray from ``point`` towards +x crosses the segments an odd number of
    times (half-open rule at the ends)."""
    x, y = point.x, point.y
    (x1, y1), (x2, y2) = segments[:, 0].T, segments[:, 1].T
    straddles = (y1 > y) != (y2 > y)
    with np.errstate(invalid="ignore", divide="ignore"):
        xs = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
    return bool(np.count_nonzero(straddles & (xs > x)) % 2)
