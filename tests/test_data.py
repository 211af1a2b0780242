"""The bundled data: the character and the primitives in data/ are what
their scripts make, and they load as the meshes the tests build.

The scripts go through third-party libraries (manifold3d's booleans,
trimesh's exporters) whose releases list the same solid's vertices in
another order and with other last digits, so these tests compare geometry:
vertices as a set of rows, faces as sets of corner positions, materials
per face, and for the character its topology, volume and area.  Never
bytes or order.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import linegeo
import meshes

DATA = Path(__file__).resolve().parents[1] / "data"


def _module(name):
    spec = importlib.util.spec_from_file_location(name, DATA / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


PRIMITIVES = _module("make_primitives").PRIMITIVES


def match_rows(A, B, tol):
    """The row of ``B`` that each row of ``A`` is, within ``tol`` per
    coordinate; asserts that this is a one-to-one matching of the sets."""
    A, B = np.asarray(A, np.float64), np.asarray(B, np.float64)
    assert A.shape == B.shape, (A.shape, B.shape)
    dist, idx = cKDTree(B).query(A, p=np.inf)
    assert dist.max(initial=0.0) <= tol, f"a vertex is {dist.max():.3g} from every other vertex"
    assert len(np.unique(idx)) == len(B), "two vertices matched one"
    return idx


def face_set(F, labels=None):
    """Faces as rows of corner ids, each turned to start at its smallest id
    (the same triangle with the same orientation gives the same row), with
    the face's label as a fourth column; sorted, so equal sets compare equal."""
    F = np.asarray(F, np.int64)
    turn = np.argmin(F, axis=1)[:, None]
    rows = np.take_along_axis(F, (turn + np.arange(3)) % 3, axis=1)
    if labels is not None:
        rows = np.column_stack([rows, labels])
    return rows[np.lexsort(rows.T[::-1])]


def assert_same_geometry(V, F, labels, W, G, glabels, tol):
    """(V, F, labels) and (W, G, glabels) are one mesh: the same vertex set
    within ``tol``, the same triangles (by corner positions, with their
    orientation) and the same label on each triangle."""
    to_w = match_rows(V, W, tol)
    np.testing.assert_array_equal(face_set(to_w[F], labels), face_set(G, glabels))


@pytest.mark.parametrize("name", sorted(PRIMITIVES))
def test_primitive_file_is_the_test_mesh(name):
    V, F = PRIMITIVES[name]()
    model = linegeo.load(DATA / f"{name}.obj", weld=False)
    assert_same_geometry(V, F, None, model.vertices, model.faces, None, tol=1e-9)  # written with 9 decimals


def _named_labels(model):
    return np.asarray(model.label_names, dtype=object)[model.labels].astype(str)


def test_character_files_are_what_the_script_makes(tmp_path):
    """The script rebuilds the character: the same vertices, faces and
    materials as the bundled OBJ once written the same way, closed and
    two-manifold, with the same volume and area."""
    mod = _module("make_character")
    V, F, labels = mod.build()
    mod.write_obj(tmp_path / "character.obj", V, F, labels)
    made = linegeo.load(tmp_path / "character.obj", weld=False)
    bundled = linegeo.load(DATA / "character.obj", weld=False)
    assert_same_geometry(made.vertices, made.faces, _named_labels(made),
                         bundled.vertices, bundled.faces, _named_labels(bundled), tol=1e-9)
    assert {"skin", "clothes", "eyes"} <= set(bundled.label_names)
    for model in (made, linegeo.load(DATA / "character.obj")):
        assert model.report.orientable and (model.topology.edge_face_count == 2).all()  # closed, manifold
    assert made.face_areas.sum() == pytest.approx(bundled.face_areas.sum(), rel=1e-9)
    volume = [meshes.signed_volume(m.vertices, m.faces) for m in (made, bundled)]
    assert volume[0] == pytest.approx(volume[1], rel=1e-9)
    assert volume[1] > 0  # outward winding


def test_geometry_comparison_sees_a_change():
    """The comparison is not blind: a moved vertex, a flipped face or a
    relabelled face each fail it, while a reordering passes."""
    V, F = PRIMITIVES["cube"]()
    V, F = np.asarray(V, np.float64), np.asarray(F, np.int64)
    labels = np.arange(len(F)) % 2
    perm = np.random.default_rng(0).permutation(len(V))
    inv = np.argsort(perm)
    order = np.random.default_rng(1).permutation(len(F))
    assert_same_geometry(V, F, labels, V[perm], inv[F][order][:, [1, 2, 0]], labels[order], tol=1e-9)
    moved = V.copy()
    moved[3, 1] += 1e-8
    with pytest.raises(AssertionError):
        assert_same_geometry(V, F, labels, moved, F, labels, tol=1e-9)
    with pytest.raises(AssertionError):
        assert_same_geometry(V, F, labels, V, F[:, ::-1], labels, tol=1e-9)
    with pytest.raises(AssertionError):
        assert_same_geometry(V, F, labels, V, F, 1 - labels, tol=1e-9)


def test_data_files_say_what_made_them():
    for path in [*DATA.glob("*.obj"), DATA / "character.mtl"]:
        second = path.read_text().splitlines()[1]
        assert second.startswith("# made by data/make_") and "manifold3d " in second, (path.name, second)
    import trimesh

    scene = trimesh.load(DATA / "character.glb", force="scene")
    assert "manifold3d " in scene.metadata.get("made_with", ""), scene.metadata


def test_character_glb_has_the_same_mesh_and_materials():
    a = linegeo.load(DATA / "character.obj")
    b = linegeo.load(DATA / "character.glb")
    assert len(a.vertices) == len(b.vertices) and len(a.faces) == len(b.faces)
    assert set(a.label_names) == set(b.label_names)
    for name in a.label_names:  # each material covers the same area (GLB holds float32)
        area_a = a.face_areas[a.labels == a.label_names.index(name)].sum()
        area_b = b.face_areas[b.labels == b.label_names.index(name)].sum()
        assert area_a == pytest.approx(area_b, rel=1e-5)
