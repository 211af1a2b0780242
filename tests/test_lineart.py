"""linegeo's intersection lines against Blender 3.4 Line Art's (Freestyle
draws none), on scenes of interpenetrating parts that are not unioned.

The references are stored (``tests/make_lineart_refs.py`` made them with
``lineart_dump.py --source scene --types intersection``): the OBJ scenes
with one ``o`` per object, Line Art's visible intersection strokes as
pixel polylines, and the cameras.  Coverage is ``linegeo.compare.match``:
the share of linegeo's line pixels within the tolerance of Line Art's, and
the other way round.
"""

import json

import make_blender_refs as refs
import pytest

import linegeo
from linegeo.compare import match, rasterize
from make_lineart_refs import CASES, REFS

META = json.loads((REFS / "cases.json").read_text())


def test_cases_are_described():
    assert set(META["cases"]) == set(CASES) and "Blender 3.4" in META["blender"]
    for case, e in META["cases"].items():
        assert (REFS / f"{case}.svg").exists() and (REFS / e["obj"]).exists()


@pytest.mark.parametrize("case", sorted(CASES))
def test_visible_intersection_lines_match_line_art(case):
    e = META["cases"][case]
    model = linegeo.load(REFS / e["obj"])
    assert len(model.object_names) >= 2  # one per o
    cam = linegeo.Camera.look_at(e["eye"], e["target"], e["up"], e["fov"], e["size"])
    d = linegeo.draw(model, cam, lines="intersection")
    ours = rasterize(d, visible_only=True, step=refs.STEP) > 0
    W, H, polys = refs.read_freestyle_svg(REFS / f"{case}.svg")
    theirs = refs.rasterize_polylines(polys, W, H)
    assert ours.sum() > 80 and theirs.sum() > 80
    m = match(ours, theirs, 1.5)
    assert m.precision >= 0.99 and m.recall >= 0.99, f"{case}: linegeo->Line Art {m.precision:.4f}, " \
                                                     f"Line Art->linegeo {m.recall:.4f}"
    hidden = rasterize(d, visible_only=False, step=refs.STEP) > 0
    assert hidden.sum() > ours.sum()  # the hidden ones are there, and Line Art's are only the visible
