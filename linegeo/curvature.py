"""Principal curvatures, their directions and the derivative of curvature
at every vertex, by Rusinkiewicz's (2004) per-face estimate.

Every face fits the second fundamental form that best explains how the
vertex normals change along its three edges (least squares in the face's
own frame); each vertex takes the forms of its faces, turned into its
tangent plane and weighted by its Voronoi share of each face (Meyer et
al. 2003).  The derivative of curvature, the symmetric cubic form ``C``
that suggestive contours and ridges need, comes the same way a second
time, from how the vertex forms change along each edge (three passes over
the faces in C: ``_ext/curvature.c``).

Conventions (as rtsc's): ``k1`` is the principal curvature of larger
magnitude, ``k2`` the other; curvature is positive where the surface turns
away from its normal (a sphere with outward normals has ``1 / r``);
``d1, d2, n`` is a right-handed frame at every vertex; ``dcurv`` holds
``C(d1, d1, d1), C(d1, d1, d2), C(d1, d2, d2), C(d2, d2, d2)``.

Open and non-manifold meshes: a boundary vertex sees its faces on one side
only, so its estimate is one-sided and often wrong.  ``Curvature.reliable``
is False on the vertices of boundary and non-manifold edges (and on
isolated ones); the line kinds built on curvature draw nothing on faces
that touch such a vertex.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _kernels
from .errors import LinegeoError
from .model import Model

#: rtsc's feature size: ``MULT / (FRACTION quantile of |k1|, |k2|)``, at
#: most ``CAP`` times the bounding sphere's radius
FEATURE_FRACTION, FEATURE_MULT, FEATURE_CAP = 0.1, 0.01, 0.05


@dataclass(frozen=True, eq=False)
class Curvature:
    """Curvature at every vertex of a model.

    Attributes
    ----------
    normals : (n, 3) float64
        The unit vertex normals the estimate used (``Model.vertex_normals``,
        smoothed ``smooth`` times).
    k1, k2 : (n,) float64
        Principal curvatures, ``|k1| >= |k2|``.
    d1, d2 : (n, 3) float64
        Their unit directions; ``d1 x d2 = normals``.
    dcurv : (n, 4) float64
        The derivative of curvature in the ``(d1, d2)`` frame.
    reliable : (n,) bool
        Vertices whose faces surround them (see the module docstring).
    feature_size : float
        rtsc's length scale of the model's features: thresholds of the line
        kinds are in units of it, so one threshold suits any model's size.
    smooth : int
        Passes of normal smoothing before the estimate.
    """

    normals: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    dcurv: np.ndarray
    reliable: np.ndarray
    feature_size: float
    smooth: int

    @property
    def mean(self) -> np.ndarray:
        return 0.5 * (self.k1 + self.k2)

    @property
    def gaussian(self) -> np.ndarray:
        return self.k1 * self.k2


def curvature(model: Model, smooth: int = 0) -> Curvature:
    """The model's ``Curvature``, made once per ``smooth`` and kept on the
    model.

    Parameters
    ----------
    model : Model
    smooth : int
        Passes of normal smoothing first (each vertex normal averaged with
        its neighbours', as rtsc's smoothing of noisy scans): 0 on clean
        meshes, 1 to 3 on scans.
    """
    if isinstance(smooth, bool) or not isinstance(smooth, (int, np.integer)) or smooth < 0:
        raise LinegeoError(f"smooth must be a whole number of passes >= 0, got {smooth!r}")
    smooth = int(smooth)
    found = model.cache.curvature.get(smooth)
    if found is None:
        found = model.cache.curvature[smooth] = _estimate(model, smooth)
    return found


def _estimate(model: Model, smooth: int) -> Curvature:
    t = model.topology
    N = smoothed_normals(model, smooth)
    k1, k2, d1, d2, dcurv, area = _kernels.curvature(model.vertices, model.faces, N, ~t.degenerate)
    reliable = area > 0
    bad_edges = t.edge_face_count != 2
    if bad_edges.any():
        reliable[t.edges[bad_edges].reshape(-1)] = False
    return Curvature(N, k1, k2, d1, d2, dcurv, reliable, _feature_size(model, k1, k2, reliable), smooth)


def smoothed_normals(model: Model, passes: int) -> np.ndarray:
    """``Model.vertex_normals`` averaged ``passes`` times with the normals
    of each vertex's neighbours (one pass: the vertex and its neighbours'
    mean, in equal parts), renormalised."""
    N = model.vertex_normals
    if passes <= 0:
        return N
    E = model.topology.edges
    n = len(N)
    deg = np.bincount(E.reshape(-1), minlength=n).astype(np.float64)
    for _ in range(passes):
        acc = np.zeros_like(N)
        for j in range(3):
            acc[:, j] = (np.bincount(E[:, 0], weights=N[E[:, 1], j], minlength=n)
                         + np.bincount(E[:, 1], weights=N[E[:, 0], j], minlength=n))
        N = N + acc / np.maximum(deg, 1.0)[:, None]
        N = _unit(N)
    return N


def _unit(a):
    norm = np.linalg.norm(a, axis=1, keepdims=True)
    return np.divide(a, norm, out=np.zeros_like(a), where=norm > 0)


def _feature_size(model: Model, k1, k2, reliable) -> float:
    """rtsc's feature size: ``0.01`` over the 10th percentile of the
    vertices' ``|k1|`` and ``|k2|``, at most 0.05 of the bounding sphere's
    radius (a flat or nearly flat model: the cap)."""
    cap = FEATURE_CAP * 0.5 * model.scale
    k = np.abs(np.concatenate([k1[reliable], k2[reliable]]))
    if not len(k):
        return cap
    q = float(np.quantile(k, FEATURE_FRACTION))
    return cap if q <= 0 else min(FEATURE_MULT / q, cap)
