"""Reads back what a Meshcat holds (the messages it would send a browser), for tests.

Uses the same private accessors as Drake's own Meshcat tests (``_GetPacked*``).
"""

import msgpack
import numpy as np

_TYPED_ARRAYS = {0x12: np.uint8, 0x16: np.uint32, 0x17: np.float32}  # meshcat's ext codes


def _unpack(packed: bytes):
    def ext_hook(code, data):
        return np.frombuffer(data, dtype=_TYPED_ARRAYS[code]) if code in _TYPED_ARRAYS else data

    return msgpack.unpackb(packed, ext_hook=ext_hook)


def scene_object(meshcat, path: str) -> dict:
    """The three.js object set at ``path``: ``geometries``, ``materials``, ``object``."""
    return _unpack(meshcat._GetPackedObject(path))["object"]


def color(meshcat, path: str) -> tuple[int, int, int]:
    """The (r, g, b) bytes of the first material at ``path``."""
    value = scene_object(meshcat, path)["materials"][0]["color"]
    return value >> 16, (value >> 8) & 0xFF, value & 0xFF


def mesh_vertices(meshcat, path: str) -> np.ndarray:
    """(N, 3) vertex positions of the mesh or line at ``path``."""
    geometry = scene_object(meshcat, path)["geometries"][0]
    return geometry["data"]["attributes"]["position"]["array"].reshape(-1, 3)


def transform(meshcat, path: str) -> np.ndarray:
    """The 4×4 transform set at ``path`` (relative to its parent)."""
    return np.array(_unpack(meshcat._GetPackedTransform(path))["matrix"]).reshape(4, 4).T


def prop(meshcat, path: str, name: str):
    """The value of property ``name`` set at ``path``."""
    return _unpack(meshcat._GetPackedProperty(path, name))["value"]


def rgb_bytes(rgb) -> tuple[int, int, int]:
    """A style colour as Meshcat stores it."""
    return tuple(int(255 * c) for c in rgb)  # Drake truncates
