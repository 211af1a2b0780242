"""Contours (``silhouette_edges``, ``smooth_contours``) against geometry
with known answers: spheres, tori, cylinders, cubes; their convergence to
the smooth contour; their consistency under mesh relabelling and winding
repair; closed loops on closed meshes (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

import linegeo
from linegeo import Camera, Kind
from linegeo.contours import front_facing

import meshes

SIZE = (320, 240)
#: a generic unit view direction (no symmetry of the test meshes)
GENERIC = np.array([0.62, -0.41, 0.67]) / np.linalg.norm([0.62, -0.41, 0.67])


def edge_set(edges):
    return {tuple(map(int, p)) for p in edges.pairs}


def vertex_degrees(pairs, n):
    return np.bincount(np.asarray(pairs).ravel(), minlength=n)


def same_cycle(a, b):
    """Whether two lists are the same cycle, up to rotation and direction."""
    if len(a) != len(b) or set(a) != set(b):
        return False
    k = a.index(b[0])
    a = a[k:] + a[:k]
    return a == b or [a[0]] + a[:0:-1] == b


def mean_edge_length(model):
    E = model.edges
    return float(np.linalg.norm(model.vertices[E[:, 0]] - model.vertices[E[:, 1]], axis=1).mean())


def max_edge_length(model):
    E = model.edges
    return float(np.linalg.norm(model.vertices[E[:, 0]] - model.vertices[E[:, 1]], axis=1).max())


def distance_to_circle(P, centre, axis, radius):
    """Distance of points to the circle of ``radius`` around ``axis``
    (unit) through ``centre`` in the plane normal to ``axis``."""
    d = np.asarray(P) - centre
    a = d @ axis
    perp = np.linalg.norm(d - np.outer(a, axis), axis=1)
    return np.hypot(perp - radius, a)


def sphere_contour_circle(r, d):
    """Centre offset (towards the eye) and radius of the contour of a sphere
    of radius r seen from distance d (perspective)."""
    return r * r / d, r * math.sqrt(1 - r * r / (d * d))


# ------------------------------------------------------------ sphere


@pytest.mark.parametrize("subdivisions", [2, 3, 4])
@pytest.mark.parametrize("r, d", [(1.0, 3.0), (0.5, 4.0)])
def test_sphere_contour_is_one_closed_loop_near_the_analytic_circle(subdivisions, r, d):
    """Perspective view of a sphere of radius r from distance d, looking at
    its centre: the mesh contour is one closed loop; its vertices lie within
    one edge length of the analytic contour circle (centre r^2/d from the
    sphere centre towards the eye, radius r sqrt(1 - r^2/d^2)); its image
    is a circle of radius f tan(asin(r/d)) around the image centre, up to
    the second-order deficit of vertices one edge length off the circle."""
    V, F = meshes.icosphere(subdivisions)
    centre = np.array([0.3, -0.2, 0.1])
    model = linegeo.load((V * r + centre, F))
    eye = centre + d * GENERIC
    cam = Camera.look_at(eye, centre, (0, 0, 1), fov=40.0, size=SIZE)
    edges = linegeo.silhouette_edges(model, cam)
    assert len(edges) > 0 and np.all(edges.kinds == Kind.SILHOUETTE)
    loops = linegeo.chain(edges)
    assert len(loops) == 1 and bool(loops.closed[0])
    assert loops.counts()[0] == len(edges)  # a simple cycle through every edge

    h = max_edge_length(model)
    offset, rho = sphere_contour_circle(r, d)
    P = model.vertices[loops.point_ids]
    dist = distance_to_circle(P, centre + offset * GENERIC, GENERIC, rho)
    assert dist.max() < h

    # image: a circle around the centre; every point of the sphere lies in
    # the cone of half-angle asin(r/d), and a point of the sphere at angle
    # eps from the contour (seen from the sphere centre) is at most
    # alpha(theta0) - alpha(theta0 +- eps) inside it.
    px, _ = cam.project(P)
    rad_px = np.linalg.norm(px - [SIZE[0] / 2, SIZE[1] / 2], axis=1)
    R_px = cam.focal * math.tan(math.asin(r / d))
    theta0 = math.acos(r / d)
    eps = 2 * math.asin(min(1.0, h / (2 * r)))

    def alpha(theta):
        return math.atan2(r * math.sin(theta), d - r * math.cos(theta))

    lo = cam.focal * math.tan(min(alpha(theta0 - eps), alpha(theta0 + eps)))
    assert rad_px.max() <= R_px * (1 + 1e-12)
    assert rad_px.min() >= lo * (1 - 1e-12)
    assert R_px - lo < 0.1 * R_px  # the bound is tight enough to mean something


def _convergence(builds, eye_dir, d=3.0):
    """Mean edge length and max distances of mesh-contour vertices and
    smooth-contour points to the analytic contour circle of the unit sphere."""
    offset, rho = sphere_contour_circle(1.0, d)
    h, e_mesh, e_smooth, e_smooth_mean = [], [], [], []
    for V, F in builds:
        model = linegeo.load((V, F))
        cam = Camera.look_at(d * eye_dir, (0, 0, 0), (0, 0, 1), fov=40.0, size=SIZE)
        edges = linegeo.silhouette_edges(model, cam)
        sc = linegeo.smooth_contours(model, cam)
        on_circle = lambda P: distance_to_circle(P, offset * eye_dir, eye_dir, rho)  # noqa: E731
        h.append(mean_edge_length(model))
        e_mesh.append(on_circle(model.vertices[np.unique(edges.pairs)]).max())
        ds = on_circle(sc.points)
        e_smooth.append(ds.max())
        e_smooth_mean.append(ds.mean())
    slope = lambda e: float(np.polyfit(np.log(h), np.log(e), 1)[0])  # noqa: E731
    return h, e_mesh, e_smooth, e_smooth_mean, slope


def test_contour_convergence_on_icospheres():
    """Icospheres of 2 to 5 subdivisions, generic eye: the mesh contour's
    error (max distance of its vertices to the analytic contour circle)
    shrinks linearly with the edge length (log-log slope about 1), the
    interpolated contour's quadratically (slope about 2: Max's vertex
    normals are exact on a mesh inscribed in a sphere, so only the linear
    interpolation of g along the edges is left), and it is far smaller at
    every resolution."""
    builds = [meshes.icosphere(s) for s in (2, 3, 4, 5)]
    h, e_mesh, e_smooth, e_mean, slope = _convergence(builds, GENERIC)
    assert slope(e_mesh) > 0.7, (h, e_mesh)
    assert slope(e_mesh) < 1.3, (h, e_mesh)  # and no better than linear
    assert slope(e_smooth) > 1.6, (h, e_smooth)
    assert all(s < 0.2 * m for s, m in zip(e_smooth, e_mesh)), (e_smooth, e_mesh)
    # the normals are exact up to rounding on these inscribed meshes
    for V, F in builds:
        n = linegeo.load((V, F)).vertex_normals
        r = V / np.linalg.norm(V, axis=1, keepdims=True)
        assert np.arccos(np.clip(np.einsum("ij,ij->i", n, r), -1, 1)).max() < 1e-6


def test_smooth_contour_converges_quadratically_on_a_regular_sphere():
    """Latitude-longitude spheres (each quad cut along the same diagonal, a
    regular grid away from the poles), 12 x 6 to 96 x 48, eye such that the contour stays 40
    degrees away from the poles: the mesh contour's max error shrinks
    linearly, the interpolated contour's quadratically."""
    u = np.array([0.4, -0.25, 0.88])
    u /= np.linalg.norm(u)
    builds = [meshes.uv_sphere(1.0, 12 * 2**k, 6 * 2**k) for k in range(4)]
    h, e_mesh, e_smooth, _, slope = _convergence(builds, u)
    assert 0.7 < slope(e_mesh) < 1.3, (h, e_mesh)
    assert slope(e_smooth) > 1.6, (h, e_smooth)


def test_smooth_contour_points_are_the_zero_crossings_of_g():
    """Definition: every point lies on its mesh edge, where the linear
    interpolation of g = n_v . (eye - v) (vertex normals with Max's weights) is
    zero; every face where g changes sign has one segment, joining the
    crossings on two of its own edges; on a closed mesh every crossing is
    in exactly two segments (closed loops)."""
    V, F = meshes.noisy_icosphere(3, sigma=0.03, seed=4)
    model = linegeo.load((V, F))
    eye = 2.5 * GENERIC
    cam = Camera.look_at(eye, (0, 0, 0), size=SIZE)
    sc = linegeo.smooth_contours(model, cam)
    assert len(sc) > 10
    # independent vertex normals with Max's (1999) weights
    Vm, Fm = model.vertices, model.faces
    n = np.zeros_like(Vm)
    for j in range(3):
        a = Vm[Fm[:, (j + 1) % 3]] - Vm[Fm[:, j]]
        b = Vm[Fm[:, (j + 2) % 3]] - Vm[Fm[:, j]]
        w = (a * a).sum(1) * (b * b).sum(1)
        np.add.at(n, Fm[:, j], np.cross(a, b) / w[:, None])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    g = np.einsum("ij,ij->i", n, eye - Vm)
    E = model.edges[sc.point_edges]
    a, b = Vm[E[:, 0]], Vm[E[:, 1]]
    ab = b - a
    t = np.einsum("ij,ij->i", sc.points - a, ab) / np.einsum("ij,ij->i", ab, ab)
    np.testing.assert_allclose(a + t[:, None] * ab, sc.points, atol=1e-12)  # on the edge line
    assert np.all((t >= -1e-12) & (t <= 1 + 1e-12))  # between its ends
    np.testing.assert_allclose(g[E[:, 0]] + t * (g[E[:, 1]] - g[E[:, 0]]), 0.0, atol=1e-10)
    assert np.all((g[E[:, 0]] >= 0) != (g[E[:, 1]] >= 0))
    # faces where g changes sign: exactly those with a segment, once each
    s = g[Fm] >= 0
    crossed = np.flatnonzero(s.any(axis=1) & ~s.all(axis=1))
    np.testing.assert_array_equal(np.sort(sc.faces), crossed)
    for (p, q), f in zip(sc.pairs, sc.faces):
        fe = set(map(int, model.topology.face_edges[f]))
        assert int(sc.point_edges[p]) in fe and int(sc.point_edges[q]) in fe and p != q
    assert np.all(vertex_degrees(sc.pairs, len(sc.points)) == 2)
    np.testing.assert_allclose(sc.lengths(), np.linalg.norm(sc.points[sc.pairs[:, 1]] - sc.points[sc.pairs[:, 0]], axis=1))


def test_smooth_contour_on_a_sphere_lies_in_the_contour_plane():
    """With exactly radial normals g(v) = v . eye - 1 is linear in space, so
    the interpolated contour would lie exactly in the plane p . eye = 1 on
    the mesh's chords; icosphere normals are nearly radial: the points are
    within a small fraction of an edge length of that plane, and inside the
    sphere (on chords)."""
    V, F = meshes.icosphere(4)
    model = linegeo.load((V, F))
    eye = 3.0 * GENERIC
    sc = linegeo.smooth_contours(model, Camera.look_at(eye, (0, 0, 0), size=SIZE))
    h = mean_edge_length(model)
    assert np.abs(sc.points @ eye - 1.0).max() / np.linalg.norm(eye) < 0.1 * h
    assert np.linalg.norm(sc.points, axis=1).max() <= 1.0 + 1e-12


def test_no_contour_from_inside_a_closed_sphere():
    """Every face of a closed sphere faces away from an eye inside it."""
    model = linegeo.load(meshes.icosphere(3))
    for eye, target in [((0.1, 0.2, 0.3), (1, 0, 0)), ((0, 0, 0), (0, 1, 0)), ((0.5, -0.4, 0.2), (0, 0, 0))]:
        cam = Camera.look_at(eye, target, size=SIZE)
        assert len(linegeo.silhouette_edges(model, cam)) == 0
        assert len(linegeo.smooth_contours(model, cam)) == 0
        assert len(linegeo.draw(model, cam)) == 0


# ------------------------------------------------------------ torus


def test_torus_seen_along_its_axis_has_two_full_visible_circles():
    """Orthographic view along the axis of a torus (tube centre radius R,
    tube radius r): the contour is the outer and inner equators, two closed
    circles of radius R + r and R - r in z = 0, both entirely visible.  Their
    drawn length is the perimeter of the two n-gons, in pixels."""
    R, r, n = 1.0, 0.35, 48
    model = linegeo.load(meshes.torus(R, r, n_major=n, n_minor=24))
    for eye, up in [((0, 0, 5), (0, 1, 0)), ((0, 0, -5), (1, 0, 0))]:
        cam = Camera.ortho(eye, (0, 0, 0), up, height=3.0, size=SIZE)
        edges = linegeo.silhouette_edges(model, cam)
        loops = linegeo.chain(edges)
        assert len(loops) == 2 and loops.closed.all()
        radii = sorted(np.linalg.norm(loop[:, :2], axis=1).mean() for loop in loops)
        for loop in loops:
            rho = np.linalg.norm(loop[:, :2], axis=1)
            assert np.ptp(rho) < 1e-12 and np.abs(loop[:, 2]).max() < 1e-12
            assert len(loop) == n
        np.testing.assert_allclose(radii, [R - r, R + r], atol=1e-12)
        d = linegeo.draw(model, cam)
        assert set(d.kinds.tolist()) == {int(Kind.SILHOUETTE)}  # 7.5 and 15 degree dihedrals: no creases
        assert np.all(d.qi == 0)
        perimeter = 2 * n * math.sin(math.pi / n) * ((R + r) + (R - r)) * cam.focal
        assert d.lengths().sum() == pytest.approx(perimeter, rel=1e-9)
        assert d.summary()["silhouette"]["hidden_px"] == 0


@pytest.mark.parametrize("ortho", [False, True])
def test_torus_oblique_view_hides_part_of_the_inner_contour(ortho):
    """From 35 degrees above the torus's plane the outer contour (the
    outline) is all visible and parts of the inner contour are hidden; the
    dense oracle agrees with every piece's visibility."""
    import oracle

    model = linegeo.load(meshes.torus())
    el, az = math.radians(35), math.radians(20)
    v = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    cam = (Camera.ortho(5 * v, (0, 0, 0), height=3.0, size=SIZE) if ortho
           else Camera.look_at(5 * v, (0, 0, 0), fov=40.0, size=SIZE))
    d = linegeo.draw(model, cam)
    rho = np.linalg.norm(d.points[:, :2], axis=1)
    outer = np.array([rho[d.offsets[i]:d.offsets[i + 1]].min() > 1.0 for i in range(len(d))])
    assert outer.any() and (~outer).any()
    assert np.all(d.qi[outer] == 0)
    inner_len = d.lengths()[~outer]
    hidden = inner_len[d.qi[~outer] > 0].sum()
    assert 0.05 * inner_len.sum() < hidden < 0.95 * inner_len.sum()
    verdict = oracle.disagreement(model, d)
    assert verdict.fraction <= 1e-3, verdict.fraction
    # the oracle's own samples see hidden inner contour too
    assert (verdict.oracle_qi[~outer[verdict.piece]] > 0).any()


# ------------------------------------------------------------ cylinder


@pytest.mark.parametrize("view", ["ortho", "perspective from far"])
def test_capped_cylinder_side_view_two_straight_lines_and_cap_rims(view):
    """Side view of a closed cylinder (axis z, radius 1, height 2, 32
    facets, 8 stacks), eye level with its middle: the caps are edge-on
    (orthographic) or face away (perspective at mid height), so the contour
    is two straight vertical lines (where the side facets turn from front
    to back) plus the front halves of the two cap rims.  The lines' points
    are collinear in the image, at the analytic distance from the axis's
    image."""
    sections, stacks = 32, 8
    model = linegeo.load(meshes.capped_cylinder(1.0, 2.0, sections, stacks))
    v = np.array([1.0, 0.26, 0.0]) / np.linalg.norm([1.0, 0.26, 0.0])
    if view == "ortho":
        cam = Camera.ortho(5 * v, (0, 0, 0), (0, 0, 1), height=3.0, size=SIZE)
    else:
        cam = Camera.look_at(60 * v, (0, 0, 0), (0, 0, 1), fov=3.0, size=SIZE)
    edges = linegeo.silhouette_edges(model, cam)
    P = model.vertices[edges.pairs]
    vertical = np.all(np.abs(P[:, 0, :2] - P[:, 1, :2]) < 1e-12, axis=1)
    rim = np.all(np.abs(np.abs(P[:, :, 2]) - 1.0) < 1e-12, axis=1) & ~vertical
    assert np.all(vertical | rim)
    assert vertical.sum() == 2 * stacks
    lines = linegeo.chain(edges.pairs[vertical], model.vertices)
    assert len(lines) == 2 and not lines.closed.any()
    for line in lines:
        assert len(line) == stacks + 1
        px, _ = cam.project(line)
        centred = px - px.mean(axis=0)
        sv = np.linalg.svd(centred, compute_uv=False)
        assert sv[1] < 1e-9 * sv[0]  # collinear in the image
        # at distance r cos(pi/n) .. r from the axis, seen across the view
        side = abs((line[0, :2] @ np.array([-v[1], v[0]])))
        assert math.cos(math.pi / sections) - 1e-12 <= side <= 1 + 1e-12
    # the rims: the front halves (half the sections on each cap)
    for z in (-1.0, 1.0):
        on = rim & (P[:, 0, 2] == z)
        assert on.sum() == sections // 2
        mid = P[on].mean(axis=1)
        assert np.all(mid[:, :2] @ v[:2] > 0)
    loops = linegeo.chain(edges)
    assert len(loops) == 1 and loops.closed[0]


# ------------------------------------------------------------ cube


@pytest.mark.parametrize("ortho", [False, True])
@pytest.mark.parametrize("eye", [(3.1, -2.2, 1.7), (-2.0, -3.3, -2.6), (1.9, 2.7, -3.4)])
def test_cube_generic_view_contour_is_its_image_hexagon(eye, ortho):
    """Seen generically (three faces visible), a cube's contour is six
    edges in one closed loop, through the six corners other than the
    nearest and the farthest, and in the image it is the convex hull of the
    eight projected corners, in hull order."""
    model = linegeo.load(meshes.unit_cube())
    cam = (Camera.ortho(eye, (0, 0, 0), height=3.0, size=SIZE) if ortho
           else Camera.look_at(eye, (0, 0, 0), fov=40.0, size=SIZE))
    edges = linegeo.silhouette_edges(model, cam)
    assert len(edges) == 6
    loops = linegeo.chain(edges)
    assert len(loops) == 1 and loops.closed[0] and loops.counts()[0] == 6
    V = model.vertices
    e = np.asarray(eye, np.float64)
    depth = (V - e) @ (-e / np.linalg.norm(e))
    excluded = {int(np.argmin(depth)), int(np.argmax(depth))}
    assert set(map(int, loops.point_ids)) == set(range(8)) - excluded
    px, _ = cam.project(V)
    hull = ConvexHull(px).vertices.tolist()  # counter-clockwise
    assert set(hull) == set(map(int, loops.point_ids))
    assert same_cycle(loops.point_ids.tolist(), hull)


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("sign", [-1.0, 1.0])
def test_cube_face_on_orthographic_contour_is_a_square(axis, sign):
    """Orthographic, face on: the four side faces are edge-on (count as back
    facing), so the contour is the front face's four edges, a square."""
    model = linegeo.load(meshes.unit_cube())
    eye = np.zeros(3)
    eye[axis] = 5 * sign
    up = (0, 0, 1) if axis != 2 else (0, 1, 0)
    cam = Camera.ortho(eye, (0, 0, 0), up, height=3.0, size=SIZE)
    edges = linegeo.silhouette_edges(model, cam)
    assert len(edges) == 4
    loops = linegeo.chain(edges)
    assert len(loops) == 1 and loops.closed[0] and loops.counts()[0] == 4
    P = model.vertices[loops.point_ids]
    np.testing.assert_allclose(P[:, axis], 0.5 * sign)  # the front face
    px, _ = cam.project(P)
    side = np.linalg.norm(np.roll(px, -1, axis=0) - px, axis=1)
    np.testing.assert_allclose(side, cam.focal, rtol=1e-12)  # unit edges
    d = linegeo.draw(model, cam)
    assert np.all(d.qi[d.kinds == Kind.SILHOUETTE] == 0)


# ------------------------------------------------------------ consistency


@pytest.mark.parametrize("ortho", [False, True])
def test_inconsistent_winding_gives_the_same_contours(ortho):
    """A sphere with a random third of its faces flipped is repaired by
    ``load``: its contours and its drawing are those of the original."""
    V, F = meshes.noisy_icosphere(3, sigma=0.02, seed=3)
    rng = np.random.default_rng(5)
    bad = meshes.flipped(F, rng.choice(len(F), len(F) // 3, replace=False))
    good_model, bad_model = linegeo.load((V, F)), linegeo.load((V, bad))
    assert bad_model.report.flipped_faces > 0
    eye = 3.0 * GENERIC
    cam = Camera.ortho(eye, (0, 0, 0), height=3.0, size=SIZE) if ortho else Camera.look_at(eye, (0, 0, 0), size=SIZE)
    ours = edge_set(linegeo.silhouette_edges(bad_model, cam))
    assert ours and ours == edge_set(linegeo.silhouette_edges(good_model, cam))
    a, b = linegeo.draw(good_model, cam).summary(), linegeo.draw(bad_model, cam).summary()
    assert a.keys() == b.keys() and "silhouette" in a
    for kind in a:
        assert a[kind] == pytest.approx(b[kind], rel=1e-9), kind


@pytest.mark.parametrize("mesh", ["noisy sphere", "open cylinder"])
def test_first_and_later_views_give_the_same_contours(mesh):
    """A model's first view streams its int64 edge faces; later views an
    int32 table of the two-face edges (on a closed mesh, of all edges):
    the contours of one camera are the same whichever path runs, and equal
    the definition (an edge whose two faces differ in facing)."""
    build = {"noisy sphere": lambda: meshes.noisy_icosphere(3, sigma=0.05), "open cylinder": meshes.open_cylinder}
    model = linegeo.load(build[mesh]())
    cams = [Camera.look_at(e, (0, 0, 0), fov=40.0, size=(320, 240)) for e in [(3, -1, 1), (-1, 2.5, -2)]]
    first = [linegeo.silhouette_edges(model, c).edge_ids for c in cams]
    later = [linegeo.silhouette_edges(model, c).edge_ids for c in cams]
    for c, a, b in zip(cams, first, later):
        np.testing.assert_array_equal(a, b)
        front = front_facing(model, c)
        t = model.topology
        two = t.edge_face_count == 2
        want = np.flatnonzero(two & (front[t.edge_faces[:, 0]] != front[np.maximum(t.edge_faces[:, 1], 0)]))
        np.testing.assert_array_equal(a[linegeo.silhouette_edges(model, c).kinds == Kind.SILHOUETTE], want)


def test_silhouette_invariant_to_face_order_and_vertex_numbering():
    """Shuffling the faces (and renumbering the vertices) of a mesh changes
    nothing about which edges, as pairs of positions, are contours."""
    V, F = meshes.noisy_icosphere(3, sigma=0.03, seed=8)
    rng = np.random.default_rng(9)
    perm = rng.permutation(len(V))
    inv = np.argsort(perm)
    V2, F2 = V[perm], inv[F][rng.permutation(len(F))]
    F2 = np.roll(F2, 1, axis=1)  # rotate each face's corners too
    m1, m2 = linegeo.load((V, F)), linegeo.load((V2, F2))
    for eye in (3 * GENERIC, (-2.0, 1.5, 0.4)):
        for cam in (Camera.look_at(eye, (0, 0, 0), size=SIZE), Camera.ortho(eye, (0, 0, 0), size=SIZE)):
            e1, e2 = linegeo.silhouette_edges(m1, cam), linegeo.silhouette_edges(m2, cam)
            assert len(e1) > 0
            assert meshes.position_pairs(m1.vertices, e1.pairs) == meshes.position_pairs(m2.vertices, e2.pairs)


def test_boundary_edges_reported_apart():
    """On an open mesh boundary edges come as Kind.BOUNDARY (all of them,
    whatever the view) when boundary=True, and not at all otherwise; the
    contour edges are interior edges."""
    V, F = meshes.with_holes(*meshes.noisy_icosphere(3, sigma=0.02, seed=1), n_holes=4, seed=2)
    model = linegeo.load((V, F))
    cam = Camera.look_at(3 * GENERIC, (0, 0, 0), size=SIZE)
    with_b = linegeo.silhouette_edges(model, cam)
    without = linegeo.silhouette_edges(model, cam, boundary=False)
    count = model.topology.edge_face_count
    b_ids = set(np.flatnonzero(count == 1).tolist())
    assert b_ids and set(with_b.edge_ids[with_b.has("boundary")].tolist()) == b_ids
    assert not without.has("boundary").any()
    assert set(without.edge_ids.tolist()) == set(with_b.edge_ids[with_b.has("silhouette")].tolist())
    assert np.all(count[without.edge_ids] == 2)


def test_front_facing_rule_matches_the_plane_test():
    """Every silhouette edge joins a face whose plane has the eye strictly
    on its front side and one that does not, recomputed here from the
    vertices (perspective) and the view direction (orthographic)."""
    V, F = meshes.noisy_icosphere(3, sigma=0.04, seed=6)
    model = linegeo.load((V, F))
    Vm, Fm = model.vertices, model.faces
    n = meshes.face_normals(Vm, Fm)
    for cam in (Camera.look_at(2.2 * GENERIC, (0, 0, 0), size=SIZE), Camera.ortho(2.2 * GENERIC, (0, 0, 0), size=SIZE)):
        if cam.perspective:
            s = np.einsum("ij,ij->i", n, cam.eye - Vm[Fm].mean(axis=1))
        else:
            s = -(n @ cam.forward)
        front = s > 1e-9
        assert not np.any(np.abs(s) <= 1e-9)  # a generic view: no near ties
        edges = linegeo.silhouette_edges(model, cam, boundary=False)
        f = model.topology.edge_faces
        want = np.flatnonzero(front[f[:, 0]] != front[f[:, 1]])
        np.testing.assert_array_equal(np.sort(edges.edge_ids), want)


NOISY = linegeo.load(meshes.noisy_icosphere(3, sigma=0.05, seed=21))

unit = st.floats(-1.0, 1.0, allow_nan=False)


@given(x=unit, y=unit, z=unit, dist=st.floats(1.3, 8.0), ortho=st.booleans(), fov=st.floats(10.0, 120.0))
def test_property_contours_of_a_closed_mesh_are_closed_loops(x, y, z, dist, ortho, fov):
    """Random cameras around a noisy (non-convex) closed sphere: every
    vertex of the contour edge set has even degree, so the contour splits
    into closed loops; smooth-contour crossings have degree two."""
    v = np.array([x, y, z])
    if np.linalg.norm(v) < 1e-3:
        v = np.array([0.3, 0.1, 0.9])
    eye = dist * v / np.linalg.norm(v)
    up = (0, 0, 1) if abs(eye[2]) < 0.95 * dist else (0, 1, 0)
    cam = (Camera.ortho(eye, (0, 0, 0), up, height=3.0, size=SIZE) if ortho
           else Camera.look_at(eye, (0, 0, 0), up, fov=fov, size=SIZE))
    edges = linegeo.silhouette_edges(NOISY, cam)
    assert len(edges) > 0
    assert np.all(vertex_degrees(edges.pairs, len(NOISY.vertices)) % 2 == 0)
    # so chaining leaves no loose end: every chain is closed or ends at a junction
    loops = linegeo.chain(edges)
    deg = vertex_degrees(edges.pairs, len(NOISY.vertices))
    for i in np.flatnonzero(~loops.closed):
        ids = loops.point_ids[loops.offsets[i]:loops.offsets[i + 1]]
        assert deg[ids[0]] >= 4 and deg[ids[-1]] >= 4
    sc = linegeo.smooth_contours(NOISY, cam)
    assert np.all(vertex_degrees(sc.pairs, len(sc.points)) == 2)
