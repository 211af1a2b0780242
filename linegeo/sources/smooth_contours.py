"""Interpolated contours (Hertzmann and Zorin 2000): the zero set of
``n . (eye - p)`` with vertex normals, in straight segments across faces
(``contours.smooth_contours``), drawn instead of the mesh contours with
``draw(..., smooth=True)``."""

from __future__ import annotations

import numpy as np

from ..contours import smooth_contours
from ..lines import Kind
from .base import LineSource, Segments, View


class SmoothContours(LineSource):
    kinds = frozenset({Kind.SILHOUETTE})

    def wanted(self, view: View) -> bool:
        return view.smooth and Kind.SILHOUETTE in view.kinds

    def segments(self, view: View) -> Segments | None:
        model, t = view.model, view.model.topology
        sc = smooth_contours(model, view.camera)
        if len(sc) == 0:
            return None
        # A segment lies on the faces of the two mesh edges it joins.  It
        # runs through faces that may face away: hits within two edge
        # lengths of it are the mesh near the contour, not occluders.
        exclude = t.edge_faces[sc.point_edges[sc.pairs]].reshape(len(sc.pairs), 4)
        near = 2.0 * t.face_size[sc.faces]
        # The mesh contours only approximate where the interpolated ones
        # pass: these are cut by both, and by each other.
        occluders = np.concatenate([np.take(model.vertices, np.take(t.edges, view.occluder_edges, axis=0), axis=0),
                                    sc.points[sc.pairs]])
        return Segments(sc.points, sc.pairs, np.full(len(sc.pairs), int(Kind.SILHOUETTE), np.int8), exclude,
                        near=near, cut=np.zeros(len(sc.points), bool), occluders=occluders)
