"""Where surfaces cross: the intersection lines of a model and the pierce
points of lines that pass through a surface.

Both rest on one exact search (``_kernels.triangle_intersections``, in
``_ext/intersect.c``): the segments where two faces cross, between
parts (objects, and the connected components of each), and within one
part with ``self_intersections``.  It does not
depend on the view, so it is made once per model and kept
(``ModelCache.crossings``).

A line drawn on a face can pass through another face only where the two
faces cross (the pierce point lies in both), so the faces of the crossing
pairs are all a pierce query needs: ``cut_at_pierces`` asks it only for
the segments that lie on such faces, against only those faces.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import _kernels
from .model import Model


@dataclass(eq=False)
class Crossings:
    """The crossing segments of a model, made once.

    Attributes
    ----------
    points : (N, 3) float64
        The ends of the segments, one per topological end (an edge of one
        face where it crosses the plane of another): continuing segments
        share their end, so the segments chain.
    pairs : (S, 2) int64
        Point ids of each segment.
    faces : (S, 2) int64
        The two faces whose crossing each segment is (``faces[:, 0] <
        faces[:, 1]``).
    n_faces : int
        Faces of the model.
    edges : (N,) int64
        The mesh edge each point lies on (where the curve passes from a
        face to its neighbour), -1 for none.
    on_edges : (K, 2) int64
        Every ``(point, mesh edge)`` where a point lies on an edge of one
        of its segments' faces: ``edges`` and, where a curve passes through
        an edge of both surfaces at once (a sphere's edge crossing a
        box's diagonal), the other surface's edge too.
    """

    points: np.ndarray
    pairs: np.ndarray
    faces: np.ndarray
    n_faces: int
    edges: np.ndarray
    on_edges: np.ndarray = None

    def __len__(self) -> int:
        return len(self.pairs)

    @cached_property
    def crossing(self) -> np.ndarray:
        """``(m,) bool``: the faces that cross another."""
        out = np.zeros(self.n_faces, bool)
        out[self.faces.reshape(-1)] = True
        return out

    @cached_property
    def crossing_faces(self) -> np.ndarray:
        """Ids of the faces that cross another, ascending."""
        return np.flatnonzero(self.crossing)


def parts(model: Model):
    """``(ids, count)``: the part of every face, a part being one connected
    component of the mesh (an eye set into a head, a spout pushed into a
    teapot, within one object or not).  Objects share no vertex, so no
    component spans two objects: the components are the parts.  Parts
    cross without ``self_intersections``; only a part crossing itself
    needs it."""
    comp = model.topology.components
    if comp is None:
        return np.zeros(len(model.faces), np.int64), 1
    return comp, int(model.report.components)


def crossings(model: Model, self_intersections: bool = False) -> Crossings:
    """The segments where faces of ``model`` cross: faces of different
    parts (``parts``: objects and their connected components), and with
    ``self_intersections`` faces of one part that share no vertex.  Made
    once per model (and flag) and kept."""
    key = bool(self_intersections)
    found = model.cache.crossings.get(key)
    if found is None:
        ids, count = parts(model)
        if count == 1 and not key:  # one part, no self-crossings asked: nothing can cross
            found = Crossings(np.zeros((0, 3)), np.zeros((0, 2), np.int64), np.zeros((0, 2), np.int64),
                              len(model.faces), np.zeros(0, np.int64))
        else:
            P, F, K = _kernels.triangle_intersections(model.vertices, model.faces, ids if count > 1 else None,
                                                      key, model.topology.degenerate)
            # Faces with a corner at the same place only meet there (or along
            # the edge they share): two copies of a surface, objects welded
            # along a seam.  As for faces that share a vertex id, that is
            # touching, not crossing.
            T, U = model.vertices[model.faces[F[:, 0]]], model.vertices[model.faces[F[:, 1]]]
            touch = (T[:, :, None, :] == U[:, None, :, :]).all(axis=3).any(axis=(1, 2))
            if touch.any():
                P, F, K = P[~touch], F[~touch], K[~touch]
            # The ends by their keys: equal keys have bit-identical points.
            keys, first, inverse = np.unique(K.reshape(-1, 3), axis=0, return_index=True, return_inverse=True)
            points, pairs = P.reshape(-1, 3)[first], inverse.reshape(-1, 2).astype(np.int64)
            found = Crossings(points, pairs, F, len(model.faces), edge_ids(model, keys[:, :2]),
                              points_on_edges(model, points, pairs, F))
        model.cache.crossings[key] = found
    return found


def points_on_edges(model: Model, points, pairs, faces) -> np.ndarray:
    """``(K, 2)`` ``(point, mesh edge)`` for every end of every crossing
    segment that lies (to 1e-9 of the model's size) on a side of one of
    the segment's two faces."""
    S = len(pairs)
    if not S:
        return np.zeros((0, 2), np.int64)
    V, F = model.vertices, model.faces
    p = np.repeat(pairs.reshape(-1), 2)  # (4S,): each end, once per face of its segment
    f = np.column_stack([faces[:, 0], faces[:, 1], faces[:, 0], faces[:, 1]]).reshape(-1)
    X = points[p]
    hits = []
    for side in range(3):  # (a triangle's three sides)
        a, b = V[F[f, side]], V[F[f, (side + 1) % 3]]
        d = b - a
        dd = np.einsum("ij,ij->i", d, d)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.clip(np.einsum("ij,ij->i", X - a, d) / dd, 0.0, 1.0)
        gap = np.linalg.norm(a + np.nan_to_num(t)[:, None] * d - X, axis=1)
        on = gap <= 1e-9 * model.scale
        hits.append(np.column_stack([p[on], model.topology.face_edges[f[on], side]]))
    out = np.concatenate(hits)
    return np.unique(out, axis=0) if len(out) else out


def edge_ids(model: Model, pairs) -> np.ndarray:
    """The id of mesh edge ``(a, b)`` (``a < b``) for each row, -1 where
    there is none (the edges are sorted: one binary search each)."""
    E = model.topology.edges
    n = len(model.vertices)
    want = np.asarray(pairs, np.int64).reshape(-1, 2)
    if not len(E):
        return np.full(len(want), -1, np.int64)
    code = E[:, 0] * n + E[:, 1]
    want = want[:, 0] * n + want[:, 1]
    at = np.minimum(np.searchsorted(code, want), len(code) - 1)
    return np.where(code[at] == want, at, -1)


def _with_neighbours(model: Model, faces) -> np.ndarray:
    """``faces`` and the faces sharing an edge with one, ascending."""
    topo = model.topology
    near = np.take(topo.edge_faces, np.take(topo.face_edges, faces, axis=0).reshape(-1), axis=0).reshape(-1)
    return np.unique(np.concatenate([faces, near[near >= 0]]))


def cut_at_pierces(segments, model: Model, found: Crossings):
    """``segments`` split where they pass through a face of the model,
    the new points marked as cut points (visibility may change there).

    Each side of a pierce gets its own ray: a line that enters another
    part changes its QI where it pierces the part's surface, with no
    crossing in the image to cut it.  Only segments on a crossing face can
    pierce one (``crossings``), so only those are asked, against only the
    crossing faces.
    """
    from .sources.base import Segments

    if segments is None or not len(segments) or not len(found):
        return segments
    ex = segments.exclude
    on = found.crossing[np.maximum(ex, 0)] & (ex >= 0)
    ask = np.flatnonzero(on.any(axis=1))
    if not len(ask):
        return segments
    # the crossing faces and their neighbours as a mesh of their own; the
    # segments' faces in its ids.  The neighbours: a line through a vertex
    # or an edge of a surface pierces whichever face the pierce test's tie
    # rule gives the point to, and the crossing search's perturbation may
    # have found that face touching, not crossing (a sphere's edge lying in
    # a box's face)
    sub = _with_neighbours(model, found.crossing_faces)
    local = np.full(found.n_faces + 1, -1, np.int64)
    local[sub] = np.arange(len(sub))
    own = local[np.where(ex[ask, :2] >= 0, ex[ask, :2], found.n_faces)]
    P = segments.points
    a, b = P[segments.pairs[ask, 0]], P[segments.pairs[ask, 1]]
    seg, t, _ = _kernels.segment_pierces(model.vertices, model.faces[sub], a, b, own)
    if not len(seg):
        return segments
    s = ask[seg]  # the pierced segment of each pierce, in (segment, t) order
    new = len(P) + np.arange(len(s))
    points = np.concatenate([P, a[seg] + t[:, None] * (b[seg] - a[seg])])
    # a pierced segment p-q with pierces n1 < n2 < ... becomes p-n1, n1-n2, ..., nk-q
    first = np.r_[True, s[1:] != s[:-1]]
    last = np.r_[s[1:] != s[:-1], True]
    starts = np.where(first, segments.pairs[s, 0], np.r_[-1, new[:-1]])
    tails = np.column_stack([new[last], segments.pairs[s[last], 1]])
    keep = np.ones(len(segments), bool)
    keep[s] = False
    rows = np.concatenate([np.flatnonzero(keep), s, s[last]])  # the source segment of each new row
    pairs = np.concatenate([segments.pairs[keep], np.column_stack([starts, new]), tails])
    order = np.argsort(rows, kind="stable")  # the pieces of a segment stay together, in order
    rows, pairs = rows[order], pairs[order]
    cut = np.zeros(len(points), bool)
    if segments.cut is not None:
        cut[: len(P)] = segments.cut
    cut[len(P):] = True

    def take(a):
        return None if a is None else a[rows]

    return Segments(points, pairs, segments.kinds[rows], ex[rows], take(segments.near), cut,
                    take(segments.known_hidden), segments.occluders, take(segments.strength), take(segments.bands))
