"""Thin numpy wrappers around the C kernels of ``linegeo._core``.

The kernels live in ``linegeo/_ext/``, one file per concern (``module.c``
lists them): ``topology.c`` (edge_topology, components, face_geometry,
edge_cos, bounds, count_flags, edge_rows, repeated_corners, face_edges), ``weld.c``,
``chain.c`` (chain_segments), ``contours.c`` (project, plane_offsets,
contour_edges), ``crossings.c`` (crossing_grid, crossings,
self_crossings), ``pieces.c`` (pieces, merge_pieces), ``svg.c``
(order_paths, path_elements), ``obj.c`` (read_obj), ``intersect.c``
(face_tree, triangle_intersections, segment_pierces), ``instances.c``
(place_instances), ``isolines.c`` (isolines) and ``curvature.c``
(vertex_normals, vertex_neighbours, smooth_normals, radial_curvature,
view_curvature, curvature).

Each wrapper allocates the outputs at their upper bound, calls the kernel and
returns trimmed arrays.  Nothing else in linegeo imports ``linegeo._core``.
"""

from __future__ import annotations

import numpy as np

from . import _core


def _i64(a):
    return np.ascontiguousarray(a, dtype=np.int64)


def edge_topology(faces, n_vertices, face_edges: bool = True):
    """Group the half-edges of a triangle mesh into unique edges.

    Parameters
    ----------
    faces : (m, 3) int
    n_vertices : int
    face_edges : bool
        Also make ``face_edges`` (else None is returned for it).

    Returns
    -------
    edges : (E, 2) int64
        ``lo < hi`` vertex ids, sorted lexicographically.
    face_edges : (m, 3) int64 or None
        The edge of half-edge ``faces[f, i] -> faces[f, (i + 1) % 3]``.
    edge_face_offsets : (E + 1,) int64
    edge_halfedges : (3m,) int64
        Half-edges ``3 f + i`` of each edge, CSR by ``edge_face_offsets``,
        in ascending face order.
    edge_faces : (E, 2) int64
        The first two faces of each edge, -1 where there is none.
    flipped : (E,) bool
        Two-face edges whose sides run the same way (inconsistent winding).
    counts : (E,) int64
        Faces of each edge.
    tally : (3,) tuple of int
        Edges with one face, with three or more, and flipped ones.
    """
    F = _i64(faces).reshape(-1)
    H = F.size
    he = np.empty(H, np.int64) if face_edges else None
    perm = np.empty(H, np.int64)
    off = np.empty(H + 1, np.int64)
    edges = np.empty(2 * H, np.int64)
    ef = np.empty(2 * H, np.int64)
    fl = np.empty(H, np.bool_)
    cnt = np.empty(H, np.int64)
    E, ones, manys, flips = _core.edge_topology(F, int(n_vertices), he, perm, off, edges, ef, fl, cnt)
    return (edges[: 2 * E].reshape(E, 2), None if he is None else he.reshape(-1, 3), off[: E + 1], perm,
            ef[: 2 * E].reshape(E, 2), fl[:E], cnt[:E], (ones, manys, flips))


def edge_cos(normals, edge_faces, counts, degenerate):
    """``n0 . n1`` per two-face edge with no zero-area face, NaN elsewhere."""
    out = np.empty(len(edge_faces), np.float64)
    _core.edge_cos(np.ascontiguousarray(normals, dtype=np.float64).reshape(-1), _i64(edge_faces).reshape(-1),
                   _i64(counts), np.ascontiguousarray(degenerate, np.bool_), out)
    return out


def weld(vertices, lo, tolerance):
    """Merge vertices in the same cell of a grid of size ``tolerance`` from
    ``lo`` (0: exact duplicates only).

    Returns ``(inverse, first)``: the new id of every vertex, in first-seen
    order, and for each new id the first vertex that has it.
    """
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    n = len(V)
    inverse = np.empty(n, np.int64)
    first = np.empty(n, np.int64)
    U = _core.weld(V.reshape(-1), np.ascontiguousarray(lo, np.float64).reshape(3), float(tolerance), inverse, first)
    return inverse, (first if U == n else first[:U].copy())


def chain_segments(pairs, kinds, n_points, first=-1):
    """Walk segments into maximal chains (see ``linegeo.chain``); the chains
    of kind code ``first`` come first (same chains, in another order).

    Returns ``(points, point_offsets, segments, segment_offsets, closed)``:
    point ids and segment ids of every chain in CSR form, and a closed flag.
    """
    P = _i64(pairs).reshape(-1)
    K = P.size // 2
    kinds = _i64(kinds)
    pts = np.empty(2 * K, np.int64)
    segs = np.empty(K, np.int64)
    po = np.empty(K + 1, np.int64)
    so = np.empty(K + 1, np.int64)
    closed = np.empty(max(K, 1), np.int64)
    L, NP = _core.chain(P, kinds, int(n_points), pts, segs, po, so, closed, int(first))
    # (views, not copies: the unused ends of the buffers were never touched)
    return pts[:NP], po[: L + 1], segs, so[: L + 1], closed[:L].astype(bool)


def components(pairs, n, mask=None):
    """Connected components of ``n`` nodes joined by the rows of ``pairs (K,
    2)`` where ``mask (K,) bool`` holds (rows with a negative end are
    ignored).

    Returns ``(labels, count)``; labels number components in order of their
    smallest node.
    """
    labels = np.empty(n, np.int64)
    C = _core.components(_i64(pairs).reshape(-1), None if mask is None else np.ascontiguousarray(mask, np.bool_),
                         int(n), labels)
    return labels, C


def face_geometry(vertices, faces, zero_area, labels, n_labels):
    """Per face: unit normals ``(m, 3)`` (zero where twice the area is at
    most ``zero_area``), areas ``(m,)`` and whether it is degenerate (that
    zero area) ``(m,) bool``; per label ``0..n_labels-1`` six times the
    signed volume of its faces."""
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    F = _i64(faces)
    m = len(F)
    normals = np.empty((m, 3), np.float64)
    areas = np.empty(m, np.float64)
    degenerate = np.empty(m, np.bool_)
    volume = np.empty(int(n_labels), np.float64)
    _core.face_geometry(V.reshape(-1), F.reshape(-1), float(zero_area), _i64(labels), normals.reshape(-1), areas,
                        degenerate, volume)
    return normals, areas, degenerate, volume


def pieces(offsets, closed, points, depths, near_z, cut, ia, t, camera):
    """Chains cut where their visibility can change (``visibility.classify``;
    see ``_ext/pieces.h``).  Returns ``(pc, npts, mseg, X (n, 3), P3 (N, 3),
    pix (N, 2), depth, si)``."""
    raw = _core.pieces(_i64(offsets), np.ascontiguousarray(closed, np.bool_),
                       np.ascontiguousarray(points, np.float64).reshape(-1), np.ascontiguousarray(depths, np.float64),
                       float(near_z), np.ascontiguousarray(cut, np.bool_), _i64(ia),
                       np.ascontiguousarray(t, np.float64), *camera.pinhole)
    pc, npts, mseg, X, P3, pix, depth, si = (np.frombuffer(b, np.float64 if k in (3, 4, 5, 6) else np.int64)
                                             for k, b in enumerate(raw))
    return pc, npts, mseg, X.reshape(-1, 3), P3.reshape(-1, 3), pix.reshape(-1, 2), depth, si


def merge_pieces(closed, pc, qi, npts, pixels, keep_hidden=True):
    """Runs of consecutive pieces of a chain with one QI (see
    ``_ext/pieces.h``).  Returns ``(src, run_offsets, run_qi, run_chain,
    run_closed, run_length, run_segments)``: the kept piece points run after
    run, as ids into the pieces' points (none for hidden runs without
    ``keep_hidden``), and per run its CSR offsets into them, QI, chain,
    closed flag, image length and number of segments."""
    pc, qi, npts = _i64(pc), _i64(qi), _i64(npts)
    n = len(pc)
    src = np.empty(int(npts.sum()), np.int64)
    ro, rq, rc = np.empty(n + 1, np.int64), np.empty(n, np.int64), np.empty(n, np.int64)
    rcl, rlen, rseg = np.empty(n, np.bool_), np.empty(n, np.float64), np.empty(n, np.int64)
    runs, points = _core.merge_pieces(np.ascontiguousarray(closed, np.bool_), pc, qi, npts,
                                      np.ascontiguousarray(pixels, np.float64).reshape(-1), src, ro, rq, rc, rcl,
                                      rlen, rseg, bool(keep_hidden))
    return src[:points], ro[: runs + 1], rq[:runs], rc[:runs], rcl[:runs], rlen[:runs], rseg[:runs]


def plane_offsets(vertices, faces, normals):
    """``(m,)`` ``normals[f] . vertices[faces[f, 0]]`` per face."""
    out = np.empty(len(faces), np.float64)
    _core.plane_offsets(np.ascontiguousarray(vertices, np.float64).reshape(-1), _i64(faces).reshape(-1),
                        np.ascontiguousarray(normals, np.float64).reshape(-1), out)
    return out


def project(points, camera):
    """``(px (N, 2), z (N,))``: Blender-convention pixels and camera depth
    of world points (``Camera.project``)."""
    P = np.ascontiguousarray(points, np.float64).reshape(-1, 3)
    px = np.empty((len(P), 2), np.float64)
    z = np.empty(len(P), np.float64)
    _core.project(P.reshape(-1), *camera.pinhole, px.reshape(-1), z)
    return px, z


def bounds(vertices):
    """``(lo, hi, n_bad)``: the bounding box of the finite vertices and the
    number of vertices with a NaN or infinite coordinate, in one pass."""
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    out = np.empty(6, np.float64)
    bad = _core.bounds(V.reshape(-1), out)
    return out[:3], out[3:], bad


_HIT = np.dtype([("ia", np.int64), ("t", np.float64)])


def crossing_grid(B, zb, origin, cell, shape):
    """Uniform grid of pixel segments ``B (M, 2, 2)`` with end depths ``zb
    (M, 2)``: ``shape = (gx, gy)`` cells of size ``cell`` from ``origin``."""
    f = lambda a: np.ascontiguousarray(a, dtype=np.float64).reshape(-1)  # noqa: E731
    return _core.crossing_grid(f(B), f(zb), float(origin[0]), float(origin[1]), float(cell), int(shape[0]),
                               int(shape[1]))


def crossings(grid, A, za, near, perspective):
    """Where pixel segments ``A (N, 2, 2)`` with end depths ``za (N, 2)``
    pass behind the segments of ``grid``; ``near (N,)`` (or None) lets
    those lie that far behind A and still count.  Returns ``(ia, t)``
    sorted by ``ia``: the segment of A and the 3D parameter along it.
    """
    f = lambda a: np.ascontiguousarray(a, dtype=np.float64).reshape(-1)  # noqa: E731
    raw = _core.crossings(grid, f(A), f(za), None if near is None else f(near), int(bool(perspective)))
    hits = np.frombuffer(raw, dtype=_HIT)
    return hits["ia"].copy(), hits["t"].copy()


def self_crossings(grid, perspective):
    """Where the segments of ``grid`` pass behind one another: ``(j, t)``
    sorted by ``j``, the row of the segment behind (as given to
    ``crossing_grid``) and the 3D parameter along it; each crossing pair is
    tested once."""
    hits = np.frombuffer(_core.self_crossings(grid, int(bool(perspective))), dtype=_HIT)
    return hits["ia"].copy(), hits["t"].copy()


_POINT = np.dtype([("e", np.int64), ("k", np.int64), ("w", np.float64)])
_SEGMENT = np.dtype([("p", np.int64), ("q", np.int64), ("f", np.int64), ("k", np.int64)])


def isolines(edges, faces, face_edges, values, levels, mask=None, corners=None):
    """Level sets ``values == levels[k]`` (``levels`` ascending) across the
    faces (where ``mask``, and with a corner where ``corners``): per point
    its edge, level and weight along the edge; per segment its two point
    ids ``(S, 2)``, face and level (``isolines.py``)."""
    raw_p, raw_s = _core.isolines(_i64(edges).reshape(-1), _i64(faces).reshape(-1), _i64(face_edges).reshape(-1),
                                  np.ascontiguousarray(values, np.float64).reshape(-1),
                                  np.ascontiguousarray(levels, np.float64).reshape(-1),
                                  None if mask is None else np.ascontiguousarray(mask, np.bool_).reshape(-1),
                                  None if corners is None else np.ascontiguousarray(corners, np.bool_).reshape(-1))
    p, s = np.frombuffer(raw_p, _POINT), np.frombuffer(raw_s, _SEGMENT)
    return (p["e"].copy(), p["k"].copy(), p["w"].copy(), np.column_stack([s["p"], s["q"]]), s["f"].copy(),
            s["k"].copy())


def place_instances(vertices, faces, nv, nf, mesh, matrices, flip):
    """A scene's instances in world coordinates: ``vertices`` ``(N, 3)`` and
    ``faces`` ``(M, 3)`` are the meshes one after another (``nv``, ``nf``
    rows each, corners numbered within the mesh); instance ``k`` is mesh
    ``mesh[k]`` moved by the ``(4, 4)`` matrix ``matrices[k]``, wound the
    other way where ``flip[k]``.  Returns ``(V, F, bad)``: the instances'
    vertices and triangles one after another, and -1 or the first mesh with
    a corner outside its vertices."""
    nv, nf, mesh = _i64(nv).reshape(-1), _i64(nf).reshape(-1), _i64(mesh).reshape(-1)
    if len(nv) != len(nf) or (len(mesh) and (mesh.min() < 0 or mesh.max() >= len(nv))) or (nv < 0).any() \
            or (nf < 0).any():
        raise ValueError("place_instances: nv and nf need one count >= 0 per mesh, and mesh ids in range")
    V = np.empty((int(nv[mesh].sum()), 3), np.float64)
    F = np.empty((int(nf[mesh].sum()), 3), np.int64)
    bad = _core.place_instances(np.ascontiguousarray(vertices, np.float64).reshape(-1), _i64(faces).reshape(-1),
                                nv, nf, mesh, np.ascontiguousarray(matrices, np.float64).reshape(-1),
                                np.ascontiguousarray(flip, np.bool_), V.reshape(-1), F.reshape(-1))
    return V, F, bad


def vertex_normals(vertices, faces):
    """``(n, 3)`` unit vertex normals with Max's weights (``Model.vertex_normals``)."""
    V = np.ascontiguousarray(vertices, np.float64)
    N = np.empty_like(V)
    _core.vertex_normals(V.reshape(-1), _i64(faces).reshape(-1), N.reshape(-1))
    return N


def vertex_neighbours(edges, n: int):
    """``(start (n + 1,), nbr (2k,))``: the neighbours of vertex ``v`` along
    ``edges`` are ``nbr[start[v]:start[v + 1]]``."""
    E = _i64(edges).reshape(-1)
    start, nbr = np.empty(int(n) + 1, np.int64), np.empty(len(E), np.int64)
    _core.vertex_neighbours(E, int(n), start, nbr)
    return start, nbr


def smooth_normals(neighbours, normals, passes: int):
    """``normals`` averaged ``passes`` times with their neighbours' (the CSR
    ``(start, nbr)`` of ``vertex_neighbours``; ``curvature.smoothed_normals``)."""
    start, nbr = neighbours
    N = np.ascontiguousarray(normals, np.float64)
    out = np.empty_like(N)
    _core.smooth_normals(_i64(start), _i64(nbr), N.reshape(-1), int(passes), out.reshape(-1))
    return out


def radial_curvature(vertices, normals, d1, d2, k1, k2, dcurv, view, perspective: bool):
    """Per vertex ``(kr, num, ndotv)`` for the eye at ``view`` (or looking
    along it): the radial curvature times ``sin^2 theta``, rtsc's
    suggestive-contour test numerator and ``n . v``
    (``curvature_lines.radial_curvature``)."""
    f = (lambda a: np.ascontiguousarray(a, np.float64).reshape(-1))
    n = len(vertices)
    kr, num, nd = np.empty(n), np.empty(n), np.empty(n)
    _core.radial_curvature(f(vertices), f(normals), f(d1), f(d2), f(k1), f(k2), f(dcurv), f(view),
                           bool(perspective), kr, num, nd)
    return kr, num, nd


def view_curvature(vertices, faces, normals, d1, d2, k1, k2, view, perspective: bool):
    """Per vertex ``(q1, t1, dq)``: Judd et al.'s view-dependent curvature,
    its direction ``(n, 3)`` and its derivative along it
    (``curvature_lines.view_dependent_curvature``)."""
    f = (lambda a: np.ascontiguousarray(a, np.float64).reshape(-1))
    n = len(vertices)
    q1, t1, dq = np.empty(n), np.empty((n, 3)), np.empty(n)
    _core.view_curvature(f(vertices), _i64(faces).reshape(-1), f(normals), f(d1), f(d2), f(k1), f(k2), f(view),
                         bool(perspective), q1, t1.reshape(-1), dq)
    return q1, t1, dq


def curvature(vertices, faces, normals, ok):
    """Per vertex (``curvature.py`` says what): ``k1, k2 (n,)``, ``d1, d2
    (n, 3)``, ``dcurv (n, 4)`` and the summed corner area ``(n,)`` of the
    faces where ``ok``."""
    V = np.ascontiguousarray(vertices, np.float64)
    n = len(V)
    k1, k2, w = np.empty(n), np.empty(n), np.empty(n)
    d1, d2, dc = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 4))
    _core.curvature(V.reshape(-1), _i64(faces).reshape(-1), np.ascontiguousarray(normals, np.float64).reshape(-1),
                    np.ascontiguousarray(ok, np.bool_), k1, k2, d1.reshape(-1), d2.reshape(-1), dc.reshape(-1), w)
    return k1, k2, d1, d2, dc, w


def read_obj(data: bytes):
    """Geometry of OBJ text: ``(V (n, 3), F (m, 3) triangles, labels,
    polygon, material names, objects, object names, error or None,
    bounds)``.  ``labels`` is an index into the material names per
    triangle, -1 before any ``usemtl``, or one int when all triangles share
    it; ``polygon`` the face line each triangle comes from, or None when
    every face is a triangle; ``objects`` likewise an index into the object
    names per triangle, or one int: objects are named by ``o`` lines, or by
    ``g`` lines where the file has no ``o`` line (-1 before the first, and
    for every triangle where there is neither), a name being the rest of its
    line, trimmed, or "" where there is none (two lines of the same name are
    one object); ``bounds`` is ``(lo, hi, number of non-finite vertices)``
    as ``bounds`` gives."""
    V, F, L, P, names, error, box, bad, O, object_names = _core.read_obj(data)

    def ids(x):
        return x if isinstance(x, int) else np.frombuffer(x, np.int64)

    return (np.frombuffer(V, np.float64).reshape(-1, 3), np.frombuffer(F, np.int64).reshape(-1, 3), ids(L),
            None if P is None else np.frombuffer(P, np.int64), names, ids(O), object_names, error,
            (np.array(box[:3]), np.array(box[3:]), bad))


def path_elements(pixels, ids, offsets, closed, qi, head):
    """The SVG path elements ``f'{head}{qi}" d="{data}"/>'`` of paths
    ``ids[offsets[i]:offsets[i + 1]]`` (point ids into ``pixels (P, 2)``),
    one per line, as one string; ``data`` is ``"Mx y Lx y ... [Z]"`` with
    three decimals (as ``"%.3f"``), ``closed`` adding the ``Z``."""
    if len(offsets) < 2:
        return ""
    return _core.path_elements(np.ascontiguousarray(pixels, np.float64).reshape(-1), _i64(ids), _i64(offsets),
                               _i64(np.asarray(closed, bool)), _i64(qi), str(head))


def order_paths(heads, tails, closed, start):
    """Greedy nearest-neighbour order of paths with reversal.

    ``heads``/``tails`` ``(n, 2)`` end points (a closed path's tail is its
    head).  Returns ``(order, reversed, travel)``: the path order, whether
    each is drawn tail first, and the pen-up distance.
    """
    n = len(heads)
    ends = np.ascontiguousarray(np.concatenate([np.asarray(heads, np.float64).reshape(n, 2),
                                                np.asarray(tails, np.float64).reshape(n, 2)]))
    order = np.empty(n, np.int64)
    rev = np.empty(n, np.int64)
    travel = _core.order_paths(ends.reshape(-1), _i64(closed), float(start[0]), float(start[1]), order, rev)
    return order, rev.astype(bool), travel


def contour_edges(normals, offsets, view, perspective, tol, pairs, pair_ids, toward=False):
    """Front-facing faces, and the edges among ``pair_ids`` whose two faces
    ``pairs (K, 2)`` (int32, or int64) differ in facing (see
    ``contours.front_facing``); ``pair_ids`` None: pair k is edge k.
    Returns ``(front (m,) bool, ids int64)``, the ids in the order of
    ``pair_ids`` (ascending when it is), and with ``toward`` also the
    ``(m,) bool`` faces above ``-tol`` (front or edge-on).  The caller
    vouches for the face ids in ``pairs``."""
    wide = pairs.dtype == np.int64
    pairs = np.ascontiguousarray(pairs)
    front = np.empty(len(offsets), np.bool_)
    tw = np.empty(len(offsets), np.bool_) if toward else None
    raw = _core.contour_edges(np.ascontiguousarray(normals, np.float64).reshape(-1),
                              np.ascontiguousarray(offsets, np.float64),
                              np.ascontiguousarray(view, np.float64).reshape(3), bool(perspective), float(tol),
                              pairs.reshape(-1), wide, None if pair_ids is None else _i64(pair_ids), front, tw)
    ids = np.frombuffer(raw, np.int64)
    return (front, ids, tw) if toward else (front, ids)


def count_flags(topology, cos, cos_max, one, many, sharp):
    """``(E,) uint8``: bit ``one`` where an edge has one face, ``many`` where
    it has three or more, ``sharp`` where the cosine between its face
    normals is at most ``cos_max`` (0 leaves one out).  ``cos``: the
    cosines (``Topology.edge_cos``) where made, else None (made as needed)."""
    t = topology
    flags = np.empty(len(t.edge_face_count), np.uint8)
    _core.count_flags(_i64(t.edge_face_count), None if cos is None else np.ascontiguousarray(cos, np.float64),
                      _i64(t.edge_faces).reshape(-1), np.ascontiguousarray(t.degenerate),
                      np.ascontiguousarray(t.face_normals, np.float64).reshape(-1), float(cos_max), int(one),
                      int(many), int(sharp), flags)
    return flags


def edge_rows(ids, want_bend, topology, values=None, valley_tol=0.0):
    """``(edges[ids], edge_faces[ids], values[ids], bend)`` of a
    ``Topology`` in one threaded pass.  ``values``: an array NaN where the
    angle is undefined (``edge_cos``, the dihedral angles), or None for the
    cosines, made from the normals.  ``bend`` (int8), where ``want_bend`` is
    set: 1 for a ridge (``Edges.convex``), -1 for a valley whose
    second face's far vertex lies more than ``valley_tol`` in front of the
    first face's plane, else 0 (flat, undefined, or not asked)."""
    t = topology
    ids = _i64(ids)
    K = len(ids)
    pairs, faces = np.empty((K, 2), np.int64), np.empty((K, 2), np.int64)
    cos, bend = np.empty(K, np.float64), np.empty(K, np.int8)
    want = np.broadcast_to(np.asarray(want_bend, np.bool_), (K,))
    _core.edge_rows(ids, np.ascontiguousarray(want), _i64(t.edges).reshape(-1), _i64(t.edge_faces).reshape(-1),
                    None if values is None else np.ascontiguousarray(values, np.float64),
                    _i64(t.faces).reshape(-1),
                    np.ascontiguousarray(t.vertices, np.float64).reshape(-1),
                    np.ascontiguousarray(t.face_normals, np.float64).reshape(-1),
                    pairs.reshape(-1), faces.reshape(-1), cos, bend, _i64(t.edge_face_count),
                    np.ascontiguousarray(t.degenerate), float(valley_tol))
    return pairs, faces, cos, bend


def face_edges(halfedges, offsets, m: int):
    """``(m, 3)``: the edge of every side of every face, from the CSR
    grouping of ``edge_topology`` (``topology.face_edges_of``)."""
    out = np.empty(3 * int(m), np.int64)
    _core.face_edges(_i64(halfedges).reshape(-1), _i64(offsets).reshape(-1), out)
    return out.reshape(-1, 3)


def repeated_corners(faces):
    """``(m,)`` bool: the triangles that use one vertex twice."""
    F = _i64(faces)
    out = np.empty(len(F), np.bool_)
    _core.repeated_corners(F.reshape(-1), out)
    return out


def _f64(a):
    return np.ascontiguousarray(a, dtype=np.float64)


class FaceTree:
    """The search structure over a mesh's faces (``face_tree``), opaque.

    A packed bounding-volume hierarchy (``_ext/intersect.c``) with its own
    copy of the vertices and faces, so it stays valid whatever happens to
    the arrays it was made from.  Build it once per model and pass it to
    ``segment_pierces`` (once per model for static lines, once per view for
    silhouettes) and, where it exists anyway, to ``triangle_intersections``.

    Attributes
    ----------
    n_vertices, n_faces : int
        The mesh it was built from.
    n_items : int
        The faces it holds (all but the degenerate ones).
    n_levels : int
        Levels of the hierarchy, the faces included (0 when empty).
    """

    __slots__ = ("handle", "n_vertices", "n_faces", "n_items", "n_levels")

    def __init__(self, handle):
        self.handle = handle
        self.n_vertices, self.n_faces, self.n_items, self.n_levels = _core.face_tree_info(handle)

    def __repr__(self):
        return f"FaceTree({self.n_items} of {self.n_faces} faces, {self.n_levels} levels)"


def face_tree(vertices, faces, degenerate=None) -> FaceTree:
    """The search structure over the faces of a mesh.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    degenerate : (m,) bool, optional
        Faces to leave out (zero-area faces: ``Topology.degenerate``).
        Faces with a repeated vertex or a coordinate beyond 1e30 in
        magnitude are always left out.

    Returns
    -------
    FaceTree
    """
    V = _f64(vertices).reshape(-1, 3)
    F = _i64(faces).reshape(-1, 3)
    deg = None if degenerate is None else np.ascontiguousarray(degenerate, np.bool_).reshape(-1)
    return FaceTree(_core.face_tree(V.reshape(-1), F.reshape(-1), deg))


def _tree_handle(tree, V, F):
    if tree is None:
        return None
    if not isinstance(tree, FaceTree):
        raise TypeError(f"tree must be a FaceTree (face_tree), not {type(tree).__name__}")
    if (tree.n_vertices, tree.n_faces) != (len(V), len(F)):
        raise ValueError(f"the tree was built from {tree.n_vertices} vertices and {tree.n_faces} faces, "
                         f"not {len(V)} and {len(F)}")
    return tree.handle


def triangle_intersections(vertices, faces, objects=None, self_intersections: bool = False, degenerate=None,
                           tree=None, stats: bool = False):
    """The segments where faces of different objects cross, exactly.

    A pair of faces is considered when they belong to different objects
    and, with ``self_intersections``, also when they belong to one object;
    never when they share a vertex (they meet there: neighbours in one
    surface, or objects welded together).  Orientation tests are exact (filtered, then
    expansion arithmetic), with ties broken by symbolic perturbation: a
    vertex on the plane of the other face counts as on its positive side,
    so coplanar faces never cross and outward-wound solids that touch give
    no segment.  Segments of zero length are dropped (their end keys merged,
    so a curve through a vertex stays one chain).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    objects : (m,) int, optional
        Object id (0 .. 2**31 - 2) of every face; None: all object 0.
    self_intersections : bool
    degenerate : (m,) bool, optional
        Faces to skip (zero-area faces).
    tree : FaceTree, optional
        A tree of this mesh (``face_tree``) to search instead of building
        one over the faces near other objects; its copy of the mesh is used.
    stats : bool
        Also return ``(zero_length, unresolved)``: the zero-length segments
        whose keys were merged, and the face pairs left out because the
        perturbation could not settle them (0 but for inputs with several
        coincidences at one point).

    Returns
    -------
    points : (k, 2, 3) float64
        The two ends of each segment.
    faces : (k, 2) int64
        The two faces whose crossing it is, ``faces[:, 0] < faces[:, 1]``;
        rows in lexicographic order.
    keys : (k, 2, 3) int64
        ``(a, b, f)`` per end, ``a < b``: the end is where edge ``(a, b)``
        crosses the plane of face ``f``.  Segments that continue each
        other share an end key, with bit-identical points.
    """
    V = _f64(vertices).reshape(-1, 3)
    F = _i64(faces).reshape(-1, 3)
    obj = None if objects is None else _i64(objects).reshape(-1)
    deg = None if degenerate is None else np.ascontiguousarray(degenerate, np.bool_).reshape(-1)
    handle = _tree_handle(tree, V, F)
    P, Fo, K, st = _core.triangle_intersections(V.reshape(-1), F.reshape(-1), obj, bool(self_intersections), deg,
                                                handle)
    out = (np.frombuffer(P, np.float64).reshape(-1, 2, 3), np.frombuffer(Fo, np.int64).reshape(-1, 2),
           np.frombuffer(K, np.int64).reshape(-1, 2, 3))
    return (*out, st) if stats else out


def segment_pierces(vertices, faces, a, b, own=None, tree=None):
    """Where line segments pass through faces, exactly.

    Segment ``i`` pierces a face when ``a[i]`` and ``b[i]`` lie strictly on
    two sides of its plane and the segment's line passes through the
    triangle; a line through an edge or a vertex is settled by moving the
    segment by an infinitesimal, so a segment through a shared edge or
    vertex pierces exactly one face there.  The faces in ``own[i]`` (those
    the segment lies on) and every face sharing a vertex with them are not
    tested: the ends of a line drawn on a face are rounded points on its
    edges, a hair off the neighbours' planes.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    a, b : (k, 3) float
        The segments' ends.
    own : (k, 2) int, optional
        Up to two faces each segment lies on, -1 for none (default: none).
    tree : FaceTree, optional
        ``face_tree(vertices, faces)``, made once and reused; built here
        when not given.

    Returns
    -------
    seg : (p,) int64
    t : (p,) float64
        In (0, 1): the pierce point is ``a + t (b - a)``.
    face : (p,) int64
        Sorted by ``(seg, t)`` (then face).
    """
    A = _f64(a).reshape(-1, 3)
    B = _f64(b).reshape(-1, 3)
    if A.shape != B.shape:
        raise ValueError(f"a and b must have the same shape, not {A.shape} and {B.shape}")
    O = np.full((len(A), 2), -1, np.int64) if own is None else _i64(own).reshape(-1, 2)
    if len(O) != len(A):
        raise ValueError(f"own must have a row per segment ({len(A)}), not {len(O)}")
    if tree is None:
        tree = face_tree(vertices, faces)
    else:
        _tree_handle(tree, _f64(vertices).reshape(-1, 3), _i64(faces).reshape(-1, 3))
    S, T, Fc = _core.segment_pierces(tree.handle, A.reshape(-1), B.reshape(-1), O.reshape(-1))
    return np.frombuffer(S, np.int64), np.frombuffer(T, np.float64), np.frombuffer(Fc, np.int64)
