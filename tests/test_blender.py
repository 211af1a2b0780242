"""linegeo against Blender 3.4's Freestyle (the peer), on stored references.

``tests/blender_refs/`` holds what ``tests/make_blender_refs.py`` gave
Blender and what Freestyle drew: the meshes (OBJ; the character with its
``.mtl``), one SVG per case and ``cameras.json``.  Here linegeo draws every
case live from the same OBJ and camera -- ``linegeo.draw(model, camera,
lines=("silhouette", "boundary", "crease", "material"), crease_angle=40)``,
visible lines only -- and both drawings are rasterised the same way (samples
every 0.25 px, the pixel under each sample set: ``linegeo.compare.rasterize``
for linegeo, the same sampler on Freestyle's ``M x, y x, y ...`` polylines).
The coverage shares are ``linegeo.compare.match``'s precision (linegeo's line
pixels within the tolerance of Freestyle's) and recall (Freestyle's within
the tolerance of linegeo's).

What is asserted, and why (figures in docs/blender.md):

- 12 cases (cube, icosphere subdivision 2, torus 1.0/0.35 48x24, the bundled
  character; 3 generic perspective views each), and 2 with open edges
  (``openbox_a``, ``opentorus_a``; the closed meshes have no border): both
  shares >= 0.99 at 1.5 px, as the issue asks.  Measured: 1 exactly in
  every case (not one of the ~1200-3100 line pixels unmatched).  The
  agreement is in fact geometric: every Freestyle polyline lies within
  0.005 px of a visible linegeo line and vice versa, so the test also
  asserts >= 0.99 at 0.5 px (measured >= 0.997; what is missing at 0.5 px
  is rasterisation: a line running along a pixel border sets the pixel on
  one side for one tool and the other side for the other).
- Shading.  The peer runs Freestyle with "face smoothness" off, so Freestyle
  uses face normals for every face whether Blender imported it flat (plain
  OBJ) or smooth (``s 1``) -- the SVG is byte-identical -- and its
  silhouettes are mesh contour edges: linegeo's ``smooth=False``.  With face
  smoothness on *and* smooth-shaded faces, Freestyle draws interpolated
  contours (zero crossings of n.v along edges, with vertex normals): the two
  ``*_smooth`` cases, compared with linegeo's ``smooth=True``.  At 1.5 px the
  two modes can hardly be told apart on these meshes (the mesh contour's
  zigzag is mostly within 1.5 px of the smooth contour: the wrong mode
  still scores >= 0.995), so the mode is pinned at 0.5 px: the right mode
  gives >= 0.99 (flat) / >= 0.95 (smooth), the wrong one < 0.9 (measured
  0.72 on the icosphere, 0.85 on the torus).
- The smooth cases reach only ~0.97 at 0.5 px (1.0 at 1.5 px) because
  linegeo's vertex normals use Max's (1999) weights while Blender's are
  angle-weighted: the interpolated contours differ by up to 0.2 px; with
  angle-weighted normals put into linegeo they agree within 0.08 px.  A
  documented choice of linegeo, not an error; hence 0.95 there.
- Controls: linegeo's hidden lines are absent from Freestyle's drawing (the
  coverage test does see visibility errors), and cameras.json describes the
  cases of make_blender_refs.py.

The live test re-runs Blender on one case (``LINEGEO_BLENDER_CASE``, default
``character_a``) and compares its SVG with the stored one; it runs only with
``blender`` on PATH and ``LINEGEO_BLENDER=1`` (about 10 s in Blender).
"""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest

import linegeo
from linegeo.compare import match, rasterize

import make_blender_refs as refs

META = json.loads((refs.REFS / "cameras.json").read_text())
CASES = META["cases"]
FLAT = [c for c, e in CASES.items() if not e["linegeo_smooth"]]
SMOOTH = [c for c, e in CASES.items() if e["linegeo_smooth"]]

_models = {}


def model(obj):
    if obj not in _models:
        _models[obj] = linegeo.load(refs.REFS / obj)
    return _models[obj]


def camera(entry):
    return linegeo.Camera.look_at(entry["eye"], entry["target"], entry["up"], entry["fov"], entry["size"])


def drawing(case, smooth=None):
    e = CASES[case]
    smooth = e["linegeo_smooth"] if smooth is None else smooth
    return linegeo.draw(model(e["obj"]), camera(e), lines=tuple(e["lines"]), crease_angle=e["crease_linegeo"],
                        smooth=smooth)


_freestyle = {}


def freestyle(case):
    """Freestyle's stored drawing of a case as a line image."""
    if case not in _freestyle:
        W, H, polys = refs.read_freestyle_svg(refs.REFS / f"{case}.svg")
        assert [W, H] == CASES[case]["size"]
        _freestyle[case] = refs.rasterize_polylines(polys, W, H)
    return _freestyle[case]


def ours(case, smooth=None, visible_only=True):
    return rasterize(drawing(case, smooth), visible_only=visible_only, step=refs.STEP) > 0


def shares(a, b, tolerance):
    m = match(a, b, tolerance)
    return m.precision, m.recall


def test_cases_are_described():
    assert len(refs.CASES) == 12 and set(refs.CASES) <= set(FLAT)
    assert {CASES[c]["mesh"] for c in refs.CASES} == {"cube", "icosphere", "torus", "character"}
    assert CASES == json.loads(json.dumps(refs.describe_cases()))  # the script and the stored refs agree
    for c, e in CASES.items():
        assert e["crease_freestyle"] == 180 - e["crease_linegeo"]
        assert (refs.REFS / f"{c}.svg").exists() and (refs.REFS / e["obj"]).exists()
    assert (refs.REFS / "character.mtl").exists()
    assert model("character.obj").label_names and len(model("character.obj").label_names) == 6


@pytest.mark.parametrize("case", FLAT)
def test_matches_freestyle(case):
    """Mesh contours, creases, material boundaries (and open boundaries in
    ``open*``): >= 99 % both ways at 1.5 px (the issue's figure) and at
    0.5 px (what is true)."""
    a, b = ours(case), freestyle(case)
    if case in refs.OPEN_CASES:
        d = drawing(case)
        assert (d.visible & (d.kinds == linegeo.Kind.BOUNDARY)).any()
    assert a.sum() > 800 and b.sum() > 800
    for tol in (1.5, 0.5):
        p, r = shares(a, b, tol)
        assert p >= 0.99 and r >= 0.99, f"{case} at {tol} px: linegeo->Freestyle {p:.4f}, Freestyle->linegeo {r:.4f}"


@pytest.mark.parametrize("case", SMOOTH)
def test_matches_freestyle_smooth(case):
    """Interpolated contours (Freestyle's face smoothness on, smooth-shaded
    OBJ) against ``smooth=True``: >= 99 % at 1.5 px; >= 95 % at 0.5 px, the
    vertex normals' weights differing (see the module docstring)."""
    a, b = ours(case), freestyle(case)
    p, r = shares(a, b, 1.5)
    assert p >= 0.99 and r >= 0.99, f"{case} at 1.5 px: {p:.4f}, {r:.4f}"
    p, r = shares(a, b, 0.5)
    assert p >= 0.95 and r >= 0.95, f"{case} at 0.5 px: {p:.4f}, {r:.4f}"


@pytest.mark.parametrize("smooth", SMOOTH)
def test_contour_mode_is_pinned(smooth):
    """At 0.5 px the wrong contour mode is far off: Freestyle's default
    (face smoothness off) draws mesh contours, not interpolated ones, and
    with face smoothness on it draws interpolated ones."""
    flat = refs.SMOOTH_CASES[smooth]
    p, r = shares(ours(flat, smooth=True), freestyle(flat), 0.5)
    assert p < 0.9 and r < 0.9, (p, r)
    p, r = shares(ours(smooth, smooth=False), freestyle(smooth), 0.5)
    assert p < 0.9 and r < 0.9, (p, r)


@pytest.mark.parametrize("case", ["cube_a", "torus_b", "character_b"])
def test_hidden_lines_are_not_drawn_by_freestyle(case):
    """Control: linegeo's hidden lines, added to its drawing, are not in
    Freestyle's -- the coverage does see visibility errors."""
    d = drawing(case)
    assert (~d.visible).any()
    hidden = rasterize(d.select(~d.visible), visible_only=False, step=refs.STEP) > 0
    visible = ours(case)
    hidden &= ~visible
    p, _ = shares(hidden, freestyle(case), 1.5)
    assert hidden.sum() > 300 and p < 0.25, (int(hidden.sum()), p)


def test_freestyle_svgs_are_polylines_in_the_image():
    for case, e in CASES.items():
        W, H, polys = refs.read_freestyle_svg(refs.REFS / f"{case}.svg")
        assert polys and all(len(p) >= 2 for p in polys)
        P = np.concatenate(polys)
        assert np.isfinite(P).all() and (P >= 0).all() and (P <= [W, H]).all()


def _live_skip_reason():
    if os.environ.get("LINEGEO_BLENDER") != "1":
        return "set LINEGEO_BLENDER=1 to re-run Blender's Freestyle (about 10 s)"
    if shutil.which("blender") is None:
        return "blender is not on PATH"
    if not refs.PEER.exists():
        return f"no Freestyle peer script at {refs.PEER} (set LINEGEO_FREESTYLE_SCRIPT)"
    return None


@pytest.mark.skipif(_live_skip_reason() is not None, reason=_live_skip_reason() or "")
def test_live_blender_matches_reference(tmp_path):
    """Blender, run now, draws what the stored reference holds."""
    case = os.environ.get("LINEGEO_BLENDER_CASE", "character_a")
    assert case in CASES
    out = tmp_path / f"{case}.svg"
    refs.run_blender(case, out)
    W, H, now = refs.read_freestyle_svg(out)
    _, _, stored = refs.read_freestyle_svg(refs.REFS / f"{case}.svg")
    assert [W, H] == CASES[case]["size"]
    a, b = refs.rasterize_polylines(now, W, H), freestyle(case)
    p, r = shares(a, b, 0.5)
    assert p >= 0.999 and r >= 0.999, (p, r)
    # and linegeo, drawn now, against the fresh SVG
    p, r = shares(ours(case), a, 1.5)
    assert p >= 0.99 and r >= 0.99, (p, r)
    if out.read_text() != (refs.REFS / f"{case}.svg").read_text():  # not required, but worth knowing
        print(f"{case}: the SVG differs in text from the stored one ({len(now)} vs {len(stored)} paths)")
