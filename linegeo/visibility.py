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
from .chain import chain
from .lines import HiddenSummary, Kind, Pieces, Polylines, piece_rows
from .model import Model
from .rays import MAX_HITS, NEAR_PLANE, occluder_count


@dataclass(frozen=True, eq=False)
class Occluders:
    """The occluding contours and boundaries of a view, in the image.

    Attributes
    ----------
    count : int
        Number of segments.
    grid : object
        The segments' pixels and depths in a uniform grid
        (``_core.crossing_grid``, which keeps its own copy), built once per
        view for every batch of lines: cells about twice the median segment
        length and about as many cells as segments, so a query costs the
        nearby pairs, not N x M.
    """

    count: int
    grid: object


def project_segments(camera: Camera, segments: np.ndarray) -> Occluders:
    """``Occluders`` of 3D segments ``(M, 2, 3)`` seen by ``camera``."""
    px, z = camera.project(np.asarray(segments, np.float64).reshape(-1, 3))
    return image_occluders(px.reshape(-1, 2, 2), z.reshape(-1, 2))


def image_occluders(px: np.ndarray, z: np.ndarray) -> Occluders:
    """``Occluders`` of segments given by their end pixels ``(M, 2, 2)`` and
    camera depths ``(M, 2)`` (non-finite ones are left out)."""
    px, z = np.ascontiguousarray(px, np.float64), np.ascontiguousarray(z, np.float64)
    d = px[:, 1] - px[:, 0]
    length = np.hypot(d[:, 0], d[:, 1])
    ok = np.isfinite(length)  # both ends finite
    if ok.any():
        # The box of the whole segments (a lone finite end of a segment cut
        # by the eye plane may lie far off), by 1D reductions that skip NaN:
        # numpy's axis-0 min over rows of two is ten times slower.
        x = np.where(ok[:, None], px[..., 0], np.nan)
        y = np.where(ok[:, None], px[..., 1], np.nan)
        lo = np.array([np.fmin.reduce(x, axis=None), np.fmin.reduce(y, axis=None)])
        hi = np.array([np.fmax.reduce(x, axis=None), np.fmax.reduce(y, axis=None)])
        # (the middle element: np.median's NaN check imports numpy.ma, 7 ms)
        lengths = length[ok]
        median = float(np.partition(lengths, len(lengths) // 2)[len(lengths) // 2])
    else:
        lo, hi, median = np.zeros(2), np.ones(2), 1.0
    span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-9))
    cell = max(2.0 * median, span / 4096.0, 1e-9,
               float(np.sqrt((hi[0] - lo[0] + 1e-9) * (hi[1] - lo[1] + 1e-9) / max(int(ok.sum()), 1))))
    shape = (int(np.floor((hi[0] - lo[0]) / cell)) + 1, int(np.floor((hi[1] - lo[1]) / cell)) + 1)
    return Occluders(len(px), _kernels.crossing_grid(px, z, lo, cell, shape))


def crossings(A: np.ndarray, za: np.ndarray, occluders: Occluders, perspective: bool, near=None):
    """Where, in the image, segments ``A`` pass behind the occluders.

    Parameters
    ----------
    A : (N, 2, 2) float
        Segments to cut (pixel end points).
    za : (N, 2) float
        Camera depth of their end points.
    occluders : Occluders
        The cutting segments.
    perspective : bool
        Image parameters map to 3D ones through the depths (perspective
        division); in an orthographic image they are the same.
    near : (N,) float, optional
        An occluder still counts as in front when it lies less than this
        behind A.

    Returns
    -------
    ia : (K,) int64
        Segment of ``A`` crossed (ascending).
    t : (K,) float64
        The 3D parameter of the crossing along it, in [0, 1].

    The pair tests and the depth test run in C (``linegeo._core.crossings``)
    on all cores: numpy spent seconds and gigabytes on the candidate arrays
    of a 1.3M-face mesh.  Parallel (and collinear) pairs do not cross.
    """
    if len(A) == 0 or occluders.count == 0:
        return np.zeros(0, np.int64), np.zeros(0)
    return _kernels.crossings(occluders.grid, A, za, near, perspective)


def self_crossed(camera: Camera, lines: Polylines, live: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the segments ``live`` of ``lines`` (``segments()`` rows,
    ascending) pass behind one another in the image, when they are all the
    occluders: ``(ia, t)``, segments ascending and the 3D parameter along
    each.  Each crossing pair is tested once (``crossings`` would test it as
    each one's A)."""
    seg, _ = lines.segments()
    px, z = camera.project(lines.points)
    grid = image_occluders(np.take(px, seg[live], axis=0), np.take(z, seg[live]))
    if grid.count == 0:
        return np.zeros(0, np.int64), np.zeros(0)
    j, t = _kernels.self_crossings(grid.grid, camera.perspective)
    return live[j], t


def visible_segments(pieces: "Pieces") -> tuple[np.ndarray, np.ndarray]:
    """End pixels ``(S, 2, 2)`` and depths ``(S, 2)`` of the segments of the
    visible pieces (``image_occluders`` takes them)."""
    seg, piece = Polylines(pieces.points, pieces.offsets, pieces.kinds, pieces.closed).segments()
    seg = seg[pieces.qi[piece] == 0]
    return np.take(pieces.pixels, seg, axis=0), np.take(pieces.depth, seg)


@dataclass(frozen=True, eq=False)
class Batch:
    """Chained lines to decide, with what their segments carry.

    Attributes
    ----------
    lines : Polylines
        Chains; their segments, in ``lines.segments()`` order, are cut.
    cut : (P,) bool
        Points of ``lines`` to cut at (vertices of occluding lines).
    exclude : (S, k) int64
        Faces a ray from each segment must not count (its own faces).
    near : (S,) float, optional
        Hits nearer than this to a ray's start do not count (smooth contours).
    known_hidden : (S,) bool, optional
        Segments known to be hidden (with ``max_qi=1``): they are not
        tested for image crossings, and a piece whose ray would start on one
        gets QI 1 without the ray.  Its QI is constant along it, so it is
        hidden all along.
    source : (S,) int64, optional
        The source's segment each segment is (for what the source says of
        it beyond visibility: strength, bands).
    """

    lines: Polylines
    cut: np.ndarray
    exclude: np.ndarray
    near: np.ndarray | None = None
    known_hidden: np.ndarray | None = None
    source: np.ndarray | None = None

    def rows(self, start: int, stop: int, segment_offsets) -> "Batch":
        """Chains ``start`` to ``stop - 1`` with what their points and
        segments carry (``segment_offsets``: ``lines.segment_offsets()``)."""
        a, b = self.lines.offsets[start], self.lines.offsets[stop]
        s0, s1 = segment_offsets[start], segment_offsets[stop]
        return Batch(self.lines.rows(start, stop, segment_offsets), self.cut[a:b], self.exclude[s0:s1],
                     None if self.near is None else self.near[s0:s1],
                     None if self.known_hidden is None else self.known_hidden[s0:s1],
                     None if self.source is None else self.source[s0:s1])


@dataclass(frozen=True)
class ClassifyOptions:
    """How pieces are decided.

    Attributes
    ----------
    max_qi : int, optional
        Count surfaces only up to this (QI ``max_qi`` then means "at least");
        1 answers visible-or-hidden with the fewest ray steps.
    scene : optional
        The Embree scene to cast in (``rays.occluder_count``); None: the
        model's own.
    keep_hidden : bool
        False leaves the hidden pieces out, with only their summary figures
        in ``Pieces.omitted``: their points are never gathered (on a rough
        mesh most are hidden).
    """

    max_qi: int | None = None
    scene: object = None
    keep_hidden: bool = True


def classify(model: Model, camera: Camera, batch: Batch, occluders: Occluders | None = None,
             options: ClassifyOptions = ClassifyOptions(), crossed=None) -> Pieces:
    """Cut a batch's lines where visibility can change and give each piece its QI.

    Parameters
    ----------
    batch : Batch
    occluders : Occluders
        Every occluding segment in the image, from ``project_segments``
        (once for all batches); unused with ``crossed``.
    options : ClassifyOptions
    crossed : (ia, t), optional
        The image crossings, where the caller found them (``self_crossed``):
        segments (ascending) and 3D parameters.
    """
    lines, max_qi, keep_hidden = batch.lines, options.max_qi, options.keep_hidden
    near, hidden_segments = batch.near, batch.known_hidden
    seg, _ = lines.segments()
    if len(seg) == 0:
        z = np.zeros(0, np.int64)
        return Pieces(points=np.zeros((0, 3)), pixels=np.zeros((0, 2)), depth=np.zeros(0),
                      offsets=np.zeros(1, np.int64), kinds=np.zeros(0, np.int8), qi=z, closed=np.zeros(0, bool),
                      chain=z, segment=z, omitted=None if keep_hidden else HiddenSummary.empty())

    px, z = camera.project(lines.points)
    # QI changes only where the occluding line passes in front (a smooth
    # contour lies off the surface that hides it: within its near distance
    # an occluder counts as in front).
    dark = hidden_segments is not None and max_qi == 1 and bool(np.any(hidden_segments))
    if crossed is not None:
        ia, t = crossed
    elif dark:
        A, za = np.take(px, seg, axis=0), np.take(z, seg)
        live = np.flatnonzero(~hidden_segments)
        ia, t = crossings(np.take(A, live, axis=0), np.take(za, live, axis=0), occluders, camera.perspective,
                          None if near is None else near[live])
        ia = live[ia]
    else:
        ia, t = crossings(np.take(px, seg, axis=0), np.take(z, seg), occluders, camera.perspective, near)
    # Cuts at the crossings, at the vertices of occluding lines and where a
    # line passes the plane NEAR_PLANE in front of the eye (the part behind is not
    # seen: QI ``rays.MAX_HITS``); the pieces between, their points, and the
    # middle of each one's longest sub-segment in the image, where its ray
    # starts: one C walk per chain (``_kernels.pieces``).
    pc, npts, mseg, X, P3, pix, depth, si = _kernels.pieces(
        lines.offsets, lines.closed, lines.points, z, NEAR_PLANE * model.scale, batch.cut, ia, t, camera)
    limit = MAX_HITS if max_qi is None else max_qi
    exclude, scene = batch.exclude, options.scene
    if dark:
        qi = np.full(len(pc), limit, np.int64)
        cast = np.flatnonzero(~hidden_segments[mseg])
        qi[cast] = occluder_count(model, camera, X[cast], exclude[mseg[cast]],
                                  None if near is None else near[mseg[cast]], limit, scene)
    else:
        qi = occluder_count(model, camera, X, exclude[mseg], None if near is None else near[mseg], limit,
                            scene)

    return _merge(lines, pc, qi, npts, P3, pix, depth, si, keep_hidden)


#: segments per visibility batch: bounds the temporary arrays of a huge
#: drawing (a rough 1.3M-face mesh has 10M pieces before merging, about 16
#: per segment, and a batch's temporaries take some 100 bytes per piece
#: point); small batches cost little, as the occluders are projected once
CHUNK = 50_000


def batches(whole: Batch):
    """Whole chains of ``whole`` in batches of about ``CHUNK`` segments."""
    lines = whole.lines
    so = lines.segment_offsets()
    L = len(lines)
    start = 0
    while start < L:
        stop = int(np.searchsorted(so, so[start] + CHUNK, side="right"))
        stop = min(max(stop - 1, start + 1), L)
        yield whole.rows(start, stop, so)
        start = stop


def view_occluders(view) -> Occluders:
    """The occluders that cut the lines of a view: its contours and
    boundaries.  For visible-or-hidden the hidden valley contours do not
    cut them: a line that passes behind a hidden point is hidden there on
    both sides (what hides the one hides the other), so its visibility
    cannot change there (a closed mesh has no boundaries)."""
    t = view.model.topology
    if view.valley is not None and view.valley.any():
        occ_v = np.take(t.edges, view.contour[~view.valley], axis=0)
    else:
        occ_v = np.take(t.edges, view.occluder_edges, axis=0)
    return project_segments(view.camera, np.take(view.model.vertices, occ_v, axis=0))


def decide(view, segments):
    """The one visibility path: chain a source's ``Segments``, cut the
    chains where visibility can change and give each piece its QI.

    Yields ``(pieces, chains, batch)`` per batch: the ``Pieces``, the
    number of chains of the batch and the ``Batch`` (its segments'
    exclusions and near distances are what a ``Drawing`` keeps to recompute
    a QI; ``source`` maps them to the source's segments).

    Visible-or-hidden with mesh contours drawn takes two passes (an
    optimisation, the same answer): the silhouettes first, their crossings
    among themselves found in one self-join, as the silhouettes that can be
    seen (not known hidden) are their only occluders; then the other lines,
    cut only where they pass behind the silhouettes' visible pieces.  On a
    rough mesh a tenth of the contour length is visible.
    """
    silhouette = int(Kind.SILHOUETTE)
    two_passes = view.visible_or_hidden and segments.occluders is None and bool(np.any(segments.kinds == silhouette))
    lines = chain(segments.pairs, segments.points, segments.kinds, first=silhouette if two_passes else None)
    if len(lines) == 0:
        return
    at = lines.edge_index
    cut = np.zeros(len(lines.points), bool) if segments.cut is None else segments.cut[lines.point_ids]
    whole = Batch(lines, cut, np.take(segments.exclude, at, axis=0),
                  None if segments.near is None else segments.near[at],
                  None if segments.known_hidden is None else segments.known_hidden[at], at)
    options = ClassifyOptions(view.max_qi, view.scene, view.keep_hidden)
    n_sil = int(np.count_nonzero(lines.kinds == silhouette)) if two_passes else 0
    if not 0 < n_sil < len(lines):
        occluders = view.occluders if segments.occluders is None else \
            project_segments(view.camera, segments.occluders)
        for batch in batches(whole):
            yield classify(view.model, view.camera, batch, occluders, options), len(batch.lines), batch
        return
    so = lines.segment_offsets()
    first, rest = whole.rows(0, n_sil, so), whole.rows(n_sil, len(lines), so)
    live = np.arange(len(first.exclude)) if first.known_hidden is None else np.flatnonzero(~first.known_hidden)
    ia, t = self_crossed(view.camera, first.lines, live)
    visible, s0 = [], 0
    for batch in batches(first):
        s1 = s0 + len(batch.exclude)
        a, b = np.searchsorted(ia, [s0, s1])  # the batch's crossings, by its own segment ids
        pieces = classify(view.model, view.camera, batch, None, options, crossed=(ia[a:b] - s0, t[a:b]))
        s0 = s1
        visible.append(visible_segments(pieces))
        yield pieces, len(batch.lines), batch
    px, z = zip(*visible) if visible else (np.zeros((0, 2, 2)), np.zeros((0, 2)))
    occluders = image_occluders(np.concatenate(px), np.concatenate(z))
    for batch in batches(rest):
        yield classify(view.model, view.camera, batch, occluders, options), len(batch.lines), batch


def _merge(lines, pc, qi, npts, P3, pix, depth, si, keep_hidden=True):
    """Join consecutive pieces of a chain that have the same QI; a closed
    chain's last run joins its first, and a closed chain of one QI stays
    closed (``_kernels.merge_pieces``).  ``keep_hidden=False`` gathers the
    points of the visible runs only."""
    src, offsets, run_qi, run_chain, run_closed, length, segments = _kernels.merge_pieces(
        lines.closed, pc, qi, npts, pix, keep_hidden)
    kinds = np.take(lines.kinds, run_chain)
    omitted = None
    if not keep_hidden:  # the hidden runs kept no points
        hidden = run_qi != 0
        omitted = HiddenSummary(kinds[hidden], run_chain[hidden], segments[hidden], length[hidden])
        visible = ~hidden
        _, offsets = piece_rows(offsets, visible)
        run_qi, run_chain, run_closed, kinds = run_qi[visible], run_chain[visible], run_closed[visible], kinds[visible]
    return Pieces(
        points=np.take(P3, src, axis=0), pixels=np.take(pix, src, axis=0), depth=np.take(depth, src),
        offsets=offsets, qi=run_qi, kinds=kinds, closed=run_closed, chain=run_chain,
        segment=np.take(si, src), omitted=omitted,
    )
