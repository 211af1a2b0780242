"""``linegeo.load``: reading, welding, triangulation, winding, labels,
topology and the errors on bad input."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
import trimesh
from hypothesis import given
from hypothesis import strategies as st

import linegeo
from linegeo import LabelError, LinegeoError, MeshError, _kernels

import meshes

# ---------------------------------------------------------------- topology


def test_cube_topology_counts_and_euler():
    """A closed triangulated cube: 8 vertices, 12 faces, 18 edges, every edge
    on exactly two faces, and V - E + F = 2."""
    model = linegeo.load(meshes.unit_cube())
    t = model.topology
    assert (len(model.vertices), len(model.faces), len(t.edges)) == (8, 12, 18)
    assert np.all(t.edge_face_count == 2)
    assert np.all(t.edge_faces >= 0)
    assert len(model.vertices) - len(t.edges) + len(model.faces) == 2
    assert model.report.components == 1


def test_cube_normals_areas_and_scale():
    """Cube faces have area 1/2, outward axis-aligned unit normals, and the
    model scale is the bounding-box diagonal sqrt(3)."""
    model = linegeo.load(meshes.unit_cube())
    t = model.topology
    np.testing.assert_allclose(t.face_areas, 0.5)
    centroids = model.vertices[model.faces].mean(axis=1)
    n = t.face_normals
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
    np.testing.assert_allclose(np.abs(n).max(axis=1), 1.0)  # axis aligned
    assert np.all(np.einsum("ij,ij->i", n, centroids) > 0)  # outwards
    assert model.scale == pytest.approx(np.sqrt(3.0))


def test_vertex_normals_of_sphere_are_radial():
    """Area-weighted vertex normals of a fine icosphere point along the radius."""
    V, F = meshes.icosphere(3)
    model = linegeo.load((V, F))
    radial = model.vertices / np.linalg.norm(model.vertices, axis=1, keepdims=True)
    cosines = np.einsum("ij,ij->i", model.vertex_normals, radial)
    assert cosines.min() > np.cos(np.radians(1.0))


@given(seed=st.integers(0, 10_000), subdivisions=st.sampled_from([1, 2]), keep=st.floats(0.2, 1.0))
def test_topology_tables_agree_with_an_independent_edge_table(seed, subdivisions, keep):
    """edges, face_edges, the edge-face CSR and edge_faces describe the same
    incidences as a plain dictionary built from the faces."""
    V, F = meshes.random_patch(seed, subdivisions, keep)
    model = linegeo.load((V, F))
    t = model.topology
    expected = meshes.edge_face_lists(model.faces)
    got = {tuple(map(int, e)): k for k, e in enumerate(t.edges)}
    assert set(got) == set(expected)
    assert np.all(t.edges[:, 0] < t.edges[:, 1])
    assert np.all(np.diff(t.edges[:, 0] * (len(model.vertices) + 1) + t.edges[:, 1]) > 0)  # sorted
    for (lo, hi), faces in expected.items():
        k = got[(lo, hi)]
        ids = t.edge_face_ids[t.edge_face_offsets[k]: t.edge_face_offsets[k + 1]]
        assert ids.tolist() == sorted(faces)  # in face order
        assert t.edge_face_count[k] == len(faces)
        assert t.edge_faces[k].tolist() == (sorted(faces) + [-1, -1])[:2]
    for f, tri in enumerate(model.faces):
        for i in range(3):
            lo, hi = sorted((int(tri[i]), int(tri[(i + 1) % 3])))
            assert t.face_edges[f, i] == got[(lo, hi)]


def test_face_edges_follow_the_faces_load_turned_outwards():
    """A sphere wound inwards is turned by ``load``; the (lazily made)
    face_edges still name the edge of every side of the turned faces."""
    V, F = meshes.icosphere(2)
    model = linegeo.load((V, F[:, ::-1]))
    assert model.report.flipped_faces == len(F)
    t = model.topology
    got = {tuple(map(int, e)): k for k, e in enumerate(t.edges)}
    tri = model.faces
    for i in range(3):
        lo = np.minimum(tri[:, i], tri[:, (i + 1) % 3])
        hi = np.maximum(tri[:, i], tri[:, (i + 1) % 3])
        assert [got[(int(a), int(b))] for a, b in zip(lo, hi)] == t.face_edges[:, i].tolist()


# ----------------------------------------------------------- input kinds


def test_pair_trimesh_and_path_sources_give_the_same_model(tmp_path):
    """The same cube from arrays, a Trimesh, a Scene and an OBJ file gives
    the same vertices (as a set of positions) and edges."""
    V, F = meshes.unit_cube()
    mesh = trimesh.Trimesh(V, F, process=False)
    path = tmp_path / "cube.obj"
    mesh.export(path)
    expected = meshes.position_pairs(V, [e for e in meshes.edge_face_lists(F)], 6)
    for source in [(V, F), mesh, trimesh.Scene([mesh]), path, str(path)]:
        model = linegeo.load(source)
        assert len(model.vertices) == 8 and len(model.faces) == 12
        assert meshes.position_pairs(model.vertices, model.edges, 6) == expected


def test_quads_are_fan_triangulated():
    """Six quads of a cube become 12 triangles of area 1/2 enclosing volume 1."""
    V, Q = meshes.quad_cube()
    model = linegeo.load((V, Q))
    assert len(model.faces) == 12
    np.testing.assert_allclose(model.face_areas, 0.5)
    assert meshes.signed_volume(model.vertices, model.faces) == pytest.approx(1.0)
    assert len(model.edges) == 18


def test_mixed_polygon_sizes_are_triangulated():
    """A list of faces of 3, 4 and 5 corners gives 1 + 2 + 3 triangles that
    cover the same area as the polygons (a flat fan of a convex polygon)."""
    t = np.linspace(0, 2 * np.pi, 6)[:-1]
    pent = np.column_stack([np.cos(t), np.sin(t), np.zeros(5)])
    V = np.vstack([pent, [[3, 0, 0], [4, 0, 0], [4, 1, 0], [3, 1, 0], [6, 0, 0], [7, 0, 0], [6, 1, 0]]])
    faces = [[9, 10, 11], [5, 6, 7, 8], [0, 1, 2, 3, 4]]
    model = linegeo.load((V, faces))
    assert len(model.faces) == 6
    pent_area = 0.5 * 5 * np.sin(2 * np.pi / 5)
    assert model.face_areas.sum() == pytest.approx(pent_area + 1.0 + 0.5)


# ---------------------------------------------------------------- welding


def test_stl_triangle_soup_is_welded(tmp_path):
    """An STL (one vertex copy per corner) welds back to the indexed mesh:
    every coincident corner merged, and vertex_map sends each input vertex
    to a model vertex at the same position."""
    V, F = meshes.icosphere(2)
    path = tmp_path / "ico.stl"
    trimesh.Trimesh(V, F, process=False).export(path)
    model = linegeo.load(path)
    assert len(model.vertices) == len(V)
    assert len(model.faces) == len(F)
    assert model.report.input_vertices == 3 * len(F)
    assert model.report.welded_vertices == 3 * len(F) - len(V)
    raw = trimesh.load(path, process=False)
    np.testing.assert_array_equal(model.vertices[model.vertex_map], np.asarray(raw.vertices, np.float64))


def test_unindexed_soup_welds_to_the_same_topology():
    """Un-indexing a mesh and loading it welds to the same vertex count and
    the same edges (as position pairs)."""
    V, F = meshes.cylinder()
    sV, sF = meshes.soup(V, F)
    welded, loaded = linegeo.load((V, F)), linegeo.load((sV, sF))
    assert len(loaded.vertices) == len(V)
    assert meshes.position_pairs(loaded.vertices, loaded.edges) == meshes.position_pairs(welded.vertices, welded.edges)


def test_weld_false_keeps_the_soup_apart():
    """weld=False keeps every corner its own vertex: each triangle is alone,
    so the soup has 3 boundary edges per face and nothing else."""
    sV, sF = meshes.soup(*meshes.unit_cube())
    model = linegeo.load((sV, sF), weld=False)
    assert len(model.vertices) == 36
    assert len(model.edges) == 36
    assert np.all(model.topology.edge_face_count == 1)
    assert model.report.welded_vertices == 0


def test_weld_tolerance_merges_near_vertices():
    """A float weld tolerance merges copies that are 1e-7 apart when the
    tolerance is 1e-5 (the cube soup welds back to 8 vertices)."""
    sV, sF = meshes.soup(*meshes.unit_cube())
    rng = np.random.default_rng(3)
    noisy = sV + rng.uniform(-1e-7, 1e-7, sV.shape)
    assert len(linegeo.load((noisy, sF)).vertices) > 8  # default tolerance: 1e-9 of the diagonal
    model = linegeo.load((noisy, sF), weld=1e-5)
    assert len(model.vertices) == 8
    assert len(model.faces) == 12


def test_weld_tolerance_zero_merges_exact_duplicates_only():
    """weld=0.0 (a zero tolerance, in model units) merges exactly coincident
    vertices, like the default, and keeps the cube intact."""
    sV, sF = meshes.soup(*meshes.unit_cube())
    model = linegeo.load((sV, sF), weld=0.0)
    assert len(model.vertices) == 8
    assert len(model.faces) == 12


def test_faces_with_a_repeated_corner_are_dropped():
    """A face (a, a, b) has no area and no edges: it is dropped, counted in
    report.dropped_faces, and face_map / labels skip it."""
    V, F = meshes.unit_cube()
    F2 = np.vstack([F[:5], [[0, 0, 1]], F[5:]])
    labels = np.r_[np.zeros(5), [7], np.ones(7)].astype(int)
    model = linegeo.load((V, F2), labels=labels)
    assert model.report.dropped_faces == 1
    assert len(model.faces) == 12
    np.testing.assert_array_equal(model.face_map, np.r_[0:5, 6:13])
    assert "7" not in [model.label_names[c] for c in model.labels]
    np.testing.assert_array_equal(np.asarray(model.label_names)[model.labels], labels[model.face_map].astype(str))


def test_soup_whose_copies_weld_into_degenerate_faces_is_dropped():
    """Welding can collapse a face: a sliver whose two corners are the same
    point becomes (a, a, b) and is dropped, while the good faces stay."""
    V, F = meshes.unit_cube()
    sV, sF = meshes.soup(V, F)
    extra = np.array([V[0], V[0], V[1]])  # a face with two identical corners
    model = linegeo.load((np.vstack([sV, extra]), np.vstack([sF, [[36, 37, 38]]])))
    assert model.report.dropped_faces == 1
    assert len(model.faces) == 12 and len(model.vertices) == 8


@given(seed=st.integers(0, 10_000), data=st.data())
def test_welding_is_invariant_to_vertex_order_and_soup_input(seed, data):
    """Permuting the vertices, shuffling the faces, rotating the corners of
    each face, or un-indexing the mesh gives the same feature edges (as
    position pairs) and the same vertex count."""
    V, F = meshes.random_patch(seed, 1, keep=data.draw(st.floats(0.3, 1.0)))
    used = np.unique(F)
    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(V))
    inv = np.argsort(perm)
    F_perm = inv[F][rng.permutation(len(F))]
    shift = rng.integers(0, 3, len(F_perm))
    F_perm = np.take_along_axis(F_perm, (np.arange(3)[None, :] + shift[:, None]) % 3, axis=1)
    base = linegeo.feature_edges(linegeo.load((V, F)), 15.0)
    expected = meshes.position_pairs(base.vertices, base.pairs)
    for source in [(V[perm], F_perm), meshes.soup(V, F)]:
        model = linegeo.load(source)
        assert len(np.unique(model.faces)) == len(used)
        got = linegeo.feature_edges(model, 15.0)
        assert meshes.position_pairs(got.vertices, got.pairs) == expected
        np.testing.assert_array_equal(np.sort(got.kinds), np.sort(base.kinds))


# ---------------------------------------------------------------- winding


@given(seed=st.integers(0, 10_000), fraction=st.floats(0.01, 0.9))
def test_flipped_faces_are_fixed_back_to_the_original_winding(seed, fraction):
    """Reversing a random subset of the faces of a closed sphere: load turns
    exactly those faces back (report.flipped_faces), the mesh is orientable,
    and the normals and creases equal the original's."""
    V, F = meshes.noisy_icosphere(2, 0.03, seed)
    rng = np.random.default_rng(seed)
    idx = rng.choice(len(F), size=max(1, int(fraction * len(F))), replace=False)
    original = linegeo.load((V, F))
    model = linegeo.load((V, meshes.flipped(F, idx)))
    assert model.report.flipped_faces == len(idx)
    assert model.report.orientable and model.report.inconsistent_edges == 0
    np.testing.assert_allclose(model.face_normals, original.face_normals, atol=1e-12)
    np.testing.assert_allclose(model.face_normals, meshes.face_normals(V, F), atol=1e-12)
    a, b = linegeo.feature_edges(original, 5.0), linegeo.feature_edges(model, 5.0)
    assert len(a) > 0
    np.testing.assert_array_equal(a.pairs, b.pairs)
    np.testing.assert_array_equal(a.convex, b.convex)


def test_inside_out_mesh_is_turned_outwards():
    """A sphere wound inwards (every face reversed) is turned out: all faces
    flipped and the enclosed signed volume is positive (close to 4/3 pi)."""
    V, F = meshes.icosphere(3)
    model = linegeo.load((V, F[:, ::-1]))
    assert model.report.flipped_faces == len(F)
    assert model.report.orientable
    vol = meshes.signed_volume(model.vertices, model.faces)
    assert vol == pytest.approx(4 / 3 * np.pi, rel=0.02)
    np.testing.assert_allclose(model.face_normals, meshes.face_normals(V, F), atol=1e-12)


def test_each_closed_component_is_turned_outwards_on_its_own():
    """Two separate spheres, one wound inwards: both end up with positive
    volume, and only the inward one's faces are flipped."""
    V1, F1 = meshes.icosphere(2)
    V = np.vstack([V1, V1 + [5.0, 0, 0]])
    F = np.vstack([F1, F1[:, ::-1] + len(V1)])
    model = linegeo.load((V, F))
    assert model.report.components == 2
    assert model.report.flipped_faces == len(F1)
    first = model.face_map < len(F1)
    assert meshes.signed_volume(model.vertices, model.faces[first]) > 4.0
    assert meshes.signed_volume(model.vertices, model.faces[~first]) > 4.0


def test_consistent_open_mesh_is_left_alone():
    """A consistently wound open mesh needs no fix: nothing flipped."""
    V, F = meshes.open_cylinder()
    model = linegeo.load((V, F))
    assert model.report.flipped_faces == 0 and model.report.orientable
    np.testing.assert_array_equal(model.faces, F)


def test_moebius_strip_is_not_orientable():
    """A Moebius strip cannot be wound consistently: report.orientable is
    False and at least one edge stays inconsistent."""
    model = linegeo.load(meshes.moebius())
    assert not model.report.orientable
    assert model.report.inconsistent_edges >= 1
    assert model.report.components == 1
    assert any("orientable" in line for line in model.report.lines())


def test_cylinder_is_orientable_but_moebius_with_same_size_is_not():
    """The same strip without the half twist (a cylinder band) is orientable."""
    V, F = meshes.moebius(n=24)
    n = 24
    band = F.copy()
    band[-2:] = [[n - 1, 2 * n - 1, n], [n - 1, n, 0]]  # join column n-1 to column 0 untwisted
    model = linegeo.load((V, band))
    assert model.report.orientable and model.report.inconsistent_edges == 0


# ----------------------------------------------------------------- labels


OBJ_TWO_MATERIALS = """mtllib two.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
v 2 1 0
usemtl red
f 1 2 3
f 1 3 4
usemtl blue
f 2 5 6
f 2 6 3
"""


def test_obj_with_two_materials_gives_two_labels_and_material_edges(tmp_path):
    """Two unit squares side by side in different `usemtl` materials: both
    names become labels, each square's faces carry its material, and the
    shared edge x = 1 is the only material edge."""
    (tmp_path / "two.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n")
    (tmp_path / "two.obj").write_text(OBJ_TWO_MATERIALS)
    model = linegeo.load(tmp_path / "two.obj")
    assert set(model.label_names) == {"red", "blue"}
    names = np.asarray(model.label_names)[model.labels]
    cx = model.vertices[model.faces].mean(axis=1)[:, 0]
    assert set(names[cx < 1]) == {"red"} and set(names[cx > 1]) == {"blue"}
    edges = linegeo.feature_edges(model)
    mat = edges.select(edges.has("material"))
    assert len(mat) == 1
    np.testing.assert_allclose(np.sort(model.vertices[mat.pairs[0]][:, 1]), [0.0, 1.0])
    np.testing.assert_allclose(model.vertices[mat.pairs[0]][:, 0], 1.0)
    assert edges.has("boundary").sum() == 6


def _synthetic_obj(n_lines, seed):
    """OBJ text with vertices in assorted number formats, triangles and
    polygons with absolute (v, v/t/n) and negative indices, usemtl
    switches, comments and normals, CRLF line ends here and there."""
    rng = np.random.default_rng(seed)
    forms = ["%.6f", "%.17g", "%.3e", "%+.2f", "%d", "%.25f"]
    out, nv = [], 0
    for _ in range(n_lines):
        r = rng.random()
        if r < 0.45 or nv < 4:
            out.append("v " + " ".join(forms[rng.integers(len(forms))] % x for x in rng.normal(size=3) * 10))
            nv += 1
        elif r < 0.85:
            k = int(rng.integers(3, 6))
            if rng.random() < 0.5:
                idx = [str(-int(rng.integers(1, min(nv, 40) + 1))) for _ in range(k)]
            else:
                idx = ["%d/1/1" % rng.integers(1, nv + 1) for _ in range(k)]
            out.append("f " + " ".join(idx))
        elif r < 0.9:
            out.append("usemtl m%d" % rng.integers(0, 6))
        else:
            out.append(rng.choice(["# a comment", "vn 0 0 1", "vt 0.5 0.5", "s off"]))
    return "".join(line + ("\r\n" if rng.random() < 0.1 else "\n") for line in out)


def _read_obj_by_lines(text):
    """The reader's definition, one line at a time: vertices, triangles
    (polygons fanned), material per triangle, polygon per triangle, names."""
    V, F, lab, poly, names, mat, npoly = [], [], [], [], [], -1, 0
    for line in text.splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "v":
            V.append([float(x) for x in w[1:4]])
        elif w[0] == "f":
            ids = [int(x.split("/")[0]) for x in w[1:]]
            ids = [i - 1 if i > 0 else len(V) + i for i in ids]
            for j in range(1, len(ids) - 1):
                F.append([ids[0], ids[j], ids[j + 1]])
                lab.append(mat)
                poly.append(npoly)
            npoly += 1
        elif w[0] == "usemtl":
            if w[1] not in names:
                names.append(w[1])
            mat = names.index(w[1])
    return np.array(V), np.array(F), np.array(lab), np.array(poly), names


_OBJ_BLOCKS_CHECK = """
import sys, numpy as np
from linegeo import _kernels
V, F, L, P, names, O, onames, err, (lo, hi, bad) = _kernels.read_obj(open(sys.argv[1], "rb").read())
np.savez(sys.argv[2], V=V, F=F, L=L, P=np.zeros(0) if P is None else P, names=np.array(names), err=str(err),
         lo=lo, hi=hi, bad=bad)
"""


@pytest.fixture(scope="module")
def big_obj(tmp_path_factory):
    """A 10 MB synthetic OBJ (three blocks with three threads or more) and
    its line-by-line reading."""
    text = _synthetic_obj(330_000, seed=5)
    assert len(text) > 2 * 2**22
    path = tmp_path_factory.mktemp("obj") / "big.obj"
    path.write_text(text)
    return path, _read_obj_by_lines(text)


@pytest.mark.parametrize("threads", [1, 2, 5])
def test_obj_reader_matches_a_line_by_line_reading_in_any_number_of_blocks(tmp_path, big_obj, threads):
    """linegeo's OBJ reader parses the text in blocks on OpenMP threads (one
    per 4 MB, four per thread at most) and joins them: on a 10 MB file with
    negative indices, polygons and materials that straddle the blocks, the
    result equals a line-by-line reading exactly (numbers as Python's float
    reads them), for 1, 2 and 5 threads (3 blocks taken by 1, 2 or 3
    threads), and so does the box of the vertices."""
    path, (V, F, lab, poly, names) = big_obj
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    subprocess.run([sys.executable, "-c", _OBJ_BLOCKS_CHECK, str(path), str(tmp_path / "out.npz")], env=env,
                   check=True)
    got = np.load(tmp_path / "out.npz")
    assert str(got["err"]) == "None"
    np.testing.assert_array_equal(got["V"], V)
    np.testing.assert_array_equal(got["F"], F)
    np.testing.assert_array_equal(got["L"], lab)
    np.testing.assert_array_equal(got["P"], poly)
    assert list(got["names"]) == names
    np.testing.assert_array_equal(got["lo"], V.min(axis=0))
    np.testing.assert_array_equal(got["hi"], V.max(axis=0))
    assert int(got["bad"]) == 0


@pytest.mark.parametrize("material", [None, "skin"])
def test_obj_reader_one_material_and_only_triangles(tmp_path, material):
    """A 10 MB file of triangles with one material or none, the common case:
    the reader hands back one label for all and no polygon array (neither
    is made, a saving of 20 MB), and the model has the same labels and face
    map as a line-by-line reading gives."""
    V, F = meshes.icosphere(7)
    V = np.round(V, 6)
    m = len(F)
    path = tmp_path / "one.obj"
    with open(path, "w") as f:
        f.write(f"usemtl {material}\n" if material else "")
        np.savetxt(f, V, fmt="v %.6f %.6f %.6f")
        np.savetxt(f, F + 1, fmt="f %d %d %d")
    assert path.stat().st_size > 2 * 2**22  # several blocks
    got, Fr, lab, poly, names, objects, onames, err, (lo, hi, bad) = _kernels.read_obj(path.read_bytes())
    assert err is None and poly is None and lab == (0 if material else -1) and bad == 0
    np.testing.assert_array_equal(got, V)
    np.testing.assert_array_equal(Fr, F)
    model = linegeo.load(path, weld=False)
    assert model.label_names == ((material,) if material else ("default",))
    np.testing.assert_array_equal(model.labels, np.zeros(m, np.int64))
    np.testing.assert_array_equal(model.face_map, np.arange(m))
    np.testing.assert_array_equal(model.bounds[0], V.min(axis=0))
    np.testing.assert_array_equal(model.bounds[1], V.max(axis=0))


@pytest.mark.parametrize("faces", ["f 1 2 4", "f 1 2 -4", "f 1 2 3\nf 1 5 2"])
def test_obj_faces_indexing_missing_vertices_is_an_error(tmp_path, faces):
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + faces + "\n")
    with pytest.raises(linegeo.MeshError, match="faces index missing vertices"):
        linegeo.load(tmp_path / "bad.obj")


def test_obj_reader_reports_the_first_error_with_its_line_in_any_block(tmp_path, big_obj):
    """Errors in the last blocks of a multi-block file: the first is
    reported, with its line number in the whole file."""
    lines = big_obj[0].read_text().splitlines()
    lines[250_000] = "f 1 2"
    lines[300_000] = "v 1 2"
    path = tmp_path / "bad.obj"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(linegeo.MeshError, match="line 250001: a face needs at least 3 corners"):
        linegeo.load(path)


_GUARDED_READ = """
import ctypes, mmap, sys
from linegeo import _kernels
text = sys.argv[1].encode()
page = mmap.PAGESIZE
buf = mmap.mmap(-1, 2 * page)  # text at the end of the first page, the second one unreadable
libc = ctypes.CDLL(None, use_errno=True)
addr = ctypes.addressof(ctypes.c_char.from_buffer(buf))
assert libc.mprotect(ctypes.c_void_p(addr + page), page, 0) == 0
buf[page - len(text):page] = text
V, F, L, P, names, O, onames, err, _ = _kernels.read_obj(memoryview(buf)[page - len(text):page])
print(len(V), len(F), err)
"""


@pytest.mark.parametrize("tail", ["f 1 2 3", "v 0.5 0.25 1.5e-1", "f 1 2 123456789012345678901"])
def test_obj_reader_never_reads_past_the_text(tail):
    """The OBJ reader maps files, so the text need not end in a line end or
    a NUL: with the text ending right before an unreadable page, in a
    number of the fast path or of strtod's, it reads nothing past it (a
    read past it would crash the process)."""
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + tail
    proc = subprocess.run([sys.executable, "-c", _GUARDED_READ, text], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    nv, nf = (4, 0) if tail.startswith("v") else (3, 1)
    assert proc.stdout.split()[:2] == [str(nv), str(nf)] or "out of range" in proc.stdout


def test_obj_face_index_too_large_is_an_error(tmp_path):
    """A face index no mesh could have (beyond 2**60) is an error with its
    line, not an index that wraps into range."""
    (tmp_path / "big.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -1\nf 1 2 %d\n" % (2**62 + 1))
    with pytest.raises(linegeo.MeshError, match="line 5: face index .* out of range"):
        linegeo.load(tmp_path / "big.obj")


PLY_HEADER = """ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 2
property list uchar int vertex_indices
property int label
end_header
"""


def test_ascii_ply_face_property_label_gives_labels(tmp_path):
    """An ASCII PLY with a face property 'label' (values 7 and 9): the two
    triangles get two different labels named 7 and 9, and their shared
    diagonal is a material edge."""
    body = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 7\n3 0 2 3 9\n"
    (tmp_path / "lab.ply").write_text(PLY_HEADER + body)
    model = linegeo.load(tmp_path / "lab.ply")
    assert sorted(model.label_names) == ["7", "9"]
    assert [model.label_names[c] for c in model.labels] == ["7", "9"]
    mat = linegeo.feature_edges(model, kinds="material")
    assert len(mat) == 1
    np.testing.assert_allclose(sorted(map(tuple, model.vertices[mat.pairs[0]])), [(0, 0, 0), (1, 1, 0)])


def test_binary_ply_face_property_label_gives_labels(tmp_path):
    """The same two-triangle PLY in binary form gives labels 7 and 9."""
    header = PLY_HEADER.replace("ascii", "binary_little_endian").encode()
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], "<f4")
    rec = np.zeros(2, np.dtype([("n", "u1"), ("i", "<i4", (3,)), ("label", "<i4")]))
    rec["n"], rec["i"], rec["label"] = 3, [[0, 1, 2], [0, 2, 3]], [7, 9]
    (tmp_path / "lab.ply").write_bytes(header + V.tobytes() + rec.tobytes())
    model = linegeo.load(tmp_path / "lab.ply")
    assert [model.label_names[c] for c in model.labels] == ["7", "9"]


def test_ply_quad_faces_keep_their_labels(tmp_path):
    """A binary PLY of the cube as 6 labelled quads: trimesh splits each quad
    into two triangles, and both keep the quad's label - six labels, whose
    boundaries are exactly the 12 cube edges."""
    V, Q = meshes.quad_cube()
    header = (PLY_HEADER.replace("ascii", "binary_little_endian")
              .replace("element vertex 4", "element vertex 8").replace("element face 2", "element face 6"))
    rec = np.zeros(6, np.dtype([("n", "u1"), ("i", "<i4", (4,)), ("label", "<i4")]))
    rec["n"], rec["i"], rec["label"] = 4, Q, np.arange(10, 16)
    (tmp_path / "quads.ply").write_bytes(header.encode() + V.astype("<f4").tobytes() + rec.tobytes())
    model = linegeo.load(tmp_path / "quads.ply")
    assert len(model.faces) == 12
    assert sorted(model.label_names) == [str(k) for k in range(10, 16)]
    mat = linegeo.feature_edges(model, kinds="material")
    assert len(mat) == 12
    np.testing.assert_allclose(mat.lengths(), 1.0)


def test_scene_of_two_meshes_gives_two_labels():
    """A trimesh.Scene of a box and a sphere: two labels, one per mesh; each
    face's label is the part it came from (told apart by position)."""
    box = trimesh.creation.box()
    ball = trimesh.creation.icosphere(1).apply_translation((3.0, 0, 0))
    model = linegeo.load(trimesh.Scene([box, ball]))
    assert len(model.label_names) == 2
    cx = model.vertices[model.faces].mean(axis=1)[:, 0]
    assert len(set(model.labels[cx < 1.5])) == 1 and len(set(model.labels[cx > 1.5])) == 1
    assert model.labels[cx < 1.5][0] != model.labels[cx > 1.5][0]
    assert np.count_nonzero(cx < 1.5) == 12 and np.count_nonzero(cx > 1.5) == 80


def test_label_array_overrides_and_string_labels():
    """String labels per face become label_names (one per distinct value),
    and model labels decode back to each face's input label."""
    V, F = meshes.unit_cube()
    normal_axis = np.abs(meshes.face_normals(V, F)).argmax(axis=1)
    labels = np.array(["x", "y", "z"])[normal_axis]
    model = linegeo.load((V, F), labels=labels)
    assert sorted(model.label_names) == ["x", "y", "z"]
    np.testing.assert_array_equal(np.asarray(model.label_names)[model.labels], labels[model.face_map])


def test_polygon_labels_are_one_per_input_face():
    """Labels for quads are one per input quad (as documented: a label per
    input face) and spread to both triangles of each quad: six faces with
    six labels make the 12 cube edges material edges, never the diagonals."""
    V, Q = meshes.quad_cube()
    model = linegeo.load((V, Q), labels=list("abcdef"))
    assert sorted(model.label_names) == list("abcdef")
    edges = linegeo.feature_edges(model, kinds="material")
    assert len(edges) == 12
    np.testing.assert_allclose(edges.lengths(), 1.0)


@given(m=st.integers(1, 40), delta=st.integers(-30, 30).filter(lambda d: d != 0))
def test_labels_of_the_wrong_length_raise(m, delta):
    """Any label array whose length differs from the face count raises a
    LabelError (a ValueError) naming the labels."""
    V, F = meshes.icosphere(1)
    F = F[:m]
    n = m + delta
    if n < 0:
        n = 0
    if n == m:
        n = m + 1
    with pytest.raises(LabelError, match="(?i)label"):
        linegeo.load((V, F), labels=np.zeros(n, int))


def test_labels_with_nan_or_wrong_shape_raise():
    """NaN labels and 2-D label arrays raise LabelError."""
    V, F = meshes.unit_cube()
    with pytest.raises(LabelError):
        linegeo.load((V, F), labels=np.full(12, np.nan))
    with pytest.raises(LabelError):
        linegeo.load((V, F), labels=np.zeros((12, 2)))


# ------------------------------------------------------------- bad input


def _tri():
    return np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float64)


BAD_ARRAYS = {
    "no vertices": ((np.zeros((0, 3)), np.zeros((0, 3), int)), r"(?i)no vertices|empty"),
    "no faces": ((_tri(), np.zeros((0, 3), int)), r"(?i)no .*faces|empty"),
    "empty face list": ((_tri(), []), r"(?i)no .*faces|empty"),
    "nan": ((np.array([[0, 0, 0], [1, np.nan, 0], [0, 1, 0]]), [[0, 1, 2]]), r"(?i)nan|finite"),
    "inf": ((np.array([[0, 0, 0], [1, 0, -np.inf], [0, 1, 0]]), [[0, 1, 2]]), r"(?i)inf|finite"),
    "negative index": ((_tri(), [[0, 1, -1]]), r"(?i)missing vert|index|range"),
    "too large index": ((_tri(), [[0, 1, 3]]), r"(?i)missing vert|index|range"),
    "two corners": ((_tri(), [[0, 1]]), r"(?i)3 corners|fewer|triangul"),
    "a face of two corners among triangles": ((_tri(), [[0, 1, 2], [1, 2]]), r"(?i)3 corners|fewer|triangul"),
    "non-integer indices": ((_tri(), [[0, 1, 1.5]]), r"(?i)integer"),
    "non-numeric vertices": (([["a", "b", "c"]] * 3, [[0, 1, 2]]), r"(?i)numeric|number"),
    "vertices of 2 coordinates": ((np.zeros((3, 2)), [[0, 1, 2]]), r"(?i)shape|\(n, 3\)"),
}


@pytest.mark.parametrize("case", list(BAD_ARRAYS))
def test_bad_arrays_raise_a_mesh_error_naming_the_problem(case):
    """Each bad (vertices, faces) pair raises MeshError (a LinegeoError and
    a ValueError) whose message names the problem."""
    source, pattern = BAD_ARRAYS[case]
    with pytest.raises(MeshError, match=pattern) as info:
        linegeo.load(source)
    assert isinstance(info.value, LinegeoError) and isinstance(info.value, ValueError)


def test_missing_file_raises(tmp_path):
    with pytest.raises(MeshError, match=r"(?i)no such file|not found|does not exist") as info:
        linegeo.load(tmp_path / "nope.obj")
    assert "nope.obj" in str(info.value)


def test_folder_raises(tmp_path):
    with pytest.raises(MeshError, match=r"(?i)folder|directory"):
        linegeo.load(tmp_path)


@pytest.mark.parametrize("name, content", [
    ("garbage.stl", bytes(range(256)) * 3),
    ("garbage.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2 3 4 5\n"),
    ("garbage.obj", b"\x00\xff\x13 not an obj at all \x88\x99\n" * 10),
    ("garbage.off", b"OFF\n3 1 0\n0 0 0\n1 0\n"),
    ("empty.obj", b""),
    ("text.xyzzy", b"hello"),
])
def test_unreadable_or_empty_files_raise(tmp_path, name, content):
    """A garbage, truncated, empty or unknown-format file raises MeshError
    (never another exception type, never an empty model)."""
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(MeshError):
        linegeo.load(path)


def test_unsupported_source_type_raises():
    with pytest.raises(MeshError, match=r"(?i)cannot read|give a path"):
        linegeo.load(12345)


def test_topology_and_contours_do_not_depend_on_the_thread_count(tmp_path):
    """The C kernels split work between OpenMP threads; with one thread
    allowed (``OMP_THREAD_LIMIT=1``, which a runtime may impose) the edge
    grouping, the winding check and a view's contour edges are the same.
    The mesh is big enough (327k faces) for the two-thread half-edge sort."""
    V, F = meshes.noisy_icosphere(7, sigma=0.01)
    np.savez(tmp_path / "mesh.npz", V=V, F=F)
    script = (
        "import sys, numpy as np, linegeo\n"
        "d = np.load(sys.argv[1]); m = linegeo.load((d['V'], d['F']))\n"
        "cam = linegeo.Camera.look_at((2.0, -2.5, 1.0), (0, 0, 0), fov=40.0, size=(400, 300))\n"
        "t = m.topology\n"
        "np.savez(sys.argv[2], edges=t.edges, edge_faces=t.edge_faces, face_edges=t.face_edges,\n"
        "         halfedges=t.edge_halfedges, contour=linegeo.silhouette_edges(m, cam).edge_ids)\n"
    )
    out = {}
    for limit in ("1", None):
        env = dict(os.environ)
        env.pop("OMP_THREAD_LIMIT", None)
        if limit:
            env["OMP_THREAD_LIMIT"] = limit
        target = tmp_path / f"out_{limit}.npz"
        subprocess.run([sys.executable, "-c", script, str(tmp_path / "mesh.npz"), str(target)], env=env, check=True)
        out[limit] = np.load(target)
    assert len(out["1"]["contour"]) > 1000
    for key in ("edges", "edge_faces", "face_edges", "halfedges", "contour"):
        np.testing.assert_array_equal(out["1"][key], out[None][key], err_msg=key)
