"""Level sets of a function given at the vertices: straight segments across
faces, with ``g`` linear over each face from its values at the corners.

On every edge where ``g - c`` changes sign the crossing is found by linear
interpolation, and the two crossings of a face are joined by a segment.  A
vertex with ``g == c`` counts as above, so every crossed face has exactly
two crossings.  Interpolated contours (``g = n . (eye - p)``), isophotes
(``g = n . L``) and the curvature lines (``g`` the radial curvature, or the
derivative of curvature) are all such level sets.

Points are shared by the faces on either side of their edge, so segments
chain into curves.  One pass over the edges and one over the faces, in C
(``_ext/isolines.c``).  Each segment runs with the side where ``g`` is above
``c`` on its left, seen from outside (against the face normal's side).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _kernels
from .model import Model


@dataclass(frozen=True, eq=False)
class Isolines:
    """Level sets ``g == levels[k]`` as segments across faces.

    Attributes
    ----------
    points : (P, 3) float64
        The crossings, one per crossed edge and level.
    point_edges : (P,) int64
        The model edge ``(a, b)`` (``a < b``) each point lies on...
    weights : (P,) float64
        ...at ``V[a] + w (V[b] - V[a])`` (any other vertex quantity there
        is ``f[a] + w (f[b] - f[a])``).
    pairs : (S, 2) int64
        Point ids of each segment, the side above the level on the left.
    faces : (S,) int64
        The face each segment crosses.
    levels : (S,) int64
        Index into the ``levels`` asked for.
    """

    points: np.ndarray
    point_edges: np.ndarray
    weights: np.ndarray
    pairs: np.ndarray
    faces: np.ndarray
    levels: np.ndarray

    def __len__(self) -> int:
        return len(self.pairs)


def isolines(model: Model, g, levels=(0.0,), faces=None, corners=None, split=None) -> Isolines:
    """The level sets of ``g`` (one value per vertex) at ``levels``.

    Parameters
    ----------
    model : Model
    g : (n,) float
    levels : sequence of float
    faces : (m,) bool, optional
        Only segments on these faces (the points of their edges all stay).
    corners : (n,) bool, optional
        Only on faces with a corner where this holds.
    split : normals.SplitMesh, optional
        ``g`` is given on these split vertices instead (one per smooth
        group of faces around a vertex): the lines break where ``g`` jumps
        across a crease.  ``point_edges`` are still the model's edges.
    """
    V, t = model.vertices, model.topology
    c = np.asarray(levels, np.float64).reshape(-1)
    order = np.argsort(c, kind="stable")
    if split is None:
        edges, faces_of, face_edges, origin = t.edges, model.faces, t.face_edges, None
    else:
        edges, faces_of, face_edges, origin = split.edges, split.faces, split.face_edges, split.origin
    pe, pk, w, pairs, sf, sk = _kernels.isolines(edges, faces_of, face_edges, g, c[order], faces, corners)
    E = edges[pe] if origin is None else origin[edges[pe]]
    points = V[E[:, 0]] + w[:, None] * (V[E[:, 1]] - V[E[:, 0]])
    if origin is not None:  # the model's edges, and the weights along them
        flip = E[:, 0] > E[:, 1]
        w = np.where(flip, 1.0 - w, w)
        pe = split.model_edges[pe]
    return Isolines(points, pe, w, pairs, sf, order[sk])
