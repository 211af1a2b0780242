"""Level sets of a function given at the vertices: straight segments across
faces, with ``g`` linear over each face from its values at the corners.

On every edge where ``g - c`` changes sign the crossing is found by linear
interpolation, and the two crossings of a face are joined by a segment.  A
vertex with ``g == c`` counts as above, so every crossed face has exactly
two crossings.  Interpolated contours (``g = n . (eye - p)``), isophotes
(``g = n . L``) and the curvature lines (``g`` the radial curvature, or the
derivative of curvature) are all such level sets.

Points are shared by the faces on either side of their edge, so segments
chain into curves.  Each segment runs with the side where ``g`` is above
``c`` on its left, seen from outside (against the face normal's side).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
        ...at ``V[a] + w (V[b] - V[a])``: ``interpolate`` gives any other
        vertex quantity there.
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

    def interpolate(self, model: Model, values: np.ndarray) -> np.ndarray:
        """``values`` (per vertex, ``(n,)`` or ``(n, k)``) at every point."""
        E = model.topology.edges[self.point_edges]
        a, b = values[E[:, 0]], values[E[:, 1]]
        w = self.weights if np.ndim(values) == 1 else self.weights[:, None]
        return a + w * (b - a)

    def select(self, mask) -> "Isolines":
        """The segments where ``mask`` holds (the points stay)."""
        mask = np.asarray(mask, bool)
        return Isolines(self.points, self.point_edges, self.weights, self.pairs[mask], self.faces[mask],
                        self.levels[mask])


def isolines(model: Model, g, levels=(0.0,), faces=None) -> Isolines:
    """The level sets of ``g`` (one value per vertex) at ``levels``.

    Parameters
    ----------
    model : Model
    g : (n,) float
    levels : sequence of float
    faces : (m,) bool, optional
        Only segments on these faces (the points of their edges all stay).
    """
    V, t = model.vertices, model.topology
    g = np.asarray(g, np.float64)
    c = np.asarray(levels, np.float64).reshape(-1)
    order = np.argsort(c, kind="stable")
    cs = c[order]
    # band: how many (sorted) levels lie at or below each vertex's value
    band = np.searchsorted(cs, g, side="right")
    E = t.edges
    ba, bb = band[E[:, 0]], band[E[:, 1]]
    eid = np.flatnonzero(ba != bb)
    lo, hi = np.minimum(ba[eid], bb[eid]), np.maximum(ba[eid], bb[eid])
    count = hi - lo
    pe = np.repeat(eid, count)  # a point per crossed edge and level it crosses
    pk = np.repeat(lo, count) + np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    ga, gb = g[E[pe, 0]], g[E[pe, 1]]
    w = (cs[pk] - ga) / (gb - ga)
    points = V[E[pe, 0]] + w[:, None] * (V[E[pe, 1]] - V[E[pe, 0]])
    L = len(cs)
    key = pe * L + pk  # ascending: edges ascending, then levels
    # faces: each face and level it straddles
    F = model.faces
    fb = band[F]
    fmin, fmax = fb.min(axis=1), fb.max(axis=1)
    cand = np.flatnonzero((fmin != fmax) if faces is None else (fmin != fmax) & np.asarray(faces, bool))
    fc = fmax[cand] - fmin[cand]
    sf = np.repeat(cand, fc)
    sk = np.repeat(fmin[cand], fc) + np.arange(fc.sum()) - np.repeat(np.cumsum(fc) - fc, fc)
    above = fb[sf] > sk[:, None]  # (S, 3): corners at or above the level
    lone = np.where(above[:, 0] == above[:, 1], 2, np.where(above[:, 0] == above[:, 2], 1, 0))
    fe = t.face_edges[sf]
    rows = np.arange(len(sf))
    e_out, e_in = fe[rows, lone], fe[rows, (lone + 2) % 3]  # sides lone -> next and previous -> lone
    p = np.searchsorted(key, e_out * L + sk)
    q = np.searchsorted(key, e_in * L + sk)
    up = above[rows, lone]
    pairs = np.column_stack([np.where(up, p, q), np.where(up, q, p)])
    return Isolines(points, pe, w, pairs, sf, order[sk])
