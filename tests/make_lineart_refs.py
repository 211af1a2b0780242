"""Reference intersection lines from Blender 3.4's Line Art, the peer of
linegeo's intersection lines (Freestyle has none).

Usage (from the repository root, with the project's virtual environment)::

    .venv/bin/python tests/make_lineart_refs.py          # all cases, ~1 min

It writes into ``tests/lineart_refs/``:

- the scenes given to Blender, as OBJ with one ``o`` per object (z up, as
  the peer script imports them: coordinates as they are);
- ``<case>.svg``: Line Art's visible intersection strokes
  (``lineart_dump.py --source scene --types intersection``), pixel
  polylines in Blender's camera convention;
- ``cases.json``: every case's scene, eye, target, up, fov and size, the
  Blender version and the SHA-256 of the peer script.

The scenes are interpenetrating parts that are not unioned: three
spheres pushed into each other, a capsule through a torus, a plate
through a box, and the bundled character's primitives before the union
(head, body, arms, ears, feet, muzzle, hat...).
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
REFS = HERE / "lineart_refs"
PEER = Path(os.environ.get("LINEGEO_LINEART_SCRIPT", "/work/shared/peers/blender/lineart_dump.py"))
SIZE = (640, 480)
FOV = 40.0
UP = (0.0, 0.0, 1.0)


def scenes() -> dict:
    """Scene name -> list of (object name, vertices, faces)."""
    import trimesh

    def sphere(r, c, sub=4):
        s = trimesh.creation.icosphere(sub, r)
        return s.vertices + c, s.faces

    torus = trimesh.creation.torus(1.0, 0.3, major_sections=96, minor_sections=32)
    capsule = trimesh.creation.capsule(height=2.0, radius=0.2, count=[32, 32])
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    plate = trimesh.creation.box((2.0, 1.6, 0.04))
    plate.apply_transform(trimesh.transformations.rotation_matrix(0.3, [1, 0.2, 0]))
    return {
        "spheres": [("a", *sphere(1.0, (0, 0, 0))), ("b", *sphere(0.8, (1.2, 0, 0))),
                    ("c", *sphere(0.5, (0.3, 0.9, 0.2)))],
        "capsule_torus": [("torus", torus.vertices, torus.faces),
                          ("capsule", capsule.vertices + [1.0, 0.0, 0.0], capsule.faces)],
        "plate_box": [("box", box.vertices, box.faces), ("plate", plate.vertices, plate.faces)],
        "character_parts": character_parts(),
    }


def character_parts():
    """The bundled character's primitives as separate objects (the
    character before ``data/make_character.py`` unions them), z up.

    The hat band rests exactly on the brim there (its bottom in the brim's
    top plane).  Line Art draws a line where parts only touch; linegeo,
    by design, does not (touching and coplanar faces give no intersection
    line, tests/test_intersections.py): here the band is pushed 0.005 into
    the brim, so that it crosses it and both draw that circle."""
    sys.path.insert(0, str(ROOT / "data"))
    import make_character

    out = []
    for i, (material, shape) in enumerate(make_character.parts()):  # one per part
        if material == "band":
            shape = shape.translate((0.0, 0.0, -0.005))
        mesh = shape.to_mesh()
        V = np.asarray(mesh.vert_properties, np.float64)[:, :3]
        out.append((f"{material}{i}", V, np.asarray(mesh.tri_verts, np.int64)))
    return out


# case -> (scene, eye, target): generic perspective views
CASES = {
    "spheres_a": ("spheres", (2.9, -3.6, 2.1), (0.4, 0.2, 0.0)),
    "spheres_b": ("spheres", (1.6, 3.9, 1.2), (0.4, 0.3, 0.0)),
    "spheres_c": ("spheres", (3.8, 1.1, 2.6), (0.5, 0.2, 0.0)),
    "capsule_torus_a": ("capsule_torus", (2.7, -3.3, 1.6), (0.3, 0.0, 0.0)),
    "capsule_torus_b": ("capsule_torus", (3.6, 1.2, -1.5), (0.6, 0.0, 0.0)),
    "plate_box_a": ("plate_box", (2.2, -2.9, 1.7), (0.0, 0.0, 0.0)),
    "character_parts_a": ("character_parts", (1.7, -3.4, 2.3), (0.0, 0.0, 1.05)),
    "character_parts_b": ("character_parts", (-2.1, -2.6, 1.8), (0.0, 0.0, 1.1)),
}


def write_scene(path, objects):
    """An OBJ with one ``o`` per object (vertex ids shared across them)."""
    with open(path, "w") as f:
        f.write(f"# {Path(path).stem}: {len(objects)} objects (tests/make_lineart_refs.py)\n")
        base = 1
        for name, V, F in objects:
            f.write(f"o {name}\n")
            for v in V:
                f.write("v %.9g %.9g %.9g\n" % tuple(v))
            for t in np.asarray(F) + base:
                f.write("f %d %d %d\n" % tuple(t))
            base += len(V)


def fmt(v):
    return ",".join(repr(float(x)) for x in v)


def run_lineart(case, out_svg, blender="blender", timeout=300):
    scene, eye, target = CASES[case]
    with tempfile.TemporaryDirectory() as tmp:
        prefix = Path(tmp) / f"{case}_"
        cmd = [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", str(PEER), "--",
               str(REFS / f"{scene}.obj"), f"--eye={fmt(eye)}", f"--target={fmt(target)}", f"--up={fmt(UP)}",
               "--fov", repr(FOV), "--width", str(SIZE[0]), "--height", str(SIZE[1]), "--source", "scene",
               "--types", "intersection", "--out", str(prefix)]
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        svg = Path(f"{prefix}lineart.svg")
        if res.returncode != 0 or not svg.exists():
            raise RuntimeError(f"Blender failed on {case} (rc {res.returncode}):\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}")
        shutil.copyfile(svg, out_svg)


def describe_cases():
    return {c: {"scene": s, "obj": f"{s}.obj", "eye": list(e), "target": list(t), "up": list(UP), "fov": FOV,
                "size": list(SIZE)} for c, (s, e, t) in CASES.items()}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    REFS.mkdir(exist_ok=True)
    for name, objects in scenes().items():
        write_scene(REFS / f"{name}.obj", objects)
    for case in argv or CASES:
        run_lineart(case, REFS / f"{case}.svg")
        print("wrote", REFS / f"{case}.svg")
    version = subprocess.run(["blender", "-b", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    meta = {"blender": version, "peer_sha256": hashlib.sha256(PEER.read_bytes()).hexdigest(),
            "cases": describe_cases()}
    (REFS / "cases.json").write_text(json.dumps(meta, indent=1) + "\n")


if __name__ == "__main__":
    main()
