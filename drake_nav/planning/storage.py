"""Saving and loading a planner's static part: one ``.npz`` of plain arrays.

``numpy.load(..., allow_pickle=False)`` reads it, so loading a file cannot run code
(no pickle). Geometry is stored as WKB bytes (a plain binary format), the rest as
numeric arrays; ``fingerprint`` (a hash of the map, the radius and this format's
version) lets :meth:`VeshpPlanner.load` refuse a file made for another map.
"""

from __future__ import annotations

import zipfile

import numpy as np
import shapely

from drake_nav.planning.errors import PlannerFileError
from drake_nav.planning.free_space import FreeSpace
from drake_nav.planning.regions import RegionGrid
from drake_nav.planning.static_graph import StaticGraph
from drake_nav.planning.visibility import VisibilityPolygons

FORMAT_VERSION = 1
_GRAPH = ("node_vertices", "nodes", "node_prev", "node_next", "edge_i", "edge_j",
          "distances", "predecessors")
_VISIBILITY = ("starts", "angles", "edges", "normals", "offsets", "band")
_REGIONS = ("lo", "size", "shape", "sure_indptr", "sure_indices", "maybe_indptr",
            "maybe_indices")


def save_planner(planner, path) -> None:
    space, graph = planner.free_space, planner.graph
    wkb = [shapely.to_wkb(g) for g in space.inflated]
    arrays = {
        "format_version": np.array(FORMAT_VERSION),
        "fingerprint": np.array(planner.fingerprint),
        "origin": space.origin, "lo": space.lo, "hi": space.hi,
        "radius": np.array(space.radius), "tau": np.array(space.tau),
        "region_wkb": np.frombuffer(shapely.to_wkb(space.region), np.uint8),
        "inflated_wkb": np.frombuffer(b"".join(wkb), np.uint8),
        "inflated_sizes": np.array([len(b) for b in wkb], np.int64),
        "labels": np.array(space.labels, dtype=str),
    }
    arrays.update({f"graph_{k}": getattr(graph, k) for k in _GRAPH})
    arrays.update({f"visibility_{k}": np.asarray(getattr(graph.visibility, k))
                   for k in _VISIBILITY})
    arrays.update({f"regions_{k}": np.asarray(getattr(graph.regions, k)) for k in _REGIONS})
    with open(path, "wb") as stream:
        np.savez_compressed(stream, **arrays)


def load_planner(cls, path, expected_fingerprint: str | None = None):
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        raise PlannerFileError(f"cannot be read as a saved planner ({error})",
                               source=str(path)) from None
    try:
        version = int(arrays["format_version"])
        if version != FORMAT_VERSION:
            raise PlannerFileError(f"format version {version}, expected {FORMAT_VERSION}",
                                   source=str(path))
        fingerprint = str(arrays["fingerprint"])
        if expected_fingerprint is not None and fingerprint != expected_fingerprint:
            raise PlannerFileError("was saved for another map, robot radius or clearance",
                                   source=str(path))
        blobs = arrays["inflated_wkb"].tobytes()
        bounds = np.concatenate([[0], np.cumsum(arrays["inflated_sizes"])])
        inflated = [shapely.from_wkb(blobs[a:b]) for a, b in zip(bounds[:-1], bounds[1:])]
        space = FreeSpace(arrays["origin"], arrays["lo"], arrays["hi"],
                          float(arrays["radius"]), float(arrays["tau"]),
                          shapely.from_wkb(arrays["region_wkb"].tobytes()), inflated,
                          [str(s) for s in arrays["labels"]])
        visibility = VisibilityPolygons(
            arrays["graph_nodes"], *(arrays[f"visibility_{k}"] for k in _VISIBILITY[:-1]),
            float(arrays["visibility_band"]))
        regions = RegionGrid(arrays["regions_lo"], float(arrays["regions_size"]),
                             *(arrays[f"regions_{k}"] for k in _REGIONS[2:]))
        graph = StaticGraph(*(arrays[f"graph_{k}"] for k in _GRAPH), visibility, regions)
        _check_consistent(space, graph)
    except PlannerFileError:  # an InputError, so a ValueError: not "corrupt"
        raise
    except KeyError as error:
        raise PlannerFileError(f"is not a saved planner (no {error.args[0]!r})",
                               source=str(path)) from None
    except (shapely.errors.ShapelyError, ValueError, TypeError) as error:
        raise PlannerFileError(f"is corrupt ({error})", source=str(path)) from None
    return cls(space, graph, fingerprint)


def _check_consistent(space: FreeSpace, graph: StaticGraph) -> None:
    n = len(graph.nodes)
    table = graph.distances.shape  # (n, n), or (0, 0) without the all-pairs table
    ok = (table in ((n, n), (0, 0)) and graph.predecessors.shape == table
          and len(graph.visibility.starts) == n + 1
          and np.all(graph.node_vertices < len(space.vertices))
          and np.array_equal(space.vertices[graph.node_vertices], graph.nodes))
    if not ok:
        raise ValueError("its arrays do not fit together")
