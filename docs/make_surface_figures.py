"""Regenerate the pictures of docs/guide.md's "Lines on the surface" in
docs/images/: a smooth blob drawn with each kind of line on the surface,
and the suggestive contours' threshold in three steps.

Every picture is drawn by the library (``linegeo.draw``, ``svg_document``,
``svg_to_png``); nothing is edited by hand.  Run from anywhere:

    .venv/bin/python docs/make_surface_figures.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the checkout's linegeo, also when it is not installed

import linegeo  # noqa: E402

sys.path.insert(0, str(ROOT / "tests"))
import meshes  # noqa: E402  (the tests' mesh builders)
from linegeo.lights import Light  # noqa: E402
from linegeo.svg import svg_document, svg_to_png  # noqa: E402

IMAGES = ROOT / "docs" / "images"
SIZE = (400, 300)
GREY = {"stroke": "#b8b8b8", "width": 1.0}  # the silhouette, for context
BOLD = 1.8
KINDS = ("suggestive", "ridge", "valley", "apparent-ridge", "isophote", "terminator")
LIGHT = Light.directional((-0.5, -0.6, 0.8))
#: rtsc's ridge threshold (0.1 feature sizes) suits scans, whose tenth
#: percentile of curvature is small; on this smooth blob no ridge reaches it
FIGURE_THRESHOLDS = {"ridge": 0.03, "valley": 0.03}


def blob(subdivisions=6):
    """A smooth blob: the unit icosphere pushed out and in by a few low
    waves (bulges, saddles and dents, and no noise)."""
    V, F = meshes.icosphere(subdivisions)
    x, y, z = V.T
    r = 1.0 + 0.16 * np.sin(3 * x + 1.0) * np.cos(2 * y) + 0.1 * np.sin(4 * z + 2 * x)
    return linegeo.load((V * r[:, None], F), name="blob")


def render(drawing, name, **svg_options):
    text, report = svg_document(drawing, **svg_options)
    path = IMAGES / f"{name}.png"
    svg_to_png(text, path, *drawing.camera.size)
    print(f"{path.relative_to(ROOT)}: {report.paths} paths, layers {report.layers}")


def main():
    model = blob()
    camera = linegeo.Camera.look_at((2.6, -2.2, 1.4), (0, 0, 0), (0, 0, 1), 38.0, SIZE)
    for kind in KINDS:
        style = {"silhouette": GREY, kind: {"stroke": "#000000", "width": BOLD}}
        d = linegeo.draw(model, camera, lines=("silhouette", kind), light=LIGHT, max_qi=1, hidden=False,
                         thresholds=FIGURE_THRESHOLDS)
        render(d, f"surface_{kind}", style=style)
    style = {"silhouette": {"stroke": "#000000", "width": 2.0}, "suggestive": {"stroke": "#000000", "width": BOLD}}
    for step, t in (("low", 0.0), ("default", 0.01), ("high", 0.04)):
        d = linegeo.draw(model, camera, lines=("silhouette", "suggestive"), thresholds={"suggestive": t},
                         max_qi=1, hidden=False)
        render(d, f"surface_threshold_{step}", style=style)
    d = linegeo.draw(model, camera, lines=("silhouette", "suggestive", "isophote", "terminator"), light=LIGHT,
                     max_qi=1, hidden=False)
    render(d, "surface_toon", style={"silhouette": {"stroke": "#000000", "width": 2.0},
                                     "suggestive": {"stroke": "#000000", "width": 1.4},
                                     "isophote": {"stroke": "#7f7f7f", "width": 0.8},
                                     "terminator": {"stroke": "#404040", "width": 1.2}})


if __name__ == "__main__":
    main()
