"""``draw()``: the per-view pipeline, and the ``Drawing`` it returns.

model -> lines (feature edges + contours for the camera) -> chains ->
cut where visibility can change -> one ray per piece -> ``Drawing``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import _kernels
from .camera import Camera
from .chain import chain
from .contours import boundary_edges, contour_ids, smooth_contours
from .errors import LinegeoError
from .features import check_crease_angle, edge_flags, edges_record
from .lines import HiddenSummary, Kind, PieceArrays, Polylines, kind_code, piece_rows
from .model import Model
from .rays import SceneJob, build_scene, exit_faces
from .visibility import Occluders, classify, image_occluders, project_segments, self_crossed, visible_segments

DRAW_KINDS = ("silhouette", "boundary", "crease", "material")

#: a contour edge is known hidden in a valley when its second face's far
#: vertex lies more than this (times the model scale) in front of the
#: first face's plane: well above rounding, so no flat edge counts
VALLEY = 1e-12


@dataclass(frozen=True, eq=False)
class Drawing(PieceArrays):
    """A line drawing of a model for one camera: ``PieceArrays`` (pieces of
    one kind and one quantitative invisibility each: points, pixels, depth,
    offsets, kinds, qi, closed, chain), what recomputes their visibility,
    the camera and the stages' timings.

    Attributes
    ----------
    exclude : (P, 4) int32
        For the segment from each point to the next: the faces a ray from
        it does not count (the faces the line lies on), -1 padded...
    min_dist : (P,) float32
        ...and the distance within which hits do not count (smooth
        contours).  ``rays.occluder_count`` with these recomputes the QI of
        any point of a piece, which is how the tests check ``draw``.
    camera : Camera
    model_name : str
    timings : dict
        Seconds spent in each stage.
    omitted : HiddenSummary or None
        With ``draw(..., hidden=False)``, the hidden pieces left out, as
        their summary figures per piece (``kinds``, ``chain``, ``segments``,
        ``length_px``), so that ``summary()`` still counts them; None
        otherwise.
    """

    exclude: np.ndarray = None
    min_dist: np.ndarray = None
    camera: Camera = None
    model_name: str = "mesh"
    timings: dict = field(default_factory=dict)
    omitted: HiddenSummary | None = None

    def select(self, mask) -> "Drawing":
        """The pieces where ``mask`` (boolean per piece) holds (and nothing
        of ``omitted``)."""
        mask = np.asarray(mask, bool)
        rows, offsets = piece_rows(self.offsets, mask)
        return Drawing(np.take(self.points, rows, axis=0), np.take(self.pixels, rows, axis=0), self.depth[rows],
                       offsets, self.kinds[mask], self.qi[mask], self.closed[mask], self.chain[mask],
                       np.take(self.exclude, rows, axis=0), self.min_dist[rows], self.camera, self.model_name,
                       dict(self.timings))

    def summary(self) -> dict:
        """Per kind: pieces, chains, segments, visible and hidden length in
        pixels (hidden pieces left out by ``draw`` included)."""
        lengths = self.lengths()
        segments = self.segment_counts()
        o = self.omitted or HiddenSummary.empty()
        out = {}
        chains = max(int(self.chain.max(initial=-1)), int(o.chain.max(initial=-1))) + 1
        for k in Kind:
            sel, osel = self.kinds == k, o.kinds == k
            if not sel.any() and not osel.any():
                continue
            seen = np.zeros(chains, bool)  # (chain ids are small: a mask, not np.unique's hash)
            seen[self.chain[sel]] = True
            seen[o.chain[osel]] = True
            out[k.label] = {
                "pieces": int(sel.sum() + osel.sum()),
                "chains": int(np.count_nonzero(seen)),
                "segments": int(segments[sel].sum() + o.segments[osel].sum()),
                "visible_px": float(lengths[sel & self.visible].sum()),
                "hidden_px": float(lengths[sel & ~self.visible].sum() + o.length_px[osel].sum()),
            }
        return out

    def arrays(self) -> dict:
        """The arrays, named, for ``np.savez``."""
        return {"points": self.points, "pixels": self.pixels, "depth": self.depth, "offsets": self.offsets,
                "kinds": self.kinds, "qi": self.qi, "closed": self.closed, "chain": self.chain}


def _wanted(lines) -> set:
    if isinstance(lines, str):
        lines = [s for s in lines.split(",") if s.strip()]
    wanted = {kind_code(k) for k in lines}
    if not wanted:
        raise LinegeoError("no line kinds selected: ask for at least one of silhouette, boundary, crease, material")
    return wanted


def _columns(pieces, chains: int, exclude, min_dist, left_out: list) -> dict:
    """A batch's ``Pieces`` (of ``chains`` chains) as the arrays of a
    ``Drawing``, taken as soon as the batch is decided; where its hidden
    pieces were left out (``classify(..., keep_hidden=False)``), their
    summary figures go to ``left_out``."""
    c = {"points": pieces.points, "pixels": pieces.pixels, "depth": pieces.depth, "offsets": pieces.offsets,
         "kinds": pieces.kinds, "qi": pieces.qi, "closed": pieces.closed, "chain": pieces.chain, "chains": chains}
    if pieces.omitted is not None:
        left_out.append(pieces.omitted)
    seg = pieces.segment
    ex = np.full((len(seg), 4), -1, np.int32)
    ex[:, : exclude.shape[1]] = np.take(exclude, seg, axis=0)
    c["exclude"] = ex
    c["near"] = np.zeros(len(seg), np.float32) if min_dist is None else min_dist[seg].astype(np.float32)
    return c


def _concat(cols, left_out, hidden, camera, name, timings) -> Drawing:
    """One ``Drawing`` from the ``_columns`` of each batch.

    The batches are emptied into the result one array at a time, each
    batch's copy dropped as soon as it is joined, so a huge drawing is held
    little more than once (the rough benchmark mesh keeps 10M points).
    """
    p0 = chain_base = 0
    for i, c in enumerate(cols):  # batch-local point and chain ids to global ones
        c["offsets"] = c["offsets"][1:] + p0
        p0 += len(c["points"])
        c["chain"] = c["chain"] + chain_base
        if left_out:  # one entry per batch
            left_out[i] = left_out[i].with_chain_base(chain_base)
        chain_base += c.pop("chains")

    def join(key, empty):
        arrays = [c.pop(key) for c in cols]
        return np.concatenate(arrays) if arrays else empty

    points, pixels = join("points", np.zeros((0, 3))), join("pixels", np.zeros((0, 2)))
    depth = join("depth", np.zeros(0))
    exclude, near = join("exclude", np.zeros((0, 4), np.int32)), join("near", np.zeros(0, np.float32))
    offsets = np.concatenate([[0], join("offsets", np.zeros(0, np.int64))]).astype(np.int64)
    kinds, qi = join("kinds", np.zeros(0, np.int8)), join("qi", np.zeros(0, np.int64))
    closed, chains = join("closed", np.zeros(0, bool)), join("chain", np.zeros(0, np.int64))
    omitted = None if hidden else HiddenSummary.concat(left_out)
    return Drawing(points, pixels, depth, offsets, kinds, qi, closed, chains, exclude, near, camera, name, timings,
                   omitted)


def draw(model: Model, camera: Camera, lines=DRAW_KINDS, crease_angle: float = 30.0,
         smooth: bool = False, max_qi=None, hidden: bool = True) -> Drawing:
    """The line drawing of ``model`` seen by ``camera``.

    Parameters
    ----------
    model : Model
    camera : Camera
    lines : iterable of str
        Kinds to draw: ``"silhouette"``, ``"boundary"``, ``"crease"``,
        ``"material"`` (and ``"nonmanifold"``).
    crease_angle : float
        Degrees between face normals that make a crease (0 = flat).
    smooth : bool
        Draw interpolated contours (``smooth_contours``) instead of mesh
        contour edges.  Visibility is still decided against the mesh.
    max_qi : int, optional
        Count hiding surfaces only up to this many: a piece with ``qi ==
        max_qi`` is behind at least that many.  ``1`` gives visible (0) or
        hidden (1) at the least cost; None (default) counts them all (up to
        ``rays.MAX_HITS``).
    hidden : bool
        Keep the hidden pieces (default).  False leaves them out as each
        batch of lines is decided, for a drawing of what is seen: on a noisy
        mesh most pieces are hidden, and this holds a fraction of the
        memory.  ``Drawing.summary()`` still counts them.

    Returns
    -------
    Drawing
        Chained pieces with their kind and quantitative invisibility; pieces
        break where visibility changes (at image crossings with occluding
        contours and boundaries, and at their vertices).
    """
    if not isinstance(model, Model):
        raise LinegeoError(f"draw needs a linegeo.Model (from linegeo.load), got {type(model).__name__}")
    if not isinstance(camera, Camera):
        raise LinegeoError(f"draw needs a linegeo.Camera, got {type(camera).__name__}")
    wanted = _wanted(lines)
    hidden = bool(hidden)
    angle = check_crease_angle(crease_angle)
    if max_qi is not None and (isinstance(max_qi, bool) or not isinstance(max_qi, (int, np.integer)) or max_qi < 1):
        raise LinegeoError(f"max_qi must be a whole number >= 1 or None, got {max_qi!r}")
    timings = {}
    t0 = time.perf_counter()
    t = model.topology
    _, contour, toward = contour_ids(model, camera, toward=True)
    # The Embree scene builds on another thread while the lines are found:
    # for visible-or-hidden on a closed mesh, only of the faces a ray can
    # leave a solid through (``rays.exit_faces``), else the model's own.
    exits = exit_faces(model, camera, toward) if max_qi == 1 else None
    scene = None if exits is None else SceneJob(model, exits)
    if scene is None:
        build_scene(model)
    flags = edge_flags(model, angle, wanted - {Kind.SILHOUETTE})
    if Kind.SILHOUETTE in wanted and not smooth:
        flags[contour] |= Kind.SILHOUETTE.flag
    ids = np.flatnonzero(flags)
    edges = edges_record(model, ids, flags[ids])
    # (silhouettes first, for the two passes below)
    two_passes = exits is not None and Kind.SILHOUETTE in wanted and not smooth
    mesh_lines = chain(edges, first=int(Kind.SILHOUETTE) if two_passes else None)
    # What exit_faces rests on also hides two kinds of edges, for
    # visible-or-hidden: a ray from them starts into a solid, which it must
    # leave before the eye.  They skip the image crossings and the rays.
    # - Edges whose two faces turn away from the eye (about half the creases).
    # - Contour edges in a valley (about half the contours of a noisy mesh):
    #   there the ray to the eye enters the solid at the edge itself.
    known = valley = None
    if exits is not None:
        valley = _kernels.edge_rows(contour, True, t, valley_tol=VALLEY * model.scale)[3] < 0
        if len(mesh_lines):
            known = ~toward[edges.faces[:, 0]] & ~toward[edges.faces[:, 1]]
            if valley.any():
                is_valley = np.zeros(len(t.edges), bool)
                is_valley[contour[valley]] = True
                known |= np.take(is_valley, edges.edge_ids)
            known = known if known.any() else None
    timings["lines"] = time.perf_counter() - t0

    # Occluding lines: mesh contours and boundaries, whatever is drawn.  Their
    # vertices cut the lines.  For visible-or-hidden the hidden valley
    # contours do not cut them at crossings: a line that passes behind a
    # hidden point is hidden there on both sides (what hides the one hides
    # the other), so its visibility cannot change there.
    t1 = time.perf_counter()
    b = boundary_edges(model)
    occ = np.union1d(contour, b) if len(b) else contour
    occ_v = np.take(t.edges, occ, axis=0)
    on_occluder = np.zeros(len(model.vertices), bool)
    on_occluder[occ_v.reshape(-1)] = True
    cols, left_out = [], []
    occluders = None
    if len(mesh_lines):
        # The same argument in two passes, for visible-or-hidden with the
        # contours drawn: the silhouettes first, then the other lines cut only
        # where they pass behind the silhouettes' visible pieces.  On a rough
        # mesh a tenth of the contour length is visible.  The silhouettes
        # that can be seen (not in a valley) are then the occluders of the
        # first pass: their crossings among themselves are found in one go.
        passes = [mesh_lines]
        n_sil = int(np.count_nonzero(mesh_lines.kinds == int(Kind.SILHOUETTE))) if two_passes else 0
        if 0 < n_sil < len(mesh_lines):  # (views of its arrays)
            so = mesh_lines.segment_offsets()
            passes = [mesh_lines.rows(0, n_sil, so), mesh_lines.rows(n_sil, len(mesh_lines), so)]
        inc = incident_faces(model, edges.edge_ids)
        visible = []  # the silhouettes' visible segments, batch by batch
        for i, lines_p in enumerate(passes):
            cut_p = on_occluder[lines_p.point_ids]
            exclude_p = np.take(inc, lines_p.edge_index, axis=0)
            away_p = None if known is None else known[lines_p.edge_index]
            crossed = None
            if len(passes) == 1:
                occluders = _occluders(model, camera, occ_v, contour, valley)
            elif i == 0:
                crossed = self_crossed(camera, lines_p, np.arange(len(exclude_p)) if away_p is None else
                                       np.flatnonzero(~away_p))
            else:
                px, z = zip(*visible) if visible else (np.zeros((0, 2, 2)), np.zeros((0, 2)))
                occluders = image_occluders(np.concatenate(px), np.concatenate(z))
            s0 = 0
            for lines_k, cut_k, exclude_k, _, away_k in _chunks(lines_p, cut_p, exclude_p, None, away_p):
                crossed_k = None
                if crossed is not None:  # the batch's crossings, by its own segment ids
                    s1 = s0 + len(exclude_k)
                    a, b = np.searchsorted(crossed[0], [s0, s1])
                    crossed_k = (crossed[0][a:b] - s0, crossed[1][a:b])
                    s0 = s1
                pieces = classify(model, camera, lines_k, occluders, cut_k, exclude_k, max_qi=max_qi, scene=scene,
                                  hidden_segments=away_k, keep_hidden=hidden, crossed=crossed_k)
                if len(passes) == 2 and i == 0:
                    visible.append(visible_segments(pieces))
                cols.append(_columns(pieces, len(lines_k), exclude_k, None, left_out))
    if smooth and Kind.SILHOUETTE in wanted:
        sc = smooth_contours(model, camera)
        if len(sc):
            sl = chain(sc.pairs, sc.points, np.full(len(sc.pairs), int(Kind.SILHOUETTE), np.int8))
            sp = sc.pairs[sl.edge_index]
            exclude = t.edge_faces[sc.point_edges[sp]].reshape(len(sp), 4)
            # The interpolated contour runs through faces that may face away;
            # hits within two edge lengths of it are the mesh near the contour.
            near = 2.0 * face_size(model)[sc.faces[sl.edge_index]]
            occ_all = project_segments(camera, np.concatenate([model.vertices[occ_v], sc.points[sc.pairs]]))
            for lines_k, cut_k, exclude_k, near_k, _ in _chunks(sl, np.zeros(len(sl.points), bool), exclude, near):
                pieces = classify(model, camera, lines_k, occ_all, cut_k, exclude_k, near_k, max_qi=max_qi,
                                  scene=scene, keep_hidden=hidden)
                cols.append(_columns(pieces, len(lines_k), exclude_k, near_k, left_out))
    timings["visibility"] = time.perf_counter() - t1
    return _concat(cols, left_out, hidden, camera, model.name, timings)


def _occluders(model: Model, camera: Camera, occ_v: np.ndarray, contour: np.ndarray, valley) -> Occluders:
    """The occluders that cut lines: the contours and boundaries ``occ_v``
    (vertex pairs), less the hidden valley contours where ``valley`` marks
    them (on a closed mesh, which has no boundaries)."""
    if valley is not None and valley.any():
        occ_v = np.take(model.topology.edges, contour[~valley], axis=0)
    return project_segments(camera, np.take(model.vertices, occ_v, axis=0))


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


#: segments per visibility batch: bounds the temporary arrays of a huge
#: drawing (a rough 1.3M-face mesh has 10M pieces before merging, about 16
#: per segment, and a batch's temporaries take some 100 bytes per piece
#: point); small batches cost little, as the occluders are projected once
CHUNK = 50_000


def _chunks(lines: Polylines, cut, exclude, near, away=None):
    """Whole chains in batches of about ``CHUNK`` segments, with their cut
    flags (per point), exclusions, near distances and known-hidden flags
    (per segment; the last two may be None)."""
    so = lines.segment_offsets()
    L = len(lines)
    start = 0
    while start < L:
        stop = int(np.searchsorted(so, so[start] + CHUNK, side="right"))
        stop = min(max(stop - 1, start + 1), L)
        a, b = lines.offsets[start], lines.offsets[stop]
        s0, s1 = so[start], so[stop]
        yield (lines.rows(start, stop, so), cut[a:b], exclude[s0:s1], None if near is None else near[s0:s1],
               None if away is None else away[s0:s1])
        start = stop


def face_size(model: Model) -> np.ndarray:
    """Longest edge of every face (``Topology.face_size``)."""
    return model.topology.face_size
