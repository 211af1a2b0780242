"""Regenerate the pictures of docs/regions.md in docs/images/: the planar map
of the bundled character, vector toon shading beside the toon viewer's own
raster image (same camera, light and bands), the fills, hatching for a
plotter, and the stroke styles.

Every picture is made by the library (``planar_map``, ``svg_document``,
``svg_to_png``, the viewer's ``Headless``); nothing is edited by hand.

    .venv/bin/python docs/make_region_figures.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import linegeo  # noqa: E402
from linegeo.bundled import bundled_character  # noqa: E402
from linegeo.lights import Light  # noqa: E402
from linegeo.svg import map_document, svg_document, svg_to_png  # noqa: E402

IMAGES = ROOT / "docs" / "images"
SIZE = (360, 480)


def png(text, name):
    svg_to_png(text, IMAGES / name, SIZE[0], SIZE[1])
    print("wrote", IMAGES / name)


def main():
    from PIL import Image

    from viewer.headless import Headless
    from viewer.scene import Scene
    from viewer.settings import Settings

    m = linegeo.load(bundled_character())
    lo, hi = m.bounds
    c, R = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    cam = linegeo.Camera.frame(m, size=SIZE)
    light_pos = c + R * np.array([0.8, 1.2, 0.9])
    light = Light.point(light_pos)
    d = linegeo.draw(m, cam, lines=list(linegeo.DRAW_KINDS) + ["isophote"], light=light)
    pm = linegeo.planar_map(d, m)
    lines = d.select(d.kinds != linegeo.Kind.ISOPHOTE)
    png(map_document(pm, model=m), "regions_map.png")
    png(svg_document(lines, fill="band", regions=pm, model=m)[0], "regions_toon_vector.png")
    # the viewer's toon image, same camera, light and bands, its outline off
    s = Settings(mode="toon", light_position=tuple(light_pos), outlines=frozenset(), specular=False,
                 show_light=False, ambient=0.0).validate()
    with Headless(Scene.from_path(bundled_character(), s), s) as h:
        Image.fromarray(h.frame(cam, s)).save(IMAGES / "regions_toon_viewer.png")
    print("wrote", IMAGES / "regions_toon_viewer.png")
    png(svg_document(lines, fill="label", regions=pm, model=m)[0], "regions_fill_label.png")
    png(svg_document(lines, hatch={"spacing": 4.0, "angle": 45.0}, regions=pm, model=m)[0], "regions_hatch.png")
    plain = linegeo.draw(m, cam)
    styled = {"depth": {"near": 1.8, "far": 0.6}, "taper": {"length": 14.0}}
    png(svg_document(plain, style=styled)[0], "styles_depth_taper.png")
    png(svg_document(linegeo.draw(m, cam, hidden=True), hidden="dashed", style={"hidden": {"levels": True}})[0],
        "styles_hidden_levels.png")


if __name__ == "__main__":
    main()
