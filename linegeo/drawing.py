"""``draw()``: the per-view pipeline, and the ``Drawing`` it returns.

model -> lines (feature edges + contours for the camera) -> chains ->
cut where visibility can change -> one ray per piece -> ``Drawing``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .camera import Camera
from .chain import chain
from .contours import front_and_contour, smooth_contours
from .errors import LinegeoError
from .features import check_crease_angle, edge_flags, edges_record
from .lines import Kind, Polylines, kind_code
from .model import Model
from .rays import build_scene
from .visibility import classify, project_segments

DRAW_KINDS = ("silhouette", "boundary", "crease", "material")


@dataclass(frozen=True, eq=False)
class Drawing:
    """A line drawing of a model for one camera.

    Pieces are polylines of one kind and one quantitative invisibility each.

    Attributes
    ----------
    points : (P, 3) float64
        3D position of every point.
    pixels : (P, 2) float64
        Its pixel position (Blender's convention, see ``Camera``).
    depth : (P,) float64
        Its camera z.
    offsets : (L + 1,) int64
        Piece ``i`` is points ``offsets[i]:offsets[i + 1]``.
    kinds : (L,) int8
        ``Kind`` code of each piece.
    qi : (L,) int64
        Quantitative invisibility: 0 visible, n behind n surfaces.
    closed : (L,) bool
        A whole closed loop of one visibility (first point not repeated).
    chain : (L,) int64
        Pieces of the same chain share this id; pieces of a chain follow one
        another along it.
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
    """

    points: np.ndarray
    pixels: np.ndarray
    depth: np.ndarray
    offsets: np.ndarray
    kinds: np.ndarray
    qi: np.ndarray
    closed: np.ndarray
    chain: np.ndarray
    exclude: np.ndarray
    min_dist: np.ndarray
    camera: Camera
    model_name: str = "mesh"
    timings: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.offsets) - 1

    @property
    def visible(self) -> np.ndarray:
        """Boolean per piece: QI is 0."""
        return self.qi == 0

    def counts(self) -> np.ndarray:
        return np.diff(self.offsets)

    def polylines(self, pixels: bool = False) -> Polylines:
        """The pieces as ``Polylines`` (3D points, or pixels with z = depth)."""
        pts = np.column_stack([self.pixels, self.depth]) if pixels else self.points
        return Polylines(pts, self.offsets, self.kinds, self.closed)

    def select(self, mask) -> "Drawing":
        """The pieces where ``mask`` (boolean per piece) holds."""
        mask = np.asarray(mask, bool)
        counts = self.counts()
        keep = np.repeat(mask, counts)
        offsets = np.concatenate([[0], np.cumsum(counts[mask])]).astype(np.int64)
        return Drawing(self.points[keep], self.pixels[keep], self.depth[keep], offsets,
                       self.kinds[mask], self.qi[mask], self.closed[mask], self.chain[mask],
                       self.exclude[keep], self.min_dist[keep], self.camera, self.model_name, dict(self.timings))

    def lengths(self, pixels: bool = True) -> np.ndarray:
        """Length of each piece, in pixels (default) or model units.  Parts
        behind the eye have no pixels and add nothing."""
        pts = self.pixels if pixels else self.points
        seg, line = Polylines(pts, self.offsets, self.kinds, self.closed).segments()
        d = np.linalg.norm(pts[seg[:, 1]] - pts[seg[:, 0]], axis=1)
        return np.bincount(line, weights=np.nan_to_num(d, nan=0.0, posinf=0.0), minlength=len(self))

    def summary(self) -> dict:
        """Per kind: pieces, points, visible and hidden length in pixels."""
        lengths = self.lengths()
        out = {}
        for k in Kind:
            sel = self.kinds == k
            if not sel.any():
                continue
            out[k.label] = {
                "pieces": int(sel.sum()),
                "chains": int(len(np.unique(self.chain[sel]))),
                "segments": int((self.counts()[sel] - 1 + self.closed[sel]).sum()),
                "visible_px": float(lengths[sel & self.visible].sum()),
                "hidden_px": float(lengths[sel & ~self.visible].sum()),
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


def _concat(parts, camera, name, timings) -> Drawing:
    """One ``Drawing`` from ``(pieces, exclude, min_dist)`` of each batch.

    The batches are emptied into the result one array at a time, each
    batch's copy dropped as soon as it is joined, so a huge drawing is held
    little more than once (the rough benchmark mesh keeps 10M points).
    """
    cols = []
    p0 = chain_base = 0
    while parts:
        pc, ex, md = parts.pop(0)
        if not len(pc.qi):
            continue
        exclude = np.full((len(pc.points), 4), -1, np.int32)
        exclude[:, : ex.shape[1]] = ex[pc.segment]
        near = np.zeros(len(pc.points), np.float32) if md is None else md[pc.segment].astype(np.float32)
        cols.append({"points": pc.points, "pixels": pc.pixels, "depth": pc.depth, "exclude": exclude, "near": near,
                     "offsets": pc.offsets[1:] + p0, "kinds": pc.kinds, "qi": pc.qi, "closed": pc.closed,
                     "chain": pc.chain + chain_base})
        p0 += len(pc.points)
        chain_base += int(pc.chain.max()) + 1
        del pc, ex, md

    def join(key, empty):
        arrays = [c.pop(key) for c in cols]
        return np.concatenate(arrays) if arrays else empty

    points, pixels, depth = join("points", np.zeros((0, 3))), join("pixels", np.zeros((0, 2))), join("depth", np.zeros(0))
    exclude, near = join("exclude", np.zeros((0, 4), np.int32)), join("near", np.zeros(0, np.float32))
    offsets = np.concatenate([[0], join("offsets", np.zeros(0, np.int64))]).astype(np.int64)
    kinds, qi = join("kinds", np.zeros(0, np.int8)), join("qi", np.zeros(0, np.int64))
    closed, chains = join("closed", np.zeros(0, bool)), join("chain", np.zeros(0, np.int64))
    return Drawing(points, pixels, depth, offsets, kinds, qi, closed, chains, exclude, near, camera, name, timings)


def draw(model: Model, camera: Camera, lines=DRAW_KINDS, crease_angle: float = 30.0,
         smooth: bool = False, max_qi=None) -> Drawing:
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
    angle = check_crease_angle(crease_angle)
    if max_qi is not None and (isinstance(max_qi, bool) or not isinstance(max_qi, (int, np.integer)) or max_qi < 1):
        raise LinegeoError(f"max_qi must be a whole number >= 1 or None, got {max_qi!r}")
    timings = {}
    t0 = time.perf_counter()
    build_scene(model)  # on another thread, while the lines are found
    t = model.topology
    front, contour = front_and_contour(model, camera)
    boundary = t.edge_face_count == 1
    flags = edge_flags(model, angle, wanted - {Kind.SILHOUETTE})
    if Kind.SILHOUETTE in wanted and not smooth:
        flags[contour] |= Kind.SILHOUETTE.flag
    ids = np.flatnonzero(flags)
    edges = edges_record(model, ids, flags[ids])
    mesh_lines = chain(edges)
    timings["lines"] = time.perf_counter() - t0

    # Occluding lines: mesh contours and boundaries, whatever is drawn.
    t1 = time.perf_counter()
    occ = np.flatnonzero(contour | boundary)
    occ_v = t.edges[occ]
    occluders = project_segments(camera, model.vertices[occ_v])
    on_occluder = np.zeros(len(model.vertices), bool)
    on_occluder[occ_v.reshape(-1)] = True

    parts = []
    if len(mesh_lines):
        cut = on_occluder[mesh_lines.point_ids]
        exclude = incident_faces(model, edges.edge_ids)[mesh_lines.edge_index]
        for lines_k, cut_k, exclude_k, _ in _chunks(mesh_lines, cut, exclude, None):
            parts.append((classify(model, camera, lines_k, occluders, cut_k, exclude_k, max_qi=max_qi),
                          exclude_k, None))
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
            for lines_k, cut_k, exclude_k, near_k in _chunks(sl, np.zeros(len(sl.points), bool), exclude, near):
                parts.append((classify(model, camera, lines_k, occ_all, cut_k, exclude_k, near_k, max_qi=max_qi),
                              exclude_k, near_k))
    timings["visibility"] = time.perf_counter() - t1
    return _concat(parts, camera, model.name, timings)


def incident_faces(model: Model, edge_ids: np.ndarray, k: int = 4) -> np.ndarray:
    """The first ``k`` faces of each edge, -1 padded: the faces a ray from a
    point on the edge must not count (a non-manifold edge has more than two)."""
    t = model.topology
    out = np.full((len(edge_ids), k), -1, np.int64)
    out[:, :2] = t.edge_faces[edge_ids]
    many = np.flatnonzero(t.edge_face_count[edge_ids] > 2)
    for j in range(2, k):  # the third and fourth face of non-manifold edges
        has = many[t.edge_face_count[edge_ids[many]] > j]
        out[has, j] = t.edge_face_ids[t.edge_face_offsets[edge_ids[has]] + j]
    return out


#: segments per visibility batch: bounds the temporary arrays of a huge
#: drawing (a rough 1.3M-face mesh has 10M pieces before merging, about 16
#: per segment, and a batch's temporaries take some 100 bytes per piece
#: point); small batches cost little, as the occluders are projected once
CHUNK = 50_000


def _chunks(lines: Polylines, cut, exclude, near):
    """Whole chains in batches of about ``CHUNK`` segments, with their cut
    flags (per point), exclusions and near distances (per segment)."""
    so = lines.segment_offsets()
    L = len(lines)
    start = 0
    while start < L:
        stop = int(np.searchsorted(so, so[start] + CHUNK, side="right"))
        stop = min(max(stop - 1, start + 1), L)
        a, b = lines.offsets[start], lines.offsets[stop]
        s0, s1 = so[start], so[stop]
        yield (lines.rows(start, stop), cut[a:b], exclude[s0:s1], None if near is None else near[s0:s1])
        start = stop


def face_size(model: Model) -> np.ndarray:
    """Longest edge of every face, cached on the model."""
    size = model.cache.get("face_size")
    if size is None:
        V, F = model.vertices, model.faces
        size = np.max([np.linalg.norm(V[F[:, i]] - V[F[:, (i + 1) % 3]], axis=1) for i in range(3)], axis=0)
        model.cache["face_size"] = size
    return size
