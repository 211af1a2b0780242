"""``linegeo.feature_edges``: boundary, crease, material and non-manifold
edges checked against analytic geometry on primitives and against
independent computations on random meshes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import linegeo
from linegeo import Kind, LinegeoError

import meshes

# ------------------------------------------------------------------- cube


@pytest.mark.parametrize("angle", [1.0, 30.0, 45.5, 89.9, 90.0])
def test_cube_has_exactly_twelve_right_angle_creases_below_90(angle):
    """A triangulated unit cube: at any crease angle up to 90 degrees, the
    creases are exactly the 12 cube edges (length 1, dihedral 90, ridges)."""
    model = linegeo.load(meshes.unit_cube())
    edges = linegeo.feature_edges(model, crease_angle=angle)
    assert len(edges) == 12
    assert np.all(edges.kinds == Kind.CREASE)
    np.testing.assert_allclose(edges.dihedral, 90.0)
    np.testing.assert_allclose(edges.lengths(), 1.0)
    assert np.all(edges.convex)
    # every cube edge is axis-parallel: its endpoints differ in one coordinate
    p = edges.vertices[edges.pairs]
    assert np.all(np.count_nonzero(np.abs(p[:, 1] - p[:, 0]) > 1e-12, axis=1) == 1)


@pytest.mark.parametrize("angle", [90.1, 120.0, 180.0])
def test_cube_has_no_crease_above_90(angle):
    edges = linegeo.feature_edges(linegeo.load(meshes.unit_cube()), crease_angle=angle)
    assert len(edges) == 0


def test_cube_face_diagonals_are_never_creases():
    """The 6 face diagonals (length sqrt 2) are flat: never creases, their
    dihedral is 0 and they are not boundaries."""
    model = linegeo.load(meshes.unit_cube())
    t = model.topology
    lengths = np.linalg.norm(np.diff(model.vertices[t.edges], axis=1)[:, 0], axis=1)
    diagonals = np.flatnonzero(np.isclose(lengths, np.sqrt(2)))
    assert len(diagonals) == 6
    np.testing.assert_allclose(t.dihedral[diagonals], 0.0, atol=1e-6)
    for angle in (1.0, 10.0, 45.5, 89.9, 90.0):
        edges = linegeo.feature_edges(model, angle)
        assert not set(edges.edge_ids) & set(diagonals)
    assert not linegeo.feature_edges(model, 1.0, kinds=["boundary"]).pairs.size


def test_crease_angle_zero_takes_every_manifold_edge():
    """crease_angle 0 means 'angle >= 0': every two-face edge of the cube,
    flat diagonals included, is a crease."""
    edges = linegeo.feature_edges(linegeo.load(meshes.unit_cube()), 0.0)
    assert len(edges) == 18


def test_cube_creases_chain_to_total_length_twelve():
    """The 12 creases meet three at each corner, so they chain into 12
    single-edge polylines with total length 12."""
    lines = linegeo.chain(linegeo.feature_edges(linegeo.load(meshes.unit_cube()), 40.0))
    assert len(lines) == 12
    assert not lines.closed.any()
    assert lines.lengths().sum() == pytest.approx(12.0)


# ---------------------------------------------------------- open cylinder


@pytest.mark.parametrize("n, r", [(8, 1.0), (12, 0.5), (31, 2.0)])
def test_open_cylinder_has_two_closed_boundary_loops(n, r):
    """A tube without caps: its boundary is two closed loops (z = 0 and
    z = h), each of n edges, of length 2 n r sin(pi / n)."""
    V, F = meshes.open_cylinder(radius=r, height=1.5, n=n)
    edges = linegeo.feature_edges(linegeo.load((V, F)), crease_angle=179.0)
    assert np.all(edges.kinds == Kind.BOUNDARY) and len(edges) == 2 * n
    lines = linegeo.chain(edges)
    assert len(lines) == 2
    assert lines.closed.all()
    np.testing.assert_array_equal(lines.counts(), [n, n])
    np.testing.assert_allclose(lines.lengths(), 2 * n * r * np.sin(np.pi / n))
    for line in lines:
        assert np.ptp(line[:, 2]) == 0.0  # each loop is one ring
    np.testing.assert_allclose(sorted(line[0, 2] for line in lines), [0.0, 1.5])
    for line in lines:
        np.testing.assert_allclose(np.hypot(line[:, 0], line[:, 1]), r)


def test_open_cylinder_side_creases_follow_the_facet_angle():
    """The side facets of an n-gon tube meet at 360/n degrees: the n vertical
    edges are creases below that angle, none above."""
    n = 12
    model = linegeo.load(meshes.open_cylinder(n=n))
    below = linegeo.feature_edges(model, 360 / n - 0.5, kinds="crease")
    above = linegeo.feature_edges(model, 360 / n + 0.5, kinds="crease")
    assert len(below) == n and len(above) == 0
    np.testing.assert_allclose(below.dihedral, 360 / n)
    p = below.vertices[below.pairs]
    np.testing.assert_allclose(p[:, 0, :2], p[:, 1, :2])  # vertical
    assert np.all(below.convex)


# ------------------------------------------------------ material: sphere


@pytest.mark.parametrize("n_lon, n_lat", [(16, 8), (24, 12), (7, 6)])
def test_hemisphere_labels_give_one_material_loop_on_the_equator(n_lon, n_lat):
    """A UV sphere with an edge ring on z = 0, faces labelled by the sign of
    their centroid's z: the material edges are one closed loop of n_lon
    edges on the equator (z = 0, radius r), length 2 n r sin(pi / n)."""
    r = 1.5
    V, F = meshes.uv_sphere(r, n_lon, n_lat)
    labels = np.where(V[F].mean(axis=1)[:, 2] > 0, "north", "south")
    model = linegeo.load((V, F), labels=labels)
    assert sorted(model.label_names) == ["north", "south"]
    edges = linegeo.feature_edges(model, crease_angle=170.0)
    assert np.all(edges.kinds == Kind.MATERIAL) and len(edges) == n_lon
    lines = linegeo.chain(edges)
    assert len(lines) == 1 and lines.closed[0]
    pts = lines[0]
    assert len(pts) == n_lon
    np.testing.assert_allclose(pts[:, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.hypot(pts[:, 0], pts[:, 1]), r)
    assert lines.lengths()[0] == pytest.approx(2 * n_lon * r * np.sin(np.pi / n_lon))


# ------------------------------------------------- crease: two spheres


@pytest.mark.parametrize("d", [1.0, 0.6, 1.5])
def test_union_of_two_spheres_creases_on_the_intersection_circle(d):
    """Two unit spheres d apart, united with manifold3d: the creases (at an
    angle between the facets' own few degrees and the seam's) form one
    closed loop lying within the mesh resolution of the analytic circle
    x = d/2, radius sqrt(1 - d^2/4)."""
    segments = 48
    V, F = meshes.two_spheres(d, segments)
    model = linegeo.load((V, F))
    # the seam's normals differ by 2 asin(d/2); the facets of the spheres by
    # about 360/segments degrees (7.5): pick the angle halfway between
    seam = np.degrees(2 * np.arcsin(d / 2))
    facet = 360.0 / segments
    assert seam > 3 * facet
    angle = 0.5 * (seam + 1.5 * facet)
    edges = linegeo.feature_edges(model, angle)
    assert np.all(edges.kinds == Kind.CREASE) and len(edges) >= segments // 2
    assert np.all(edges.convex == False)  # noqa: E712 - the seam is a valley
    lines = linegeo.chain(edges)
    assert len(lines) == 1 and lines.closed[0]
    p = lines[0]
    radius = np.sqrt(1 - d * d / 4)
    h = 2 * np.pi / segments  # edge length of the spheres' facets
    tol = h * h  # a chord's sagitta is h^2 / 8; the crossing of two faceted surfaces a few times that
    assert np.abs(p[:, 0] - d / 2).max() < tol
    assert np.abs(np.hypot(p[:, 1], p[:, 2]) - radius).max() < tol
    # the loop goes once around the x axis
    phi = np.arctan2(p[:, 2], p[:, 1])
    turn = np.angle(np.exp(1j * (np.roll(phi, -1) - phi))).sum()
    assert abs(abs(turn) - 2 * np.pi) < 1e-6
    assert lines.lengths()[0] == pytest.approx(2 * np.pi * radius, rel=0.02)


# -------------------------------------------------------- non-manifold


def test_fin_has_exactly_one_nonmanifold_edge():
    """Three triangles on one edge: that edge (length 1 on the x axis) is
    the only non-manifold edge; it is neither boundary nor crease, and the
    six other edges are boundaries."""
    model = linegeo.load(meshes.fin())
    edges = linegeo.feature_edges(model, 1.0)
    nm = edges.select(edges.has("nonmanifold"))
    assert len(nm) == 1
    np.testing.assert_allclose(sorted(map(tuple, model.vertices[nm.pairs[0]])), [(0, 0, 0), (1, 0, 0)])
    assert nm.kinds[0] == Kind.NONMANIFOLD
    assert not nm.has("boundary")[0] and not nm.has("crease")[0]
    assert np.isnan(nm.dihedral[0])
    assert model.topology.edge_face_count[nm.edge_ids[0]] == 3
    assert edges.has("boundary").sum() == 6 and edges.has("crease").sum() == 0


def test_two_cubes_sharing_an_edge_give_one_four_face_nonmanifold_edge():
    """Two unit cubes touching along one edge (welded): exactly one
    non-manifold edge with four faces, and 2 x 11 creases elsewhere."""
    V, F = meshes.unit_cube()
    V2 = np.vstack([V, V + [1.0, 1.0, 0.0]])
    F2 = np.vstack([F, F + len(V)])
    model = linegeo.load((V2, F2))
    assert model.report.welded_vertices == 2
    edges = linegeo.feature_edges(model, 40.0)
    nm = edges.select(edges.has("nonmanifold"))
    assert len(nm) == 1
    assert model.topology.edge_face_count[nm.edge_ids[0]] == 4
    np.testing.assert_allclose(model.vertices[nm.pairs[0]][:, :2], 0.5)
    assert edges.has("crease").sum() == 22


def test_nonmanifold_edge_between_labels_is_a_material_edge():
    """On a fin whose standing face has another label, the non-manifold edge
    is also a material edge (flags keep both, the drawn kind is non-manifold)."""
    model = linegeo.load(meshes.fin(), labels=[0, 0, 1])
    edges = linegeo.feature_edges(model)
    nm = edges.select(edges.has("nonmanifold"))
    assert len(nm) == 1 and nm.has("material")[0] and nm.kinds[0] == Kind.NONMANIFOLD
    assert edges.has("material").sum() == 1
    same = linegeo.feature_edges(linegeo.load(meshes.fin(), labels=[2, 2, 2]))
    assert same.has("material").sum() == 0


# --------------------------------------------------------- Moebius strip


def test_moebius_boundary_is_one_loop():
    """The boundary of a Moebius strip of n quads is a single closed loop
    of 2 n edges (a cylinder band would have two loops of n)."""
    n = 20
    model = linegeo.load(meshes.moebius(n=n))
    edges = linegeo.feature_edges(model, 180.0, kinds=["boundary"])
    assert len(edges) == 2 * n
    lines = linegeo.chain(edges)
    assert len(lines) == 1 and lines.closed[0] and lines.counts()[0] == 2 * n


# ------------------------------------------------------ convex / concave


def test_l_prism_reflex_edge_is_the_only_valley():
    """An L-shaped prism (a cube minus a quarter, manifold3d): 18 crease
    segments of total length 28; the valleys are exactly the reflex edge
    x = y = 1 (length 2); convexity agrees with whether the midpoint of the
    two adjacent face centroids lies inside the solid."""
    V, F = meshes.l_prism()
    model = linegeo.load((V, F))
    edges = linegeo.feature_edges(model, 40.0)
    assert np.all(edges.kinds == Kind.CREASE)
    assert edges.lengths().sum() == pytest.approx(28.0)
    valleys = edges.select(~edges.convex)
    assert valleys.lengths().sum() == pytest.approx(2.0)
    np.testing.assert_allclose(valleys.vertices[valleys.pairs][..., :2], 1.0)
    centroids = model.vertices[model.faces].mean(axis=1)
    mid = 0.5 * (centroids[edges.faces[:, 0]] + centroids[edges.faces[:, 1]])
    np.testing.assert_array_equal(edges.convex, meshes.inside_l_prism(mid))


def test_convexity_matches_geometry_on_a_noisy_sphere():
    """On a bumpy closed sphere, an edge is convex exactly when the opposite
    vertex of its second face lies below the first face's plane (computed
    here from the input faces, which are outward)."""
    V, F = meshes.noisy_icosphere(2, 0.05, seed=7)
    model = linegeo.load((V, F))
    edges = linegeo.feature_edges(model, 0.5, kinds="crease")
    assert 0 < np.count_nonzero(~edges.convex) < len(edges)
    n = meshes.face_normals(V, F)
    f0, f1 = edges.faces[:, 0], edges.faces[:, 1]
    # the vertex of face f1 that is not on the edge
    opp = np.array([next(v for v in F[b] if v not in pair) for b, pair in zip(f1, edges.pairs)])
    height = np.einsum("ij,ij->i", V[opp] - V[edges.pairs[:, 0]], n[f0])
    np.testing.assert_array_equal(edges.convex, height < 0)
    # the midpoint of the two centroids is inside (closer to the centre) for ridges
    c = V[F].mean(axis=1)
    mid = 0.5 * (c[f0] + c[f1])
    chord = 0.5 * (V[edges.pairs[:, 0]] + V[edges.pairs[:, 1]])
    outward = 0.5 * (n[f0] + n[f1])
    np.testing.assert_array_equal(edges.convex, np.einsum("ij,ij->i", mid - chord, outward) < 0)


@pytest.mark.parametrize("fin_first", [False, True])
def test_cube_with_a_fin_keeps_its_ridges_convex_whatever_the_face_order(fin_first):
    """An inside-out cube with a fin triangle glued to one of its edges: the
    cube is turned outwards, so its 11 manifold cube edges are ridges
    (convex) - listing the fin's face before or after the cube's must not
    change that."""
    V, F = meshes.unit_cube()
    t = meshes.edge_face_lists(F)
    (a, b), = [e for e in t if np.allclose(V[list(e)][:, :2], 0.5)]  # the vertical edge x = y = 0.5
    V = np.vstack([V, [[0.5, 1.5, 0.0]]])
    fin = np.array([[a, b, 8]])
    inside_out = F[:, ::-1]
    F2 = np.vstack([fin, inside_out]) if fin_first else np.vstack([inside_out, fin])
    model = linegeo.load((V, F2))
    edges = linegeo.feature_edges(model, 40.0)
    creases = edges.select(edges.has("crease"))
    assert len(creases) == 11
    assert creases.convex.all()
    cube = model.face_map != (0 if fin_first else 12)
    assert meshes.signed_volume(model.vertices, model.faces[cube]) == pytest.approx(1.0)


# ------------------------------------------------------- zero-area faces


def test_zero_area_face_never_makes_a_crease():
    """A flat strip folded 90 degrees, with a collinear sliver (A, M, B) on
    the fold: report.zero_area_faces counts it, and the three edges next to
    it are never creases (dihedral undefined) at any angle, though a zero
    normal would 'differ' by 90 degrees from its neighbours."""
    V, F, sliver = meshes.sliver_strip()
    model = linegeo.load((V, F))
    assert model.report.zero_area_faces == 1
    assert model.topology.degenerate[np.flatnonzero(model.face_map == sliver)[0]]
    t = model.topology
    touching = np.flatnonzero((t.edge_faces == sliver).any(axis=1))
    assert len(touching) == 3
    assert np.all(np.isnan(t.dihedral[touching]))
    for angle in (0.5, 10.0, 45.0, 89.0):
        creases = linegeo.feature_edges(model, angle, kinds="crease")
        assert not set(creases.edge_ids) & set(touching)
    # the other two-face edges are flat and defined
    others = np.setdiff1d(np.flatnonzero(t.edge_face_count == 2), touching)
    np.testing.assert_allclose(t.dihedral[others], 0.0, atol=1e-6)


def test_zero_area_faces_are_counted_on_a_real_mesh():
    """Three cube faces split at the midpoint m of their diagonal p-q, with a
    collinear sliver (p, q, m) closing each split: report.zero_area_faces
    is 3, and the creases are still exactly the 12 cube edges."""
    V, F = meshes.unit_cube()
    V, F = list(V), [list(f) for f in F]
    done_planes = set()
    for f in range(12):
        tri = F[f]
        for i in range(3):
            p, q, r = tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3]
            if np.isclose(np.linalg.norm(V[p] - V[q]), np.sqrt(2)):
                break
        plane = tuple(np.round(meshes.face_normals(np.array(V), np.array([tri]))[0]).astype(int))
        if plane in done_planes or len(done_planes) == 3:
            continue
        done_planes.add(plane)
        m = len(V)
        V.append(0.5 * (V[p] + V[q]))
        F[f] = [p, m, r]
        F.append([m, q, r])
        F.append([p, q, m])  # the sliver: pairs with p->m, m->q and the other face's q->p
    V, F = np.array(V), np.array(F)
    model = linegeo.load((V, F))
    assert model.report.zero_area_faces == 3
    assert model.report.orientable and model.report.flipped_faces == 0
    creases = linegeo.feature_edges(model, 40.0, kinds="crease")
    assert len(creases) == 12
    np.testing.assert_allclose(creases.lengths(), 1.0)
    assert linegeo.feature_edges(model, 40.0, kinds="boundary").pairs.size == 0


# ------------------------------------------------------------ properties


patch_args = dict(
    seed=st.integers(0, 100_000),
    subdivisions=st.sampled_from([1, 2]),
    keep=st.floats(0.3, 1.0),
)


@given(**patch_args, a=st.floats(0.0, 180.0), b=st.floats(0.0, 180.0))
def test_crease_sets_are_monotone_in_the_angle(seed, subdivisions, keep, a, b):
    """A higher crease angle selects a subset of the creases of a lower one."""
    model = linegeo.load(meshes.random_patch(seed, subdivisions, keep, sigma=0.1))
    lo, hi = sorted((a, b))
    c_lo = set(linegeo.feature_edges(model, lo, kinds="crease").edge_ids)
    c_hi = set(linegeo.feature_edges(model, hi, kinds="crease").edge_ids)
    assert c_hi <= c_lo


@given(**patch_args, angle=st.floats(1.0, 120.0))
def test_feature_edges_match_an_independent_definition(seed, subdivisions, keep, angle):
    """On random patches: boundary = edges of one face; crease = two-face
    edges whose input face normals (right-hand rule) are at least `angle`
    apart; dihedral = that angle; nothing else selected."""
    V, F = meshes.random_patch(seed, subdivisions, keep, sigma=0.1)
    model = linegeo.load((V, F))
    np.testing.assert_array_equal(model.faces, F)  # consistent input: left as is
    edges = linegeo.feature_edges(model, angle, kinds=("boundary", "crease"))
    got = {tuple(map(int, p)): (int(k), d) for p, k, d in zip(edges.pairs, edges.kinds, edges.dihedral)}
    n = meshes.face_normals(V, F)
    expected, expected_dihedral = {}, {}
    for e, faces in meshes.edge_face_lists(F).items():
        if len(faces) == 1:
            expected[e] = Kind.BOUNDARY
        elif len(faces) == 2:
            d = math.degrees(math.acos(np.clip(n[faces[0]] @ n[faces[1]], -1, 1)))
            if abs(d - angle) < 1e-6:
                got.pop(e, None)  # a tie: either answer is fine
            elif d >= angle:
                expected[e] = Kind.CREASE
                expected_dihedral[e] = d
    assert {e: k for e, (k, _) in got.items()} == expected
    for e, d in expected_dihedral.items():
        assert got[e][1] == pytest.approx(d, abs=1e-6)
    # The cosines are made from the normals as needed until the table of
    # them is made; then they are read from it, with the same result.
    assert model.topology.made("edge_cos") is None
    model.topology.edge_cos
    again = linegeo.feature_edges(model, angle, kinds=("boundary", "crease"))
    for key in ("pairs", "kinds", "flags", "dihedral", "convex"):
        np.testing.assert_array_equal(getattr(again, key), getattr(edges, key), err_msg=key)


@given(**patch_args, n_labels=st.integers(1, 4))
def test_material_edges_are_edges_between_different_labels(seed, subdivisions, keep, n_labels):
    """With random face labels, the material edges are exactly the two-face
    edges whose faces have different labels."""
    V, F = meshes.random_patch(seed, subdivisions, keep)
    labels = np.random.default_rng(seed).integers(0, n_labels, len(F))
    model = linegeo.load((V, F), labels=labels)
    got = {tuple(map(int, p)) for p in linegeo.feature_edges(model, kinds="material").pairs}
    expected = {e for e, f in meshes.edge_face_lists(F).items() if len(f) >= 2 and len(set(labels[f])) > 1}
    assert got == expected


@given(**patch_args, angle=st.floats(1.0, 90.0), n_labels=st.integers(1, 3))
def test_kinds_follow_the_priority_of_the_flags(seed, subdivisions, keep, angle, n_labels):
    """Every selected edge has at least one flag; its drawn kind is the first
    of PRIORITY among its flags; has() agrees with the flags; asking for
    one kind gives exactly the edges flagged with it."""
    V, F = meshes.random_patch(seed, subdivisions, keep)
    labels = np.random.default_rng(seed).integers(0, n_labels, len(F))
    model = linegeo.load((V, F), labels=labels)
    edges = linegeo.feature_edges(model, angle)
    assert np.all(edges.flags != 0)
    for flags, kind in zip(edges.flags, edges.kinds):
        first = next(k for k in linegeo.PRIORITY if flags & k.flag)
        assert kind == first
    for name in linegeo.STATIC_KINDS:
        alone = linegeo.feature_edges(model, angle, kinds=[name])
        np.testing.assert_array_equal(alone.edge_ids, edges.edge_ids[edges.has(name)])
        assert np.all(alone.kinds == Kind[name.upper()])
        np.testing.assert_array_equal(edges.of_kind(name).edge_ids, edges.edge_ids[edges.kinds == Kind[name.upper()]])


# --------------------------------------------------------- record & args


def test_edges_record_fields_are_consistent():
    """pairs are the model edges of edge_ids, faces their first two faces,
    lengths the distance between the endpoints."""
    model = linegeo.load(meshes.cylinder())
    edges = linegeo.feature_edges(model, 20.0)
    np.testing.assert_array_equal(edges.pairs, model.edges[edges.edge_ids])
    np.testing.assert_array_equal(edges.faces, model.topology.edge_faces[edges.edge_ids])
    p = model.vertices[edges.pairs]
    np.testing.assert_allclose(edges.lengths(), np.linalg.norm(p[:, 0] - p[:, 1], axis=1))
    assert np.all(edges.pairs[:, 0] < edges.pairs[:, 1])
    sub = edges.select(edges.lengths() > 0.5)
    assert len(sub) == np.count_nonzero(edges.lengths() > 0.5)


@pytest.mark.parametrize("bad", [-1.0, 180.5, float("nan"), float("inf"), "abc", None])
def test_bad_crease_angle_raises(bad):
    model = linegeo.load(meshes.unit_cube())
    with pytest.raises(LinegeoError, match="(?i)crease_angle|degree"):
        linegeo.feature_edges(model, bad)


def test_unknown_kind_raises_and_silhouette_is_refused():
    model = linegeo.load(meshes.unit_cube())
    with pytest.raises(ValueError, match="(?i)kind"):
        linegeo.feature_edges(model, kinds=["creases"])
    with pytest.raises(LinegeoError, match="(?i)silhouette"):
        linegeo.feature_edges(model, kinds=["silhouette"])


# ------------------------------------------------------------ converters


def test_edges_to_pyvista_has_one_line_per_edge():
    """Edges.to_pyvista: one two-point line per edge over the model's
    points, with the kind as cell data."""
    model = linegeo.load(meshes.cylinder(sections=10))
    edges = linegeo.feature_edges(model, 20.0)
    poly = edges.to_pyvista()
    assert poly.n_lines == len(edges) == 30
    assert poly.n_points == len(model.vertices)
    cells = poly.lines.reshape(-1, 3)
    np.testing.assert_array_equal(cells[:, 0], 2)
    np.testing.assert_array_equal(cells[:, 1:], edges.pairs)
    np.testing.assert_array_equal(poly.cell_data["kind"], edges.kinds)
    sizes = poly.compute_cell_sizes(length=True, area=False, volume=False)
    assert sizes.cell_data["Length"].sum() == pytest.approx(edges.lengths().sum())


def test_edges_to_path3d_has_the_same_length():
    edges = linegeo.feature_edges(linegeo.load(meshes.cylinder(sections=10)), 20.0)
    path = edges.to_path3d()
    assert len(path.entities) == len(edges)
    assert path.length == pytest.approx(edges.lengths().sum())
