"""The line-source protocol (linegeo/sources, docs/design.md): a source
registered in ``SOURCES`` is drawn by ``draw`` with nothing in ``draw``
changed, its lines chained and decided by the same rays as every other
line.  The source here is the example of docs/design.md: height lines, the
level set z = c across the faces."""

import numpy as np
import pytest

import linegeo
from linegeo import sources
from linegeo.lines import Kind
from linegeo.sources import LineSource, Segments

import meshes


class HeightLines(LineSource):
    """Where the surface crosses the plane z = c: a point on every edge the
    plane crosses, a segment across every face two of its edges cross."""

    kinds = frozenset({Kind.CREASE})  # (a stand-in code: a real kind gets its own Kind member)

    def __init__(self, c):
        self.c = c

    def segments(self, view):
        t, V = view.model.topology, view.model.vertices
        h = V[:, 2] - self.c
        a, b = t.edges[:, 0], t.edges[:, 1]
        crossed = (h[a] < 0) != (h[b] < 0)
        s = h[a][crossed] / (h[a][crossed] - h[b][crossed])
        points = V[a[crossed]] + s[:, None] * (V[b[crossed]] - V[a[crossed]])
        point_of_edge = np.full(len(t.edges), -1)
        point_of_edge[crossed] = np.arange(crossed.sum())
        ends = point_of_edge[t.face_edges]  # (m, 3): the point on each side, or -1
        faces = np.flatnonzero((ends >= 0).sum(axis=1) == 2)
        pairs = np.sort(ends[faces], axis=1)[:, 1:]  # the two points of each crossed face
        exclude = np.column_stack([faces, np.full(len(faces), -1)])  # a segment lies on its face
        return Segments(points, pairs, np.full(len(pairs), int(Kind.CREASE), np.int8), exclude,
                        cut=np.zeros(len(points), bool))


@pytest.fixture
def height_lines(monkeypatch):
    """Register the source for one test: one line, as a user would add it."""
    def register(c):
        monkeypatch.setattr(sources, "SOURCES", [*sources.SOURCES, HeightLines(c)])
        monkeypatch.setattr("linegeo.drawing.SOURCES", sources.SOURCES)
    return register


def _sphere():
    V, F = meshes.icosphere(4)
    return linegeo.load((V, F))


@pytest.mark.parametrize("eye_z, seen", [(5.0, True), (-5.0, False)])
def test_a_registered_source_is_drawn_with_exact_visibility(height_lines, eye_z, seen):
    """The circle z = 0.5 on the unit sphere: from (0, 0, 5) all of it is
    seen (the visible cap reaches down to z = 1/5), from (0, 0, -5) none of
    it; its length is that of the inscribed polygon of radius sqrt(0.75)."""
    height_lines(0.5)
    model = _sphere()
    camera = linegeo.Camera.look_at((0, 0, eye_z), (0, 0, 0), up=(0, 1, 0), fov=40, size=(400, 400))
    d = linegeo.draw(model, camera, lines=("crease",), crease_angle=180.0)  # (no mesh crease reaches 180)
    assert len(d) and np.allclose(d.points[:, 2], 0.5, atol=1e-12)
    assert (d.qi == 0).all() == seen and (d.qi > 0).all() == (not seen)
    circle = 2 * np.pi * np.sqrt(0.75)
    assert d.lengths(pixels=False).sum() == pytest.approx(circle, rel=2e-3)
    assert d.closed.all() and len(d) == 1  # one closed loop, chained as one


def test_sources_say_what_they_draw():
    """Every registered source names the kinds it gives, and a view asks
    only those it wants: mesh contours or smooth ones, never both."""
    names = [type(s).__name__ for s in sources.SOURCES]
    assert names == ["MeshEdges", "SmoothContours", "IntersectionLines", "CurvatureLines", "Isophotes"]
    model = _sphere()
    camera = linegeo.Camera.frame(model.vertices, size=(64, 48))
    for smooth in (False, True):
        view = sources.View.of(model, camera, {Kind.SILHOUETTE}, 30.0, smooth, None, True)
        assert [type(s).__name__ for s in sources.SOURCES if s.wanted(view)] == \
            (["SmoothContours"] if smooth else ["MeshEdges"])
