"""The up axis of a model: what a file's format says it is, how a user
names one, and the frame the default views are placed in.

Coordinates are never changed.  A model only records which way is up
(``Model.up``), and the default cameras (``Camera.frame``, ``linegeo draw``
without ``--eye``, the viewer, ``linegeo batch``) are placed in the frame
that up gives: Blender's frame (+Z up, the front looking from -Y) turned so
that +Z goes to up.  For +Y up that is glTF's frame, whose assets face +Z.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import LinegeoError

#: ``up=`` names and their vectors
AXES = {
    "x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
    "-x": (-1.0, 0.0, 0.0), "-y": (0.0, -1.0, 0.0), "-z": (0.0, 0.0, -1.0),
}

#: the up axis each format's specification or common use gives (glTF by its
#: specification; OBJ as Blender, Maya and most exporters write it and as
#: Blender's importer reads it; PLY, STL and OFF are left as they are by
#: Blender's importers, so +Z)
FORMAT_UP = {".gltf": "y", ".glb": "y", ".obj": "y", ".ply": "z", ".stl": "z", ".off": "z"}

#: the up of what has no format (arrays, trimesh objects), and of formats not listed
DEFAULT_UP = "z"


class AxisError(LinegeoError):
    """An up axis that is neither an axis name nor a non-zero vector."""


def up_vector(value) -> np.ndarray:
    """A unit up vector from an axis name (``"x"``, ``"-y"``, ``"+z"``,
    any case) or three numbers.

    Raises
    ------
    AxisError
        Anything else, a zero vector or non-finite numbers.
    """
    if isinstance(value, str):
        key = value.strip().lower().lstrip("+")
        if key not in AXES:
            raise AxisError(f"up axis must be one of x, y, z, -x, -y, -z or three numbers, got {value!r}")
        return np.array(AXES[key])
    try:
        v = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise AxisError(f"up axis must be one of x, y, z, -x, -y, -z or three numbers, got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise AxisError(f"up axis must be one of x, y, z, -x, -y, -z or three finite numbers, got {value!r}")
    n = float(np.linalg.norm(v))
    if n == 0:
        raise AxisError("up axis must not be the zero vector")
    return v / n


def format_up(source) -> np.ndarray:
    """The up vector a source's format gives (``FORMAT_UP``); +Z for what
    is not a file."""
    suffix = Path(source).suffix.lower() if isinstance(source, (str, Path)) else ""
    return up_vector(FORMAT_UP.get(suffix, DEFAULT_UP))


def up_frame(up) -> np.ndarray:
    """The rotation ``(3, 3)`` that takes Blender's frame (+Z up, front
    -Y) to the frame of ``up``: the smallest turn that takes +Z to ``up``
    (a half turn about +X for -Z).  Exact (a signed permutation) for the
    six axes, so a view placed in it is the same numbers, permuted."""
    u = up_vector(up)
    z = np.array([0.0, 0.0, 1.0])
    c = float(u @ z)
    if c > 1 - 1e-15:
        return np.eye(3)
    if c < -1 + 1e-15:
        return np.diag([1.0, -1.0, -1.0])
    axis = np.cross(z, u)
    s = float(np.linalg.norm(axis))
    k = axis / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * (K @ K)  # Rodrigues (exact for an axis: s = 1, c = 0)


def front(up) -> np.ndarray:
    """The direction a model of this up faces (the front view looks from
    there): -Y for +Z up, +Z for +Y up."""
    return up_frame(up) @ np.array([0.0, -1.0, 0.0])
