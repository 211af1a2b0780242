"""Regenerate the pictures and tables of docs/screen_space.md in docs/images/.

Everything is made by the library itself: ``linegeo.draw`` and
``linegeo.compare.rasterize`` for the object-space lines,
``linegeo.screen.gbuffer`` (headless OpenGL) and the detectors of
``linegeo.screen.DETECTORS`` for the screen-space ones, and
``linegeo.compare.overlay`` / ``markdown_table`` for the comparison.
Nothing is edited by hand.  Run from anywhere:

    .venv/bin/python docs/make_screen_figures.py

It writes docs/images/screen_*.png and prints the metrics table of each
scene (the character's is the one in docs/screen_space.md; the command
``linegeo compare --size 400x300`` prints the same table).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the checkout's linegeo, also when it is not installed

import linegeo  # noqa: E402
from linegeo import Camera, Kind  # noqa: E402
from linegeo.compare import compare_detector, markdown_table, overlay, rasterize  # noqa: E402
from linegeo.screen import DETECTORS, create_context, gbuffer  # noqa: E402

IMAGES = ROOT / "docs" / "images"
SIZE = (400, 300)
#: colours of the object-space kinds in the "lines" pictures
KIND_RGB = {Kind.SILHOUETTE: (0, 0, 0), Kind.BOUNDARY: (120, 60, 0), Kind.CREASE: (30, 90, 220),
            Kind.MATERIAL: (215, 40, 40), Kind.NONMANIFOLD: (150, 0, 150)}
HIDDEN_RGB = (200, 200, 200)


def scenes():
    """``(name, model, camera)`` of each pictured scene."""
    character = linegeo.load(ROOT / "data" / "character.obj")
    yield "character", character, Camera.frame(character.vertices, size=SIZE)  # = linegeo compare's view
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    cube = linegeo.load((np.asarray(box.vertices), np.asarray(box.faces)), name="cube")
    yield "cube", cube, Camera.look_at((2.2, -3.0, 1.7), (0, 0, 0), fov=35.0, size=SIZE)
    # a 10 x 10 floor of 10 x 10 quads seen from 0.25 above it: its far part is nearly edge-on
    xs = np.linspace(-5.0, 5.0, 11)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    V = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    a = (np.arange(10)[:, None] * 11 + np.arange(10)[None, :]).ravel()
    F = np.vstack([np.column_stack([a, a + 11, a + 12]), np.column_stack([a, a + 12, a + 1])])
    floor = linegeo.load((V, F), name="floor")
    yield "floor", floor, Camera.look_at((0.0, -5.5, 0.25), (0, 0, 0), fov=35.0, size=SIZE)


def lines_picture(visible, every):
    """Visible lines coloured by kind over the hidden ones in light grey."""
    img = np.full(visible.shape + (3,), 255, np.uint8)
    img[(every > 0) & (visible == 0)] = HIDDEN_RGB
    for k, rgb in KIND_RGB.items():
        img[visible == k] = rgb
    return img


def mask_picture(edges):
    return np.where(edges[..., None], 0, 255).astype(np.uint8).repeat(3, axis=2)


def save(img, name):
    path = IMAGES / f"screen_{name}.png"
    Image.fromarray(img).save(path, optimize=True)
    return path


def main():
    IMAGES.mkdir(parents=True, exist_ok=True)
    ctx = create_context()
    written = []
    try:
        for name, model, camera in scenes():
            drawing = linegeo.draw(model, camera)
            visible = rasterize(drawing)
            every = rasterize(drawing, visible_only=False)
            gb = gbuffer(model, camera, ctx)
            written.append(save(lines_picture(visible, every), f"{name}_lines"))
            results = {}
            for det, detector in DETECTORS.items():
                edges, _ = detector(gb)
                results[det] = compare_detector(edges, visible)
                written.append(save(mask_picture(edges), f"{name}_{det}"))
                written.append(save(overlay(edges, visible), f"{name}_overlay_{det}"))
            print(f"## {name} ({camera.width}x{camera.height})\n")
            print(markdown_table(results))
    finally:
        ctx.release()
    for p in written:
        print(f"wrote {p.relative_to(ROOT)} ({p.stat().st_size // 1024 + 1} KiB)")


if __name__ == "__main__":
    main()
