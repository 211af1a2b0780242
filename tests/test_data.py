"""The bundled data: the character and the primitives in data/ are what
their scripts make, and they load as the meshes the tests build."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import linegeo

DATA = Path(__file__).resolve().parents[1] / "data"


def _module(name):
    spec = importlib.util.spec_from_file_location(name, DATA / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


PRIMITIVES = _module("make_primitives").PRIMITIVES


@pytest.mark.parametrize("name", sorted(PRIMITIVES))
def test_primitive_file_is_the_test_mesh(name):
    V, F = PRIMITIVES[name]()
    model = linegeo.load(DATA / f"{name}.obj", weld=False)
    np.testing.assert_allclose(model.vertices, V, atol=1e-9)  # written with 9 decimals
    assert len(model.faces) == len(F)
    assert {tuple(sorted(f)) for f in model.faces.tolist()} == {tuple(sorted(f)) for f in np.asarray(F).tolist()}


def test_character_files_are_what_the_script_makes(tmp_path):
    """The script rebuilds the character exactly: same vertices, faces and
    materials as the bundled OBJ."""
    mod = _module("make_character")
    V, F, labels = mod.build()
    mod.write_obj(tmp_path / "character.obj", V, F, labels)
    assert (tmp_path / "character.obj").read_bytes() == (DATA / "character.obj").read_bytes()
    model = linegeo.load(DATA / "character.obj")
    assert {"skin", "clothes", "eyes"} <= set(model.label_names)
    assert model.report.orientable and (model.topology.edge_face_count == 2).all()  # closed, manifold


def test_character_glb_has_the_same_mesh_and_materials():
    a = linegeo.load(DATA / "character.obj")
    b = linegeo.load(DATA / "character.glb")
    assert len(a.vertices) == len(b.vertices) and len(a.faces) == len(b.faces)
    assert set(a.label_names) == set(b.label_names)
    for name in a.label_names:  # each material covers the same area (GLB holds float32)
        area_a = a.face_areas[a.labels == a.label_names.index(name)].sum()
        area_b = b.face_areas[b.labels == b.label_names.index(name)].sum()
        assert area_a == pytest.approx(area_b, rel=1e-5)
