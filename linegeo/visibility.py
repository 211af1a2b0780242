"""Visibility of chained lines: cut them where their QI can change, then one
ray per piece.

Quantitative invisibility (the number of surfaces in front of a point)
changes along a line only where, in the image, the line crosses an
occluding contour or boundary, or passes through a vertex of one (contour
ends, T-junctions and cusps all sit on such vertices).  So the lines are cut
at exactly those places, each piece gets one ray (``rays.occluder_count``)
at the middle of its longest sub-segment, and consecutive pieces of a chain
with the same QI are merged again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _kernels
from .camera import Camera
from .lines import Polylines
from .model import Model
from .rays import MAX_HITS, occluder_count

#: cut positions closer than this (in segments) are one cut
CUT_TOL = 1e-9
#: lines are cut where they pass this depth (times the model scale) in front
#: of the eye; what lies nearer or behind is not drawn visible
NEAR = 1e-3


def crossings(A: np.ndarray, B: np.ndarray):
    """Where segments ``B`` cross segments ``A`` in the image.

    Parameters
    ----------
    A : (N, 2, 2) float
        Segments to cut (pixel end points).
    B : (M, 2, 2) float
        Cutting segments.

    Returns
    -------
    ia : (K,) int64
        Segment of ``A`` crossed (ascending).
    t : (K,) float64
        Parameter of the crossing along it, in [0, 1].
    ib : (K,) int64
        The crossing segment of ``B``.
    u : (K,) float64
        The parameter along it.

    A uniform grid (cells about twice the median segment length, about as
    many cells as segments) gives the candidate pairs, so the cost follows
    the number of nearby pairs rather than N x M; the pair tests run in C
    (``linegeo._core.crossings``), as numpy spent seconds on the candidate
    arrays of a 1.3M-face mesh.  Parallel (and collinear) pairs do not cross.
    """
    A = np.asarray(A, np.float64).reshape(-1, 2, 2)
    B = np.asarray(B, np.float64).reshape(-1, 2, 2)
    empty = (np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64), np.zeros(0))
    fa, fb = np.isfinite(A).all(axis=(1, 2)), np.isfinite(B).all(axis=(1, 2))
    if not fa.any() or not fb.any():
        return empty
    pts = np.concatenate([A[fa].reshape(-1, 2), B[fb].reshape(-1, 2)])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    lens = np.linalg.norm(B[fb, 1] - B[fb, 0], axis=1)
    span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-9))
    cell = max(2.0 * float(np.median(lens)), span / 4096.0, 1e-9)
    # about as many cells as segments, so the grid stays small
    cell = max(cell, float(np.sqrt((hi[0] - lo[0] + 1e-9) * (hi[1] - lo[1] + 1e-9) / (len(A) + len(B)))))
    gx = int(np.floor((hi[0] - lo[0]) / cell)) + 1
    gy = int(np.floor((hi[1] - lo[1]) / cell)) + 1
    return _kernels.crossings(A, B, lo, cell, (gx, gy))


@dataclass(frozen=True, eq=False)
class Pieces:
    """Lines cut into pieces of constant visibility.

    Attributes
    ----------
    points : (P, 3) float64
    pixels : (P, 2) float64
    depth : (P,) float64
        Camera z of every point.
    offsets : (L + 1,) int64
        CSR over points, one entry per piece.
    qi : (L,) int64
        Quantitative invisibility of each piece (0 = visible).
    kinds : (L,) int8
    closed : (L,) bool
        A whole closed chain of one QI; its first point is not repeated.
    chain : (L,) int64
        The chain (row of the input ``Polylines``) each piece comes from.
    segment : (P,) int64
        For every point, the chain segment (``lines.segments()`` row) that
        runs from it to the next point of its piece.
    """

    points: np.ndarray
    pixels: np.ndarray
    depth: np.ndarray
    offsets: np.ndarray
    qi: np.ndarray
    kinds: np.ndarray
    closed: np.ndarray
    chain: np.ndarray
    segment: np.ndarray


def classify(
    model: Model,
    camera: Camera,
    lines: Polylines,
    occluders: np.ndarray,
    cut_points: np.ndarray,
    exclude: np.ndarray,
    min_dist=None,
    max_qi=None,
) -> Pieces:
    """Cut ``lines`` where visibility can change and give each piece its QI.

    Parameters
    ----------
    lines : Polylines
        Chains; their segments, in ``lines.segments()`` order, are cut.
    occluders : (M, 2, 3) float
        3D segments of every occluding contour and boundary.
    cut_points : (P,) bool
        Points of ``lines`` to cut at (vertices of occluding lines).
    exclude : (S, k) int64
        Faces a ray from each segment must not count (its own faces).
    min_dist : (S,) float, optional
        Hits nearer than this to a ray's start do not count (smooth contours).
    max_qi : int, optional
        Count surfaces only up to this (QI ``max_qi`` then means "at least");
        1 answers visible-or-hidden with the fewest ray steps.
    """
    seg, line_of_seg = lines.segments()
    S = len(seg)
    counts = lines.counts()
    nseg = np.maximum(counts - 1 + lines.closed.astype(np.int64), 0)
    seg_start = np.concatenate([[0], np.cumsum(nseg)])
    L = len(lines)
    if S == 0:
        z = np.zeros(0, np.int64)
        return Pieces(np.zeros((0, 3)), np.zeros((0, 2)), np.zeros(0), np.zeros(1, np.int64), z,
                      np.zeros(0, np.int8), np.zeros(0, bool), z, z)

    px, z = camera.project(lines.points)
    occ_px, occ_z = camera.project(occluders.reshape(-1, 3))
    occ_px, occ_z = occ_px.reshape(-1, 2, 2), occ_z.reshape(-1, 2)
    ia, t, ib, u = crossings(px[seg], occ_px)
    # Image parameters to 3D ones (perspective divides by depth), and the
    # depth of both lines where they cross.
    z0, z1 = z[seg[ia, 0]], z[seg[ia, 1]]
    w0, w1 = occ_z[ib, 0], occ_z[ib, 1]
    if camera.perspective:
        t = t * z0 / ((1 - t) * z1 + t * z0)
        u = u * w0 / ((1 - u) * w1 + u * w0)
    za = (1 - t) * z0 + t * z1
    zb = (1 - u) * w0 + u * w1
    # QI changes only where the occluding line passes in front; a crossing
    # at a segment's end is a cut at that vertex.
    front = zb < za
    if min_dist is not None:
        # A smooth contour lies off the surface that hides it: within its
        # near distance an occluder counts as in front.
        front |= zb < za + min_dist[ia]
    ia, t = ia[front], t[front]
    t = np.where(t < 1e-7, 0.0, np.where(t > 1 - 1e-7, 1.0, t))

    # Cut positions: segment index + parameter along it, global over chains.
    pos = [ia + t, seg_start[:-1].astype(np.float64), seg_start[1:].astype(np.float64)]
    pline = [line_of_seg[ia], np.arange(L), np.arange(L)]
    # Lines that pass the plane of the eye are cut there: the part behind
    # is not seen at all (QI ``rays.MAX_HITS``).
    zn = NEAR * model.scale
    za_, zb_ = z[seg[:, 0]], z[seg[:, 1]]
    through = np.flatnonzero((za_ - zn) * (zb_ - zn) < 0)
    if len(through):
        pos.append(through + (zn - za_[through]) / (zb_[through] - za_[through]))
        pline.append(line_of_seg[through])
    pid = np.flatnonzero(cut_points)
    if len(pid):
        pl = np.searchsorted(lines.offsets, pid, side="right") - 1
        pos.append((seg_start[pl] + (pid - lines.offsets[pl])).astype(np.float64))
        pline.append(pl)
    pos = np.concatenate(pos)
    pline = np.concatenate(pline)
    keep = nseg[pline] > 0
    pos, pline = pos[keep], pline[keep]
    order = np.lexsort((pos, pline))
    pos, pline = pos[order], pline[order]
    new = np.ones(len(pos), bool)
    new[1:] = (pline[1:] != pline[:-1]) | (pos[1:] - pos[:-1] > CUT_TOL)
    pos, pline = pos[new], pline[new]

    # Pieces between consecutive cuts of a chain.
    same = pline[1:] == pline[:-1]
    s0, s1, pc = pos[:-1][same], pos[1:][same], pline[:-1][same]

    # Points of each piece: its two ends and the chain vertices between.
    first_int = np.floor(s0).astype(np.int64) + 1
    last_int = np.ceil(s1).astype(np.int64) - 1
    n_int = np.maximum(last_int - first_int + 1, 0)
    npts = n_int + 2
    piece_of_pt = np.repeat(np.arange(len(s0)), npts)
    k = np.arange(npts.sum()) - np.repeat(np.cumsum(npts) - npts, npts)
    ppos = np.where(k == 0, s0[piece_of_pt], (first_int[piece_of_pt] + k - 1).astype(np.float64))
    ends = k == npts[piece_of_pt] - 1
    ppos[ends] = s1[piece_of_pt[ends]]

    pl = pc[piece_of_pt]
    P3, si = _at(lines.points, seg, seg_start, pl, ppos)
    # The segment that follows a point: at the end of a closed chain, the
    # chain's first one (the last point of a wrapped run leads into it).
    wraps = lines.closed[pl] & (ppos >= seg_start[pl + 1])
    si[wraps] = seg_start[pl[wraps]]
    pix, depth = camera.project(P3)

    # One ray per piece, from the middle of its longest sub-segment (pixels).
    sub = np.flatnonzero(~ends)  # sub-segment from point i to i + 1
    sub_piece = piece_of_pt[sub]
    sub_len = np.linalg.norm(np.nan_to_num(pix[sub + 1] - pix[sub], nan=0.0), axis=1)
    sub_len += 1e-9 * np.linalg.norm(P3[sub + 1] - P3[sub], axis=1)
    best = np.lexsort((-sub_len, sub_piece))
    first_of_piece = np.ones(len(best), bool)
    first_of_piece[1:] = sub_piece[best][1:] != sub_piece[best][:-1]
    pick = sub[best[first_of_piece]]
    mid = 0.5 * (ppos[pick] + ppos[pick + 1])
    X, mseg = _at(lines.points, seg, seg_start, pc, mid)
    qi = occluder_count(model, camera, X, exclude[mseg], None if min_dist is None else min_dist[mseg],
                        MAX_HITS if max_qi is None else max_qi)

    return _merge(lines, pc, qi, npts, P3, pix, depth, si)


def _at(points, seg, seg_start, line, s):
    """3D points at positions ``s`` of chains ``line``, and their segments."""
    i = np.clip(np.floor(s).astype(np.int64), seg_start[line], seg_start[line + 1] - 1)
    t = (s - i)[:, None]
    a, b = points[seg[i, 0]], points[seg[i, 1]]
    return a + t * (b - a), i


def _merge(lines, pc, qi, npts, P3, pix, depth, si):
    """Join consecutive pieces of a chain that have the same QI; a closed
    chain's last run joins its first, and a closed chain of one QI stays
    closed."""
    n = len(pc)
    L = len(lines)
    starts = np.searchsorted(pc, np.arange(L), "left")
    ends = np.searchsorted(pc, np.arange(L), "right")
    k = np.arange(n) - starts[pc]
    per = (ends - starts)[pc]
    # For closed chains whose last piece has the QI of the first, rotate so
    # the last run leads.
    diff = np.ones(n, bool)
    diff[1:] = (pc[1:] != pc[:-1]) | (qi[1:] != qi[:-1])
    run_start_k = np.maximum.accumulate(np.where(diff, np.arange(n), 0)) - starts[pc]
    last = ends - 1
    has = ends > starts
    closed = lines.closed & has
    wrap = np.zeros(L, bool)
    wrap[has] = closed[has] & (qi[starts[has]] == qi[np.maximum(last[has], 0)])
    shift = np.zeros(L, np.int64)
    shift[has] = np.where(wrap[has], run_start_k[np.maximum(last[has], 0)], 0)
    rot = (k - shift[pc]) % per
    order = np.lexsort((rot, pc))
    pc, qi_o, npts_o = pc[order], qi[order], npts[order]

    # Runs of equal QI in the rotated order.
    brk = np.ones(n, bool)
    brk[1:] = (pc[1:] != pc[:-1]) | (qi_o[1:] != qi_o[:-1])
    run = np.cumsum(brk) - 1
    nrun = int(run[-1]) + 1 if n else 0
    run_chain = pc[brk]
    run_qi = qi_o[brk]
    runs_per_chain = np.bincount(run_chain, minlength=L)
    run_closed = lines.closed[run_chain] & (runs_per_chain[run_chain] == 1)

    # Points: piece point lists in the rotated order; a piece continuing a
    # run drops its first point, a closed run drops its last.
    off_piece = np.concatenate([[0], np.cumsum(npts)])
    pt_piece = np.repeat(np.arange(n), npts_o)
    pt_k = np.arange(npts_o.sum()) - np.repeat(np.cumsum(npts_o) - npts_o, npts_o)
    src = off_piece[order][pt_piece] + pt_k
    keep = ~((pt_k == 0) & ~brk[pt_piece])
    last_pt = pt_k == npts_o[pt_piece] - 1
    is_last_piece_of_run = np.ones(n, bool)
    is_last_piece_of_run[:-1] = brk[1:]
    keep &= ~(last_pt & is_last_piece_of_run[pt_piece] & run_closed[run[pt_piece]])
    src = src[keep]
    pt_run = run[pt_piece[keep]]
    offsets = np.concatenate([[0], np.cumsum(np.bincount(pt_run, minlength=nrun))])
    return Pieces(
        points=P3[src], pixels=pix[src], depth=depth[src], offsets=offsets.astype(np.int64),
        qi=run_qi, kinds=lines.kinds[run_chain], closed=run_closed, chain=run_chain, segment=si[src],
    )
