"""The lines that run along mesh edges: boundaries, creases, material
seams, non-manifold edges and the mesh contours (silhouettes) of the view.

One source for all of them, because an edge is drawn once whatever it is:
an edge that is a contour and a crease at once is drawn as the first of
``lines.PRIORITY`` it is.
"""

from __future__ import annotations

import numpy as np

from ..features import edge_flags, edges_record
from ..lines import Kind
from ..model import Model
from .base import LineSource, Segments, View

EDGE_KINDS = frozenset({Kind.SILHOUETTE, Kind.BOUNDARY, Kind.CREASE, Kind.MATERIAL, Kind.NONMANIFOLD})


class MeshEdges(LineSource):
    kinds = EDGE_KINDS

    def wanted(self, view: View) -> bool:
        return bool((view.kinds - {Kind.SILHOUETTE} if view.smooth else view.kinds) & self.kinds)

    def segments(self, view: View) -> Segments:
        model = view.model
        flags = edge_flags(model, view.crease_angle, view.kinds - {Kind.SILHOUETTE})
        if Kind.SILHOUETTE in view.kinds and not view.smooth:
            flags[view.contour] |= Kind.SILHOUETTE.flag
        ids = np.flatnonzero(flags)
        edges = edges_record(model, ids, flags[ids])
        return Segments(model.vertices, edges.pairs, edges.kinds, incident_faces(model, edges.edge_ids),
                        cut=view.on_occluder, known_hidden=_known_hidden(view, edges))


def _known_hidden(view: View, edges):
    """For visible-or-hidden, what ``exit_faces`` rests on also hides two
    kinds of edges: a ray from them starts into a solid, which it must
    leave before the eye.  They skip the image crossings and the rays.
    - Edges whose two faces turn away from the eye (about half the creases).
    - Contour edges in a valley (about half the contours of a noisy mesh):
      there the ray to the eye enters the solid at the edge itself."""
    if not view.visible_or_hidden or len(edges) == 0:
        return None
    known = ~view.toward[edges.faces[:, 0]] & ~view.toward[edges.faces[:, 1]]
    if view.valley.any():
        is_valley = np.zeros(len(view.model.topology.edges), bool)
        is_valley[view.contour[view.valley]] = True
        known |= np.take(is_valley, edges.edge_ids)
    return known if known.any() else None


def incident_faces(model: Model, edge_ids: np.ndarray, k: int = 4) -> np.ndarray:
    """The first ``k`` faces of each edge, -1 padded: the faces a ray from a
    point on the edge must not count (a non-manifold edge has more than two).
    Two columns where no edge has more than two faces."""
    t = model.topology
    many = np.flatnonzero(t.edge_face_count[edge_ids] > 2)
    if len(many) == 0:  # skips the (3m,) edge_face_ids a manifold mesh never needs
        return np.take(t.edge_faces, edge_ids, axis=0)
    out = np.full((len(edge_ids), k), -1, np.int64)
    out[:, :2] = np.take(t.edge_faces, edge_ids, axis=0)
    for j in range(2, k):  # the third and fourth face of non-manifold edges
        has = many[t.edge_face_count[edge_ids[many]] > j]
        out[has, j] = t.edge_face_ids[t.edge_face_offsets[edge_ids[has]] + j]
    return out
