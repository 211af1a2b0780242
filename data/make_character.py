"""Build the bundled toon character: data/character.obj (+ .mtl) and
data/character.glb, the same mesh and materials in both.

A small bear in a shirt and a top hat, made of primitives united exactly with manifold3d, so the mesh is closed
and two-manifold and the creases where parts meet are exact.  Each part
keeps its material through the booleans (manifold3d's original ids), which
gives the material edges (M): skin (head, ears, arms, feet, muzzle),
clothes (the body's shirt), eyes, nose, hat and band.  The hat's brim and
crown give creases (C).  Running the script again rewrites the same
geometry: the same vertices, faces and materials, though another
manifold3d release may list them in another order and differ in the last
digits (tests/test_data.py compares the geometry, not the bytes).

It is modelled z up, facing -y (Blender's front), and written as both
formats say: +Y up (glTF by its specification, OBJ as Blender and most
exporters write it), so facing +z; Blender's own export turns it the same
way, (x, y, z) -> (x, z, -y).  The GLB holds one node with one mesh, a
primitive per material: one object, as the OBJ is.  Each
file says which versions made it: the OBJ's and MTL's second line, the
GLB's scene extras ("made_with").

    python data/make_character.py
"""

import sys
from pathlib import Path

import manifold3d as m3
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from made_with import made_with  # noqa: E402

MADE_WITH = made_with("make_character.py", "manifold3d", "trimesh")

SEG = 40

COLOURS = {
    "skin": (0.80, 0.55, 0.35),
    "clothes": (0.20, 0.45, 0.75),
    "eyes": (0.05, 0.05, 0.08),
    "nose": (0.15, 0.08, 0.06),
    "hat": (0.15, 0.15, 0.25),
    "band": (0.75, 0.15, 0.15),
}


def sphere(r, centre, scale=(1, 1, 1), seg=SEG):
    return m3.Manifold.sphere(r, seg).scale(scale).translate(centre)


def capsule(a, b, r):
    return m3.Manifold.batch_hull([sphere(r, a, seg=24), sphere(r, b, seg=24)])


def parts():
    yield "clothes", sphere(0.55, (0, 0, 0.6), (1.0, 0.9, 1.1))  # body in a shirt
    yield "skin", sphere(0.42, (0, 0, 1.45))  # head
    for s in (-1, 1):
        yield "skin", sphere(0.14, (s * 0.30, 0.0, 1.80))  # ears
        yield "skin", capsule((s * 0.45, 0.0, 0.85), (s * 0.75, -0.15, 0.45), 0.13)  # arms
        yield "skin", sphere(0.2, (s * 0.28, -0.1, 0.12), (1.0, 1.4, 0.6))  # feet
        yield "eyes", sphere(0.055, (s * 0.15, -0.36, 1.55))
    yield "skin", sphere(0.18, (0, -0.33, 1.38), (1.0, 0.8, 0.75))  # muzzle
    yield "nose", sphere(0.06, (0, -0.47, 1.44))
    brim = m3.Manifold.cylinder(0.03, 0.36, 0.36, SEG).translate((0, 0, 1.78))
    crown = m3.Manifold.cylinder(0.32, 0.22, 0.2, SEG).translate((0, 0, 1.80))
    band = m3.Manifold.cylinder(0.06, 0.225, 0.222, SEG).translate((0, 0, 1.81))
    yield "hat", brim
    yield "hat", crown
    yield "band", band


def build():
    names, pieces, ids = [], [], {}
    for name, shape in parts():
        shape = shape.as_original()
        ids[shape.original_id()] = name
        pieces.append(shape)
    solid = m3.Manifold.batch_boolean(pieces, m3.OpType.Add)
    mesh = solid.to_mesh()
    V = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    F = np.asarray(mesh.tri_verts, dtype=np.int64)
    run_index = np.asarray(mesh.run_index)
    run_ids = np.asarray(mesh.run_original_id)
    labels = np.empty(len(F), dtype=object)
    for start, stop, oid in zip(run_index[:-1] // 3, run_index[1:] // 3, run_ids):
        labels[start:stop] = ids[int(oid)]
    return V, F, labels


def y_up(V):
    """Blender's z-up coordinates as a +Y-up file holds them."""
    return np.column_stack([V[:, 0], V[:, 2], -V[:, 1]])


def write_obj(path: Path, V, F, labels):
    """The OBJ (+Y up) and its MTL; ``V`` is z up."""
    V = y_up(V)
    mtl = path.with_suffix(".mtl")
    with open(mtl, "w") as f:
        f.write(f"# linegeo bundled character's materials\n# {MADE_WITH}\n")
        for name, (r, g, b) in COLOURS.items():
            f.write(f"newmtl {name}\nKd {r} {g} {b}\n\n")
    with open(path, "w") as f:
        f.write(f"# linegeo bundled character: {len(V)} vertices, {len(F)} faces\n# {MADE_WITH}\n")
        f.write(f"mtllib {mtl.name}\n")
        np.savetxt(f, V, fmt="v %.6f %.6f %.6f")
        for name in COLOURS:
            sel = labels == name
            if sel.any():
                f.write(f"usemtl {name}\n")
                np.savetxt(f, F[sel] + 1, fmt="f %d %d %d")


def write_glb(path: Path, V, F, labels):
    """The GLB (+Y up): one node, "character", whose mesh has a primitive
    per material (trimesh writes the materials by name, but a mesh per
    node; the nodes are joined here).  ``V`` is z up."""
    import trimesh
    from trimesh.visual.material import PBRMaterial

    V = y_up(V)
    scene = trimesh.Scene(metadata={"made_with": MADE_WITH})
    for name, (r, g, b) in COLOURS.items():
        sel = labels == name
        if not sel.any():
            continue
        used, faces = np.unique(F[sel], return_inverse=True)
        mat = PBRMaterial(name=name, baseColorFactor=[int(255 * c) for c in (r, g, b)] + [255])
        part = trimesh.Trimesh(V[used], faces.reshape(-1, 3), process=False,
                               visual=trimesh.visual.TextureVisuals(material=mat))
        scene.add_geometry(part, node_name=name, geom_name=name)
    path.write_bytes(one_node(scene.export(file_type="glb"), "character"))


def one_node(glb: bytes, name: str) -> bytes:
    """A GLB whose meshes, each on a node of its own with no transform,
    become the primitives of one mesh on one node called ``name``."""
    import json
    import struct

    magic, version, _ = struct.unpack_from("<4sII", glb)
    n, kind = struct.unpack_from("<I4s", glb, 12)
    assert magic == b"glTF" and kind == b"JSON"
    doc = json.loads(glb[20:20 + n])
    rest = glb[20 + n:]
    assert all("matrix" not in node and "translation" not in node for node in doc["nodes"])
    prims = [p for node in doc["nodes"] if "mesh" in node for p in doc["meshes"][node["mesh"]]["primitives"]]
    doc["meshes"] = [{"name": name, "primitives": prims}]
    doc["nodes"] = [{"name": name, "mesh": 0}]
    doc["scenes"] = [{**doc["scenes"][doc.get("scene", 0)], "nodes": [0]}]
    doc["scene"] = 0
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)  # chunks are 4-byte aligned
    body = struct.pack("<I4s", len(text), b"JSON") + text + rest
    return struct.pack("<4sII", magic, version, 12 + len(body)) + body


if __name__ == "__main__":
    V, F, labels = build()
    here = Path(__file__).resolve().parent
    write_obj(here / "character.obj", V, F, labels)
    write_glb(here / "character.glb", V, F, labels)
    print(f"wrote {here / 'character.obj'} and .glb: {len(V)} vertices, {len(F)} faces, "
          f"materials {sorted(set(labels))}")
