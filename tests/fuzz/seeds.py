"""The valid files the fuzzer starts from: small meshes in every format
linegeo reads (OBJ by its own C reader; PLY, STL, OFF, GLB and glTF by
trimesh), written with the features real exporters use, so mutations reach
every branch of the readers: texture and normal indices, quads and
n-gons, negative (relative) indices, materials, objects and groups
(o and g lines, or g lines alone), comments, binary
and text variants, vertex colours and face labels."""

from __future__ import annotations

import base64
import io
import json
import struct
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import meshes  # noqa: E402


def _obj_rich() -> bytes:
    """A quad cube with vt/vn, negative indices, two materials, objects,
    groups, smoothing, a line and a point element, odd spacing and a comment."""
    V, Q = meshes.quad_cube()
    out = ["# a cube as an exporter writes it", "mtllib cube.mtl", "o cube"]
    out += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in V]
    out += ["vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1", "vn 0 0 1", "vn 0 0 -1"]
    out += ["g top", "usemtl red", "s 1"]
    for i, q in enumerate(np.asarray(Q) + 1):
        if i == 3:
            out += ["g bottom", "usemtl blue", "s off"]
        if i % 3 == 0:
            out.append("f " + " ".join(f"{v}/{k + 1}/{1 + i % 2}" for k, v in enumerate(q)))
        elif i % 3 == 1:
            out.append("f " + " ".join(f"{v - len(V) - 1}//{1 + i % 2}" for v in q))  # relative indices
        else:
            out.append(f"f  {q[0]}\t{q[1]}   {q[2]} {q[3]}  ")
    out += ["l 1 2", "p 3"]
    return ("\n".join(out) + "\n").encode()


def _obj_objects(kind) -> bytes:
    """A torus cut into objects (``kind`` "o") or groups ("g", no o line):
    faces before the first, a repeated name, a name with spaces, a bare
    tag, a material, lines that start with the letters but are not tags,
    and a quad."""
    V, F = meshes.torus(n_major=12, n_minor=6)
    F = np.asarray(F) + 1
    out = ["# objects", "mtllib parts.mtl"] + [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in V] + ["vt 0 0"]
    tags = [None, "ring", "side panel", "", "ring", "\tinner\t", None]
    for j, part in enumerate(np.array_split(np.arange(len(F)), len(tags))):
        if tags[j] is not None:
            out.append(f"{kind} {tags[j]}" if tags[j] else kind)
        if j == 2:
            out += ["usemtl steel", "octave 1", "group 2", "s 1"]
        if kind == "o" and j == 4:
            out.append("g ignored group")
        rows = F[part]
        out += [f"f {a}/1 {b}/1 {c}/1" if j % 2 else f"f {a} {b} {c}" for a, b, c in rows]
    out.append("f 1 2 %d %d" % (len(V), len(V) - 1))  # a quad, in the object last named
    return ("\n".join(out) + "\n").encode()


def _obj_plain(V, F, header="") -> bytes:
    buf = io.StringIO()
    buf.write(header)
    np.savetxt(buf, V, fmt="v %.7g %.7g %.7g")
    np.savetxt(buf, np.asarray(F) + 1, fmt="f %d %d %d")
    return buf.getvalue().encode()


def _trimesh(V, F, **kw):
    import trimesh

    return trimesh.Trimesh(np.asarray(V, np.float64), np.asarray(F, np.int64), process=False, **kw)


def _ply_labelled(V, F, binary) -> bytes:
    """PLY with a per-face ``label`` property (what linegeo reads as labels)."""
    F = np.asarray(F, np.int64)
    head = ["ply", f"format {'binary_little_endian' if binary else 'ascii'} 1.0", f"element vertex {len(V)}",
            "property float x", "property float y", "property float z", f"element face {len(F)}",
            "property list uchar int vertex_indices", "property int label", "end_header"]
    labels = np.arange(len(F)) % 3
    if not binary:
        rows = [" ".join(f"{c:.6g}" for c in v) for v in V]
        rows += [f"3 {a} {b} {c} {k}" for (a, b, c), k in zip(F.tolist(), labels.tolist())]
        return ("\n".join(head + rows) + "\n").encode()
    rec = np.zeros(len(F), dtype=[("n", "u1"), ("idx", "<i4", 3), ("label", "<i4")])
    rec["n"], rec["idx"], rec["label"] = 3, F, labels
    return ("\n".join(head) + "\n").encode() + np.asarray(V, "<f4").tobytes() + rec.tobytes()


def _gltf_embedded(glb: bytes) -> bytes:
    """The glTF (JSON) form of a GLB, its binary chunk as a data URI."""
    n = struct.unpack_from("<I", glb, 12)[0]
    tree = json.loads(glb[20:20 + n])
    binary = glb[20 + n + 8:]
    tree["buffers"] = [{"byteLength": len(binary),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(binary).decode()}]
    return json.dumps(tree).encode()


@lru_cache(maxsize=1)
def seeds() -> tuple:
    """``((name, suffix, bytes), ...)``, made once per process."""
    import trimesh

    cube_V, cube_F = meshes.unit_cube()
    ico_V, ico_F = meshes.icosphere(1)
    cyl_V, cyl_F = meshes.open_cylinder(1.0, 1.0, 8)
    tor_V, tor_F = meshes.torus(n_major=12, n_minor=6)
    ico = _trimesh(ico_V, ico_F)
    coloured = _trimesh(cube_V, cube_F, vertex_colors=np.tile([200, 30, 30, 255], (len(cube_V), 1)))
    scene = trimesh.Scene()
    scene.add_geometry(_trimesh(tor_V, tor_F), node_name="torus")
    scene.add_geometry(coloured, node_name="box", transform=trimesh.transformations.translation_matrix([2, 0, 0]))
    glb = scene.export(file_type="glb")
    out = [
        ("rich", ".obj", _obj_rich()),
        ("icosphere", ".obj", _obj_plain(ico_V, ico_F, "o sphere\nusemtl skin\n")),
        ("open_cylinder", ".obj", _obj_plain(cyl_V, cyl_F).replace(b"\n", b"\r\n")),
        ("objects", ".obj", _obj_objects("o")),
        ("groups", ".obj", _obj_objects("g").replace(b"\n", b"\r\n")),
        ("torus", ".ply", _ply_labelled(tor_V, tor_F, binary=False)),
        ("torus_binary", ".ply", _ply_labelled(tor_V, tor_F, binary=True)),
        ("icosphere", ".stl", ico.export(file_type="stl_ascii").encode()),
        ("icosphere_binary", ".stl", ico.export(file_type="stl")),
        ("cube", ".off", coloured.export(file_type="off").encode()),
        ("scene", ".glb", glb),
        ("scene", ".gltf", _gltf_embedded(glb)),
    ]
    return tuple(out)
