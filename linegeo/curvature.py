"""Principal curvatures, their directions and the derivative of curvature
at every vertex, by Rusinkiewicz's (2004) per-face estimate.

Every face fits the second fundamental form that best explains how the
vertex normals change along its three edges (least squares in the face's
own frame); each vertex takes the forms of its faces, turned into its
tangent plane and weighted by its Voronoi share of each face (Meyer et
al. 2003).  The derivative of curvature, the symmetric cubic form ``C``
that suggestive contours and ridges need, comes the same way a second
time, from how the vertex forms change along each edge (two passes over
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

#: ``smooth="auto"``: a doubling of the passes must lower the normals'
#: turning rate (the median over about ``AUTO_SAMPLE`` edges) by more than
#: this fraction to be taken; at most ``AUTO_MAX`` passes
AUTO_DROP, AUTO_MAX, AUTO_SAMPLE = 0.25, 64, 100_000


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
    usable : (m,) bool
        Faces with an area and every corner reliable: where curvature lines
        may run.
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
    usable: np.ndarray
    feature_size: float
    smooth: int

    @property
    def mean(self) -> np.ndarray:
        return 0.5 * (self.k1 + self.k2)

    @property
    def gaussian(self) -> np.ndarray:
        return self.k1 * self.k2


def curvature(model: Model, smooth="auto") -> Curvature:
    """The model's ``Curvature``, made once per smoothing and kept on the
    model.

    Parameters
    ----------
    model : Model
    smooth : "auto" or int
        Passes of normal smoothing first (each vertex normal averaged with
        its neighbours'), for noisy scans; ``"auto"`` (default) takes as
        many as take out the mesh's noise (``auto_smoothing``: 0 on a clean
        mesh).
    """
    smooth = check_smooth(smooth)
    if smooth == "auto":
        smooth = auto_smoothing(model)
    found = model.cache.curvature.get(smooth)
    if found is None:
        found = model.cache.curvature[smooth] = _estimate(model, smooth)
    return found


def check_smooth(smooth):
    """``"auto"`` or a whole number of passes >= 0."""
    if smooth == "auto":
        return smooth
    if isinstance(smooth, bool) or not isinstance(smooth, (int, np.integer)) or not 0 <= smooth <= 100_000:
        raise LinegeoError(f"smooth must be \"auto\" or a whole number of passes from 0 to 100000, got {smooth!r}")
    return int(smooth)


def _estimate(model: Model, smooth: int) -> Curvature:
    t = model.topology
    N = smoothed_normals(model, smooth)
    k1, k2, d1, d2, dcurv, area = _kernels.curvature(model.vertices, model.faces, N, ~t.degenerate)
    reliable = area > 0
    bad_edges = t.edge_face_count != 2
    if bad_edges.any():
        reliable[t.edges[bad_edges].reshape(-1)] = False
    r = reliable[model.faces]
    usable = r[:, 0] & r[:, 1] & r[:, 2] & ~t.degenerate
    return Curvature(N, k1, k2, d1, d2, dcurv, reliable, usable, _feature_size(model, k1, k2, reliable), smooth)


def smoothed_normals(model: Model, passes: int) -> np.ndarray:
    """``Model.vertex_normals`` averaged ``passes`` times with the normals
    of each vertex's neighbours (one pass: the vertex and its neighbours'
    mean, in equal parts), renormalised."""
    N = model.vertex_normals
    if passes <= 0:
        return N
    auto = model.cache.curvature.get("auto")
    if auto is not None and auto[0] == passes:
        return auto[1]
    return _kernels.smooth_normals(model.topology.vertex_neighbours, N, passes)


def auto_smoothing(model: Model) -> int:
    """The passes of normal smoothing that take out a mesh's noise, and no
    more: doubling the passes (1, 2, 4, ...) while each doubling still
    lowers the normals' turning rate (the median over edges of ``|n_a -
    n_b| / |v_a - v_b|``, a curvature's size) by more than ``AUTO_DROP``.
    Noise turns the normals fast and smoothing takes that out; a smooth
    surface's turning is its curvature, which smoothing hardly changes.
    Past that knee one doubling more: the lines follow the derivative of
    curvature, which amplifies the noise that is left.  A clean mesh (a
    sphere, a torus, a modelled character, the downloaded assets) gets 0;
    the noisy benchmark sphere, whose noise is a tenth of an edge, 32."""
    found = model.cache.curvature.get("auto")
    if found is not None:
        return found[0]
    V, E = model.vertices, model.topology.edges
    S = E[:: max(1, len(E) // AUTO_SAMPLE)]  # (a median needs a sample, not every edge)
    length = np.linalg.norm(V[S[:, 1]] - V[S[:, 0]], axis=1)
    ok = length > 0
    S, length = S[ok], length[ok]

    def rate(N):
        return float(np.median(np.linalg.norm(N[S[:, 1]] - N[S[:, 0]], axis=1) / length)) if len(S) else 0.0

    passes, N = 0, model.vertex_normals
    prev = rate(N)
    while passes < AUTO_MAX and prev > 0:
        more = max(1, passes)
        M = _kernels.smooth_normals(model.topology.vertex_neighbours, N, more)
        r = rate(M)
        if r > (1.0 - AUTO_DROP) * prev:
            if passes:  # one doubling past the knee: the derivative of curvature amplifies what is left
                passes, N = passes + more, M
            break
        passes, N, prev = passes + more, M, r
    model.cache.curvature["auto"] = (passes, N)  # (the normals too: the estimate starts from them)
    return passes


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
