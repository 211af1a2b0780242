"""Figures and table of docs/blender.md: linegeo against Blender's Freestyle.

Usage (from the repository root)::

    .venv/bin/python docs/make_blender_figures.py          # images + table on stdout

Reads the stored references in tests/blender_refs/ (made by
tests/make_blender_refs.py; Blender is not needed here), draws every case
with linegeo and writes

- docs/images/blender_<case>.png for a few cases: Freestyle's visible lines
  in light red, 4 px wide, under linegeo's visible lines in black, 1 px wide --
  where they agree one sees a black line in a red band; red alone is a line
  only Freestyle drew, black without red one only linegeo drew;
- docs/images/blender_contour_modes.png: a piece of the icosphere's outline
  zoomed 24 times on the pixel grid, Freestyle's (mesh contours, light red)
  against linegeo's ``smooth=False`` (black) and ``smooth=True`` (blue);

and prints the Markdown table of coverage shares (at 1.5 px and 0.5 px).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # the checkout's linegeo
sys.path.insert(0, str(ROOT / "tests"))

import make_blender_refs as refs  # noqa: E402

IMAGES = ROOT / "docs" / "images"
FIGURES = ["cube_a", "icosphere_b", "torus_b", "character_a", "character_c", "openbox_a"]
LIGHT_RED, BLACK, BLUE = (255, 140, 140), (0, 0, 0), (40, 90, 230)


def visible_polylines(drawing):
    v = drawing.select(drawing.visible)
    out = []
    for i in range(len(v)):
        p = v.pixels[v.offsets[i]:v.offsets[i + 1]]
        if v.closed[i]:
            p = np.vstack([p, p[:1]])
        if np.isfinite(p).all() and len(p) >= 2:
            out.append(p)
    return out


def draw_lines(img, polys, colour, width, scale, origin=(0.0, 0.0)):
    dr = ImageDraw.Draw(img)
    o = np.asarray(origin)
    for p in polys:
        dr.line([tuple(x) for x in ((p - o) * scale)], fill=colour, width=width, joint="curve")


def overlay(case, scale=1, crop=None):
    """Freestyle red (wide) under linegeo black (thin), cropped to the lines."""
    W, H, fs = refs.read_freestyle_svg(refs.REFS / f"{case}.svg")
    ours = visible_polylines(refs.linegeo_drawing(case))
    if crop is None:
        P = np.concatenate(fs + ours)
        lo = np.maximum(np.floor(P.min(axis=0)) - 12, 0)
        hi = np.minimum(np.ceil(P.max(axis=0)) + 12, [W, H])
    else:
        lo, hi = np.asarray(crop[:2], float), np.asarray(crop[2:], float)
    size = tuple(int(s) for s in np.ceil((hi - lo) * scale))
    img = Image.new("RGB", size, (255, 255, 255))
    draw_lines(img, fs, LIGHT_RED, 4 * scale, scale, lo)
    draw_lines(img, ours, BLACK, scale, scale, lo)
    return img


def _dense(polys, step=0.05):
    out = []
    for p in polys:
        for a, b in zip(p[:-1], p[1:]):
            n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1) + 1
            out.append(a + np.linspace(0, 1, n)[:, None] * (b - a))
    return np.concatenate(out)


def contour_modes(case="icosphere_a", scale=24, size=(32, 12)):
    """The piece of the outline where linegeo's two contour modes differ
    most, zoomed ``scale`` times on the pixel grid: Freestyle (red, wide),
    linegeo smooth=False (black), linegeo smooth=True (blue)."""
    from scipy.spatial import cKDTree

    W, H, fs = refs.read_freestyle_svg(refs.REFS / f"{case}.svg")
    flat = visible_polylines(refs.linegeo_drawing(case, smooth=False))
    smooth = visible_polylines(refs.linegeo_drawing(case, smooth=True))
    A, B = _dense(flat), _dense(smooth)
    centre = A[np.argmax(cKDTree(B).query(A)[0])]
    lo = np.floor(centre - np.asarray(size) / 2)
    img = Image.new("RGB", (size[0] * scale, size[1] * scale), (255, 255, 255))
    dr = ImageDraw.Draw(img)
    for k in range(1, size[0]):  # the pixel grid
        dr.line([(k * scale, 0), (k * scale, img.size[1])], fill=(225, 225, 225))
    for k in range(1, size[1]):
        dr.line([(0, k * scale), (img.size[0], k * scale)], fill=(225, 225, 225))
    draw_lines(img, fs, LIGHT_RED, scale // 3, scale, lo)
    draw_lines(img, flat, BLACK, 2, scale, lo)
    draw_lines(img, smooth, BLUE, 2, scale, lo)
    return img


def table():
    """Rows of (case, px ours, px theirs, 1.5 px both ways, 0.5 px both ways)."""
    from linegeo.compare import match

    rows = []
    for case in refs.ALL_CASES:
        a, b = refs.images(case)
        m15, m05 = match(a, b, 1.5), match(a, b, 0.5)
        rows.append((case, m15.detected, m15.reference, m15.precision, m15.recall, m05.precision, m05.recall))
    return rows


def markdown(rows):
    out = ["| case | linegeo px | Freestyle px | linegeo->Freestyle 1.5 px | Freestyle->linegeo 1.5 px "
           "| linegeo->Freestyle 0.5 px | Freestyle->linegeo 0.5 px |",
           "|---|---:|---:|---:|---:|---:|---:|"]
    for case, nd, nr, p, r, p5, r5 in rows:
        out.append(f"| {case} | {nd} | {nr} | {p:.4f} | {r:.4f} | {p5:.4f} | {r5:.4f} |")
    return "\n".join(out)


def main():
    IMAGES.mkdir(parents=True, exist_ok=True)
    for case in FIGURES:
        overlay(case).save(IMAGES / f"blender_{case}.png", optimize=True)
    contour_modes().save(IMAGES / "blender_contour_modes.png", optimize=True)
    print(markdown(table()))


if __name__ == "__main__":
    main()
