"""Lines of curvature inside the silhouette: suggestive contours, ridges and
valleys, apparent ridges.

All three start from the model's ``curvature.Curvature`` (made once and
kept) and follow rtsc, Rusinkiewicz's reference implementation, in their
tests and in how their thresholds scale: each threshold is a number in
units of the model's feature size (``Curvature.feature_size``), so one
threshold suits any model's size (rtsc's defaults: suggestive 0.01,
ridges and valleys 0.1, apparent ridges 0.1).

- **Suggestive contours** (DeCarlo et al. 2003): where the radial
  curvature ``kappa_r`` (the normal curvature along the view direction
  projected into the tangent plane) is zero and growing away from the eye:
  ``D_w kappa_r > 0``.  The test, as rtsc's: ``tan(theta) D_w kappa_r >
  threshold / fz^2`` with ``theta`` the angle between normal and view; the
  segments are clipped where the test or ``n . v`` changes sign.  Per view.
- **Ridges and valleys** (Ohtake et al. 2004): where the larger-magnitude
  principal curvature ``k1`` is extreme along its own direction: the
  derivative ``C(d1, d1, d1)`` crosses zero, with ``k1 > 0`` (ridge) or
  ``< 0`` (valley) and ``|k1| > threshold / fz``.  The sign of ``d1`` is
  arbitrary at each vertex; ``C(d1, d1, d1) d1`` does not depend on it,
  which is what orients the directions consistently across an edge.
  Only maxima of ``|k1|`` are drawn (rtsc's test of the extremum's
  flavour), and nothing at umbilics (``|k1| = |k2|``: no direction).
  View-independent: made once per model and threshold.
- **Apparent ridges** (Judd et al. 2007): extremes of the view-dependent
  curvature (the largest singular value of the shape operator seen through
  the projection, ``q1``), along its own direction ``t1``, where ``q1 >
  threshold / fz^2``, maxima only.  Per view.

A face touching a vertex whose curvature is not reliable (on a boundary
or non-manifold edge: ``Curvature.reliable``) gives no line.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _kernels
from .camera import Camera
from .curvature import curvature
from .errors import LinegeoError
from .lines import Kind, SurfaceLines
from .model import Model

#: rtsc's default thresholds, in units of the feature size
THRESHOLDS = {"suggestive": 0.01, "ridge": 0.1, "valley": 0.1, "apparent-ridge": 0.1}

#: principal curvatures within this fraction of each other make an umbilic
UMBILIC = 1e-6


def check_threshold(name: str, value) -> float:
    """A threshold: a finite number >= 0."""
    try:
        t = float(value)
    except (TypeError, ValueError):
        raise LinegeoError(f"the {name} threshold must be a number >= 0, got {value!r}") from None
    if not np.isfinite(t) or t < 0:
        raise LinegeoError(f"the {name} threshold must be a number >= 0, got {value!r}")
    return t


def _every_corner(flags):
    """``(m, 3) bool`` -> ``(m,)``: all three (numpy's ``all(axis=1)`` over
    rows of three is several times slower than this)."""
    return flags[:, 0] & flags[:, 1] & flags[:, 2]


def _usable_faces(model: Model, c, faces):
    return c.usable if faces is None else c.usable & np.asarray(faces, bool)


# -- suggestive contours -----------------------------------------------------

def radial_curvature(model: Model, camera: Camera, smooth="auto"):
    """Per vertex: ``kr`` (``kappa_r sin^2 theta``, whose zero set the
    suggestive contours follow), ``num`` (``tan(theta) D_w kappa_r`` times
    ``n . v``) and ``ndotv`` (``n . v``), as rtsc computes them."""
    c = curvature(model, smooth)
    view = camera.eye if camera.perspective else camera.forward
    kr, num, ndotv = _kernels.radial_curvature(model.vertices, c.normals, c.d1, c.d2, c.k1, c.k2, c.dcurv, view,
                                               camera.perspective)
    return kr, num, ndotv


def suggestive_contours(model: Model, camera: Camera, threshold: float = THRESHOLDS["suggestive"],
                        smooth="auto", faces=None) -> SurfaceLines:
    """The suggestive contours of ``model`` seen by ``camera``.

    Parameters
    ----------
    threshold : float
        rtsc's ``sug_thresh``: ``tan(theta) D_w kappa_r`` must exceed
        ``threshold / fz^2``; 0 keeps every zero of ``kappa_r`` where it
        grows away from the eye.
    smooth : "auto" or int
        Passes of normal smoothing for the curvature (``curvature``).
    faces : (m,) bool, optional
        Only on these faces (``draw`` gives the front-facing ones).
    """
    threshold = check_threshold("suggestive", threshold)
    c = curvature(model, smooth)
    return _suggestive(model, camera, threshold, c, _saddle_region(model, c), faces)


def _suggestive(model: Model, camera: Camera, threshold: float, c, region, faces) -> SurfaceLines:
    """The suggestive contours on ``region`` (a ``_Region`` of the model's
    faces, with its vertices' curvature gathered)."""
    view = camera.eye if camera.perspective else camera.forward
    kr, num, ndotv = _kernels.radial_curvature(region.vertices, region.normals, region.d1, region.d2, region.k1,
                                               region.k2, region.dcurv, view, camera.perspective)
    test = num - threshold / c.feature_size ** 2 * ndotv  # > 0 with ndotv > 0: the test passes
    mask = region.usable if faces is None else region.usable & np.asarray(faces, bool)[region.faces]
    pe, _, w, pairs, sf, _ = _kernels.isolines(region.edges, region.faces_local, region.face_edges, kr, (0.0,), mask,
                                               ndotv > 0)
    if not len(pairs):
        return SurfaceLines.empty()
    E = region.edges[pe]  # (local vertex ids)
    P = region.vertices[E[:, 0]] + w[:, None] * (region.vertices[E[:, 1]] - region.vertices[E[:, 0]])
    x = test[E[:, 0]] + w * (test[E[:, 1]] - test[E[:, 0]])
    d = ndotv[E[:, 0]] + w * (ndotv[E[:, 1]] - ndotv[E[:, 0]])
    points, point_edges, pairs, keep, strength = _clip(P, region.edge_ids[pe], pairs, x, d)
    strength = strength * c.feature_size ** 2 + threshold  # back to tan(theta) D_w kappa_r, in fz units
    n = len(pairs)
    return SurfaceLines(points, point_edges, pairs, region.faces[sf][keep], np.full(n, int(Kind.SUGGESTIVE), np.int8),
                        strength, np.full((n, 2), -1, np.int8))


@dataclass(frozen=True, eq=False)
class _Region:
    """Some of a model's faces as a mesh of their own, with their
    vertices' curvature gathered (what a view of them reads)."""

    faces: np.ndarray  # (r,) model face ids
    faces_local: np.ndarray  # (r, 3) local vertex ids
    face_edges: np.ndarray  # (r, 3) local edge ids
    edges: np.ndarray  # (e, 2) local vertex ids
    edge_ids: np.ndarray  # (e,) model edge ids
    usable: np.ndarray  # (r,) bool
    vertices: np.ndarray
    normals: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    dcurv: np.ndarray


def _region(model: Model, c, faces) -> _Region:
    """The faces ``faces`` (ids) of ``model`` as a ``_Region``."""
    F, t = model.faces, model.topology
    used = np.zeros(len(model.vertices), bool)
    used[F[faces].reshape(-1)] = True
    vid = np.flatnonzero(used)
    local = np.full(len(model.vertices), -1, np.int64)
    local[vid] = np.arange(len(vid))
    fe = t.face_edges[faces]
    has = np.zeros(len(t.edges), bool)
    has[fe.reshape(-1)] = True
    eid = np.flatnonzero(has)
    elocal = np.full(len(t.edges), -1, np.int64)
    elocal[eid] = np.arange(len(eid))
    return _Region(faces, local[F[faces]], elocal[fe], local[t.edges[eid]], eid, c.usable[faces], model.vertices[vid],
                   c.normals[vid], c.d1[vid], c.d2[vid], c.k1[vid], c.k2[vid], c.dcurv[vid])


def _saddle_region(model: Model, c) -> _Region:
    """Where suggestive contours can be, for any view: faces with a corner
    that is not elliptic, or corners of both signs.  At an elliptic vertex
    (``k1``, ``k2`` of one sign) the radial curvature has that sign from
    every direction, so a face whose corners are all convex, or all
    concave, holds no zero of it.  (A concave corner seen exactly along
    its normal has ``kr = 0``, which counts as above; rtsc's test is 0
    there, below any threshold, so no segment is lost.)  Made once per
    curvature and kept: on a smoothed scan of a convex shape it is a few
    faces in a thousand, on a character about half."""
    key = ("saddle", c.smooth)
    found = model.cache.curvature.get(key)
    if found is None:
        convex, concave = (c.k1 > 0) & (c.k2 > 0), (c.k1 < 0) & (c.k2 < 0)
        F = model.faces
        fixed = _every_corner(convex[F]) | _every_corner(concave[F])
        found = model.cache.curvature[key] = _region(model, c, np.flatnonzero(~fixed))
    return found


def _clip(points, point_edges, pairs, x, d):
    """Segments cut to where both ``x`` and ``d`` (linear along each, given
    at the points) are positive.  Returns the points (the new ends
    appended, on no edge), the pairs, which segments remain and the mean
    of ``x / d`` over each remaining one."""
    a, b = pairs[:, 0], pairs[:, 1]
    lo, hi = np.zeros(len(pairs)), np.ones(len(pairs))
    for f in (x, d):
        fa, fb = f[a], f[b]
        with np.errstate(divide="ignore", invalid="ignore"):
            s = fa / (fa - fb)
        lo = np.where((fa <= 0) & (fb > 0), np.maximum(lo, s), lo)
        hi = np.where((fa > 0) & (fb <= 0), np.minimum(hi, s), hi)
        dead = (fa <= 0) & (fb <= 0)
        lo, hi = np.where(dead, 1.0, lo), np.where(dead, 0.0, hi)
    keep = hi > lo
    a, b, lo, hi = a[keep], b[keep], lo[keep], hi[keep]
    P = points
    start, end = lo > 0, hi < 1
    new_a = P[a[start]] + lo[start, None] * (P[b[start]] - P[a[start]])
    new_b = P[a[end]] + hi[end, None] * (P[b[end]] - P[a[end]])
    ia, ib = a.copy(), b.copy()
    ia[start] = len(P) + np.arange(start.sum())
    ib[end] = len(P) + start.sum() + np.arange(end.sum())
    mid = 0.5 * (lo + hi)
    xm, dm = x[a] + mid * (x[b] - x[a]), d[a] + mid * (d[b] - d[a])
    strength = xm / np.where(dm > 0, dm, 1.0)
    points = np.concatenate([P, new_a, new_b])
    point_edges = np.concatenate([point_edges, np.full(start.sum() + end.sum(), -1, np.int64)])
    return points, point_edges, np.column_stack([ia, ib]), keep, strength


# -- ridges, valleys and apparent ridges: extremes along a direction ----------

def ridges_valleys(model: Model, threshold: float = THRESHOLDS["ridge"], smooth="auto",
                   faces=None) -> SurfaceLines:
    """The ridges (``Kind.RIDGE``) and valleys (``Kind.VALLEY``) of ``model``.

    Parameters
    ----------
    threshold : float
        rtsc's ``rv_thresh``: ``|k1|`` must exceed ``threshold / fz`` at one
        end of a segment at least (the segment fades to the other).
    smooth : "auto" or int
        Passes of normal smoothing for the curvature (``curvature``).
    faces : (m,) bool, optional
        Only on these faces.
    """
    threshold = check_threshold("ridge", threshold)
    c = curvature(model, smooth)
    # at an umbilic (|k1| = |k2|: a sphere's every point) d1 is any direction,
    # and so no extreme along it is defined
    distinct = np.abs(c.k1) - np.abs(c.k2) > UMBILIC * np.abs(c.k1)
    usable = _usable_faces(model, c, faces) & _every_corner(distinct[model.faces])
    k1 = c.k1[model.faces]
    thr = threshold / c.feature_size
    parts = []
    for kind, sign in ((Kind.RIDGE, 1.0), (Kind.VALLEY, -1.0)):
        # (a segment's ends interpolate its corners: none above the threshold, no segment)
        above = np.abs(k1) > thr
        cand = usable & _every_corner(sign * k1 > 0) & (above[:, 0] | above[:, 1] | above[:, 2])
        # the direction in which |k1| grows: C(d1, d1, d1) d1 (the sign of d1 cancels)
        grow = sign * c.dcurv[:, 0]
        parts.append(_extremes(model, cand, grow, c.d1, np.abs(c.k1), thr, kind, c.feature_size, flavour=True))
    return SurfaceLines.join(parts)


def view_dependent_curvature(model: Model, camera: Camera, smooth="auto"):
    """Judd et al.'s view-dependent curvature at every vertex: ``q1`` (the
    largest singular value of the shape operator seen through the
    projection, squared), its unit direction ``t1`` ``(n, 3)``, and the
    derivative of ``q1`` along ``t1`` (from the faces around each vertex, as
    rtsc estimates it; in C, ``_ext/curvature.c``)."""
    c = curvature(model, smooth)
    view = camera.eye if camera.perspective else camera.forward
    return _kernels.view_curvature(model.vertices, model.faces, c.normals, c.d1, c.d2, c.k1, c.k2, view,
                                   camera.perspective)


def apparent_ridges(model: Model, camera: Camera, threshold: float = THRESHOLDS["apparent-ridge"],
                    smooth="auto", faces=None) -> SurfaceLines:
    """The apparent ridges of ``model`` seen by ``camera`` (Judd et al. 2007).

    Parameters
    ----------
    threshold : float
        rtsc's ``ar_thresh``: ``q1`` must exceed ``threshold / fz^2`` at one
        end of a segment at least.
    smooth : "auto" or int
        Passes of normal smoothing for the curvature (``curvature``).
    faces : (m,) bool, optional
        Only on these faces (``draw`` gives the front-facing ones).
    """
    threshold = check_threshold("apparent-ridge", threshold)
    c = curvature(model, smooth)
    q1, t1, dq = view_dependent_curvature(model, camera, smooth)
    thr = threshold / c.feature_size ** 2
    strong = q1[model.faces] > thr
    cand = _usable_faces(model, c, faces) & (strong[:, 0] | strong[:, 1] | strong[:, 2])
    return _extremes(model, cand, dq, t1, q1, thr, Kind.APPARENT_RIDGE, c.feature_size ** 2, maximum=True)


def _extremes(model: Model, cand, grow, dirs, value, thr, kind, unit, flavour=False, maximum=False):
    """Where ``grow * dirs`` (a vector per vertex: where ``value`` grows)
    turns round: on every side of a candidate face whose two vertices'
    vectors point against each other, a point, placed by the magnitudes of
    ``grow``; a segment joins a face's two such points (three: spokes to the
    face's centre).  ``flavour``: sides where both vectors point away from
    each other (a minimum) do not count.  ``maximum``: a segment is kept
    only where all three vectors point towards it.  Segments with
    ``value <= thr`` at both ends are dropped; the strength is the mean of
    the ends' ``value`` times ``unit``."""
    V, F, t = model.vertices, model.faces, model.topology
    f = np.flatnonzero(cand)
    if not len(f):
        return None
    # which edges the vectors turn round on: a test of the edge's two
    # vertices alone (the flavour's too, either way along it), so made once
    # per edge rather than per side of every face
    Tv = grow[:, None] * dirs
    fe = t.face_edges[f]
    asked = np.zeros(len(t.edges), bool)
    asked[fe.reshape(-1)] = True
    ask = np.flatnonzero(asked)  # the candidates' edges
    E = t.edges[ask]
    ta, tb = Tv[E[:, 0]], Tv[E[:, 1]]
    on = np.einsum("ij,ij->i", ta, tb) <= 0
    if flavour:
        d = V[E[:, 1]] - V[E[:, 0]]
        on &= (np.einsum("ij,ij->i", ta, d) >= 0) | (np.einsum("ij,ij->i", tb, d) <= 0)
    turns = np.zeros(len(t.edges), bool)
    turns[ask] = on
    cross = turns[fe]  # (k, 3): side s runs corner s -> corner s + 1
    n = cross[:, 0].astype(np.int64) + cross[:, 1] + cross[:, 2]
    two, three = n == 2, n == 3
    keep = two | three
    f, cross, n, two, three = f[keep], cross[keep], n[keep], two[keep], three[keep]
    T = Tv[F[f]]  # (k, 3 corners, 3)
    # a point on every crossed side, shared through the model edge
    side_edges = t.face_edges[f]
    edges = np.unique(side_edges[cross])
    E = t.edges[edges]
    ga, gb = np.abs(grow[E[:, 0]]), np.abs(grow[E[:, 1]])
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(ga + gb > 0, ga / (ga + gb), 0.5)
    pts = V[E[:, 0]] + w[:, None] * (V[E[:, 1]] - V[E[:, 0]])
    val = np.abs(value[E[:, 0]] + w * (value[E[:, 1]] - value[E[:, 0]]))
    pid = np.searchsorted(edges, side_edges)  # (k, 3): a point id per side (used where crossed)
    # faces with two crossed sides: one segment
    a = np.flatnonzero(two)
    sides = np.argsort(~cross[a], axis=1, kind="stable")[:, :2]
    pa = np.take_along_axis(pid[a], sides, axis=1)
    fa = f[a]
    # three: spokes from each side's point to the centre
    b = np.flatnonzero(three)
    centre = V[F[f[b]]].mean(axis=1)
    cval = np.abs(value[F[f[b]]].mean(axis=1))
    cid = len(pts) + np.arange(len(b))
    pb = np.column_stack([pid[b].reshape(-1), np.repeat(cid, 3)])
    fb = np.repeat(f[b], 3)
    points = np.concatenate([pts, centre])
    vals = np.concatenate([val, cval])
    pairs = np.concatenate([pa, pb])
    faces = np.concatenate([fa, fb])
    ok = (vals[pairs] > thr).any(axis=1)
    if maximum and len(a):
        # rtsc's test: the segment from the point on side ab to the point on
        # side bc, with b their shared corner: all three vectors towards it
        s0, s1 = sides[:, 0], sides[:, 1]
        b_corner = np.where((s0 + 1) % 3 == s1, s1, s0)  # the corner both sides touch
        first = np.where((s0 + 1) % 3 == s1, s0, s1)  # side a -> b
        p_ab = pts[np.take_along_axis(pid[a], first[:, None], axis=1)[:, 0]]
        p_bc = pts[np.take_along_axis(pid[a], ((first + 1) % 3)[:, None], axis=1)[:, 0]]
        normal = t.face_normals[fa]
        perp = np.cross(normal, p_ab - p_bc)
        rows = np.arange(len(a))
        cb = b_corner
        ca, cc = (cb + 2) % 3, (cb + 1) % 3
        Ta, Tb, Tc = T[a][rows, ca], T[a][rows, cb], T[a][rows, cc]
        towards = ((np.einsum("ij,ij->i", Ta, perp) > 0) & (np.einsum("ij,ij->i", Tb, perp) < 0)
                   & (np.einsum("ij,ij->i", Tc, perp) > 0))
        ok[: len(a)] &= towards
    pairs, faces = pairs[ok], faces[ok]
    point_edges = np.concatenate([edges, np.full(len(b), -1, np.int64)])
    strength = vals[pairs].mean(axis=1) * unit
    m = len(pairs)
    return SurfaceLines(points, point_edges, pairs, faces, np.full(m, int(kind), np.int8), strength,
                        np.full((m, 2), -1, np.int8))
