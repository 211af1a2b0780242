"""Reference line drawings from Blender 3.4's Freestyle, the peer of ``linegeo.draw``.

Usage (from the repository root, with the project's virtual environment)::

    .venv/bin/python tests/make_blender_refs.py            # all 16 cases, ~2 min
    .venv/bin/python tests/make_blender_refs.py cube_a     # some cases only

It writes into ``tests/blender_refs/``:

- the meshes given to Blender, as OBJ (``cube.obj``, ``icosphere.obj``,
  ``torus.obj``, ``openbox.obj``, ``opentorus.obj``, ``*_smooth.obj``, and
  ``character.obj`` + ``character.mtl`` copied from ``data/``), so the test
  loads exactly the same mesh in linegeo;
- ``<case>.svg``: Freestyle's SVG for each case (silhouette, border, crease
  and material boundary; visible lines only), as the SVG exporter add-on
  wrote it: 12 cases (4 meshes x 3 views); 2 with open edges
  (``openbox_a``, ``opentorus_a``: ``openbox.obj`` / ``opentorus.obj``, the
  cube and torus with faces taken away); and 2 for the shading
  question (``*_smooth``: the mesh written with ``s 1`` as
  ``icosphere_smooth.obj`` / ``torus_smooth.obj``, and Freestyle's face
  smoothness switched on in a patched copy of the peer script);
- ``cameras.json``: every case's mesh, eye, target, up, vertical fov, size,
  and the crease angle both ways (linegeo 40 = Freestyle 140), plus the
  Blender version and the SHA-256 of the peer script.

Blender runs the peer script ``freestyle_svg.py`` (by default
``/work/shared/peers/blender/freestyle_svg.py``; set ``LINEGEO_FREESTYLE_SCRIPT``
to use another copy) with the EEVEE engine, no Sampling modifier (raw chain
vertices), butt caps, culling off and *face smoothness off* (the peer's
setting), so every face is flat for Freestyle, whatever the OBJ's shading,
and its silhouettes are mesh contour edges: linegeo's ``smooth=False``.

The module also holds what the test and the figure script share: the cases,
the SVG reader, the rasteriser and the coverage figures.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
REFS = HERE / "blender_refs"
PEER = Path(os.environ.get("LINEGEO_FREESTYLE_SCRIPT", "/work/shared/peers/blender/freestyle_svg.py"))

LINES = ("silhouette", "boundary", "crease", "material")
CREASE = 40.0  # linegeo: angle between face normals; Freestyle: 180 - this (dihedral angle)
SIZE = (640, 480)
FOV = 40.0
UP = (0.0, 0.0, 1.0)
TOLERANCE = 1.5  # px
STEP = 0.25  # px between samples when rasterising

# case -> (mesh, eye, target): three generic perspective views per mesh.
CASES = {
    "cube_a": ("cube", (2.3, -3.1, 1.9), (0.0, 0.0, 0.0)),
    "cube_b": ("cube", (-3.2, -1.4, 2.2), (0.05, 0.0, 0.0)),
    "cube_c": ("cube", (1.7, 2.9, -1.6), (0.0, 0.05, 0.0)),
    "icosphere_a": ("icosphere", (2.6, -2.9, 1.4), (0.0, 0.0, 0.0)),
    "icosphere_b": ("icosphere", (-3.3, 1.1, 2.0), (0.0, 0.0, 0.05)),
    "icosphere_c": ("icosphere", (0.7, 3.6, -1.3), (0.03, 0.0, 0.0)),
    "torus_a": ("torus", (3.1, -3.6, 2.9), (0.0, 0.0, 0.0)),
    "torus_b": ("torus", (-4.4, -1.9, 1.1), (0.0, 0.0, 0.0)),
    "torus_c": ("torus", (1.3, 2.2, 4.8), (0.1, 0.0, 0.0)),
    "character_a": ("character", (1.58, -3.31, 2.3), (0.0, 0.0, 1.05)),
    "character_b": ("character", (-2.81, -2.16, 1.3), (0.0, 0.0, 1.0)),
    "character_c": ("character", (2.45, 2.59, 2.45), (0.0, 0.0, 1.1)),
}

# Extra cases with open edges (Freestyle's "border", linegeo's "boundary"),
# which the four closed meshes above do not have: the cube without its top
# face (one looks into the box) and the torus with a quarter cut away.
OPEN_CASES = {
    "openbox_a": ("openbox", (2.3, -3.1, 2.6), (0.0, 0.0, 0.0)),
    "opentorus_a": ("opentorus", (-2.0, 2.5, 3.9), (0.0, 0.0, 0.0)),
}

# Extra cases for the shading question: the same views, the mesh written with
# ``s 1`` (Blender imports every face smooth-shaded) and Freestyle's "face
# smoothness" switched on, so that Freestyle draws interpolated contours.
# linegeo is compared with smooth=True there.
SMOOTH_CASES = {"icosphere_a_smooth": "icosphere_a", "torus_b_smooth": "torus_b"}
ALL_CASES = list(CASES) + list(OPEN_CASES) + list(SMOOTH_CASES)


def case_info(case):
    """``(mesh file stem, eye, target, smooth)`` of a case."""
    if case in SMOOTH_CASES:
        mesh, eye, target = CASES[SMOOTH_CASES[case]]
        return f"{mesh}_smooth", eye, target, True
    mesh, eye, target = CASES[case] if case in CASES else OPEN_CASES[case]
    return mesh, eye, target, False


# -- meshes ---------------------------------------------------------------
def mesh_arrays(name):
    """Vertices and faces of a generated mesh (not the character)."""
    import trimesh

    if name == "cube":
        m = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    elif name == "icosphere":
        m = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    elif name == "torus":
        m = trimesh.creation.torus(major_radius=1.0, minor_radius=0.35, major_sections=48, minor_sections=24)
    elif name == "openbox":  # the cube without the two triangles of its top
        V, F = mesh_arrays("cube")
        return V, F[V[F].mean(axis=1)[:, 2] < 0.49]
    elif name == "opentorus":  # the torus without the faces in the quadrant x > 0.3, y < 0
        V, F = mesh_arrays("torus")
        c = V[F].mean(axis=1)
        return V, F[~((c[:, 0] > 0.3) & (c[:, 1] < 0))]
    else:
        raise KeyError(name)
    return np.asarray(m.vertices, np.float64), np.asarray(m.faces, np.int64)


def write_obj(path, V, F, smooth=False):
    """A plain OBJ: ``v`` and ``f`` lines only (no normals; no ``s`` group,
    so Blender imports every face flat, unless ``smooth``: then ``s 1``)."""
    with open(path, "w") as f:
        f.write(f"# {Path(path).stem}: {len(V)} vertices, {len(F)} triangles (tests/make_blender_refs.py)\n")
        if smooth:
            f.write("s 1\n")
        for v in V:
            f.write("v %.9g %.9g %.9g\n" % tuple(v))
        for t in F + 1:
            f.write("f %d %d %d\n" % tuple(t))


def write_meshes(out=REFS):
    out.mkdir(parents=True, exist_ok=True)
    for name in ("cube", "icosphere", "torus", "openbox", "opentorus"):
        write_obj(out / f"{name}.obj", *mesh_arrays(name))
    for name in {case_info(c)[0] for c in SMOOTH_CASES}:
        write_obj(out / f"{name}.obj", *mesh_arrays(name.removesuffix("_smooth")), smooth=True)
    for ext in ("obj", "mtl"):
        shutil.copyfile(ROOT / "data" / f"character.{ext}", out / f"character.{ext}")


def mesh_path(mesh, refs=REFS):
    return refs / f"{mesh}.obj"


# -- Blender --------------------------------------------------------------
def fmt(v):
    return ",".join(repr(float(x)) for x in v)


def blender_command(case, prefix, refs=REFS, peer=PEER, blender="blender"):
    mesh, eye, target, _ = case_info(case)
    return [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", str(peer), "--",
            str(mesh_path(mesh, refs)), f"--eye={fmt(eye)}", f"--target={fmt(target)}", f"--up={fmt(UP)}",
            "--fov", repr(FOV), "--width", str(SIZE[0]), "--height", str(SIZE[1]),
            "--crease", repr(180.0 - CREASE), "--engine", "BLENDER_EEVEE", "--out", str(prefix)]


def run_blender(case, out_svg, refs=REFS, peer=PEER, blender="blender", timeout=300):
    """Run Freestyle on one case and copy its SVG to ``out_svg``."""
    with tempfile.TemporaryDirectory() as tmp:
        prefix = Path(tmp) / f"{case}_"
        if case_info(case)[3]:  # the peer script with Freestyle's face smoothness on
            text = Path(peer).read_text()
            if text.count("fs.use_smoothness = False") != 1:
                raise RuntimeError(f"{peer}: cannot find the line 'fs.use_smoothness = False' to switch it on")
            peer = Path(tmp) / "freestyle_svg_smooth.py"
            peer.write_text(text.replace("fs.use_smoothness = False", "fs.use_smoothness = True"))
        cmd = blender_command(case, prefix, refs, peer, blender)
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        svg = Path(f"{prefix}0001.svg")
        if res.returncode != 0 or not svg.exists():
            raise RuntimeError(f"Blender failed on {case} (rc {res.returncode}):\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}")
        shutil.copyfile(svg, out_svg)
    return res.stdout


def blender_version(blender="blender"):
    out = subprocess.run([blender, "-b", "--factory-startup", "--version"], capture_output=True, text=True).stdout
    return out.splitlines()[0].strip() if out else "unknown"


def describe_cases():
    out = {}
    for case in ALL_CASES:
        mesh, eye, target, smooth = case_info(case)
        out[case] = {"mesh": mesh, "obj": f"{mesh}.obj", "eye": list(eye), "target": list(target), "up": list(UP),
                     "fov": FOV, "fov_axis": "vertical", "size": list(SIZE), "crease_linegeo": CREASE,
                     "crease_freestyle": 180.0 - CREASE, "lines": list(LINES),
                     "freestyle_face_smoothness": smooth, "linegeo_smooth": smooth}
    return out


# -- reading and comparing ------------------------------------------------
_NUM = r"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?"


def read_freestyle_svg(path):
    """``(width, height, polylines)`` of a Freestyle SVG: every ``<path d="M
    x, y x, y ...">`` is one polyline (a list of ``(n, 2)`` pixel arrays)."""
    txt = Path(path).read_text()
    head = re.search(r"<svg\b[^>]*>", txt).group(0)
    W = int(round(float(re.search(r'\bwidth="([\d.]+)', head).group(1))))
    H = int(round(float(re.search(r'\bheight="([\d.]+)', head).group(1))))
    polys = []
    for d in re.findall(r'<path\b[^>]*?\bd="([^"]*)"', txt):
        if re.search(r"[A-LN-Za-ln-z]", d):
            raise ValueError(f"{path}: unexpected path command in {d[:80]!r}")
        for sub in re.split(r"[Mm]", d):  # one subpath per M
            nums = [float(x) for x in re.findall(_NUM, sub)]
            if len(nums) >= 2:
                polys.append(np.asarray(nums, np.float64).reshape(-1, 2))
    return W, H, polys


def rasterize_polylines(polys, W, H, step=STEP):
    """Boolean ``(H, W)`` image of polylines, sampled exactly as
    ``linegeo.compare.rasterize`` samples a drawing (it is the same code)."""
    from linegeo.compare import rasterize_segments

    segs = [np.stack([p[:-1], p[1:]], axis=1) for p in polys if len(p) >= 2]
    if not segs:
        return np.zeros((H, W), bool)
    s = np.concatenate(segs)
    return rasterize_segments(s[:, 0], s[:, 1], 1, W, H, step) > 0


def camera(case):
    import linegeo

    _, eye, target, _ = case_info(case)
    return linegeo.Camera.look_at(eye, target, UP, FOV, SIZE)


_MODELS = {}


def model(mesh, refs=REFS):
    import linegeo

    key = (mesh, str(refs))
    if key not in _MODELS:
        _MODELS[key] = linegeo.load(mesh_path(mesh, refs))
    return _MODELS[key]


def linegeo_drawing(case, refs=REFS, smooth=None):
    """linegeo's drawing of a case (``smooth`` defaults to the case's mode)."""
    import linegeo

    mesh, _, _, case_smooth = case_info(case)
    smooth = case_smooth if smooth is None else smooth
    return linegeo.draw(model(mesh, refs), camera(case), lines=LINES, crease_angle=CREASE, smooth=smooth)


def images(case, refs=REFS, svg=None, smooth=None):
    """``(linegeo, freestyle)`` boolean line images of one case: visible
    lines only, both sampled every ``STEP`` px."""
    from linegeo.compare import rasterize

    ours = rasterize(linegeo_drawing(case, refs, smooth), visible_only=True, step=STEP) > 0
    W, H, polys = read_freestyle_svg(svg or refs / f"{case}.svg")
    assert (W, H) == SIZE, (W, H)
    return ours, rasterize_polylines(polys, W, H)


def coverage(ours, theirs, tolerance=TOLERANCE):
    """``(linegeo->Freestyle, Freestyle->linegeo)``: the share of each
    drawing's line pixels that lie within ``tolerance`` px of the other's."""
    from linegeo.compare import match

    m = match(ours, theirs, tolerance)  # precision: ours near theirs; recall: theirs near ours
    return m.precision, m.recall, m.detected, m.reference


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    cases = argv or ALL_CASES
    unknown = [c for c in cases if c not in ALL_CASES]
    if unknown:
        raise SystemExit(f"unknown cases {unknown}; expected some of {ALL_CASES}")
    if shutil.which("blender") is None:
        raise SystemExit("blender is not on PATH")
    if not PEER.exists():
        raise SystemExit(f"no peer script at {PEER} (set LINEGEO_FREESTYLE_SCRIPT)")
    write_meshes()
    for case in cases:
        run_blender(case, REFS / f"{case}.svg")
        p, r, nd, nr = coverage(*images(case))
        print(f"{case:18s} linegeo->Freestyle {p:.4f}  Freestyle->linegeo {r:.4f}  ({nd} / {nr} px)")
    meta = {"blender": blender_version(), "peer_script": str(PEER),
            "peer_sha256": hashlib.sha256(PEER.read_bytes()).hexdigest(),
            "engine": "BLENDER_EEVEE", "freestyle": {"face_smoothness": "per case", "culling": False, "sampling": 0,
                                                      "caps": "BUTT", "chaining": "PLAIN", "visibility": "VISIBLE",
                                                      "edge_types": ["silhouette", "border", "crease",
                                                                     "material_boundary"]},
            "pixel_convention": "px = W/2 + (x/z) f, py = H/2 - (y/z) f, f = H / (2 tan(fov/2)), origin top-left",
            "cases": describe_cases()}
    (REFS / "cameras.json").write_text(dump_json(meta))


def dump_json(meta):
    """JSON with one line per case."""
    cases = meta["cases"]
    head = json.dumps({k: v for k, v in meta.items() if k != "cases"}, indent=1)[:-2]
    body = ",\n".join(f"  {json.dumps(c)}: {json.dumps(v)}" for c, v in cases.items())
    return f"{head},\n \"cases\": {{\n{body}\n }}\n}}\n"


if __name__ == "__main__":
    main()
