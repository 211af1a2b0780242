"""``planar_map()``: a drawing's visible lines as a graph, and the image
regions between them (Bénard and Hertzmann's planar map).

Named stages:

1. the visible segments, clipped to the image (``_visible_segments``);
2. where they meet: pairs from shapely's STRtree within ``EPS`` pixels,
   met exactly in float64 (``_meetings``), so that a line ending on
   another (a T-junction) joins it;
3. the arrangement: every segment split where it meets another, the
   image border added (``_arrangement``);
4. the faces: half-edges sorted by angle around each vertex, the cycles of
   "next" traced, and each hole (a connected part's outer boundary) given
   to the smallest face around it (``_faces``);
5. what each face shows: one ray at an interior point (``_what_faces_show``);
6. the map's edges: the arrangement's pieces chained between vertices.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from . import _kernels
from .camera import Camera
from .drawing import Drawing
from .errors import LinegeoError
from .lights import TOON_THRESHOLDS
from .lines import Kind, segment_rows
from .model import Model

#: pixels within which a line's end is taken to lie on another line
EPS = 1e-5

#: ``PlanarMap.edge_kinds`` of the image border
BORDER = -1


class VertexType(IntEnum):
    """What happens at a vertex of the planar map."""

    ENDPOINT = 0     # a line ends (degree 1)
    CUSP = 1         # a contour's image turns back and goes on hidden (degree 1)
    T_JUNCTION = 2   # a line ends behind an occluder, which runs on (degree 3)
    CROSSING = 3     # two lines cross (degree 4)
    KIND_CHANGE = 4  # one line goes on as another kind or object (degree 2)
    JUNCTION = 5     # lines meet at one point of the surface (a corner of creases; degree 3 or more)
    BORDER = 6       # on the image's border (its corners, and where lines leave it)
    LOOP = 7         # a point chosen on a closed line that meets nothing (degree 2)

    @property
    def label(self) -> str:
        return self.name.lower().replace("_", "-")


@dataclass(frozen=True, eq=False)
class PlanarMap:
    """The visible curves of a drawing, split where they meet, and the image
    regions (faces) they bound, each with what it shows.

    Attributes
    ----------
    camera : Camera
    vertex_pixels : (V, 2) float64
    vertex_points : (V, 3) float64
        The 3D point seen there (at a T-junction, the occluder's); NaN on
        the border where no line is.
    vertex_types : (V,) int8
        ``VertexType`` codes.
    vertex_degrees : (V,) int64
        Edges that meet there (an edge that starts and ends there counts twice).
    edge_vertices : (E, 2) int64
        First and last vertex of each edge.
    edge_offsets : (E + 1,) int64
        Edge ``i`` is points ``edge_offsets[i]:edge_offsets[i + 1]`` of
        ``edge_pixels`` and ``edge_points`` (first and last are its vertices).
    edge_pixels : (K, 2) float64
    edge_points : (K, 3) float64
        The 3D points of the line (NaN on the border).
    edge_kinds : (E,) int8
        ``Kind`` codes; ``BORDER`` (-1) for the image border.
    edge_objects : (E,) int64
        The object of the line (-1 on the border).
    edge_pieces : (E,) int64
        The drawing's piece the edge comes from (-1 on the border).
    edge_faces : (E, 2) int64
        The face on the left and on the right of the edge, walking from its
        first to its last point in the image as seen (rows down); -1 is
        outside the image.
    faces : (F,) object
        shapely ``Polygon`` of each face, in pixels, holes kept.
    face_areas : (F,) float64
        Pixels.
    face_points : (F, 2) float64
        The interior point at which each face was asked what it shows.
    face_hits : (F,) int64
        The model face seen there; -1 for the background.
    face_objects, face_labels : (F,) int64
        Its object and label (``Model.objects``, ``Model.labels``); -1 for
        the background.
    face_bands : (F,) int8
        With a light: the toon band seen there (``n . L`` against
        ``lights.TOON_THRESHOLDS``, as isophotes number the bands); -1
        without a light or on the background.
    object_names, label_names : tuple of str
    """

    camera: Camera
    vertex_pixels: np.ndarray
    vertex_points: np.ndarray
    vertex_types: np.ndarray
    vertex_degrees: np.ndarray
    edge_vertices: np.ndarray
    edge_offsets: np.ndarray
    edge_pixels: np.ndarray
    edge_points: np.ndarray
    edge_kinds: np.ndarray
    edge_objects: np.ndarray
    edge_pieces: np.ndarray
    edge_faces: np.ndarray
    faces: np.ndarray
    face_areas: np.ndarray
    face_points: np.ndarray
    face_hits: np.ndarray
    face_objects: np.ndarray
    face_labels: np.ndarray
    face_bands: np.ndarray
    object_names: tuple = ("mesh",)
    label_names: tuple = ("default",)

    @property
    def background(self) -> np.ndarray:
        """Boolean per face: it shows no surface (a view may have several
        such faces: the gap between a figure's legs is one)."""
        return self.face_hits < 0

    def face_of(self, what: str) -> np.ndarray:
        """The faces' ``"object"``, ``"label"`` or ``"band"``."""
        try:
            return {"object": self.face_objects, "label": self.face_labels, "band": self.face_bands}[what]
        except KeyError:
            raise LinegeoError(f"a face shows an object, a label or a band, not {what!r}") from None

    def rasterize(self, what: str = "object") -> np.ndarray:
        """``(H, W) int64`` image of what each pixel's face shows (pixel
        ``(r, c)`` is the face holding its centre ``(c + 0.5, r + 0.5)``);
        -1 for the background."""
        from PIL import Image, ImageDraw

        import shapely

        W, H = self.camera.size
        values = self.face_of(what)
        # Each face's shell is painted with its id, largest shell first: the
        # faces inside a hole have smaller shells than the face around it,
        # so they paint over it and the holes come out right.  PIL fills by
        # pixel centres, at (c + 0.5, r + 0.5) in Camera's convention.
        ids = Image.new("I", (W, H), -1)
        pen = ImageDraw.Draw(ids)
        shells = shapely.area(shapely.polygons(shapely.get_exterior_ring(self.faces)))
        for f in np.argsort(-shells, kind="stable").tolist():  # (the map's faces, not a mesh's: hundreds)
            ring = shapely.get_coordinates(self.faces[f].exterior) - 0.5
            pen.polygon(ring.ravel().tolist(), fill=int(f))
        out = np.asarray(ids, np.int64)
        return np.where(out >= 0, values[np.maximum(out, 0)], -1)

    def _repr_svg_(self) -> str:
        """The faces filled (by object where there are several, else by
        label; the background left white) under the edges: a map shows
        itself in Jupyter."""
        from .svg import map_document

        return map_document(self)

    def arrays(self) -> dict:
        """The map as named arrays for ``np.savez`` (data for research): the
        vertex and edge arrays, the faces' attributes, and their polygons as
        rings in CSR form (``ring_points``, ``ring_offsets``, the face of
        each ring and whether it is a hole; the first ring of a face is its
        shell)."""
        import shapely

        rings, face = shapely.get_rings(self.faces, return_index=True)
        xy, ring = shapely.get_coordinates(rings, return_index=True)
        counts = np.bincount(ring, minlength=len(rings))
        first = np.r_[True, face[1:] != face[:-1]] if len(face) else np.zeros(0, bool)
        return {"vertex_pixels": self.vertex_pixels, "vertex_points": self.vertex_points,
                "vertex_types": self.vertex_types, "vertex_degrees": self.vertex_degrees,
                "edge_vertices": self.edge_vertices, "edge_offsets": self.edge_offsets,
                "edge_pixels": self.edge_pixels, "edge_points": self.edge_points, "edge_kinds": self.edge_kinds,
                "edge_objects": self.edge_objects, "edge_pieces": self.edge_pieces, "edge_faces": self.edge_faces,
                "face_areas": self.face_areas, "face_points": self.face_points, "face_hits": self.face_hits,
                "face_objects": self.face_objects, "face_labels": self.face_labels, "face_bands": self.face_bands,
                "ring_points": xy, "ring_offsets": np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
                "ring_faces": face.astype(np.int64), "ring_holes": ~first,
                "object_names": np.asarray(self.object_names, dtype=str),
                "label_names": np.asarray(self.label_names, dtype=str)}

    def summary(self) -> dict:
        types = np.bincount(self.vertex_types.astype(np.int64), minlength=len(VertexType))
        return {"vertices": {t.label: int(types[t]) for t in VertexType if types[t]},
                "edges": int(len(self.edge_kinds)), "faces": int(len(self.faces)),
                "background_faces": int(self.background.sum())}


def planar_map(drawing: Drawing, model: Model, light=None) -> PlanarMap:
    """The planar map of ``drawing``'s visible lines.

    Parameters
    ----------
    drawing : Drawing
    model : Model
        The model drawn: each face asks it, by a ray at an interior point,
        which surface it shows.
    light : Light, optional
        The light of the faces' toon bands; default the drawing's own
        (``Drawing.light``: the light its isophotes were drawn with), and
        no bands without either.

    Returns
    -------
    PlanarMap
    """
    if not isinstance(drawing, Drawing):
        raise LinegeoError(f"planar_map needs a linegeo.Drawing (from linegeo.draw), got {type(drawing).__name__}")
    if not isinstance(model, Model):
        raise LinegeoError(f"planar_map needs the linegeo.Model drawn, got {type(model).__name__}")
    from .rays import build_scene

    build_scene(model)  # (on a thread of its own, while the map is made)
    light = drawing.light if light is None else light
    cam = drawing.camera
    seg = _visible_segments(drawing)
    meet = _meetings(seg)
    arr = _arrangement(seg, meet, cam.size)
    faces = _faces(arr)
    shown = _what_faces_show(model, cam, faces["points"], light, drawing.crease_angle)
    return _assemble(drawing, model, seg, arr, faces, shown)


# -- 1. the visible segments ---------------------------------------------------

def _visible_segments(drawing: Drawing) -> dict:
    """The visible pieces' segments in pixels, clipped to the image
    (Liang-Barsky), with their piece, kind, object and 3D ends."""
    vis = drawing.visible
    rows, piece = segment_rows(drawing.offsets, drawing.closed)
    keep = vis[piece]
    rows, piece = rows[keep], piece[keep]
    A, B = drawing.pixels[rows[:, 0]], drawing.pixels[rows[:, 1]]
    P0, P1 = drawing.points[rows[:, 0]], drawing.points[rows[:, 1]]
    za, zb = drawing.depth[rows[:, 0]], drawing.depth[rows[:, 1]]
    W, H = drawing.camera.size
    d = B - A
    t0, t1 = np.zeros(len(A)), np.ones(len(A))
    ok = np.isfinite(A).all(axis=1) & np.isfinite(B).all(axis=1) & (np.abs(d).sum(axis=1) > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        for p, q in ((-d[:, 0], A[:, 0]), (d[:, 0], W - A[:, 0]), (-d[:, 1], A[:, 1]), (d[:, 1], H - A[:, 1])):
            r = q / p
            ok &= ~((p == 0) & (q < 0))
            t0 = np.where(p < 0, np.maximum(t0, r), t0)
            t1 = np.where(p > 0, np.minimum(t1, r), t1)
    ok &= t1 > t0
    A, B, d, t0, t1 = A[ok], B[ok], d[ok], t0[ok], t1[ok]
    cut0, cut1 = t0 > 0, t1 < 1
    a = np.where(cut0[:, None], A + t0[:, None] * d, A)
    b = np.where(cut1[:, None], A + t1[:, None] * d, B)
    # a clipped end lies on the border: put it there exactly
    for e, cut in ((a, cut0), (b, cut1)):
        e[cut] = np.clip(e[cut], 0.0, [W, H])
    s0 = _perspective_param(t0, za[ok], zb[ok], drawing.camera.perspective)
    s1 = _perspective_param(t1, za[ok], zb[ok], drawing.camera.perspective)
    Q0, Q1 = P0[ok], P1[ok]
    q0 = Q0 + s0[:, None] * (Q1 - Q0)
    q1 = Q0 + s1[:, None] * (Q1 - Q0)
    piece = piece[ok]
    za, zb = za[ok], zb[ok]
    return {"a": a, "b": b, "ends": _row_groups(np.concatenate([a, b]))[0],  # (equal ends, one id)
            "pa": q0, "pb": q1, "za": za + s0 * (zb - za), "zb": za + s1 * (zb - za),
            "piece": piece, "kind": drawing.kinds[piece].astype(np.int64), "object": drawing.objects[piece],
            "border": np.column_stack([cut0, cut1]), "rows": rows[ok]}


def _perspective_param(t, za, zb, perspective: bool):
    """The 3D parameter of image parameter ``t`` along a segment with end
    depths ``za``, ``zb`` (1 / z is linear in the image)."""
    if not perspective:
        return t
    with np.errstate(divide="ignore", invalid="ignore"):
        s = t * za / ((1 - t) * zb + t * za)
    return np.where(np.isfinite(s), np.clip(s, 0.0, 1.0), t)


# -- 2. where they meet --------------------------------------------------------

def _meetings(seg: dict) -> dict:
    """Pairs of segments that meet, and where: ``i, j`` and the image
    parameters ``t`` along i and ``u`` along j (ends within ``EPS`` of the
    other segment meet it)."""
    import shapely

    a, b = seg["a"], seg["b"]
    N = len(a)
    if N < 2:
        z = np.zeros(0, np.int64)
        return {"i": z, "j": z, "t": np.zeros(0), "u": np.zeros(0)}
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    # boxes within EPS; the segments' exact meeting is decided below
    i, j = shapely.STRtree(_boxes(lo, hi, 0.0)).query(_boxes(lo, hi, EPS))
    keep = i < j
    i, j = i[keep], j[keep]
    d1, d2 = b[i] - a[i], b[j] - a[j]
    den = _cross(d1, d2)
    l1, l2 = np.hypot(*d1.T), np.hypot(*d2.T)
    crossing = np.abs(den) > 1e-12 * l1 * l2
    # two straight segments with an end in common meet only there (most
    # pairs: the neighbours along a line), unless they lie on one line
    end = seg["ends"]
    share = ((end[i] == end[j]) | (end[i] == end[N + j]) | (end[N + i] == end[j]) | (end[N + i] == end[N + j]))
    keep = ~(share & crossing)
    i, j, d1, d2, den, l1, l2, crossing = (x[keep] for x in (i, j, d1, d2, den, l1, l2, crossing))
    w = a[j] - a[i]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(crossing, _cross(w, d2) / den, np.nan)
        u = np.where(crossing, _cross(w, d1) / den, np.nan)
    e1, e2 = EPS / l1, EPS / l2
    hit = crossing & (t >= -e1) & (t <= 1 + e1) & (u >= -e2) & (u <= 1 + e2)
    I, J, T, U = [i[hit]], [j[hit]], [np.clip(t[hit], 0, 1)], [np.clip(u[hit], 0, 1)]
    # parallel pairs meet where an end of one lies on the other: each end
    # of i projected on j, then each end of j on i (the parameters swapped)
    par = np.flatnonzero(~crossing)
    pi, pj, di, dj = i[par], j[par], d1[par], d2[par]
    for own, other, d_own, d_other, swap in ((pi, pj, di, dj, False), (pj, pi, dj, di, True)):
        for end in (0.0, 1.0):
            s, dist = _project(a[own] + end * d_own, a[other], d_other)
            m = dist <= EPS
            here = (np.full(m.sum(), end), s[m])
            I.append(pi[m]); J.append(pj[m]); T.append(here[swap]); U.append(here[not swap])
    i, j, t, u = (np.concatenate(x) for x in (I, J, T, U))
    # snap to an end within EPS: a line's end on another line is that end
    L1, L2 = np.hypot(*(b[i] - a[i]).T), np.hypot(*(b[j] - a[j]).T)
    t = np.where(t * L1 <= EPS, 0.0, np.where((1 - t) * L1 <= EPS, 1.0, t))
    u = np.where(u * L2 <= EPS, 0.0, np.where((1 - u) * L2 <= EPS, 1.0, u))
    return {"i": i, "j": j, "t": t, "u": u}


def _row_groups(a):
    """``(inverse, counts, first)`` of the distinct rows of ``a (N, 2)``:
    one lexsort (``np.unique(axis=0)`` sorts rows as structured values,
    several times slower)."""
    n = len(a)
    if n == 0:
        z = np.zeros(0, np.int64)
        return z, z, z
    o = np.lexsort((a[:, 1], a[:, 0]))
    b = a[o]
    new = np.r_[True, (b[1:, 0] != b[:-1, 0]) | (b[1:, 1] != b[:-1, 1])]
    group = np.cumsum(new) - 1
    inverse = np.empty(n, np.int64)
    inverse[o] = group
    return inverse, np.bincount(group), o[new]


def _boxes(lo, hi, pad):
    import shapely

    return shapely.box(lo[:, 0] - pad, lo[:, 1] - pad, hi[:, 0] + pad, hi[:, 1] + pad)


def _cross(p, q):
    return p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]


def _project(p, a, d):
    """Parameter of the nearest point to ``p`` on segments ``a + s d`` and the distance."""
    dd = np.einsum("ij,ij->i", d, d)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.clip(np.einsum("ij,ij->i", p - a, d) / dd, 0.0, 1.0)
    s = np.where(dd > 0, s, 0.0)
    return s, np.hypot(*(a + s[:, None] * d - p).T)


# -- 3. the arrangement --------------------------------------------------------

def _arrangement(seg: dict, meet: dict, size) -> dict:
    """Every segment split where it meets another, and the image border:
    ``pairs (S, 2)`` of vertex ids with the segment each piece lies on (-1
    on the border) and its image parameters ``t0, t1`` there."""
    a, b = seg["a"], seg["b"]
    N = len(a)
    W, H = size
    ends = np.concatenate([a, b])
    end_vertex = seg["ends"]
    nv = int(end_vertex.max(initial=-1)) + 1
    pos = np.zeros((nv, 2))
    pos[end_vertex] = ends
    i, j, t, u = meet["i"], meet["j"], meet["t"], meet["u"]
    at_i = np.where(t == 0, end_vertex[i], np.where(t == 1, end_vertex[N + i], -1))
    at_j = np.where(u == 0, end_vertex[j], np.where(u == 1, end_vertex[N + j], -1))
    new = (at_i < 0) & (at_j < 0)
    fresh = nv + np.arange(int(new.sum()))
    vertex = np.where(at_i >= 0, at_i, at_j)
    vertex[new] = fresh
    crossing_vertex = np.zeros(nv + len(fresh), bool)
    crossing_vertex[fresh] = True
    pos = np.concatenate([pos, a[i[new]] + t[new, None] * (b[i[new]] - a[i[new]])])
    nv += len(fresh)
    # two ends within EPS of each other are one vertex
    both = (at_i >= 0) & (at_j >= 0) & (at_i != at_j)
    label, nv2 = _kernels.components(np.column_stack([at_i[both], at_j[both]]), nv)
    first = np.full(nv2, -1, np.int64)
    first[label[::-1]] = np.arange(nv)[::-1]
    pos, crossing_vertex = pos[first], crossing_vertex[first]
    end_vertex, vertex = label[end_vertex], label[vertex]
    # the splits along each segment, in order
    split_seg = np.concatenate([np.arange(N), np.arange(N), i[at_i < 0], j[at_j < 0]])
    split_t = np.concatenate([np.zeros(N), np.ones(N), t[at_i < 0], u[at_j < 0]])
    split_v = np.concatenate([end_vertex, vertex[at_i < 0], vertex[at_j < 0]])
    o = np.lexsort((split_t, split_seg))
    split_seg, split_t, split_v = split_seg[o], split_t[o], split_v[o]
    run = split_seg[1:] == split_seg[:-1]
    p, q = split_v[:-1][run], split_v[1:][run]
    s, t0, t1 = split_seg[:-1][run], split_t[:-1][run], split_t[1:][run]
    real = p != q
    p, q, s, t0, t1 = p[real], q[real], s[real], t0[real], t1[real]
    direction = b[s] - a[s]
    # the border: the clipped ends and the corners, around the perimeter
    on = np.concatenate([end_vertex[:N][seg["border"][:, 0]], end_vertex[N:][seg["border"][:, 1]]])
    corners = nv2 + np.arange(4)
    pos = np.concatenate([pos, [[0.0, 0.0], [W, 0.0], [W, H], [0.0, H]]])
    crossing_vertex = np.concatenate([crossing_vertex, np.zeros(4, bool)])
    bv = np.unique(np.concatenate([on, corners]))
    x, y = pos[bv, 0], pos[bv, 1]
    perimeter = np.select([y <= 0, x >= W, y >= H], [x, W + y, W + H + (W - x)], 2 * W + H + (H - y))
    bv = bv[np.argsort(perimeter, kind="stable")]
    bp, bq = bv, np.roll(bv, -1)
    bdir = pos[bq] - pos[bp]
    pairs = np.concatenate([np.column_stack([p, q]), np.column_stack([bp, bq])])
    segment = np.concatenate([s, np.full(len(bp), -1)])
    dirs = np.concatenate([direction, bdir])
    t0 = np.concatenate([t0, np.zeros(len(bp))])
    t1 = np.concatenate([t1, np.ones(len(bp))])
    # one edge per pair of vertices (lines first, so that one along the border keeps its kind)
    key = np.sort(pairs, axis=1)
    # (the first of each pair: lexsort is stable, so lines before the border)
    once = np.sort(_row_groups(key)[2])
    keep = (pairs[once, 0] != pairs[once, 1])
    once = once[keep]
    border_vertex = np.zeros(len(pos), bool)
    border_vertex[bv] = True
    return {"pairs": pairs[once], "segment": segment[once], "dirs": dirs[once], "t0": t0[once], "t1": t1[once],
            "pos": pos, "crossing": crossing_vertex, "border": border_vertex}


# -- 4. the faces --------------------------------------------------------------

def _trace(pairs, dirs, n_vertices):
    """The face cycles of a planar graph: half-edge ``2e`` runs along edge
    ``e``, ``2e + 1`` back.  Returns the cycle of each half-edge (its
    face on the left in the image as seen), each cycle's smallest
    half-edge, ``next`` and each half-edge's origin vertex."""
    E = len(pairs)
    origin = np.column_stack([pairs[:, 0], pairs[:, 1]]).reshape(-1)
    d = np.stack([dirs, -dirs], axis=1).reshape(-1, 2)
    # rows go down in the image: the angle as seen is against -y
    angle = np.arctan2(-d[:, 1], d[:, 0])
    order = np.lexsort((angle, origin))
    rank = np.empty(2 * E, np.int64)
    rank[order] = np.arange(2 * E)
    start = np.searchsorted(origin[order], np.arange(n_vertices))
    count = np.bincount(origin, minlength=n_vertices)
    twin = np.arange(2 * E) ^ 1
    # next(h): at h's head, the half-edge just clockwise of h's twin
    tw = twin
    v = origin[tw]
    k = rank[tw] - start[v]
    nxt = order[start[v] + (k - 1) % count[v]]
    heads, cycle = np.unique(_cycle_minimum(nxt), return_inverse=True)
    return cycle.reshape(-1), heads, nxt, origin


def _cycle_minimum(nxt) -> np.ndarray:
    """The smallest member of each element's cycle of the permutation
    ``nxt``, by doubling: after k rounds each holds the minimum of its next
    2^k; once a round changes nothing the windows of one cycle all hold
    its minimum (scipy's graph components cost a fifth of a second to
    import)."""
    low = np.arange(len(nxt))
    jump = nxt.copy()
    while True:
        new = np.minimum(low, low[jump])
        if np.array_equal(new, low):
            return low
        low = new
        jump = jump[jump]


def _cycle_order(cycle, head, nxt):
    """The half-edges of each cycle in order, from its smallest (``head``)
    (list ranking by pointer doubling: no walk one half-edge at a time)."""
    succ = nxt.copy()
    is_last = succ == head[cycle]
    succ[is_last] = -1
    dist = np.where(is_last, 0, 1).astype(np.int64)
    jump = succ.copy()
    while (jump >= 0).any():
        live = jump >= 0
        dist[live] += dist[jump[live]]
        jump = np.where(live, jump[np.maximum(jump, 0)], -1)
    return np.lexsort((-dist, cycle))


def _faces(arr: dict) -> dict:
    """Faces of the arrangement as polygons with holes, and the face on
    each side of every edge."""
    import shapely

    pairs, dirs, pos = arr["pairs"], arr["dirs"], arr["pos"]
    nv = len(pos)
    cycle, _, nxt, origin = _trace(pairs, dirs, nv)
    # edges with one cycle on both sides (a line that ends inside a face,
    # or joins two of its boundaries) bound no area: out, and traced again
    inner = cycle[0::2] == cycle[1::2]
    kept = np.flatnonzero(~inner)
    cycle, heads, nxt, origin = _trace(pairs[kept], dirs[kept], nv)
    n = len(heads)
    order = _cycle_order(cycle, heads, nxt)
    dest = np.empty_like(origin)  # (a half-edge's head: its twin's origin)
    dest[0::2], dest[1::2] = origin[1::2], origin[0::2]
    # shoelace, with rows turned up (faces on the left come out positive)
    x0, y0, x1, y1 = pos[origin, 0], -pos[origin, 1], pos[dest, 0], -pos[dest, 1]
    area = 0.5 * np.bincount(cycle, weights=x0 * y1 - x1 * y0, minlength=n)
    outside = int(np.argmin(area)) if n else -1  # the border's outer side: -W H
    shell = np.flatnonzero(area > 0)
    holes = np.flatnonzero((area < 0) & (np.arange(n) != outside))
    face_of_cycle = np.full(n, -1, np.int64)
    face_of_cycle[shell] = np.arange(len(shell))
    coords = pos[origin[order]]
    ring_of = cycle[order]
    rings = _rings(coords, ring_of, n)
    shells = shapely.polygons(rings[shell])
    # a hole's face: the smallest shell around one of its vertices
    first_vertex = np.full(n, -1, np.int64)
    first_vertex[ring_of[::-1]] = origin[order][::-1]
    hole_face = _smallest_around(shells, pos[first_vertex[holes]], shapely.area(shells))
    face_of_cycle[holes] = hole_face
    polys = shapely.polygons(rings[shell]) if len(holes) == 0 else _with_holes(rings, shell, holes, hole_face)
    sides = np.full(2 * len(pairs), -1, np.int64)
    sides[np.column_stack([2 * kept, 2 * kept + 1]).reshape(-1)] = face_of_cycle[cycle]
    inner_edges = np.flatnonzero(inner)
    if len(inner_edges):
        mid = 0.5 * (pos[pairs[inner_edges, 0]] + pos[pairs[inner_edges, 1]])
        f = _smallest_around(polys, mid, shapely.area(polys))
        sides[2 * inner_edges] = sides[2 * inner_edges + 1] = f
    points = _interior_points(polys)
    return {"polygons": polys, "sides": sides.reshape(-1, 2), "points": points,
            "areas": shapely.area(polys) if len(polys) else np.zeros(0)}


def _interior_points(polys) -> np.ndarray:
    """A point inside each polygon.  shapely's ``point_on_surface`` lands
    on round coordinates (the middle of a scan line), where a ray can pass
    exactly through a mesh edge and slip between its two faces; a small
    shift off them, kept where it stays inside, avoids that."""
    import shapely

    if not len(polys):
        return np.zeros((0, 2))
    p = shapely.get_coordinates(shapely.point_on_surface(polys))
    step = np.minimum(0.25, 0.05 * np.sqrt(shapely.area(polys)))[:, None] * np.array([0.6180339887, 0.4142135624])
    q = p + step
    inside = shapely.contains_xy(polys, q[:, 0], q[:, 1])
    return np.where(inside[:, None], q, p)


def _rings(coords, ring_of, n):
    import shapely

    out = np.full(n, None, object)
    counts = np.bincount(ring_of, minlength=n)
    ok = counts >= 3
    sel = ok[ring_of]
    if sel.any():
        ids = np.flatnonzero(ok)
        remap = np.full(n, -1, np.int64)
        remap[ids] = np.arange(len(ids))
        out[ids] = shapely.linearrings(coords[sel], indices=remap[ring_of[sel]])
    return out


def _smallest_around(polys, xy, areas):
    """For each point ``xy (k, 2)``, the smallest of ``polys`` holding it
    strictly inside (-1: none).  The polygons are the query (shapely
    prepares each once) and the points the tree: a big face's boundary is
    not walked again for every point in its box."""
    import shapely

    out = np.full(len(xy), -1, np.int64)
    if not len(xy) or not len(polys):
        return out
    f, p = shapely.STRtree(shapely.points(xy)).query(polys, predicate="contains")
    o = np.lexsort((areas[f], p))
    p, f = p[o], f[o]
    firsts = np.r_[True, p[1:] != p[:-1]]
    out[p[firsts]] = f[firsts]
    return out


def _with_holes(rings, shell, holes, hole_face):
    import shapely

    ok = (hole_face >= 0) & shapely.is_geometry(rings[holes])
    geoms = np.concatenate([rings[shell], rings[holes[ok]]])
    index = np.concatenate([np.arange(len(shell)), hole_face[ok]])
    # each polygon's rings in a row, its shell first
    o = np.lexsort((np.r_[np.zeros(len(shell)), np.ones(int(ok.sum()))], index))
    return shapely.polygons(geoms[o], indices=index[o])


# -- 5. what the faces show ----------------------------------------------------

def _what_faces_show(model: Model, cam: Camera, points, light, crease_angle) -> dict:
    """The model face hit by the ray through each point, and the toon band
    there (``n . L`` interpolated as isophotes interpolate it: on the
    normals split at creases, ``normals.split_mesh``)."""
    from . import _rays
    from .isophotes import light_values
    from .rays import scene_of

    F = len(points)
    hit = np.full(F, -1, np.int64)
    dist = np.full(F, np.inf)
    origins, directions = cam.rays(points)
    if F:
        sc = scene_of(model)
        _rays.first_hits(sc.handle, np.ascontiguousarray(origins, np.float64).reshape(-1),
                         np.ascontiguousarray(directions, np.float64).reshape(-1), *map(float, sc.centre),
                         float(sc.scale), hit, dist)
    band = np.full(F, -1, np.int8)
    seen = hit >= 0
    if light is not None and seen.any():
        from .normals import split_mesh

        U = light_values(model, light, crease_angle)
        corners = model.vertices[model.faces[hit[seen]]]
        p = origins[seen] + dist[seen, None] * directions[seen]
        w = _barycentric(p, corners)
        u = np.einsum("ij,ij->i", w, U[split_mesh(model, crease_angle).faces[hit[seen]]])
        band[seen] = np.searchsorted(np.asarray(TOON_THRESHOLDS), u, "right")
    return {"hit": hit, "band": band}


def _barycentric(p, tri):
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    v0, v1, v2 = b - a, c - a, p - a
    d00, d01, d11 = (np.einsum("ij,ij->i", x, y) for x, y in ((v0, v0), (v0, v1), (v1, v1)))
    d20, d21 = np.einsum("ij,ij->i", v2, v0), np.einsum("ij,ij->i", v2, v1)
    den = d00 * d11 - d01 * d01
    with np.errstate(divide="ignore", invalid="ignore"):
        v = np.where(den != 0, (d11 * d20 - d01 * d21) / den, 1 / 3)
        w = np.where(den != 0, (d00 * d21 - d01 * d20) / den, 1 / 3)
    return np.column_stack([1 - v - w, v, w])


# -- 6. the map's edges and vertices -------------------------------------------

def _assemble(drawing, model, seg, arr, faces, shown) -> PlanarMap:
    pairs, segment, pos = arr["pairs"], arr["segment"], arr["pos"]
    nv = len(pos)
    line = segment >= 0
    sg = np.maximum(segment, 0)
    kind = np.where(line, seg["kind"][sg] if len(seg["kind"]) else 0, BORDER)
    obj = np.where(line, seg["object"][sg] if len(seg["object"]) else 0, -1)
    n_obj = int(max(obj.max(initial=0), 0)) + 2
    key = (kind + 2) * n_obj + (obj + 1)
    pts, po, segs, so, closed = _kernels.chain_segments(pairs, key, nv)
    degree = np.bincount(pairs.reshape(-1), minlength=nv)
    # each sub-edge's 3D ends, and depths
    s0 = _perspective_param(arr["t0"], seg["za"][sg], seg["zb"][sg], drawing.camera.perspective) if len(seg["za"]) \
        else arr["t0"]
    s1 = _perspective_param(arr["t1"], seg["za"][sg], seg["zb"][sg], drawing.camera.perspective) if len(seg["za"]) \
        else arr["t1"]
    if len(seg["pa"]):
        pa, pb = seg["pa"][sg], seg["pb"][sg]
        q0 = np.where(line[:, None], pa + s0[:, None] * (pb - pa), np.nan)
        q1 = np.where(line[:, None], pa + s1[:, None] * (pb - pa), np.nan)
        z0 = np.where(line, seg["za"][sg] + s0 * (seg["zb"][sg] - seg["za"][sg]), np.nan)
        z1 = np.where(line, seg["za"][sg] + s1 * (seg["zb"][sg] - seg["za"][sg]), np.nan)
    else:
        q0 = q1 = np.full((len(pairs), 3), np.nan)
        z0 = z1 = np.full(len(pairs), np.nan)
    # at each vertex: the nearest 3D point of the lines there, and the depth gap
    ends_v = pairs.reshape(-1)
    ends_z = np.column_stack([z0, z1]).reshape(-1)
    ends_q = np.stack([q0, q1], axis=1).reshape(-1, 3)
    finite = np.isfinite(ends_z)
    # the ends by vertex, then depth: each vertex's first is its nearest, its last its farthest
    o = np.lexsort((ends_z, ends_v))
    o = o[finite[o]]
    v_sorted = ends_v[o]
    near = np.full(nv, -1, np.int64)
    far = np.full(nv, -1, np.int64)
    near[v_sorted[::-1]] = o[::-1]
    far[v_sorted] = o
    vpoints = np.where((near >= 0)[:, None], ends_q[np.maximum(near, 0)], np.nan)
    gap = (near >= 0) & (ends_z[np.maximum(far, 0)] - ends_z[np.maximum(near, 0)] > 1e-4 * model.scale)
    # a line end that goes on hidden (a contour's cusp)
    continues = _continues_hidden(drawing, seg, nv, arr, pairs, segment)
    types = np.full(nv, -1, np.int8)
    types[degree == 1] = np.where(continues[degree == 1], VertexType.CUSP, VertexType.ENDPOINT)
    # degree 2: a change of kind or object (else a point along one line)
    e_of = np.argsort(ends_v, kind="stable") // 2
    first_e = np.full(nv, -1, np.int64)
    last_e = np.full(nv, -1, np.int64)
    sv = ends_v[np.argsort(ends_v, kind="stable")]
    first_e[sv[::-1]] = e_of[::-1]
    last_e[sv] = e_of
    two = degree == 2
    types[two & (key[np.maximum(first_e, 0)] != key[np.maximum(last_e, 0)])] = VertexType.KIND_CHANGE
    many = degree >= 3
    types[many] = np.where(gap[many], VertexType.T_JUNCTION,
                           np.where((degree[many] == 4) & arr["crossing"][many], VertexType.CROSSING,
                                    VertexType.JUNCTION))
    types[arr["border"] & (degree > 0)] = VertexType.BORDER
    # the map's vertices: where its edges end (a closed edge: its first point)
    ends = np.column_stack([pts[po[:-1]], pts[po[1:] - 1]])
    ends[closed, 1] = ends[closed, 0]
    used = np.unique(ends.reshape(-1))
    loop_start = pts[po[:-1]][closed]
    lonely = loop_start[types[loop_start] < 0]
    types[lonely] = VertexType.LOOP
    types[used[types[used] < 0]] = VertexType.KIND_CHANGE  # (a chain breaks only where something changes)
    new_id = np.full(nv, -1, np.int64)
    new_id[used] = np.arange(len(used))
    # each edge's points in order, and its sub-edges' orientation
    counts = np.diff(po) + closed
    idx = np.repeat(po[:-1], counts) + (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts))
    wrap = np.zeros(counts.sum(), bool)
    wrap[np.cumsum(counts)[closed] - 1] = True
    idx = np.where(wrap, np.repeat(po[:-1], counts), idx)
    epts = pts[idx]
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    first_seg = segs[so[:-1]]
    forward = pairs[first_seg, 0] == pts[po[:-1]]
    # 3D: each point from the sub-edge that leaves it (the last from the one that ends there)
    nseg = np.diff(so)
    seg_of_point = np.repeat(so[:-1], counts) + np.minimum(
        np.arange(counts.sum()) - np.repeat(offsets[:-1], counts), np.repeat(nseg, counts) - 1)
    sub = segs[seg_of_point]
    epoints = np.where((pairs[sub, 0] == epts)[:, None], q0[sub], q1[sub])
    left = faces["sides"][first_seg, np.where(forward, 0, 1)]
    right = faces["sides"][first_seg, np.where(forward, 1, 0)]
    hit = shown["hit"]
    face_obj = np.where(hit >= 0, model.objects[np.maximum(hit, 0)], -1)
    face_lab = np.where(hit >= 0, model.labels[np.maximum(hit, 0)], -1)
    pieces = np.where(line[first_seg], seg["piece"][sg[first_seg]] if len(seg["piece"]) else -1, -1)
    return PlanarMap(
        drawing.camera, pos[used], vpoints[used], types[used], degree[used],
        new_id[ends], offsets, pos[epts], epoints, kind[first_seg].astype(np.int8), obj[first_seg],
        pieces.astype(np.int64), np.column_stack([left, right]),
        faces["polygons"], faces["areas"], faces["points"], hit, face_obj, face_lab, shown["band"],
        tuple(model.object_names), tuple(model.label_names))


def _continues_hidden(drawing, seg, nv, arr, pairs, segment) -> np.ndarray:
    """Per arrangement vertex: a contour piece ends there and its chain goes
    on (hidden) beyond it."""
    out = np.zeros(nv, bool)
    if not len(seg["piece"]):
        return out
    p = seg["piece"]
    rows = seg["rows"]
    off = drawing.offsets
    chain = drawing.chain
    L = len(chain)
    contour = seg["kind"] == int(Kind.SILHOUETTE)
    prev_same = (p > 0) & (chain[np.maximum(p - 1, 0)] == chain[p])
    next_same = (p + 1 < L) & (chain[np.minimum(p + 1, L - 1)] == chain[p])
    starts = contour & (rows[:, 0] == off[p]) & prev_same & ~seg["border"][:, 0]
    stops = contour & (rows[:, 1] == off[p + 1] - 1) & ~drawing.closed[p] & next_same & ~seg["border"][:, 1]
    line = segment >= 0
    s = np.where(line, segment, 0)
    a_end = line & (arr["t0"] == 0) & starts[s]
    b_end = line & (arr["t1"] == 1) & stops[s]
    out[pairs[a_end, 0]] = True
    out[pairs[b_end, 1]] = True
    return out
