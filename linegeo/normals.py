"""Shading normals split at creases (Blender's auto smooth by sharp edges):
what the toon viewer shades with, and what isophotes and the planar map's
toon bands use, so vector toon shading has the viewer's bands.

Around each vertex the faces fall into smooth groups: faces joined across
edges that are not creases (``crease_angle``, the angle between face
normals) nor boundaries nor non-manifold.  Each group is a vertex of its
own (``SplitMesh``), with the Max-weighted mean normal of its faces, so
shading is smooth inside a group and breaks at creases; a flat face
between creases (a hat's brim) shades flat.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _kernels
from .model import Model


@dataclass(frozen=True, eq=False)
class SplitMesh:
    """A model's faces on vertices split at creases.

    Attributes
    ----------
    faces : (m, 3) int64
        The split vertex at each corner (the model's faces, in order).
    origin : (k,) int64
        The model vertex of each split vertex.
    normals : (k, 3) float64
        Unit normal of each split vertex: its corners' Max weights (the
        weights of ``Model.vertex_normals``).
    edges : (E, 2) int64
        The split mesh's unique edges (split vertex ids, ascending).
    face_edges : (m, 3) int64
        The edge of each side ``faces[f, i] -> faces[f, (i + 1) % 3]``.
    model_edges : (E,) int64
        The model edge each split edge lies on.
    """

    faces: np.ndarray
    origin: np.ndarray
    normals: np.ndarray
    edges: np.ndarray
    face_edges: np.ndarray
    model_edges: np.ndarray

    def corner_normals(self) -> np.ndarray:
        """``(m, 3, 3)``: the shading normal at each corner of each face."""
        return self.normals[self.faces]


def _max_weighted(model: Model) -> np.ndarray:
    """``(3m, 3)``: each corner's ``(a x b) / (|a|^2 |b|^2)`` for its two
    sides ``a``, ``b`` (Max 1999; exact on meshes inscribed in a sphere, as
    ``Model.vertex_normals``)."""
    V, F = model.vertices, model.faces
    out = np.empty((len(F), 3, 3))
    for i in range(3):  # three corners, not faces
        a = V[F[:, (i + 1) % 3]] - V[F[:, i]]
        b = V[F[:, (i + 2) % 3]] - V[F[:, i]]
        d = np.einsum("ij,ij->i", a, a) * np.einsum("ij,ij->i", b, b)
        out[:, i] = np.cross(a, b) / np.where(d > 0, d, np.inf)[:, None]
    return out.reshape(-1, 3)


def split_mesh(model: Model, crease_angle: float = 30.0) -> SplitMesh:
    """The model's vertices split at creases of at least ``crease_angle``
    degrees (180: split only at boundaries and non-manifold edges); made
    once per model and angle."""
    key = float(crease_angle)
    found = model.cache.split.get(key)
    if found is not None:
        return found
    F, topo = model.faces, model.topology
    m = len(F)
    # corners of one vertex are joined across each smooth two-face edge
    cos_limit = math.cos(math.radians(min(max(key, 0.0), 180.0)))
    with np.errstate(invalid="ignore"):
        smooth = (topo.edge_face_count == 2) & (topo.edge_cos >= cos_limit - 1e-12)
    if key >= 180.0:
        smooth = topo.edge_face_count == 2
    e = np.flatnonzero(smooth)
    f, g = topo.edge_faces[e, 0], topo.edge_faces[e, 1]
    pairs = []
    for end in (0, 1):  # the edge's two vertices
        v = topo.edges[e, end]
        cf = 3 * f + np.argmax(F[f] == v[:, None], axis=1)
        cg = 3 * g + np.argmax(F[g] == v[:, None], axis=1)
        pairs.append(np.column_stack([cf, cg]))
    label, k = _kernels.components(np.concatenate(pairs), 3 * m)
    faces = label.reshape(m, 3)
    origin = np.empty(k, np.int64)
    origin[label] = F.reshape(-1)
    wn = _max_weighted(model)
    n = np.stack([np.bincount(label, weights=wn[:, j], minlength=k) for j in range(3)], axis=1)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    # a group of zero-area faces only: its first face's normal
    first = np.full(k, -1, np.int64)
    first[label[::-1]] = np.arange(3 * m)[::-1] // 3
    n = np.where(norm > 0, n / np.where(norm > 0, norm, 1.0), topo.face_normals[first])
    edges, face_edges = _kernels.edge_topology(faces, k)[:2]
    from .intersections import edge_ids

    model_edges = edge_ids(model, np.sort(origin[edges], axis=1))
    found = model.cache.split[key] = SplitMesh(faces, origin, n, edges, face_edges, model_edges)
    return found


def corner_normals(model: Model, crease_angle: float = 30.0) -> np.ndarray:
    """``(m, 3, 3)`` shading normal of every corner: smooth within each
    vertex's smooth groups, split at creases (``split_mesh``)."""
    return split_mesh(model, crease_angle).corner_normals()
