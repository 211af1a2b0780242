"""``feature_edges()``: the view-independent lines of a model (boundary,
crease, material and non-manifold edges) as an ``Edges`` record."""

from __future__ import annotations

import math

import numpy as np

from . import _kernels
from .errors import LinegeoError
from .lines import PRIORITY, Edges, Kind, kind_code
from .model import Model

STATIC_KINDS = ("boundary", "crease", "material", "nonmanifold")


def check_crease_angle(crease_angle) -> float:
    try:
        a = float(crease_angle)
    except (TypeError, ValueError):
        raise LinegeoError(f"crease_angle must be a number of degrees, got {crease_angle!r}") from None
    if not (math.isfinite(a) and 0.0 <= a <= 180.0):
        raise LinegeoError(f"crease_angle must be between 0 and 180 degrees, got {crease_angle!r}")
    return a


def edge_flags(model: Model, crease_angle: float, kinds) -> np.ndarray:
    """Bit flags (``Kind.flag``) of every model edge for the static kinds."""
    t = model.topology
    count = t.edge_face_count
    # Creases compare cosines, as VTK does (n0 . n1 <= cos(angle)): NaN
    # (boundary, non-manifold, zero-area neighbour) is never a crease.
    crease = Kind.CREASE in kinds
    flags = _kernels.count_flags(t, t.made("edge_cos"), math.cos(math.radians(crease_angle)),
                                 Kind.BOUNDARY.flag if Kind.BOUNDARY in kinds else 0,
                                 Kind.NONMANIFOLD.flag if Kind.NONMANIFOLD in kinds else 0,
                                 Kind.CREASE.flag if crease else 0)
    if Kind.MATERIAL in kinds and len(model.label_names) > 1:
        lab = model.labels
        f0, f1 = t.edge_faces[:, 0], t.edge_faces[:, 1]
        differ = (count >= 2) & (lab[f0] != lab[np.maximum(f1, 0)])
        many = t.nonmanifold_edges
        if len(many):  # non-manifold edges: any two of their faces differ
            rows, faces = t.faces_of_edges(many)
            vals = lab[faces]
            lo = np.full(len(many), np.iinfo(np.int64).max)
            hi = np.full(len(many), np.iinfo(np.int64).min)
            np.minimum.at(lo, rows, vals)
            np.maximum.at(hi, rows, vals)
            differ[many] = lo != hi
        flags[differ] |= Kind.MATERIAL.flag
    return flags


def _kind_table() -> np.ndarray:
    """The drawn kind of each of the 256 flag bytes: its first kind in ``PRIORITY``."""
    flags = np.arange(256, dtype=np.uint8)
    table = np.zeros(256, np.int8)
    for k in reversed(PRIORITY):
        table[(flags & k.flag) != 0] = int(k)
    return table


_KIND_OF_FLAGS = _kind_table()


def kinds_from_flags(flags: np.ndarray) -> np.ndarray:
    """The drawn kind of every edge: the first of ``PRIORITY`` it has."""
    return np.take(_KIND_OF_FLAGS, flags)


def edges_record(model: Model, edge_ids: np.ndarray, flags: np.ndarray, kind=None) -> Edges:
    """An ``Edges`` record of the model edges ``edge_ids`` with their flags
    (``kind``: the drawn kind of them all, when the caller knows it is one).

    The dihedral angles come from the arccos of the selected cosines, or
    from ``Topology.dihedral`` once that is made (for all edges, by the
    repeated views of ``silhouette_edges``)."""
    t = model.topology
    # Ridge or valley is asked of creases only; other edges (a contour every
    # view) skip the gathers it costs.
    is_crease = (flags & Kind.CREASE.flag) != 0
    made = t.made("dihedral")
    pairs, faces, dihedral, bend = _kernels.edge_rows(edge_ids, is_crease, t,
                                                      t.made("edge_cos") if made is None else made)
    if made is None:
        np.clip(dihedral, -1.0, 1.0, out=dihedral)
        np.degrees(np.arccos(dihedral, out=dihedral), out=dihedral)
    return Edges(
        vertices=model.vertices,
        pairs=pairs,
        kinds=kinds_from_flags(flags) if kind is None else np.full(len(flags), int(kind), np.int8),
        flags=flags,
        edge_ids=edge_ids,
        faces=faces,
        dihedral=dihedral,
        convex=bend > 0,
    )


def feature_edges(model: Model, crease_angle: float = 30.0, kinds=STATIC_KINDS) -> Edges:
    """Boundary, crease, material and non-manifold edges.

    Parameters
    ----------
    model : Model
    crease_angle : float
        Degrees between the two face normals (0 = flat), as in VTK and
        trimesh; an edge whose normals differ by at least this is a crease.
        Blender's crease angle is 180 minus this.
    kinds : iterable of str
        Any of ``"boundary"``, ``"crease"``, ``"material"``, ``"nonmanifold"``.

    Returns
    -------
    Edges
        One row per edge that is any of ``kinds``; ``flags`` says which,
        ``kinds`` the one it is drawn as (``lines.PRIORITY``).
    """
    angle = check_crease_angle(crease_angle)
    wanted = {kind_code(k) for k in ([kinds] if isinstance(kinds, str) else kinds)}
    if Kind.SILHOUETTE in wanted:
        raise LinegeoError("silhouettes depend on the view: use silhouette_edges(model, camera)")
    flags = edge_flags(model, angle, wanted)
    ids = np.flatnonzero(flags)
    return edges_record(model, ids, flags[ids])
