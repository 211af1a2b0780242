"""glTF skins and animations posed on the CPU (``linegeo.skins``,
``linegeo.load(path, pose=...)``) against the analytic pose of the test rig
(``rigs.py``: a two-bone cylinder and one animation)."""

import numpy as np
import pytest

import linegeo
from linegeo.errors import LinegeoError, MeshError
from linegeo.skins import read_rig, sample, world_matrices

import rigs

pytest.importorskip("pygltflib")


@pytest.fixture(scope="module")
def rig_path(tmp_path_factory):
    return rigs.write_rig(tmp_path_factory.mktemp("rig") / "arm.glb")


def test_the_rig_is_read(rig_path):
    rig = read_rig(rig_path)
    assert [a[0] for a in rig.animations] == ["bend"] and rig.animations[0][2] == 1.0
    assert len(rig.skins) == 1 and rig.primitives[0].skin == 0
    np.testing.assert_allclose(rig.primitives[0].weights.sum(axis=1), 1.0)


@pytest.mark.parametrize("t", [0.0, 0.25, 0.49, 0.5, 0.8, 1.0, 1.7])
def test_the_posed_mesh_is_the_analytic_pose(rig_path, t):
    V0, _ = rigs.cylinder()
    m = linegeo.load(rig_path, pose=("bend", t), weld=False)
    # (the file holds float32: its positions and rotations to 1e-7)
    np.testing.assert_allclose(m.vertices, rigs.expected(V0, t), atol=1e-6 * m.scale)
    assert m.object_names == ("arm",) and m.label_names == ("skin",) and tuple(m.up) == (0.0, 1.0, 0.0)


def test_the_rest_pose_is_the_bind_pose_and_trimesh_agrees(rig_path):
    V0, _ = rigs.cylinder()
    rest = linegeo.load(rig_path, pose=(None, 0.0), weld=False)
    np.testing.assert_allclose(rest.vertices, V0, atol=1e-6)
    plain = linegeo.load(rig_path)  # trimesh's reading: the bind pose
    assert len(plain.faces) == len(rest.faces)
    np.testing.assert_allclose(np.sort(plain.vertices, axis=0), np.sort(linegeo.load(rig_path, pose=(None, 0)).vertices,
                                                                         axis=0), atol=1e-6)


def test_samplers_slerp_and_cubic_splines():
    from linegeo.skins import Channel

    half = np.radians(90) / 2
    c = Channel(0, "rotation", np.array([0.0, 2.0]), np.array([[0, 0, 0, 1], [0, 0, np.sin(half), np.cos(half)]]),
                "LINEAR")
    q = sample(c, 1.0)  # halfway: 45 degrees, by slerp (a lerp would not be unit)
    np.testing.assert_allclose(q, [0, 0, np.sin(np.radians(22.5)), np.cos(np.radians(22.5))], atol=1e-12)
    # a cubic spline through (0, 0) and (1, 1) with zero tangents: 3u^2 - 2u^3
    s = Channel(0, "translation", np.array([0.0, 1.0]), np.array([[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0],
                                                                   [1, 1, 1], [0, 0, 0]], float), "CUBICSPLINE")
    np.testing.assert_allclose(sample(s, 0.25), 3 * 0.25 ** 2 - 2 * 0.25 ** 3)
    np.testing.assert_allclose(sample(s, 5.0), [1, 1, 1])


def test_bad_poses(rig_path, tmp_path):
    with pytest.raises(LinegeoError, match="no animation 'walk'; the file has bend"):
        linegeo.load(rig_path, pose=("walk", 0.0))
    with pytest.raises(LinegeoError, match="index 0..0"):
        linegeo.load(rig_path, pose=(3, 0.0))
    with pytest.raises(MeshError, match="pose must be"):
        linegeo.load(rig_path, pose="bend")
    with pytest.raises(MeshError, match="finite"):
        linegeo.load(rig_path, pose=("bend", float("nan")))
    with pytest.raises(MeshError, match="only glTF"):
        from linegeo.bundled import bundled_character

        linegeo.load(bundled_character(), pose=(None, 0))
    bad = tmp_path / "bad.glb"
    bad.write_bytes(b"glTF\x02\x00\x00\x00garbage")
    with pytest.raises(MeshError, match="cannot read bad.glb"):
        linegeo.load(bad, pose=(None, 0))
    world = world_matrices(read_rig(rig_path), "bend", 1.0)
    assert np.allclose(world[2][:3, 3], rigs.PIVOT + [0.5, 0, 0])


@pytest.mark.parametrize("spoil, said", [
    (lambda g: setattr(g.skins[0], "joints", [1, 99]), "joints are not nodes"),
    (lambda g: setattr(g.animations[0].channels[0].target, "node", 99), "channel whose node"),
    (lambda g: setattr(g.nodes[0], "skin", 3), "malformed glTF|names skin 3"),
    (lambda g: setattr(g.accessors[2], "count", 5), "JOINTS_0 and WEIGHTS_0"),
    (lambda g: setattr(g.meshes[0].primitives[0].attributes, "POSITION", 40), "malformed glTF"),
])
def test_a_spoilt_rig_is_a_clear_error(rig_path, tmp_path, spoil, said):
    import pygltflib

    g = pygltflib.GLTF2().load(str(rig_path))
    spoil(g)
    bad = tmp_path / "bad.glb"
    g.save_binary(str(bad))
    with pytest.raises(MeshError, match=said):
        linegeo.load(bad, pose=("bend", 0.5))
