"""Intersection lines (``_kernels.triangle_intersections``) and segment
pierce points (``_kernels.segment_pierces``), checked against geometry with
known answers: analytic curves, exact degenerate configurations, and a
point-in-mesh oracle.  The kernels' bad-input behaviour is in
test_kernel_inputs.py."""

from __future__ import annotations

import numpy as np

import meshes
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from linegeo import _kernels
from linegeo.chain import chain

# ---------------------------------------------------------------------------
# helpers


def combine(*meshes):
    """One vertex and face array for several meshes, and each face's object."""
    Vs, Fs, Os, off = [], [], [], 0
    for i, (V, F) in enumerate(meshes):
        V, F = np.asarray(V, np.float64), np.asarray(F, np.int64)
        Vs.append(V)
        Fs.append(F + off)
        Os.append(np.full(len(F), i))
        off += len(V)
    return np.vstack(Vs), np.vstack(Fs), np.concatenate(Os)


def sphere(subdivisions, radius=1.0, centre=(0, 0, 0)):
    s = trimesh.creation.icosphere(subdivisions=subdivisions)
    return np.asarray(s.vertices) * radius + centre, np.asarray(s.faces)


def grid(g, lo, hi, height=lambda x, y: 0 * x):
    """A gridded square [lo, hi]^2 of g x g vertices, z = height(x, y)."""
    xs = np.linspace(lo, hi, g)
    gx, gy = np.meshgrid(xs, xs)
    V = np.c_[gx.ravel(), gy.ravel(), height(gx.ravel(), gy.ravel())]
    idx = np.arange(g * g).reshape(g, g)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    return V, np.r_[np.c_[a, b, c], np.c_[a, c, d]]


def chains(points, keys):
    """The segments chained by their end keys (no float compares)."""
    uniq, inv = np.unique(keys.reshape(-1, 3), axis=0, return_inverse=True)
    pts = np.zeros((len(uniq), 3))
    pts[inv.ravel()] = points.reshape(-1, 3)
    return chain(inv.reshape(-1, 2), pts)


def check_keys(points, keys):
    """Ends with one key have bit-identical points; every key ends two segments (closed curves)."""
    flat_k, flat_p = keys.reshape(-1, 3), points.reshape(-1, 3)
    uniq, inv, counts = np.unique(flat_k, axis=0, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    first = np.zeros(len(uniq), np.int64)
    first[inv[::-1]] = np.arange(len(inv))[::-1]
    np.testing.assert_array_equal(flat_p, flat_p[first[inv]])
    assert (keys[:, :, 0] < keys[:, :, 1]).all()
    return counts


def check_on_faces(V, F, points, faces, tol):
    """Every end lies on both faces of its segment: on their planes and inside them."""
    for side in (0, 1):
        T = V[F[faces[:, side]]]  # (k, 3, 3)
        n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
        area2 = np.linalg.norm(n, axis=1)
        n /= area2[:, None]
        for end in (0, 1):
            p = points[:, end]
            assert np.abs(np.einsum("ij,ij->i", p - T[:, 0], n)).max() <= tol
            for e in range(3):  # barycentric: the sub-triangle opposite each vertex is not negative
                a, b = T[:, (e + 1) % 3], T[:, (e + 2) % 3]
                w = np.einsum("ij,ij->i", np.cross(b - a, p - a), n) / area2
                assert w.min() >= -tol


def winding(V, F, points):
    """Generalized winding number of a closed mesh at points (van Oosterom-Strackee solid angles)."""
    T = V[F]  # (m, 3, 3)
    out = np.zeros(len(points))
    for i, p in enumerate(points):
        a, b, c = (T[:, k] - p for k in range(3))
        la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
        num = np.einsum("ij,ij->i", a, np.cross(b, c))
        den = la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", a, c) * lb + \
            np.einsum("ij,ij->i", b, c) * la
        out[i] = 2 * np.arctan2(num, den).sum() / (4 * np.pi)
    return out


def on_surface(V, F, p, tol=1e-12):
    """Whether point p lies on a face of (V, F)."""
    T = V[F]
    n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    area2 = np.linalg.norm(n, axis=1)
    n = n / area2[:, None]
    d = np.einsum("ij,ij->i", p - T[:, 0], n)
    w = [np.einsum("ij,ij->i", np.cross(T[:, (e + 2) % 3] - T[:, (e + 1) % 3], p - T[:, (e + 1) % 3]), n) / area2
         for e in range(3)]
    return bool(((np.abs(d) <= tol) & (np.min(w, axis=0) >= -tol)).any())


# ---------------------------------------------------------------------------
# triangle_intersections: curves with known answers

X0 = (1 + 1.2**2 - 0.8**2) / (2 * 1.2)  # the plane of the two spheres' circle
R0 = np.sqrt(1 - X0**2)


def two_spheres(sub):
    return combine(sphere(sub), sphere(sub, 0.8, (1.2, 0, 0)))


def test_two_spheres_meet_in_one_closed_loop_on_both_meshes():
    V, F, O = two_spheres(4)
    P, Fc, Ks, (zero, unresolved) = _kernels.triangle_intersections(V, F, O, stats=True)
    assert len(P) > 100 and unresolved == 0
    assert (O[Fc[:, 0]] == 0).all() and (O[Fc[:, 1]] == 1).all() and (Fc[:, 0] < Fc[:, 1]).all()
    assert (np.lexsort(Fc.T[::-1]) == np.arange(len(Fc))).all()  # rows sorted
    counts = check_keys(P, Ks)
    assert (counts == 2).all()
    loops = chains(P, Ks)
    assert len(loops.offsets) == 2 and loops.closed.tolist() == [True]
    assert len(loops.edge_index) == len(P)
    check_on_faces(V, F, P, Fc, 1e-12)
    # within mesh resolution (h^2 of the inscribed meshes) of the analytic circle
    h = np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1).max()
    Q = P.reshape(-1, 3)
    assert np.abs(Q[:, 0] - X0).max() < h * h
    assert np.abs(np.hypot(Q[:, 1], Q[:, 2]) - R0).max() < h * h


def test_two_spheres_loop_length_converges_as_h_squared():
    errors = []
    for sub in range(3, 7):
        P, _, Ks = _kernels.triangle_intersections(*two_spheres(sub))
        assert len(chains(P, Ks).offsets) == 2
        errors.append(2 * np.pi * R0 - np.linalg.norm(P[:, 1] - P[:, 0], axis=1).sum())
    errors = np.array(errors)
    assert (errors > 0).all()  # inscribed meshes: the loop is shorter
    ratios = errors[:-1] / errors[1:]
    assert ((ratios > 3.5) & (ratios < 4.6)).all(), ratios


def test_cylinder_through_tilted_plane_is_its_ellipse():
    cyl = trimesh.creation.cylinder(radius=0.5, height=3.0, sections=128)
    plane = grid(21, -1.5, 1.5, lambda x, y: 0.3 * x + 0.2 * y + 0.1)
    V, F, O = combine((cyl.vertices, cyl.faces), plane)
    P, Fc, Ks, (_, unresolved) = _kernels.triangle_intersections(V, F, O, stats=True)
    assert unresolved == 0
    loops = chains(P, Ks)
    assert loops.closed.tolist() == [True]
    Q = P.reshape(-1, 3)
    np.testing.assert_allclose(Q[:, 2], 0.3 * Q[:, 0] + 0.2 * Q[:, 1] + 0.1, atol=1e-9, rtol=0)
    radius = np.hypot(Q[:, 0], Q[:, 1])  # the inscribed 128-gon's radius lies in [r cos(pi/128), r]
    assert radius.min() >= 0.5 * np.cos(np.pi / 128) - 1e-12 and radius.max() <= 0.5 + 1e-12
    # the ellipse's length (numerically) within the polygon's approximation
    t = np.linspace(0, 2 * np.pi, 20001)
    e = np.c_[0.5 * np.cos(t), 0.5 * np.sin(t), 0.3 * 0.5 * np.cos(t) + 0.2 * 0.5 * np.sin(t) + 0.1]
    ellipse = np.linalg.norm(np.diff(e, axis=0), axis=1).sum()
    length = np.linalg.norm(P[:, 1] - P[:, 0], axis=1).sum()
    assert 0 < ellipse - length < ellipse * (1 - np.cos(np.pi / 128)) * 1.5


def test_cube_corner_in_a_sphere_gives_three_arcs_meeting_on_its_edges():
    s = sphere(5)
    box = trimesh.creation.box(extents=(1, 1, 1))
    R = trimesh.transformations.rotation_matrix(0.3, [1, 2, 3])[:3, :3]
    BV = np.asarray(box.vertices) @ R.T
    corner = BV[np.argmin(BV @ np.ones(3))]
    BV = BV + (np.ones(3) / np.sqrt(3) * 0.8 - corner)  # that corner 0.2 inside the sphere
    V, F, O = combine(s, (BV, box.faces))
    P, Fc, Ks = _kernels.triangle_intersections(V, F, O)
    loops = chains(P, Ks)
    assert loops.closed.tolist() == [True]
    # each segment lies on one cube face; going round the loop the face changes three times
    cube = Fc[:, 1] - len(s[1])
    T = BV[box.faces[cube]]
    N = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    N /= np.linalg.norm(N, axis=1)[:, None]
    plane = np.unique(np.round(N, 9), axis=0, return_inverse=True)[1].ravel()
    assert plane.max() == 2
    order = plane[loops.edge_index]
    changes = np.flatnonzero(order != np.roll(order, 1))
    assert len(changes) == 3
    # where two arcs meet, the point lies on both cube planes: on the cube's edge
    for c in changes:
        p = loops.points[c]  # the point between segments c - 1 and c of the loop
        for seg in (loops.edge_index[c - 1], loops.edge_index[c]):
            t = BV[box.faces[cube[seg]]]
            n = np.cross(t[1] - t[0], t[2] - t[0])
            assert abs((p - t[0]) @ n) / np.linalg.norm(n) < 1e-12


def test_self_crossing_tube_gives_its_loop_only_with_self_intersections():
    r = 0.1
    V, F = meshes.figure_eight_tube(r)
    assert len(_kernels.triangle_intersections(V, F)[0]) == 0
    P, Fc, Ks, (_, unresolved) = _kernels.triangle_intersections(V, F, None, True, stats=True)
    assert unresolved == 0
    loops = chains(P, Ks)
    assert loops.closed.tolist() == [True]  # two tubes crossing 0.06 apart: one loop
    assert np.abs(P[..., :2]).max() < 2 * r  # at the crossing
    check_on_faces(V, F, P, Fc, 1e-12)
    assert not (F[Fc[:, 0]][:, :, None] == F[Fc[:, 1]][:, None, :]).any()  # the pairs share no vertex


def test_tree_given_or_not_the_same_segments():
    V, F, O = combine(sphere(4), sphere(3, 0.5, (0.3, 0.9, 0.2)), sphere(4, 0.8, (1.2, 0, 0)))
    want = _kernels.triangle_intersections(V, F, O)
    tree = _kernels.face_tree(V, F)
    assert tree.n_items == len(F) and tree.n_levels > 1
    got = _kernels.triangle_intersections(V, F, O, tree=tree)
    for a, b in zip(want, got):
        np.testing.assert_array_equal(a, b)
    assert (check_keys(want[0], want[2]) == 2).all()
    # a tree of another mesh is refused
    with pytest.raises(ValueError):
        _kernels.triangle_intersections(V[:-1], F[:-1], O[:-1], tree=tree)


def test_degenerate_faces_are_skipped():
    V, F, O = two_spheres(3)
    P, Fc, _ = _kernels.triangle_intersections(V, F, O)
    deg = np.zeros(len(F), bool)
    deg[Fc[0, 0]] = True
    P2, Fc2, _ = _kernels.triangle_intersections(V, F, O, degenerate=deg)
    assert len(P2) < len(P) and not np.isin(Fc[0, 0], Fc2).any()


# ---------------------------------------------------------------------------
# triangle_intersections: exact degeneracies


def test_a_curve_through_vertices_and_along_edges_is_one_loop():
    s = sphere(4)
    assert (s[0][:, 2] == 0).sum() >= 16  # the plane z = 0 holds vertices, and edges, of the sphere
    for flip in (False, True):
        GV, GF = grid(9, -1.7, 1.7)
        V, F, O = combine(s, (GV, GF[:, ::-1] if flip else GF))
        P, Fc, Ks, (zero, unresolved) = _kernels.triangle_intersections(V, F, O, stats=True)
        assert zero > 0 and unresolved == 0
        assert (check_keys(P, Ks) == 2).all()
        loops = chains(P, Ks)
        assert loops.closed.tolist() == [True]
        assert (P[..., 2] == 0).all()
        # the loop is the polygon of the sphere's section by z = 0, run once
        length = np.linalg.norm(P[:, 1] - P[:, 0], axis=1).sum()
        assert 2 * np.pi * 0.999 < length < 2 * np.pi


def test_cubes_touching_face_to_face_give_no_line():
    box = trimesh.creation.box(extents=(2, 2, 2))
    for top in (box.vertices + [0, 0, 2], box.vertices * [0.5, 0.5, 1] + [0.3, 0.2, 2],
                box.vertices * [2, 0.5, 1] + [0, 0.2, 2]):  # same size, smaller, overhanging
        V, F, O = combine((box.vertices, box.faces), (top, box.faces))
        P, _, _, (_, unresolved) = _kernels.triangle_intersections(V, F, O, stats=True)
        assert len(P) == 0 and unresolved == 0
    # pushed into it by a little: a real loop, round the smaller one
    V, F, O = combine((box.vertices, box.faces), (box.vertices * [0.5, 0.5, 1] + [0.3, 0.2, 1.9], box.faces))
    P, _, Ks = _kernels.triangle_intersections(V, F, O)
    assert chains(P, Ks).closed.tolist() == [True]
    assert np.linalg.norm(P[:, 1] - P[:, 0], axis=1).sum() == pytest.approx(4.0)


SQUARE = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float64)
SQUARE_F = np.array([[0, 1, 2], [0, 2, 3]])


@pytest.mark.parametrize("offset", [(0, 0, 0), (0.5, 0.3, 0), (0.5, 0.5, 0), (1, 0, 0)])
@pytest.mark.parametrize("flip", [False, True])
def test_coplanar_overlapping_faces_give_no_segment(offset, flip):
    other = (SQUARE + offset, SQUARE_F[:, ::-1] if flip else SQUARE_F)
    V, F, O = combine((SQUARE, SQUARE_F), other)
    P, _, _, (_, unresolved) = _kernels.triangle_intersections(V, F, O, stats=True)
    assert len(P) == 0 and unresolved == 0


def test_a_vertex_on_the_other_plane():
    t1 = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0]], np.float64)
    touch = np.array([[0.5, 0.5, 0], [0.5, 0.5, 1], [1.0, 0.2, 1]])  # one vertex on t1, the rest above
    cross = np.array([[0.5, 0.5, 0], [0.5, 0.5, 1], [1.0, 0.2, -1]])  # one on it, the others either side
    for tri, want in ((touch, 0), (touch[:, ::-1] * [1, 1, -1], 0), (cross, 1)):
        for order in ([0, 1, 2], [2, 1, 0]):
            V, F, O = combine((t1, [order]), (tri, [[0, 1, 2]]))
            P, _, Ks = _kernels.triangle_intersections(V, F, O)
            assert len(P) == want
    V, F, O = combine((t1, [[0, 1, 2]]), (cross, [[0, 1, 2]]))
    P, _, Ks = _kernels.triangle_intersections(V, F, O)
    # vertex 5 alone below (vertex 3, on the plane, counts as above): from where edge (3, 5) crosses
    # face 0 (at vertex 3 itself, exactly) to where edge (4, 5) does
    np.testing.assert_array_equal(sorted(P[0].tolist()), [[0.5, 0.5, 0.0], [0.75, 0.35, 0.0]])
    assert sorted(map(tuple, Ks[0].tolist())) == [(3, 5, 0), (4, 5, 0)]


def test_edge_through_edge_exactly():
    # two squares crossing at right angles, the diagonal edge of one through the other's
    A = (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float64), [[0, 1, 2], [0, 2, 3]])
    B = (np.array([[-1, -1, -1], [1, 1, -1], [1, 1, 1], [-1, -1, 1]], np.float64), [[0, 1, 2], [0, 2, 3]])
    V, F, O = combine(A, B)
    P, Fc, Ks, (_, unresolved) = _kernels.triangle_intersections(V, F, O, stats=True)
    assert unresolved == 0
    loops = chains(P, Ks)
    assert len(loops.offsets) == 2 and not loops.closed[0]  # one open chain, from (-1, -1) to (1, 1)
    ends = loops.points[[0, -1]]
    np.testing.assert_array_equal(sorted(ends.tolist()), [[-1, -1, 0], [1, 1, 0]])
    assert np.linalg.norm(P[:, 1] - P[:, 0], axis=1).sum() == pytest.approx(2 * np.sqrt(2))


# ---------------------------------------------------------------------------
# segment_pierces


def test_segment_through_a_sphere_pierces_it_twice_at_the_analytic_t():
    V, F = sphere(5)
    a = np.array([[-2.0, 0.1, 0.05], [0.0, 0.0, 0.0], [-2.0, 3.0, 0.0]])
    b = np.array([[2.0, 0.1, 0.05], [0.0, 0.0, 2.0], [2.0, 3.0, 0.0]])
    seg, t, face = _kernels.segment_pierces(V, F, a, b)
    assert seg.tolist() == [0, 0, 1]
    # |a + t (b - a)| = 1: t = 1/2 -+ sqrt(1 - y^2 - z^2) / 4 for the first, 1/2 for the second
    d = np.sqrt(1 - 0.1**2 - 0.05**2) / 4
    h = np.linalg.norm(V[F[:, 0]] - V[F[:, 1]], axis=1).max()
    np.testing.assert_allclose(t, [0.5 - d, 0.5 + d, 0.5], atol=h * h)
    assert t[0] < t[1]
    # the points lie on their faces
    p = a[seg] + t[:, None] * (b[seg] - a[seg])
    T = V[F[face]]
    n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    assert np.abs(np.einsum("ij,ij->i", p - T[:, 0], n / np.linalg.norm(n, axis=1)[:, None])).max() < 1e-12


def test_segment_along_a_mesh_edge_pierces_nothing():
    V, F = sphere(3)
    tm = trimesh.Trimesh(V, F, process=False)
    edges = tm.edges_unique[:50]
    own = np.array([np.flatnonzero((np.isin(F, e).sum(1) == 2)) for e in edges])
    assert own.shape == (50, 2)
    for o in (own, None):  # (without own: every face there holds an end, on its plane: not pierced)
        seg, t, face = _kernels.segment_pierces(V, F, V[edges[:, 0]], V[edges[:, 1]], o)
        assert len(seg) == 0


def test_segment_lying_on_a_face_is_not_pierced_by_its_neighbours():
    V, F = sphere(3)
    T = V[F]
    # across each face, from a point of one edge to a point of another (a silhouette's shape)
    a = 0.3 * T[:, 0] + 0.7 * T[:, 1]
    b = 0.6 * T[:, 1] + 0.4 * T[:, 2]
    own = np.c_[np.arange(len(F)), np.full(len(F), -1)]
    seg, t, face = _kernels.segment_pierces(V, F, a, b, own)
    assert len(seg) == 0


def octahedron():
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], np.float64)
    F = []
    for x in (0, 1):
        for y in (2, 3):
            for z in (4, 5):
                tri = [x, y, z]
                n = np.cross(V[y] - V[x], V[z] - V[x])
                F.append(tri if n @ (V[x] + V[y] + V[z]) > 0 else tri[::-1])
    return V, np.array(F)


def test_segment_through_a_shared_edge_or_vertex_pierces_once():
    V, F = octahedron()
    a = np.zeros((6, 3))
    b = np.array([[1, 1, 0], [2, 0, 0], [0, 0, -3], [0.5, 0.5, 2], [1, -1, 0.0], [-1, 0, 1]])
    seg, t, face = _kernels.segment_pierces(V, F, a, b)
    assert np.bincount(seg, minlength=6).tolist() == [1] * 6
    np.testing.assert_allclose(t, [0.5, 0.5, 1 / 3, 1 / 3, 0.5, 0.5])
    # from outside to outside through a vertex, or grazing one: even
    a2 = np.array([[2, 0, -1], [1, 0, 1], [2, 2, 0]], np.float64)
    b2 = np.array([[0, 0, 1], [1, 0, -1], [-2, -2, 0]], np.float64)
    seg, t, face = _kernels.segment_pierces(V, F, a2, b2)
    counts = np.bincount(seg, minlength=3)
    assert (counts % 2 == 0).all() and counts[2] == 2


def test_tree_reused_gives_the_same_pierces():
    V, F = sphere(4)
    rng = np.random.default_rng(1)
    a, b = rng.uniform(-1.5, 1.5, (500, 3)), rng.uniform(-1.5, 1.5, (500, 3))
    tree = _kernels.face_tree(V, F)
    want = _kernels.segment_pierces(V, F, a, b)
    got = _kernels.segment_pierces(V, F, a, b, tree=tree)
    for x, y in zip(want, got):
        np.testing.assert_array_equal(x, y)
    seg, t, face = got
    assert ((t > 0) & (t < 1)).all()
    assert (np.lexsort((t, seg)) == np.arange(len(seg))).all()
    inside = np.linalg.norm(a, axis=1) < 0.99, np.linalg.norm(b, axis=1) < 0.99
    far = np.abs(np.linalg.norm(a, axis=1) - 1) > 0.01, np.abs(np.linalg.norm(b, axis=1) - 1) > 0.01
    sure = far[0] & far[1]
    counts = np.bincount(seg, minlength=500)
    np.testing.assert_array_equal(counts[sure] % 2, (inside[0] ^ inside[1])[sure])


def test_many_segments_in_one_call_or_in_chunks_give_the_same_pierces():
    # (8192 segments and more are walked in the Morton order of their midpoints, then put back)
    V, F = sphere(4)
    rng = np.random.default_rng(2)
    a = rng.uniform(-1.2, 1.2, (30000, 3))
    b = a + rng.normal(0, 0.3, a.shape)
    a[7] = np.nan  # (skipped, wherever it falls in the order)
    tree = _kernels.face_tree(V, F)
    seg, t, face = _kernels.segment_pierces(V, F, a, b, tree=tree)
    assert len(seg) > 1000
    parts = [_kernels.segment_pierces(V, F, a[i:i + 5000], b[i:i + 5000], tree=tree) for i in range(0, 30000, 5000)]
    np.testing.assert_array_equal(seg, np.concatenate([p[0] + i * 5000 for i, p in enumerate(parts)]))
    np.testing.assert_array_equal(t, np.concatenate([p[1] for p in parts]))
    np.testing.assert_array_equal(face, np.concatenate([p[2] for p in parts]))


CLOSED = {"cube": (np.asarray(trimesh.creation.box(extents=(2, 2, 2)).vertices),
                   np.asarray(trimesh.creation.box(extents=(2, 2, 2)).faces)),
          "octahedron": octahedron()}
half = st.integers(-4, 4).map(lambda v: v / 2.0)
point = st.tuples(half, half, half)


@settings(deadline=None)
@given(mesh=st.sampled_from(sorted(CLOSED)), ends=st.lists(st.tuples(point, point), min_size=1, max_size=8))
def test_property_pierce_parity_is_inside_xor_inside(mesh, ends):
    """On a grid of halves the segments run through edges, vertices and face planes exactly; the
    perturbation must still count each crossing of the surface once."""
    V, F = CLOSED[mesh]
    a = np.array([e[0] for e in ends], np.float64)
    b = np.array([e[1] for e in ends], np.float64)
    keep = [not on_surface(V, F, p) and not on_surface(V, F, q) for p, q in zip(a, b)]
    a, b = a[keep], b[keep]
    if not len(a):
        return
    seg, t, face = _kernels.segment_pierces(V, F, a, b)
    counts = np.bincount(seg, minlength=len(a))
    inside_a, inside_b = np.round(winding(V, F, a)) == 1, np.round(winding(V, F, b)) == 1
    np.testing.assert_array_equal(counts % 2, inside_a ^ inside_b)
    assert ((t > 0) & (t < 1)).all()


@pytest.mark.parametrize("mesh", sorted(CLOSED))
def test_pierce_parity_for_every_segment_of_a_grid(mesh):
    """Every segment between two points of {-2, -1, 0, 1, 2}^3 off the surface: thousands run exactly
    through the mesh's edges and vertices, and each must cross the surface as often as it changes
    sides."""
    V, F = CLOSED[mesh]
    g = np.arange(-2, 3, dtype=np.float64)
    pts = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    pts = pts[[not on_surface(V, F, p) for p in pts]]
    i, j = np.triu_indices(len(pts), 1)
    a, b = pts[i], pts[j]
    seg, t, face = _kernels.segment_pierces(V, F, a, b)
    inside = np.round(winding(V, F, pts)) == 1
    np.testing.assert_array_equal(np.bincount(seg, minlength=len(a)) % 2, inside[i] ^ inside[j])
    # (small integers: these float determinants are exact) the segments through an edge or a vertex
    E = np.unique(np.sort(np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1), axis=0)
    c, d = V[E[:, 0]], V[E[:, 1]]
    det = np.einsum("kij,kij->ki", (a[:, None] - d[None]),
                    np.cross(b[:, None] - d[None], c[None] - d[None]))
    ab = b - a
    touches = 0
    for e in range(len(E)):  # segment and edge lines coplanar, and the two segments meet
        u = c[e] - a
        w = d[e] - c[e]
        n = np.cross(ab, w)
        nn = (n * n).sum(1)
        ok = (det[:, e] == 0) & (nn > 0)
        s_ = np.einsum("ij,ij->i", np.cross(u, w), n) / np.where(nn > 0, nn, 1)
        r_ = np.einsum("ij,ij->i", np.cross(u, ab), n) / np.where(nn > 0, nn, 1)
        touches += (ok & (s_ > 0) & (s_ < 1) & (r_ >= 0) & (r_ <= 1)).sum()
    assert touches > 500


# ---------------------------------------------------------------------------
# a peer: VTK's vtkIntersectionPolyDataFilter


def test_vtk_intersection_lines_agree():
    pv = pytest.importorskip("pyvista")
    A, B = sphere(4), sphere(4, 0.8, (1.2, 0, 0))
    ours = _kernels.triangle_intersections(*combine(A, B))[0].reshape(-1, 3)
    lines, _, _ = pv.PolyData.from_regular_faces(*A).intersection(pv.PolyData.from_regular_faces(*B),
                                                                   split_first=False, split_second=False)
    theirs = np.asarray(lines.points, np.float64)
    assert lines.n_cells > 100
    from scipy.spatial import cKDTree

    hausdorff = max(cKDTree(theirs).query(ours)[0].max(), cKDTree(ours).query(theirs)[0].max())
    assert hausdorff < 1e-5  # (VTK's points are float32)
