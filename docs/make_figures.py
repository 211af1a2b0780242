"""Regenerate the pictures of the README and of docs/guide.md in docs/images/.

Every picture is drawn by the library itself (``linegeo.draw``, then
``svg_document`` / ``write_svg`` and ``svg_to_png``); nothing is edited by
hand.  Run from anywhere:

    .venv/bin/python docs/make_figures.py

The README's picture, docs/images/character.png, is exactly what ``make draw``
(``linegeo draw -o out/character.svg --png out/character.png``) makes: the
script runs the command's own ``main()`` with those defaults.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the checkout's linegeo, also when it is not installed

import linegeo  # noqa: E402

sys.path.insert(0, str(ROOT / "tests"))
import meshes  # noqa: E402  (the tests' mesh builders)
from linegeo.cli import BUNDLED, main  # noqa: E402
from linegeo.svg import svg_document, svg_to_png  # noqa: E402

IMAGES = ROOT / "docs" / "images"
SIZE = (400, 300)  # the small pictures
GREY = {"stroke": "#b8b8b8", "width": 1.0}  # context lines
BOLD = 2.4


def render(drawing, name, **svg_options):
    """SVG of ``drawing`` rasterised to docs/images/NAME.png at the camera's size."""
    text, report = svg_document(drawing, **svg_options)
    W, H = drawing.camera.size
    path = IMAGES / f"{name}.png"
    svg_to_png(text, path, width=W, height=H)
    print(f"{path.relative_to(ROOT)}: {report.paths} paths, layers {report.layers}")
    return path


def character_png():
    """The README picture: ``linegeo draw`` with every default."""
    with tempfile.TemporaryDirectory() as tmp:
        rc = main(["draw", "-o", str(Path(tmp) / "character.svg"), "--png", str(IMAGES / "character.png")])
    if rc != 0:
        raise SystemExit(f"linegeo draw failed with status {rc}")


def kinds(model, camera):
    """One picture per line kind: that kind bold in its colour, the
    silhouette in light grey for context."""
    for kind, colour in (("silhouette", "#000000"), ("crease", "#1f3a93"), ("material", "#b03a2e")):
        lines = ("silhouette",) if kind == "silhouette" else ("silhouette", kind)
        style = {kind: {"stroke": colour, "width": BOLD}}
        if kind != "silhouette":
            style["silhouette"] = GREY
        render(linegeo.draw(model, camera, lines=lines), f"kind_{kind}", style=style)


def cut_character(model, z=1.45):
    """The character with the top of its head cut off by the plane z = ``z``
    (manifold3d ``trim_by_plane``), the cut left open: an open mesh whose
    boundary is the rim of the cut."""
    import manifold3d as m3

    mesh = m3.Mesh(vert_properties=np.asarray(model.vertices, np.float32),
                   tri_verts=np.asarray(model.faces, np.uint32))
    solid = m3.Manifold(mesh).trim_by_plane((0.0, 0.0, -1.0), -z)  # keeps z <= ``z``
    out = solid.to_mesh()
    V = np.asarray(out.vert_properties, np.float64)[:, :3]
    F = np.asarray(out.tri_verts, np.int64)
    cap = np.all(np.abs(V[F, 2] - z) < 1e-5, axis=1)  # the faces that close the cut
    return linegeo.load((V, F[~cap]), name="character, cut open")


def boundary(model):
    cut = cut_character(model)
    camera = linegeo.Camera.frame(cut.vertices, direction=(0.8, -1.6, 1.5), fov=35, size=SIZE)  # from above
    d = linegeo.draw(cut, camera, lines=("silhouette", "boundary"))
    render(d, "kind_boundary", style={"boundary": {"stroke": "#000000", "width": BOLD}, "silhouette": GREY})


def hidden(model, camera):
    d = linegeo.draw(model, camera)
    render(d, "hidden_omit")
    render(d, "hidden_dashed", hidden="dashed")
    render(d, "hidden_thin", hidden="thin")


def torus(R=1.0, r=0.4, n_major=24, n_minor=12):
    """A coarse torus around the z axis, the tests' own builder."""
    return linegeo.load(meshes.torus(R, r, n_major, n_minor), name="coarse torus")


def contours():
    """Mesh contours (edges between front and back faces) zig-zag on a
    coarse mesh; smooth contours (interpolated inside faces) do not."""
    model = torus()
    whole = linegeo.Camera.look_at((0.0, -3.2, 1.2), (0.0, 0.0, 0.0), fov=40, size=SIZE)
    render(linegeo.draw(model, whole, lines=("silhouette",)), "contours_torus", hidden="dashed")
    # Zoomed in on the right end of the hole's contour, where the surface is
    # saddle-shaped: the mesh contour zig-zags along the edges there.
    camera = linegeo.Camera.look_at((0.0, -3.2, 1.2), (0.62, -0.36, 0.26), fov=14, size=SIZE)
    for smooth, name in ((False, "contours_mesh"), (True, "contours_smooth")):
        d = linegeo.draw(model, camera, lines=("silhouette",), smooth=smooth)
        render(d, name, hidden="dashed")


def main_figures():
    IMAGES.mkdir(parents=True, exist_ok=True)
    character_png()
    model = linegeo.load(BUNDLED)
    camera = linegeo.Camera.frame(model.vertices, size=SIZE, fov=35)  # the command's default view, smaller
    kinds(model, camera)
    boundary(model)
    hidden(model, camera)
    contours()


if __name__ == "__main__":
    main_figures()
