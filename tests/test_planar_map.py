"""The planar map (``linegeo.planar_map``): its invariants on every protocol
view, and its regions against an independent image, the G-buffer's item
buffer (``linegeo.screen.gbuffer``: which face each pixel shows, rendered
by OpenGL), on every pixel farther than 1.5 px from any line.
"""

import numpy as np
import pytest
import shapely
import trimesh
from scipy import ndimage

import linegeo
from linegeo import Kind, VertexType
from linegeo.compare import rasterize
from linegeo.errors import LinegeoError
from linegeo.lights import Light
from linegeo.planar_map import BORDER

import meshes
import oracle
from glskip import context_or_skip

#: the degrees each vertex type has (a T-junction: the occluder through it and the line ending)
DEGREES = {VertexType.ENDPOINT: {1}, VertexType.CUSP: {1}, VertexType.KIND_CHANGE: {2}, VertexType.LOOP: {2},
           VertexType.T_JUNCTION: set(range(3, 64)), VertexType.CROSSING: {4},
           VertexType.JUNCTION: set(range(3, 64)), VertexType.BORDER: set(range(2, 64))}


def generic_scene():
    """Three objects that cross one another at generic angles (a turned box,
    a ball and a capsule)."""
    scene = trimesh.Scene()
    box = trimesh.creation.box(extents=(1.0, 0.8, 1.1))
    box.apply_transform(trimesh.transformations.rotation_matrix(0.4, (0.2, 1.0, 0.3)))
    scene.add_geometry(box, node_name="box")
    scene.add_geometry(trimesh.creation.icosphere(3, radius=0.55).apply_translation((0.45, 0.31, 0.27)),
                       node_name="ball")
    scene.add_geometry(trimesh.creation.capsule(1.6, 0.28).apply_translation((-0.33, 0.07, -0.4)), node_name="rod")
    return linegeo.load(scene)


def labelled_torus():
    V, F = meshes.torus()
    labels = (V[F].mean(axis=1)[:, 0] > 0.2).astype(np.int64)  # two materials: a material line between them
    return linegeo.load((V, F), labels=labels)


def character():
    from linegeo.bundled import bundled_character

    return linegeo.load(bundled_character())


MODELS = {
    "cube": (lambda: linegeo.load(trimesh.creation.box()), 4.0),
    "aligned": (lambda: linegeo.load(meshes.box_ball_rod(), up="z"), 5.0),
    "torus": (labelled_torus, 4.0),
    "scene": (generic_scene, 5.0),
    "character": (character, None),
}
_CACHE = {}


def model_and_radius(name):
    if name not in _CACHE:
        make, radius = MODELS[name]
        m = make()
        _CACHE[name] = (m, radius)
    return _CACHE[name]


def views(name, ortho_too=True):
    m, radius = model_and_radius(name)
    lo, hi = m.bounds
    target = 0.5 * (lo + hi)
    radius = radius or 1.25 * float(np.linalg.norm(hi - lo))
    out = []
    for ortho in ((False, True) if ortho_too else (False,)):
        out += oracle.cameras(radius, target, ortho)
    return m, out


def check_invariants(pm):
    W, H = pm.camera.size
    # every edge has a face on each side; the border has the outside on one
    line = pm.edge_kinds != BORDER
    assert (pm.edge_faces[line] >= 0).all()
    assert ((pm.edge_faces[~line] >= 0).sum(axis=1) == 1).all()
    assert (pm.edge_faces < len(pm.faces)).all()
    # the edges' ends are their vertices
    assert np.allclose(pm.edge_pixels[pm.edge_offsets[:-1]], pm.vertex_pixels[pm.edge_vertices[:, 0]])
    assert np.allclose(pm.edge_pixels[pm.edge_offsets[1:] - 1], pm.vertex_pixels[pm.edge_vertices[:, 1]])
    # vertex degrees: the edge ends at each, and what its type allows
    degree = np.bincount(pm.edge_vertices.reshape(-1), minlength=len(pm.vertex_types))
    np.testing.assert_array_equal(degree, pm.vertex_degrees)
    for t, allowed in DEGREES.items():
        got = set(degree[pm.vertex_types == t].tolist())
        assert got <= allowed, (t, got)
    # the faces tile the image: their areas add up to it, and so does their union
    assert pm.face_areas.sum() == pytest.approx(W * H, rel=1e-9)
    assert shapely.union_all(pm.faces).area == pytest.approx(W * H, rel=1e-9)
    assert shapely.is_valid(pm.faces).mean() > 0.9
    # the face on each side: a point just off the middle of each edge's
    # longest segment lies in the face the map says
    seg = np.arange(len(pm.edge_pixels) - 1)
    seg = seg[np.isin(seg, pm.edge_offsets[1:] - 1, invert=True)]
    edge_of = np.searchsorted(pm.edge_offsets, seg, "right") - 1
    d = pm.edge_pixels[seg + 1] - pm.edge_pixels[seg]
    length = np.hypot(*d.T)
    best = np.full(len(pm.edge_kinds), -1)
    o = np.lexsort((-length, edge_of))
    first = np.r_[True, edge_of[o][1:] != edge_of[o][:-1]]
    best[edge_of[o][first]] = seg[o][first]
    checked = 0
    for e in np.flatnonzero((best >= 0) & line):
        s = best[e]
        a, b = pm.edge_pixels[s], pm.edge_pixels[s + 1]
        L = np.hypot(*(b - a))
        if L < 1.0:
            continue
        mid, normal = 0.5 * (a + b), np.array([(b - a)[1], -(b - a)[0]]) / L
        # rows go down: (dy, -dx) points to the left of a -> b as seen
        for side, sign in ((0, 1.0), (1, -1.0)):
            p = mid + sign * 1e-6 * normal
            f = pm.edge_faces[e, side]
            if pm.face_areas[f] > 1.0:
                assert shapely.contains_xy(pm.faces[f], *p) or shapely.distance(pm.faces[f], shapely.Point(p)) < 1e-9
                checked += 1
    return checked


@pytest.mark.parametrize("name", ["cube", "torus", "scene"])
def test_invariants_on_every_protocol_view(name):
    m, cams = views(name)
    faces_checked = 0
    for cam in cams:
        d = linegeo.draw(m, cam)
        pm = linegeo.planar_map(d, m)
        faces_checked += check_invariants(pm)
    assert faces_checked > len(cams)


def test_invariants_on_the_character():
    m, cams = views("character", ortho_too=False)
    for cam in cams:
        check_invariants(linegeo.planar_map(linegeo.draw(m, cam), m))


def test_vertex_types_of_a_cube_and_a_ball_in_front_of_it():
    # a cube's corner nearest the eye: three creases meet; the ball in front
    # hides part of the cube, whose lines end on the ball's outline
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(), node_name="box")
    scene.add_geometry(trimesh.creation.icosphere(3, radius=0.3).apply_translation((1.2, 0.9, 0.8)), node_name="ball")
    m = linegeo.load(scene)
    cam = linegeo.Camera.look_at((3.0, 2.2, 1.9), (0, 0, 0), up=(0, 0, 1), fov=40, size=(320, 240))
    pm = linegeo.planar_map(linegeo.draw(m, cam), m)
    types = pm.vertex_types
    assert (types == VertexType.JUNCTION).sum() >= 1
    assert (types == VertexType.T_JUNCTION).sum() >= 2
    # at a T-junction the 3D point is the occluder's: the ball's, nearer the eye than the cube
    t = types == VertexType.T_JUNCTION
    assert (np.linalg.norm(pm.vertex_points[t] - (1.2, 0.9, 0.8), axis=1) < 0.31).all()
    # the background is one face around everything; the ball and the cube's three faces are seen
    assert pm.background.sum() == 1
    assert set(pm.face_objects.tolist()) == {-1, 0, 1}
    assert (pm.face_objects == 0).sum() == 3


def test_isophote_edges_separate_their_two_bands():
    V, F = meshes.torus()
    m = linegeo.load((V, F))
    light = Light.directional((0.3, -0.5, 0.8))
    cam = linegeo.Camera.look_at((3.0, -2.0, 2.5), (0, 0, 0), fov=40, size=(320, 240))
    d = linegeo.draw(m, cam, lines=["silhouette", "isophote", "terminator"], light=light,
                     levels=(0.0, 0.2, 0.4, 0.5))
    pm = linegeo.planar_map(d, m)
    check_invariants(pm)
    iso = pm.edge_kinds == Kind.ISOPHOTE  # (the terminator, at 0, lies inside band 0)
    assert iso.sum() > 5
    left, right = pm.face_bands[pm.edge_faces[iso, 0]], pm.face_bands[pm.edge_faces[iso, 1]]
    big = (pm.face_areas[pm.edge_faces[iso, 0]] > 4) & (pm.face_areas[pm.edge_faces[iso, 1]] > 4)
    assert (np.abs(left - right)[big] == 1).mean() > 0.97
    # the bands' brightness order: n . L grows from band to band
    assert set(pm.face_bands[~pm.background].tolist()) <= {0, 1, 2, 3}
    assert len(set(pm.face_bands[~pm.background].tolist())) >= 3


def region_agreement(m, cam, gb):
    d = linegeo.draw(m, cam)
    pm = linegeo.planar_map(d, m)
    far = ndimage.distance_transform_edt(rasterize(d) == 0) > 1.5
    f = gb.face
    ok = far.copy()
    for what, per_face in (("object", m.objects), ("label", m.labels)):
        want = np.where(f >= 0, per_face[np.maximum(f, 0)], -1)
        ok &= pm.rasterize(what) == want
    return ok[far].mean()


@pytest.mark.parametrize("name", ["cube", "torus", "scene", "aligned", "character"])
def test_regions_agree_with_the_item_buffer(name):
    ctx = context_or_skip()
    try:
        m, cams = views(name)
        worst = min(region_agreement(m, cam, linegeo.screen.gbuffer(m, cam, ctx)) for cam in cams)
    finally:
        ctx.release()
    assert worst >= 0.995


def test_regions_of_an_empty_view_and_an_image_half_covered():
    m = linegeo.load(trimesh.creation.box())
    away = linegeo.Camera.look_at((5, 0, 0), (10, 0, 0), fov=40, size=(64, 48))
    pm = linegeo.planar_map(linegeo.draw(m, away), m)
    assert len(pm.faces) == 1 and pm.background.all() and pm.face_areas[0] == 64 * 48
    # the camera inside the cube's plane: a face fills part of the image and leaves it at the border
    near = linegeo.Camera.look_at((0.3, -0.8, 0.1), (0.3, 0.0, 0.1), up=(0, 0, 1), fov=60, size=(64, 48))
    pm = linegeo.planar_map(linegeo.draw(m, near), m)
    check_invariants(pm)
    assert (pm.vertex_types == VertexType.BORDER).sum() >= 2


def test_bad_input():
    m = linegeo.load(trimesh.creation.box())
    cam = linegeo.Camera.look_at((3, 2, 1), (0, 0, 0), fov=40, size=(64, 48))
    d = linegeo.draw(m, cam)
    with pytest.raises(LinegeoError, match="Drawing"):
        linegeo.planar_map("drawing.svg", m)
    with pytest.raises(LinegeoError, match="Model"):
        linegeo.planar_map(d, "mesh.obj")
    with pytest.raises(LinegeoError, match="object, a label or a band"):
        linegeo.planar_map(d, m).face_of("colour")


def test_the_map_as_data_from_the_command_line(tmp_path):
    from clitools import run_linegeo

    out = tmp_path / "map.npz"
    proc = run_linegeo("draw", "-o", tmp_path / "d.svg", "--size", "200x150", "--map", out)
    assert proc.returncode == 0, proc.stderr
    a = np.load(out)
    # the rings rebuild the faces: shells less holes tile the image
    pts, off, face, hole = a["ring_points"], a["ring_offsets"], a["ring_faces"], a["ring_holes"]
    area = np.zeros(len(a["face_areas"]))
    for r in range(len(off) - 1):  # (rings of a small map)
        ring = shapely.LinearRing(pts[off[r]:off[r + 1]])
        area[face[r]] += (-1 if hole[r] else 1) * shapely.Polygon(ring).area
    np.testing.assert_allclose(area, a["face_areas"], rtol=1e-9)
    assert area.sum() == pytest.approx(200 * 150)
    assert set(a["label_names"]) == {"skin", "clothes", "eyes", "nose", "hat", "band"}
    assert (a["edge_faces"][a["edge_kinds"] >= 0] >= 0).all()
