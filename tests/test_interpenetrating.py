"""Scenes of interpenetrating parts: intersection lines where they meet,
and lines cut where they pierce a surface, checked by the dense ray-cast
oracle (``oracle.py``) over the protocol's 52 views.

Where the oracle and ``draw`` disagree on a sample, an exact float64 ray
test against every face (``oracle.crosses_exactly``) decides, and it must
side with ``draw``, or the disagreement must stay within 0.1% of the
length.
"""

import numpy as np
import pytest
import trimesh

import linegeo
import oracle
from linegeo import Kind

SIZE = (320, 240)


def _sphere(r, centre, sub=3):
    s = trimesh.creation.icosphere(sub, r)
    return s.vertices + centre, s.faces


def spheres():
    """The benchmark's three spheres, pushed into each other (coarser)."""
    return linegeo.load([_sphere(1.0, (0, 0, 0)), _sphere(0.8, (1.2, 0, 0)), _sphere(0.5, (0.3, 0.9, 0.2))], up="z")


def capsule_through_torus():
    torus = trimesh.creation.torus(1.0, 0.3, major_sections=48, minor_sections=16)
    capsule = trimesh.creation.capsule(height=2.0, radius=0.2, count=[16, 16])
    return linegeo.load([(torus.vertices, torus.faces), (capsule.vertices + [1.0, 0.0, -1.0], capsule.faces)],
                        up="z")


def plate_through_box():
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    plate = trimesh.creation.box((2.0, 1.6, 0.04))
    plate.apply_transform(trimesh.transformations.rotation_matrix(0.3, [1, 0.2, 0]))
    return linegeo.load([(box.vertices, box.faces), (plate.vertices, plate.faces)], up="z")


def spheres_as_one_object():
    """The spheres as one object: its connected components cross."""
    m = spheres()
    return linegeo.load((m.vertices, m.faces), up="z")


def box_ball_rod():
    """Axis-aligned parts whose edges meet exactly (``meshes.box_ball_rod``)."""
    import meshes

    return linegeo.load(meshes.box_ball_rod(), up="z")


def self_crossing_tube():
    """One surface crossing itself: only ``self_intersections`` sees it."""
    import meshes

    return linegeo.load(meshes.figure_eight_tube(0.2, 24, 200))


SCENES = {"spheres": (spheres, 5.0, False), "capsule through torus": (capsule_through_torus, 5.0, False),
          "plate through box": (plate_through_box, 5.0, False),
          "spheres, one object": (spheres_as_one_object, 5.0, False),
          "box, ball and rod, edges meeting": (box_ball_rod, 5.0, False),
          "self-crossing tube": (self_crossing_tube, 4.0, True)}


def _protocol(model, radius, self_intersections, max_qi=None):
    rows = []
    centre = 0.5 * (model.bounds[0] + model.bounds[1])
    for ortho in (False, True):
        for i, cam in enumerate(oracle.cameras(radius, centre, ortho, SIZE)):
            d = linegeo.draw(model, cam, lines="silhouette,boundary,crease,material,intersection",
                             self_intersections=self_intersections, max_qi=max_qi)
            rows.append((cam, d, oracle.disagreement(model, d)))
    return rows


@pytest.mark.parametrize("name", list(SCENES))
@pytest.mark.parametrize("max_qi", [None, 1])
def test_drawn_visibility_agrees_with_the_dense_oracle(name, max_qi):
    build, radius, self_x = SCENES[name]
    model = build()
    rows = _protocol(model, radius, self_x, max_qi)
    total = sum(v.total_px for _, _, v in rows)
    crossing = sum(float(v.weight[d.kinds[v.piece] == Kind.INTERSECTION].sum()) for _, d, v in rows)
    assert crossing > 0.05 * total  # the intersection lines are there, a good share of the drawing
    wrong = []
    for cam, d, v in rows:  # where they disagree, an exact float64 test decides
        P, first, piece, _ = oracle.samples(d)
        for r in np.flatnonzero(v.oracle_qi.astype(bool) != v.drawn_qi.astype(bool)):
            ray = cam.eye - P[r] if cam.perspective else -cam.forward
            exact = oracle.crosses_exactly(model, P[r], ray / np.linalg.norm(ray), d.exclude[first[r]])
            if exact != (d.qi[piece[r]] > 0):
                wrong.append(float(v.weight[r]))
    assert sum(wrong) <= 1e-3 * total, f"{name}: {sum(wrong) / total:.3%} of {total:.0f} px disagrees with the exact test"


def test_without_pierce_cuts_the_oracle_disagrees(monkeypatch):
    """The cuts are what makes it right: a silhouette of one sphere that
    runs into another is hidden from where it pierces it; with the stage
    taken out, such lines keep one ray's answer and the oracle disagrees."""
    import linegeo.drawing as drawing

    model = spheres()
    cams = oracle.cameras(5.0, 0.5 * (model.bounds[0] + model.bounds[1]), size=SIZE)[::5]
    good = [oracle.disagreement(model, linegeo.draw(model, c)) for c in cams]
    monkeypatch.setattr(drawing, "cut_at_pierces", lambda segments, model, found: segments)
    bad = [oracle.disagreement(model, linegeo.draw(model, c)) for c in cams]

    def fraction(rows):
        return sum(v.wrong_px for v in rows) / sum(v.total_px for v in rows)

    assert fraction(good) <= 1e-4 and fraction(bad) > 2e-3, (fraction(good), fraction(bad))
