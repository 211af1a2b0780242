"""Inputs the fuzzer (tests/fuzz/) found that ended in something other
than a drawing or a LinegeoError, kept as plain cases."""

import json
import struct
import subprocess
import sys
import warnings

import numpy as np
import pytest

import linegeo


def _glb(positions, indices, colors=None) -> bytes:
    """A one-triangle-list GLB written by hand, so it can lie."""
    P = np.asarray(positions, "<f4").tobytes()
    I = np.asarray(indices, "<u2").tobytes()
    I += b"\0" * (-len(I) % 4)
    C = b"" if colors is None else np.asarray(colors, "<f4").tobytes()
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": len(P)},
             {"buffer": 0, "byteOffset": len(P), "byteLength": len(I)}]
    accessors = [{"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3",
                  "min": np.min(positions, 0).tolist(), "max": np.max(positions, 0).tolist()},
                 {"bufferView": 1, "componentType": 5123, "count": len(indices), "type": "SCALAR"}]
    attributes = {"POSITION": 0}
    if colors is not None:
        views.append({"buffer": 0, "byteOffset": len(P) + len(I), "byteLength": len(C)})
        accessors.append({"bufferView": 2, "componentType": 5126, "count": len(colors), "type": "VEC4"})
        attributes["COLOR_0"] = 2
    binary = P + I + C
    tree = {"asset": {"version": "2.0"}, "buffers": [{"byteLength": len(binary)}], "bufferViews": views,
            "accessors": accessors, "meshes": [{"primitives": [{"attributes": attributes, "indices": 1}]}],
            "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    text = json.dumps(tree).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(binary), 0x004E4942) + binary
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


TRIANGLE = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


def test_glb_whose_indices_pass_its_coloured_vertices(tmp_path):
    """trimesh raised IndexError while averaging vertex colours over faces
    that index missing vertices (fuzz case 33, seed 0)."""
    path = tmp_path / "bad.glb"
    path.write_bytes(_glb(TRIANGLE, [0, 1, 446], colors=np.ones((3, 4))))
    with pytest.raises(linegeo.MeshError, match="bad.glb"):
        linegeo.load(path)
    path.write_bytes(_glb(TRIANGLE, [0, 1, 2], colors=np.ones((3, 4))))  # the same file, honest, loads
    assert len(linegeo.load(path).faces) == 1


def test_gltf_positions_of_four_components(tmp_path):
    """POSITION pointing at a VEC4 accessor (a deleted accessor shifts the
    others) reached numpy as a shape error in trimesh's node transform: a
    ValueError, not a LinegeoError (fuzz case 298, seed 0)."""
    import base64

    glb = _glb(TRIANGLE, [0, 1, 2])
    n = struct.unpack_from("<I", glb, 12)[0]
    tree = json.loads(glb[20:20 + n])
    tree["accessors"][0].update(type="VEC4", count=2, min=[0, 0, 0, 0], max=[1, 1, 1, 1])
    tree["nodes"][0]["matrix"] = [1.0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 2, 0, 0, 1]
    tree["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(glb[20 + n + 8:]).decode()
    path = tmp_path / "bad.gltf"
    path.write_text(json.dumps(tree))
    with pytest.raises(linegeo.MeshError, match="bad.gltf"):
        linegeo.load(path)


@pytest.mark.parametrize("scale", [1e69, 1e140, 1e300])
def test_coordinates_too_far_out_for_the_geometry(scale):
    """Vertices near 1e140 made the weld tolerance infinite (every vertex in
    one cell) and near 1e69 overflowed the smooth contours' weights and the
    float32 ray scene, with numpy warnings and wrong drawings (fuzz seeds 0
    and 11)."""
    V = np.array(TRIANGLE + [[0, 0, 1]], np.float64) * scale
    F = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]
    with pytest.raises(linegeo.MeshError, match="coordinates reach"):
        linegeo.load((V, F))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        model = linegeo.load((V / scale * 1e17, F))  # far out, but inside the bound: draws without a warning
        linegeo.draw(model, linegeo.Camera.frame(model.vertices, size=(64, 48)), smooth=True)


def test_the_command_prints_no_traceback_that_trimesh_logs(tmp_path):
    """trimesh logs the traceback of an ASCII STL normal it cannot parse;
    with no handler of the application's own, Python printed it to the
    command's stderr (the fuzzer's command check, on a mutated STL)."""
    path = tmp_path / "odd.stl"
    path.write_text("solid x\nfacet normal 0 0 1 x\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                    "endloop\nendfacet\nendsolid x\n")
    proc = subprocess.run([sys.executable, "-m", "linegeo.cli", "draw", str(path), "-o", str(tmp_path / "d.svg")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and "failed to extract" not in proc.stderr, proc.stderr
    assert (tmp_path / "d.svg").exists()
