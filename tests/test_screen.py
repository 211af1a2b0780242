"""Screen-space line detection (``linegeo.screen``) and its comparison with
the object-space lines (``linegeo.compare``, ``linegeo compare``).

The G-buffer is checked against a float64 ray cast through every pixel
centre (``cast`` below: each face's plane intersected with the pixel's ray,
nearest hit wins).  The detectors are checked on real renders of scenes
whose lines are known exactly (a cube, a sphere labelled by hemisphere, two
boxes one behind the other) and on synthetic G-buffers built by hand.  One
GL context serves the whole module.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

import linegeo
from linegeo import Camera, Kind
from linegeo.cli import BUNDLED
from linegeo.compare import TOLERANCE, compare_detector, markdown_table, match, overlay, rasterize
from linegeo.drawing import Drawing
from linegeo.screen import (DETECTORS, GBuffer, combined_edges, depth_edges, gbuffer,
                            label_edges, normal_edges)

import meshes
from clitools import assert_clean_failure, files_under
from glskip import context_or_skip, require_context

SIZE = (320, 240)
SCRIPT = Path(sys.executable).with_name("linegeo")


@pytest.fixture(scope="module")
def ctx():
    context = context_or_skip()  # (a skip of one line where no GL context can be made)
    yield context
    context.release()


# -- helpers ------------------------------------------------------------------
def cast(model, camera):
    """Float64 ray cast through every pixel centre ``(col + 0.5, row + 0.5)``.

    Returns ``(face, depth)`` images: the nearest face hit (-1 where none)
    and the camera z of the hit, found by intersecting the pixel's ray with
    the face's plane.  A ray meets a face in front of the eye exactly where
    the pixel centre lies inside the face's projection, so each face only
    tests the pixels of its image bounding box.
    """
    W, H, f = camera.width, camera.height, camera.focal
    C = camera.to_camera(model.vertices)
    P, z = camera.project(model.vertices)
    assert np.all(z > 0), "the oracle needs the whole model in front of the eye"
    N = model.face_normals @ camera.rotation.T  # camera-frame face normals
    face = np.full((H, W), -1, np.int64)
    depth = np.full((H, W), np.inf)
    for i, tri in enumerate(model.faces):
        a, b, c = P[tri]
        area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        if abs(area) < 1e-9:  # seen edge-on: no pixel centre strictly inside
            continue
        lo = np.floor(P[tri].min(0)).astype(int)
        hi = np.ceil(P[tri].max(0)).astype(int) + 1
        c0, c1, r0, r1 = max(lo[0], 0), min(hi[0], W), max(lo[1], 0), min(hi[1], H)
        if c0 >= c1 or r0 >= r1:
            continue
        U, V = np.meshgrid(np.arange(c0, c1) + 0.5, np.arange(r0, r1) + 0.5)
        s = np.sign(area)
        inside = np.ones(U.shape, bool)
        for p, q in ((a, b), (b, c), (c, a)):
            inside &= s * ((q[0] - p[0]) * (V - p[1]) - (q[1] - p[1]) * (U - p[0])) >= 0
        x, y = (U - W / 2) / f, -(V - H / 2) / f
        n, k = N[i], N[i] @ C[tri[0]]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = k / (n[0] * x + n[1] * y + n[2]) if camera.perspective else (k - n[0] * x - n[1] * y) / n[2]
        sub_d = depth[r0:r1, c0:c1]
        nearer = inside & (t > 0) & (t < sub_d)
        sub_d[nearer] = t[nearer]
        face[r0:r1, c0:c1][nearer] = i
    return face, depth


def well_inside(face):
    """Pixels whose 3x3 neighbourhood of pixel centres all hit the same
    face: the 2 x 2 px square around the centre lies inside the face's
    visible image (at least 1 px from any edge)."""
    p = np.pad(face, 1, constant_values=-2)
    H, W = face.shape
    ok = face >= 0
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            ok &= p[1 + dy:1 + dy + H, 1 + dx:1 + dx + W] == face
    return ok


def dist_to(mask):
    """Euclidean distance of every pixel to the nearest pixel of ``mask``."""
    mask = np.asarray(mask, bool)
    return ndimage.distance_transform_edt(~mask) if mask.any() else np.full(mask.shape, np.inf)


def synthetic(depth, normals=None, label=None, mask=None):
    """A GBuffer from arrays (normals default to +z, labels to 0)."""
    depth = np.asarray(depth, np.float64)
    H, W = depth.shape
    mask = np.ones((H, W), bool) if mask is None else np.asarray(mask, bool)
    if normals is None:
        normals = np.zeros((H, W, 3))
        normals[..., 2] = 1.0
    label = np.zeros((H, W), np.int64) if label is None else np.asarray(label, np.int64)
    face = np.where(mask, 0, -1).astype(np.int64)
    return GBuffer(np.where(mask, depth, np.inf).astype(np.float32),
                   np.where(mask[..., None], normals, 0).astype(np.float32), face,
                   np.where(mask, label, -1), mask)


def cube_labels(V, F):
    """A label per cube side (by the axis and sign of the face normal)."""
    n = meshes.face_normals(V, F)
    axis = np.argmax(np.abs(n), axis=1)
    return 2 * axis + (n[np.arange(len(n)), axis] > 0)


EYE = (2.2, -3.0, 1.7)  # a generic view: three faces of the cube, none edge-on


def cube_camera(ortho):
    if ortho:
        return Camera.ortho(EYE, (0, 0, 0), height=2.2, size=SIZE)
    return Camera.look_at(EYE, (0, 0, 0), fov=35.0, size=SIZE)


@pytest.fixture(scope="module")
def cube_model():
    return linegeo.load(meshes.unit_cube())


@pytest.fixture(scope="module")
def labelled_cube():
    """The cube with a label per side (its edges are material lines)."""
    V, F = meshes.unit_cube()
    return linegeo.load((V, F), labels=cube_labels(V, F))


@pytest.fixture(scope="module")
def sphere_model():
    """A UV sphere (32 x 16, with an exact vertex ring on the equator)
    labelled by hemisphere: its only material line is the equator."""
    V, F = meshes.uv_sphere(1.0, 32, 16)
    return linegeo.load((V, F), labels=meshes.hemisphere_labels(V, F))


def sphere_camera(ortho):
    eye = (2.0, -3.5, 1.6)  # the equator is seen as an ellipse, its front half visible
    if ortho:
        return Camera.ortho(eye, (0, 0, 0), height=2.6, size=SIZE)
    return Camera.look_at(eye, (0, 0, 0), fov=35.0, size=SIZE)


# -- the G-buffer against a float64 ray cast ----------------------------------
@pytest.mark.parametrize("ortho", [False, True], ids=["perspective", "ortho"])
@pytest.mark.parametrize("scene", ["cube", "sphere"])
def test_gbuffer_matches_a_float64_ray_cast(ctx, labelled_cube, sphere_model, scene, ortho):
    model = labelled_cube if scene == "cube" else sphere_model
    camera = cube_camera(ortho) if scene == "cube" else sphere_camera(ortho)
    gb = gbuffer(model, camera, ctx)
    face, depth = cast(model, camera)
    assert gb.depth.shape == gb.face.shape == gb.label.shape == gb.mask.shape == (SIZE[1], SIZE[0])
    assert gb.normals.shape == (SIZE[1], SIZE[0], 3)

    inner = well_inside(face)
    assert inner.sum() > 0.35 * (face >= 0).sum() > 5000  # much of the image is tested
    # face ids and labels of the face hit at the pixel centre
    assert np.array_equal(gb.face[inner], face[inner])
    assert np.array_equal(gb.label[inner], model.labels[face[inner]])
    # depth: the camera z of the ray-plane intersection
    rel = np.abs(gb.depth[inner].astype(np.float64) - depth[inner]) / depth[inner]
    assert rel.max() < 1e-4, rel.max()
    # normals: the face normals rotated into view space (x right, y up, z to the eye)
    expect = model.face_normals[face[inner]] @ camera.view_matrix()[:3, :3].T
    assert np.abs(gb.normals[inner] - expect).max() < 1e-3
    # coverage: the rasteriser and the ray cast differ only at the outline
    hit = face >= 0
    assert np.array_equal(gb.mask, gb.face >= 0)
    disagree = gb.mask != hit
    assert (dist_to(hit != ndimage.binary_erosion(hit, border_value=0))[disagree] <= 1.0).all()
    # empty pixels
    assert np.all(np.isinf(gb.depth[~gb.mask])) and np.all(gb.normals[~gb.mask] == 0)
    assert np.all(gb.label[~gb.mask] == -1)


def test_gbuffer_without_a_context_makes_its_own(ctx, cube_model):  # (ctx: skipped without GL)
    camera = cube_camera(False)
    gb = gbuffer(cube_model, camera)
    face, _ = cast(cube_model, camera)
    inner = well_inside(face)
    assert np.array_equal(gb.face[inner], face[inner])


def test_gbuffer_rejects_non_models(cube_model):
    with pytest.raises(linegeo.LinegeoError):
        gbuffer((np.eye(3), np.array([[0, 1, 2]])), cube_camera(False))
    with pytest.raises(linegeo.LinegeoError):
        gbuffer(cube_model, "camera")


def test_thin_plate_front_face_wins_over_its_back_face(ctx):
    """A plate 1 x 1 x 0.001 framed by ``Camera.frame``: its back face is
    0.001 behind the front one (0.04 % of the viewing distance).  Every
    pixel inside the plate's image sees the front face (the float64 ray
    cast agrees), so the G-buffer must show the front face's id and a
    normal towards the eye there."""
    V, F = meshes.box(extents=(1.0, 1.0, 0.001))
    model = linegeo.load((V, F))
    camera = Camera.frame(model.vertices, direction=(0.3, -0.5, 1.0), size=SIZE)
    gb = gbuffer(model, camera, ctx)
    face, _ = cast(model, camera)
    inner = well_inside(face)
    assert inner.sum() > 10000
    wrong = gb.face[inner] != face[inner]
    assert wrong.sum() == 0, f"{wrong.sum()} of {inner.sum()} pixels show a hidden face (z-fighting)"
    assert (gb.normals[inner][:, 2] > 0).all()


# -- a cube from a generic view -------------------------------------------------
@pytest.fixture(scope="module", params=[False, True], ids=["perspective", "ortho"])
def cube_view(request, ctx, cube_model):
    camera = cube_camera(request.param)
    drawing = linegeo.draw(cube_model, camera)
    visible = rasterize(drawing)
    every = rasterize(drawing, visible_only=False)
    return gbuffer(cube_model, camera, ctx), visible, every


def test_cube_view_has_the_expected_lines(cube_view):
    _, visible, every = cube_view
    assert (visible == Kind.SILHOUETTE).sum() > 300  # the outline
    assert (visible == Kind.CREASE).sum() > 150  # the three inner edges
    hidden = (every > 0) & (visible == 0)
    assert hidden.sum() > 150  # the three hidden edges
    assert not np.isin(visible, [Kind.BOUNDARY, Kind.MATERIAL]).any()


def test_cube_depth_detector_finds_the_silhouette_and_no_crease(cube_view):
    gb, visible, _ = cube_view
    edges, _ = depth_edges(gb)
    outline = np.isin(visible, [Kind.SILHOUETTE, Kind.BOUNDARY])
    assert match(edges, outline, 1.5).recall >= 0.95
    # every depth pixel lies at the outline: the creases have no depth jump
    far = edges & (dist_to(outline) > 1.5)
    assert far.sum() == 0, np.argwhere(far)[:10]


def test_cube_normal_detector_finds_the_creases(cube_view):
    gb, visible, _ = cube_view
    edges, _ = normal_edges(gb)
    assert match(edges, visible == Kind.CREASE, 1.5).recall >= 0.95


@pytest.mark.parametrize("detector", sorted(DETECTORS))
def test_cube_detectors_find_no_hidden_line(cube_view, detector):
    gb, visible, every = cube_view
    edges, _ = DETECTORS[detector](gb)
    hidden = (every > 0) & (visible == 0)
    near_hidden = dist_to(hidden) <= 1.5
    near_visible = dist_to(visible > 0) <= 1.5
    assert (edges & near_hidden & ~near_visible).sum() == 0


def test_labelled_cube_sides_are_label_edges(ctx, labelled_cube):
    """With a label per side, the cube's inner edges are material lines
    (material wins over crease) and the label detector finds them, and
    nothing away from the lines (on the outline, a pixel of a back side can
    meet a front side's pixel)."""
    camera = cube_camera(False)
    gb = gbuffer(labelled_cube, camera, ctx)
    visible = rasterize(linegeo.draw(labelled_cube, camera))
    inner = visible == Kind.MATERIAL
    assert inner.sum() > 150 and not (visible == Kind.CREASE).any()
    edges, _ = label_edges(gb)
    assert match(edges, inner, 1.5).recall >= 0.95
    assert (edges & (dist_to(visible > 0) > 1.5)).sum() == 0


@pytest.mark.parametrize("operator", ["sobel", "roberts"])
def test_cube_depth_operators_find_the_whole_outline(ctx, cube_model, operator):
    camera = cube_camera(False)
    gb = gbuffer(cube_model, camera, ctx)
    outline = rasterize(linegeo.draw(cube_model, camera)) == Kind.SILHOUETTE
    edges, _ = depth_edges(gb, operator=operator)
    assert match(edges, outline, 1.5).recall >= 0.95


def test_ortho_depth_edges_do_not_depend_on_where_the_eye_plane_is(ctx, cube_model):
    """An orthographic image does not change when the eye slides along the
    view direction, as long as the eye's plane stays in front of the model:
    the same faces and the same depth edges.  When the eye plane cuts the
    model, what lies behind it is clipped, as draw() does not see it
    either: only positive depths, and less of the cube covered."""
    d = np.array([0.55, -0.75, 0.45])
    d /= np.linalg.norm(d)
    far_cam = Camera.ortho(3.0 * d, 2.0 * d, height=2.2, size=SIZE)
    farther_cam = Camera.ortho(9.0 * d, 8.0 * d, height=2.2, size=SIZE)
    gb_far, gb_farther = gbuffer(cube_model, far_cam, ctx), gbuffer(cube_model, farther_cam, ctx)
    assert np.array_equal(gb_far.face, gb_farther.face)  # the same image
    e_far, _ = depth_edges(gb_far)
    e_farther, _ = depth_edges(gb_farther)
    m = match(e_farther, e_far, 1.0)
    assert m.precision >= 0.95 and m.recall >= 0.95, (e_farther.sum(), e_far.sum(), m)
    near_cam = Camera.ortho(0.3 * d, -0.7 * d, height=2.2, size=SIZE)  # eye plane through the cube
    gb_near = gbuffer(cube_model, near_cam, ctx)
    assert (gb_near.depth[gb_near.mask] > 0).all()
    assert 0 < gb_near.mask.sum() < gb_far.mask.sum()


# -- a sphere labelled by hemisphere ------------------------------------------
@pytest.mark.parametrize("ortho", [False, True], ids=["perspective", "ortho"])
def test_sphere_equator_is_found_by_the_label_detector_only(ctx, sphere_model, ortho):
    camera = sphere_camera(ortho)
    gb = gbuffer(sphere_model, camera, ctx)
    visible = rasterize(linegeo.draw(sphere_model, camera))
    equator = visible == Kind.MATERIAL
    assert equator.sum() > 150
    assert not (visible == Kind.CREASE).any()  # facets 11.25 degrees apart: no crease
    inner = equator & (dist_to(visible == Kind.SILHOUETTE) > 4)
    assert inner.sum() > 0.8 * equator.sum()

    label, _ = label_edges(gb)
    assert match(label, equator, 1.5).recall >= 0.95
    assert (label & (dist_to(equator) > 1.5)).sum() == 0
    near_equator = dist_to(inner) <= 1.5
    for name in ("depth", "normal"):
        edges, _ = DETECTORS[name](gb)
        assert (edges & near_equator).sum() == 0, name
    combined, _ = combined_edges(gb)
    assert match(combined, equator, 1.5).recall >= 0.95


# -- two boxes, one in front of the other -------------------------------------
def test_front_box_outline_over_the_back_box_is_a_depth_edge(ctx):
    V, F, which = meshes.two_boxes()
    model = linegeo.load((V, F), labels=which, weld=False)
    camera = Camera.look_at((1.2, -4.0, 1.0), (0.15, 1.5, 0.1), fov=40.0, size=SIZE)
    gb = gbuffer(model, camera, ctx)
    back_only = gbuffer(linegeo.load((V[8:], F[which == 1] - 8)), camera, ctx).mask
    front_only = gbuffer(linegeo.load((V[:8], F[which == 0])), camera, ctx).mask

    drawing = linegeo.draw(model, camera)
    piece_y = np.array([drawing.points[a:b, 1].mean() for a, b in zip(drawing.offsets[:-1], drawing.offsets[1:])])
    front_sil = rasterize(drawing.select((drawing.kinds == Kind.SILHOUETTE) & (piece_y < 1.0))) > 0
    # the front outline where the back box lies on both sides of it
    over_back = front_sil & ndimage.binary_erosion(back_only, iterations=3)
    assert over_back.sum() > 100
    assert (front_only & back_only).sum() > 2000  # they overlap in the image

    edges, _ = depth_edges(gb)
    assert match(edges, over_back, 1.5).recall >= 0.95
    # the back box's own outline is hidden where the front box covers it:
    # it must not show up inside the front box's image
    inside_front = ndimage.binary_erosion(front_only, iterations=3)
    assert (edges & inside_front & (dist_to(rasterize(drawing) > 0) > 1.5)).sum() == 0


# -- detectors on synthetic G-buffers -----------------------------------------
STEPS = {  # (near region, where the near-side line must be)
    "near-left": ((slice(None), slice(0, 10)), (None, 9)),
    "near-right": ((slice(None), slice(10, None)), (None, 10)),
    "near-top": ((slice(0, 10), slice(None)), (9, None)),
    "near-bottom": ((slice(10, None), slice(None)), (10, None)),
}


def step_depth(kind, near=1.0, far=2.0, n=20):
    d = np.full((n, n), far)
    d[STEPS[kind][0]] = near
    return d


@pytest.mark.parametrize("operator", ["sobel", "roberts"])
@pytest.mark.parametrize("kind", sorted(STEPS))
def test_depth_step_gives_an_edge_on_its_near_side_only(kind, operator):
    edges, strength = depth_edges(synthetic(step_depth(kind)), operator=operator)
    row, col = STEPS[kind][1]
    expect = np.zeros_like(edges)
    if row is None:
        expect[:, col] = True
    else:
        expect[row, :] = True
    assert edges.sum() > 0, f"{operator} finds no edge on a {kind} depth step"
    assert np.array_equal(edges, expect), np.argwhere(edges ^ expect)[:5]
    assert strength.shape == edges.shape


@pytest.mark.parametrize("operator", ["sobel", "roberts"])
def test_depth_threshold_is_relative_to_depth(operator):
    line = np.zeros((20, 20), bool)
    line[:, 9] = True
    # the same relative jump ten times farther away is as strong
    e1, s1 = depth_edges(synthetic(step_depth("near-left", 1.0, 1.5)), operator=operator)
    e10, s10 = depth_edges(synthetic(step_depth("near-left", 10.0, 15.0)), operator=operator)
    assert np.array_equal(e1, line) and np.array_equal(e10, line)
    assert np.allclose(s1, s10, rtol=1e-5)
    # the same absolute jump far away is too weak, and a small relative jump
    # is below the default threshold but above a lower one
    e_abs, _ = depth_edges(synthetic(step_depth("near-left", 10.0, 10.3)), operator=operator)
    assert not e_abs.any()
    e_small, _ = depth_edges(synthetic(step_depth("near-left", 1.0, 1.03)), operator=operator)
    assert not e_small.any()
    e_low, _ = depth_edges(synthetic(step_depth("near-left", 1.0, 1.03)), threshold=0.02, operator=operator)
    assert np.array_equal(e_low, line)


def test_depth_edges_of_an_object_against_the_background():
    """The background is far behind everything: the outline of a covered
    disc is found all round, on the object's side: the disc's pixels that
    have an 8-neighbour in the background."""
    yy, xx = np.mgrid[0:40, 0:40]
    disc = (yy - 19.5) ** 2 + (xx - 19.5) ** 2 < 12 ** 2
    edges, _ = depth_edges(synthetic(np.full((40, 40), 5.0), mask=disc))
    rim = disc & ~ndimage.binary_erosion(disc, structure=np.ones((3, 3)))
    assert np.array_equal(edges, rim)


def test_depth_operator_is_checked():
    with pytest.raises(linegeo.LinegeoError):
        depth_edges(synthetic(step_depth("near-left")), operator="prewitt")


def crease_normals(angle_deg, n=20):
    """Normals +z on the left half, turned by ``angle_deg`` about y on the right."""
    a = np.radians(angle_deg)
    N = np.zeros((n, n, 3))
    N[..., 2] = 1.0
    N[:, n // 2:] = (np.sin(a), 0.0, np.cos(a))
    return N


def test_normal_crease_fires_above_its_angle_only():
    gb = synthetic(np.full((20, 20), 3.0), normals=crease_normals(40.0))
    e30, s30 = normal_edges(gb, angle=30.0)
    e50, _ = normal_edges(gb, angle=50.0)
    assert not e50.any()
    cols = np.unique(np.nonzero(e30)[1])
    assert set(cols) == {9, 10}  # both sides of the crease
    assert e30[1:-1, 9].all() and e30[1:-1, 10].all()
    assert np.isclose(s30[5, 9], 40.0, atol=1e-3) and np.isclose(s30[5, 5], 0.0, atol=1e-3)
    # no depth jump and one label: the other detectors stay quiet
    assert not depth_edges(gb)[0].any()
    assert not label_edges(gb)[0].any()


def test_label_change_fires_the_label_detector_only():
    lab = np.zeros((20, 20), np.int64)
    lab[:, 12:] = 3
    lab[15:, :] = 7
    gb = synthetic(np.full((20, 20), 3.0), label=lab)
    edges, strength = label_edges(gb)
    change = np.zeros((20, 20), bool)
    change[:15, 12] = True  # 0 | 3
    change[15, :] = True  # 0 or 3 above, 7 below
    assert np.array_equal(edges, change)
    assert np.array_equal(strength, change.astype(float))
    assert not depth_edges(gb)[0].any()
    assert not normal_edges(gb)[0].any()
    comb, count = combined_edges(gb)
    assert np.array_equal(comb, change) and count.max() == 1


def test_label_edges_ignore_the_background():
    mask = np.zeros((20, 20), bool)
    mask[5:15, 5:15] = True
    edges, _ = label_edges(synthetic(np.full((20, 20), 3.0), mask=mask))
    assert not edges.any()


def test_combined_counts_the_detectors_that_fire():
    d = step_depth("near-left")  # depth line at column 9
    lab = np.zeros((20, 20), np.int64)
    lab[:, 10:] = 1  # label line at column 10
    gb = synthetic(d, normals=crease_normals(60.0), label=lab)  # normal lines at 9 and 10
    edges, count = combined_edges(gb)
    assert np.array_equal(edges, depth_edges(gb)[0] | normal_edges(gb)[0] | label_edges(gb)[0])
    assert count[5, 9] == 2 and count[5, 10] == 2 and count[5, 5] == 0
    assert set(DETECTORS) == {"depth", "normal", "label", "combined"}


# -- compare ------------------------------------------------------------------
def hline(shape, row, c0, c1):
    img = np.zeros(shape, bool)
    img[row, c0:c1 + 1] = True
    return img


def test_match_of_a_line_shifted_by_one_pixel():
    ref = hline((60, 60), 10, 5, 45)
    det = hline((60, 60), 11, 5, 45)
    m = match(det, ref, 1.5)
    assert (m.precision, m.recall, m.f1, m.detected, m.reference) == (1.0, 1.0, 1.0, 41, 41)
    m = match(det, ref, 0.5)
    assert (m.precision, m.recall, m.f1) == (0.0, 0.0, 0.0)
    assert match(det, ref).recall == 1.0 and TOLERANCE == 1.5


def test_match_is_euclidean_and_counts_pixels():
    ref = hline((60, 60), 10, 5, 45)
    diag = np.roll(hline((60, 60), 11, 5, 45), 1, axis=1)  # one down, one right: sqrt(2) away
    assert match(diag, ref, 1.5).precision == 1.0
    assert match(diag, ref, 1.4).precision == 40 / 41  # the last one is sqrt(2) from ref's last pixel
    half = hline((60, 60), 10, 5, 24)  # 20 of the 41 pixels
    m = match(half, ref, 1.5)
    assert m.precision == 1.0
    assert m.recall == 21 / 41  # the 20 pixels and the one next to the half line's end
    assert np.isclose(m.f1, 2 * (21 / 41) / (1 + 21 / 41))
    empty = np.zeros((60, 60), bool)
    assert match(empty, ref).as_dict() == {"precision": 0.0, "recall": 0.0, "f1": 0.0,
                                           "detected_px": 0, "reference_px": 41}
    assert match(ref, empty).recall == 0.0 and match(ref, empty).precision == 0.0


def test_compare_detector_per_kind():
    lines = np.zeros((60, 60), np.int8)
    lines[10, 5:46] = Kind.SILHOUETTE  # 41 px
    lines[30, 5:46] = Kind.CREASE  # 41 px
    lines[50, 5:46] = Kind.MATERIAL  # 41 px
    edges = hline((60, 60), 11, 5, 45)  # the silhouette, 1 px off
    edges |= hline((60, 60), 50, 5, 24)  # half the material line
    edges |= hline((60, 60), 40, 20, 29)  # 10 px on no line
    r = compare_detector(edges, lines, 1.5)
    nd = 41 + 20 + 10
    assert r["overall"]["detected_px"] == nd and r["overall"]["reference_px"] == 123
    assert np.isclose(r["overall"]["precision"], 61 / nd)
    assert np.isclose(r["overall"]["recall"], (41 + 21) / 123)
    assert np.isclose(r["false_lines"], 10 / nd)
    assert set(r["per_kind"]) == {"silhouette", "crease", "material"}
    sil, cr, mat = r["per_kind"]["silhouette"], r["per_kind"]["crease"], r["per_kind"]["material"]
    assert (sil["recall"], cr["recall"]) == (1.0, 0.0) and np.isclose(mat["recall"], 21 / 41)
    assert np.isclose(sil["share"], 41 / nd) and cr["share"] == 0.0 and np.isclose(mat["share"], 20 / nd)
    assert np.isclose(sil["f1"], 2 * (41 / nd) / (41 / nd + 1)) and cr["f1"] == 0.0
    assert sil["reference_px"] == cr["reference_px"] == mat["reference_px"] == 41
    assert np.isclose(r["missed"]["material"], 20 / 41) and r["missed"]["crease"] == 1.0
    json.dumps(r)  # plain values


def test_false_lines_of_a_detector_that_finds_nothing():
    """A detector that marks no pixel (the label detector on a mesh of one
    material) has no false pixels: ``false_lines``, "the share of detected
    pixels that match no object-space line", must not report all of them
    false.  Its recall is 0 and it misses every kind."""
    lines = np.zeros((30, 30), np.int8)
    lines[5, 2:22] = Kind.CREASE
    r = compare_detector(np.zeros((30, 30), bool), lines)
    assert r["overall"]["recall"] == 0.0 and r["overall"]["detected_px"] == 0
    assert r["missed"] == {"crease": 1.0}
    assert r["false_lines"] == 0.0, r["false_lines"]


def test_markdown_table_rows():
    lines = np.zeros((30, 30), np.int8)
    lines[5, 2:22] = Kind.CREASE
    lines[20, 2:22] = Kind.SILHOUETTE
    a = compare_detector(hline((30, 30), 5, 2, 21), lines)  # the crease exactly
    b = compare_detector(hline((30, 30), 25, 2, 21), lines)  # nothing
    only_sil = compare_detector(hline((30, 30), 20, 2, 21), np.where(lines == Kind.SILHOUETTE, lines, 0))
    text = markdown_table({"a": a, "b": b, "c": only_sil})
    rows = text.splitlines()
    assert text.endswith("\n") and len(rows) == 5
    assert rows[0] == "| detector | precision | recall | F1 | false lines | recall silhouette | recall crease |"
    assert rows[1] == "|---|---:|---:|---:|---:|---:|---:|"
    assert rows[2] == "| a | 1.000 | 0.500 | 0.667 | 0.000 | 0.000 | 1.000 |"
    assert rows[3] == "| b | 0.000 | 0.000 | 0.000 | 1.000 | 0.000 | 0.000 |"
    assert rows[4] == "| c | 1.000 | 1.000 | 1.000 | 0.000 | 1.000 | - |"


def test_overlay_colours():
    lines = np.zeros((30, 30), np.int8)
    lines[5, 2:12] = Kind.SILHOUETTE
    lines[15, 2:12] = Kind.CREASE
    edges = hline((30, 30), 6, 2, 11) | hline((30, 30), 25, 2, 11)
    img = overlay(edges, lines, 1.5)
    assert img.shape == (30, 30, 3) and img.dtype == np.uint8
    assert (img[5, 2:12] == (30, 160, 60)).all()  # matched: green
    assert (img[15, 2:12] == (220, 40, 40)).all()  # missed: red
    assert (img[25, 2:12] == (40, 80, 220)).all()  # false: blue
    assert (img[6, 2:12] == 255).all()  # a detected pixel that matches is not drawn
    rest = np.ones((30, 30), bool)
    rest[[5, 15, 25, 6], 2:12] = False
    assert (img[rest] == 255).all()


def _drawing(camera, pieces):
    """A Drawing of 2D pieces ``(pixels, kind, qi)`` (points and depths are
    placeholders: rasterize reads pixels, kinds and qi only)."""
    px = np.vstack([np.asarray(p, float) for p, _, _ in pieces])
    counts = [len(p) for p, _, _ in pieces]
    P = len(px)
    return Drawing(np.zeros((P, 3)), px, np.ones(P), np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
                   np.array([k for _, k, _ in pieces], np.int8), np.array([q for _, _, q in pieces], np.int64),
                   np.zeros(len(pieces), bool), np.arange(len(pieces)), np.full((P, 4), -1, np.int64),
                   np.zeros(P), camera)


def test_rasterize_pixels_kinds_and_visibility():
    camera = Camera.look_at((0, -5, 0), (0, 0, 0), size=(40, 30))
    d = _drawing(camera, [
        ([(3.2, 10.5), (30.7, 10.5)], Kind.CREASE, 0),  # row 10, columns 3..30
        ([(20.5, 2.0), (20.5, 25.9)], Kind.SILHOUETTE, 0),  # column 20, rows 2..25, crosses the crease
        ([(5.5, 20.5), (12.5, 20.5)], Kind.MATERIAL, 1),  # hidden
        ([(-100.0, 28.5), (100.0, 28.5)], Kind.BOUNDARY, 0),  # runs off both sides
    ])
    img = rasterize(d)
    expect = np.zeros((30, 40), np.int8)
    expect[10, 3:31] = Kind.CREASE
    expect[2:26, 20] = Kind.SILHOUETTE  # the lower code wins the crossing
    expect[28, :] = Kind.BOUNDARY
    assert np.array_equal(img, expect)
    every = rasterize(d, visible_only=False)
    expect[20, 5:13] = Kind.MATERIAL
    assert np.array_equal(every, expect)


# -- the command --------------------------------------------------------------
def run_cli(*args, cwd=None):
    cmd = [str(SCRIPT)] if SCRIPT.exists() else [sys.executable, "-m", "linegeo.cli"]
    return subprocess.run(cmd + ["compare"] + [str(a) for a in args], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


@pytest.fixture(scope="module")
def compare_run(tmp_path_factory):
    require_context()  # the command renders a G-buffer
    tmp = tmp_path_factory.mktemp("compare")
    proc = run_cli("--size", "320x240", "-o", tmp / "report", cwd=tmp)
    return proc, tmp / "report"


def test_compare_writes_png_json_and_markdown(compare_run):
    proc, out = compare_run
    assert proc.returncode == 0, proc.stderr
    assert files_under(out) == ["compare.png", "metrics.json", "metrics.md"]
    from PIL import Image

    with Image.open(out / "compare.png") as im:
        assert im.size == (6 * 320, 240)  # lines, four detectors, overlay
        sheet = np.asarray(im.convert("RGB"))
    # panels 1-5 are black on white; the overlay has green (matched) pixels
    assert set(np.unique(sheet[:, : 5 * 320])) <= {0, 255}
    tile = sheet[:, 5 * 320:]
    assert ((tile == (30, 160, 60)).all(axis=2)).sum() > 500
    data = json.loads((out / "metrics.json").read_text())
    assert set(data["detectors"]) == {"depth", "normal", "label", "combined"}
    assert data["meta"]["camera"]["size"] == [320, 240] and data["meta"]["tolerance_px"] == 1.5
    for name, r in data["detectors"].items():
        o = r["overall"]
        for key in ("precision", "recall", "f1"):
            assert 0.0 <= o[key] <= 1.0
        assert np.isclose(o["f1"], 2 * o["precision"] * o["recall"] / (o["precision"] + o["recall"]))
        assert set(r["per_kind"]) == {"silhouette", "crease", "material"}  # the character's visible kinds
        for k, row in r["per_kind"].items():
            assert 0.0 <= row["recall"] <= 1.0 and row["reference_px"] > 0
            assert np.isclose(r["missed"][k], 1.0 - row["recall"])
    c = data["detectors"]["combined"]["overall"]
    assert c["recall"] >= max(data["detectors"][n]["overall"]["recall"] for n in ("depth", "normal", "label"))
    md = (out / "metrics.md").read_text()
    assert md.startswith("# linegeo compare: character.obj")
    table = [line for line in md.splitlines() if line.startswith("|")]
    assert len(table) == 6 and table[0].startswith("| detector | precision | recall | F1 |")
    assert table[2:] == [line for line in proc.stdout.splitlines() if line.startswith("|")][2:]


def test_compare_numbers_are_the_library_s(compare_run, ctx):
    """The report equals what the library computes for the same camera."""
    proc, out = compare_run
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "metrics.json").read_text())
    model = linegeo.load(BUNDLED)
    camera = Camera.frame(model, size=SIZE)
    assert np.allclose(data["meta"]["camera"]["eye"], camera.eye)
    lines = rasterize(linegeo.draw(model, camera))
    gb = gbuffer(model, camera, ctx)
    for name, detector in DETECTORS.items():
        r = compare_detector(detector(gb)[0], lines)
        got = data["detectors"][name]
        assert got["overall"]["detected_px"] == r["overall"]["detected_px"]
        assert np.isclose(got["overall"]["recall"], r["overall"]["recall"], atol=0.01)
        assert np.isclose(got["overall"]["precision"], r["overall"]["precision"], atol=0.01)
    # what the document says of the character: material edges are invisible
    # to the depth detector, the label detector finds them all
    assert data["detectors"]["depth"]["per_kind"]["material"]["recall"] < 0.2
    assert data["detectors"]["label"]["per_kind"]["material"]["recall"] >= 0.95


def test_compare_missing_mesh_fails_cleanly(tmp_path):
    proc = run_cli(tmp_path / "nope.obj", "--size", "320x240", "-o", tmp_path / "report", cwd=tmp_path)
    assert_clean_failure(proc)
    assert "nope.obj" in proc.stderr
    assert files_under(tmp_path) == []


@pytest.mark.parametrize("args", [
    ["--tolerance", "-1"],
    ["--tolerance", "nan"],
    ["--size", "0x240"],
    ["--fov", "30", "--ortho", "2"],
    ["--target", "0,0,0"],
    ["--crease-angle", "200"],
], ids=["negative-tolerance", "nan-tolerance", "zero-size", "fov-and-ortho", "target-without-eye",
        "crease-angle"])
def test_compare_bad_options_fail_cleanly(tmp_path, capfd, args):
    from linegeo.cli import main

    capfd.readouterr()
    try:
        rc = main(["compare", "--size", "320x240", "-o", str(tmp_path / "report")] + args)
    except SystemExit as exc:
        rc = exc.code
    out, err = capfd.readouterr()
    assert_clean_failure(subprocess.CompletedProcess(args, rc, out, err))
    assert files_under(tmp_path) == []


def clipped_samples(a, b, W, H, step=0.1):
    """Points every ``step`` px along the part of segment ``a``-``b`` inside
    the image rectangle (Liang-Barsky clipping)."""
    t0, t1 = 0.0, 1.0
    d = b - a
    for p, q in ((-d[0], a[0]), (d[0], W - a[0]), (-d[1], a[1]), (d[1], H - a[1])):
        if p == 0:
            if q < 0:
                return np.zeros((0, 2))
            continue
        r = q / p
        t0, t1 = (max(t0, r), t1) if p < 0 else (t0, min(t1, r))
    if t0 >= t1:
        return np.zeros((0, 2))
    L = (t1 - t0) * np.linalg.norm(d)
    t = np.linspace(t0, t1, max(int(np.ceil(L / step)), 1) + 1)
    return a + t[:, None] * d


def test_rasterize_keeps_the_on_image_part_of_long_segments():
    """A floor seen from a camera standing on it: its side edges start at
    the near plane, where their pixels are 10^5 px off the image, and run
    into the picture.  The part inside the image must be rasterised all
    along, however long the segment is off the image."""
    model = linegeo.load(meshes.floor_grid(5.0, 1))
    camera = Camera.look_at((1.0, -4.0, 0.6), (0.5, 0.0, 0.0), fov=50.0, size=SIZE)
    drawing = linegeo.draw(model, camera)
    vis = drawing.select(drawing.visible)
    assert np.nanmax(np.abs(vis.pixels)) > 1e4  # the case: a segment reaching far off the image
    seg, _ = vis.polylines().segments()
    expect = np.zeros((SIZE[1], SIZE[0]), bool)
    for i, j in seg:
        p = clipped_samples(vis.pixels[i], vis.pixels[j], *SIZE)
        col, row = np.floor(p[:, 0]).astype(int), np.floor(p[:, 1]).astype(int)
        ok = (col >= 0) & (col < SIZE[0]) & (row >= 0) & (row < SIZE[1])
        expect[row[ok], col[ok]] = True
    assert expect.sum() > 300
    img = rasterize(drawing) > 0
    m = match(img, expect, 1.0)
    assert m.recall >= 0.99 and m.precision >= 0.99, m
