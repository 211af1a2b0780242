"""``Camera``: Blender's pixel convention, checked against the formulas.

Camera frame: z forward from the eye, x right, y up.  Perspective:
``px = W/2 + (x/z) f``, ``py = H/2 - (y/z) f`` with ``f = H / (2 tan(fov/2))``;
orthographic of view height h: ``px = W/2 + x H/h``, ``py = H/2 - y H/h``.
The frame is rebuilt here independently (Gram-Schmidt of the view
direction and the up hint) rather than read back from the camera.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh
from hypothesis import assume, given
from hypothesis import strategies as st

import linegeo
from linegeo import Camera, CameraError, LinegeoError

W, H = 320, 240


def frame(eye, target, up):
    """Right, true-up and forward unit vectors of a look-at camera."""
    eye, target, up = (np.asarray(v, np.float64) for v in (eye, target, up))
    fwd = (target - eye) / np.linalg.norm(target - eye)
    up_perp = up - (up @ fwd) * fwd
    up_perp /= np.linalg.norm(up_perp)
    right = np.cross(fwd, up_perp)
    return right, up_perp, fwd


def expected_pixels(points, eye, target, up, fov=None, height=None, size=(W, H)):
    """The documented formula, from an independent frame."""
    w, h = size
    right, upv, fwd = frame(eye, target, up)
    d = np.asarray(points, np.float64) - np.asarray(eye, np.float64)
    x, y, z = d @ right, d @ upv, d @ fwd
    if fov is not None:
        f = h / (2 * math.tan(math.radians(fov) / 2))
        return np.column_stack([w / 2 + x / z * f, h / 2 - y / z * f]), z
    f = h / height
    return np.column_stack([w / 2 + x * f, h / 2 - y * f]), z


RNG = np.random.default_rng(7)
POINTS = RNG.uniform(-1.5, 1.5, (200, 3))
VIEWS = [
    ((4.0, -3.0, 2.0), (0.1, 0.2, -0.1), (0, 0, 1)),
    ((-2.5, 1.0, -3.5), (0.0, 0.0, 0.0), (0.3, 1.0, 0.2)),
    ((0.2, 0.1, 6.0), (0.0, 0.0, 0.0), (0, 1, 0)),
]


def test_right_handed_frame_convention():
    """Looking along +y with z up (Blender's front view), the camera's right
    is +x: the independent frame agrees with that, so it can be the
    reference for the pixel tests."""
    right, up, fwd = frame((0, -5, 0), (0, 0, 0), (0, 0, 1))
    np.testing.assert_allclose(right, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(up, [0, 0, 1], atol=1e-15)
    cam = Camera.look_at((0, -5, 0), (0, 0, 0), (0, 0, 1))
    np.testing.assert_allclose(cam.rotation, [[1, 0, 0], [0, 0, 1], [0, 1, 0]], atol=1e-15)


@pytest.mark.parametrize("eye, target, up", VIEWS)
@pytest.mark.parametrize("fov", [20.0, 45.0, 90.0, 150.0])
def test_perspective_pixels_follow_the_formula(eye, target, up, fov):
    cam = Camera.look_at(eye, target, up, fov=fov, size=(W, H))
    px, z = cam.project(POINTS)
    want, wz = expected_pixels(POINTS, eye, target, up, fov=fov)
    assert np.all(wz > 0)  # every test point is in front of these eyes
    np.testing.assert_allclose(px, want, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(z, wz, rtol=1e-12, atol=1e-12)
    assert cam.focal == pytest.approx(H / (2 * math.tan(math.radians(fov) / 2)), rel=1e-14)


@pytest.mark.parametrize("eye, target, up", VIEWS)
@pytest.mark.parametrize("height", [0.5, 2.0, 7.0])
def test_orthographic_pixels_follow_the_formula(eye, target, up, height):
    cam = Camera.ortho(eye, target, up, height=height, size=(W, H))
    px, z = cam.project(POINTS)
    want, wz = expected_pixels(POINTS, eye, target, up, height=height)
    np.testing.assert_allclose(px, want, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(z, wz, rtol=1e-12, atol=1e-12)
    assert cam.focal == pytest.approx(H / height, rel=1e-14)


def test_field_of_view_spans_the_image_height():
    """A point at half the vertical field of view above the axis lands on
    the top row; below, on the bottom row; the image's left and right
    columns are at the horizontal half-angle atan(W / (2 f))."""
    fov = 50.0
    cam = Camera.look_at((0, -10, 0), (0, 0, 0), (0, 0, 1), fov=fov, size=(W, H))
    a = math.radians(fov / 2)
    d = 10.0
    top = [0.0, 0.0, d * math.tan(a)]
    bottom = [0.0, 0.0, -d * math.tan(a)]
    half_w = d * (W / 2) / cam.focal
    px, _ = cam.project([top, bottom, [half_w, 0, 0], [-half_w, 0, 0]])
    np.testing.assert_allclose(px, [[W / 2, 0], [W / 2, H], [W, H / 2], [0, H / 2]], atol=1e-9)


def test_orthographic_view_height_spans_the_image_height():
    cam = Camera.ortho((0, -10, 0), (0, 0, 0), (0, 0, 1), height=3.0, size=(W, H))
    px, _ = cam.project([[0, 0, 1.5], [0, 5, -1.5], [1.5 * W / H, -3, 0]])
    np.testing.assert_allclose(px, [[W / 2, 0], [W / 2, H], [W, H / 2]], atol=1e-9)


@pytest.mark.parametrize("ortho", [False, True])
@pytest.mark.parametrize("eye, target, up", VIEWS)
def test_target_at_centre_right_is_plus_x_up_is_minus_y(eye, target, up, ortho):
    cam = Camera.ortho(eye, target, up, 2.0, (W, H)) if ortho else Camera.look_at(eye, target, up, 40.0, (W, H))
    right, upv, fwd = frame(eye, target, up)
    t = np.asarray(target, np.float64)
    px, z = cam.project([t, t + 0.1 * right, t + 0.1 * upv, t + 0.1 * fwd])
    np.testing.assert_allclose(px[0], [W / 2, H / 2], atol=1e-9)
    assert px[1, 0] > W / 2 + 1 and abs(px[1, 1] - H / 2) < 1e-9
    assert px[2, 1] < H / 2 - 1 and abs(px[2, 0] - W / 2) < 1e-9
    np.testing.assert_allclose(px[3], [W / 2, H / 2], atol=1e-9)  # along the axis
    assert z[0] == pytest.approx(np.linalg.norm(t - np.asarray(eye)), rel=1e-12)
    assert z[3] == pytest.approx(z[0] + 0.1, rel=1e-12)
    # the rotation rows are the frame, orthonormal; x right, y up, z forward
    # is a left-handed frame (OpenGL's eye space, z backwards, is right-handed)
    np.testing.assert_allclose(cam.rotation, [right, upv, fwd], atol=1e-12)
    np.testing.assert_allclose(cam.rotation @ cam.rotation.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(cam.rotation) == pytest.approx(-1.0, abs=1e-12)
    assert np.linalg.det(cam.view_matrix()[:3, :3]) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(cam.forward, fwd, atol=1e-12)


def test_to_camera_coordinates():
    eye, target, up = VIEWS[0]
    cam = Camera.look_at(eye, target, up)
    right, upv, fwd = frame(eye, target, up)
    C = cam.to_camera(POINTS)
    d = POINTS - np.asarray(eye)
    np.testing.assert_allclose(C, np.column_stack([d @ right, d @ upv, d @ fwd]), atol=1e-12)
    np.testing.assert_allclose(cam.to_camera(eye), [[0, 0, 0]], atol=1e-12)


def test_points_behind_the_eye_have_no_pixel():
    cam = Camera.look_at((0, -5, 0), (0, 0, 0))
    px, z = cam.project([[0, -6, 0], [0, -5, 0], [0, -4, 0]])
    assert np.isnan(px[0]).all() and np.isnan(px[1]).all() and np.isfinite(px[2]).all()
    np.testing.assert_allclose(z, [-1, 0, 1], atol=1e-12)
    ortho = Camera.ortho((0, -5, 0), (0, 0, 0), height=2.0, size=(800, 600))
    px, _ = ortho.project([[0.3, -6, 0.2]])  # orthographic: any depth has a pixel
    np.testing.assert_allclose(px, [[400 + 0.3 * 300, 300 - 0.2 * 300]], atol=1e-9)


# ------------------------------------------------------------ OpenGL


@pytest.mark.parametrize("ortho", [False, True])
@pytest.mark.parametrize("eye, target, up", VIEWS)
def test_opengl_matrices_give_the_same_pixels(eye, target, up, ortho):
    """NDC of ``projection @ view @ p`` mapped to pixels (y flipped) are
    ``project(p)``; the clip w of a perspective is the camera z."""
    cam = Camera.ortho(eye, target, up, 2.5, (W, H)) if ortho else Camera.look_at(eye, target, up, 35.0, (W, H))
    V, P = cam.view_matrix(), cam.projection_matrix(0.1, 100.0)
    hom = np.column_stack([POINTS, np.ones(len(POINTS))])
    clip = hom @ (P @ V).T
    ndc = clip[:, :3] / clip[:, 3:]
    px = np.column_stack([(ndc[:, 0] + 1) / 2 * W, (1 - ndc[:, 1]) / 2 * H])
    want, z = cam.project(POINTS)
    np.testing.assert_allclose(px, want, rtol=1e-10, atol=1e-8)
    if not ortho:
        np.testing.assert_allclose(clip[:, 3], z, rtol=1e-12)
    # the view matrix is world -> eye space looking down -z
    eye_space = hom @ V.T
    np.testing.assert_allclose(-eye_space[:, 2], z, rtol=1e-12, atol=1e-12)
    # depth range: near maps to -1 and far to +1
    for dist, ndc_z in ((0.1, -1.0), (100.0, 1.0)):
        p = np.append(cam.eye + dist * cam.forward, 1.0)
        c = P @ V @ p
        assert c[2] / c[3] == pytest.approx(ndc_z, abs=1e-9)


@pytest.mark.parametrize("ortho", [False, True])
@pytest.mark.parametrize("eye, target, up", VIEWS)
def test_from_matrices_round_trips(eye, target, up, ortho):
    cam = Camera.ortho(eye, target, up, 2.5, (W, H)) if ortho else Camera.look_at(eye, target, up, 35.0, (W, H))
    back = Camera.from_matrices(cam.view_matrix(), cam.projection_matrix(0.01, 50.0), (W, H))
    assert back.perspective == cam.perspective
    np.testing.assert_allclose(back.eye, cam.eye, atol=1e-12)
    np.testing.assert_allclose(back.rotation, cam.rotation, atol=1e-12)
    np.testing.assert_allclose(back.project(POINTS)[0], cam.project(POINTS)[0], rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(back.project(POINTS)[1], cam.project(POINTS)[1], rtol=1e-12, atol=1e-12)
    if ortho:
        assert back.ortho_height == pytest.approx(2.5, rel=1e-12)
    else:
        assert back.fov == pytest.approx(35.0, rel=1e-12)


# ------------------------------------------------------------ view vectors


def test_view_vectors_are_unit_and_point_at_the_eye():
    eye, target, up = VIEWS[1]
    cam = Camera.look_at(eye, target, up)
    v = cam.view_vectors(POINTS)
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0, rtol=1e-14)
    # each point plus its distance to the eye along v is the eye
    dist = np.linalg.norm(np.asarray(eye) - POINTS, axis=1)
    np.testing.assert_allclose(POINTS + dist[:, None] * v, np.broadcast_to(eye, POINTS.shape), atol=1e-12)
    ortho = Camera.ortho(eye, target, up)
    vo = ortho.view_vectors(POINTS)
    np.testing.assert_allclose(vo, np.broadcast_to(-frame(eye, target, up)[2], POINTS.shape), atol=1e-14)
    vo[0] = 0.0  # a fresh array, not a view of the camera's state
    np.testing.assert_allclose(ortho.view_vectors(POINTS[:1]), -ortho.forward[None], atol=1e-14)


# ------------------------------------------------------------ property


finite = st.floats(-50, 50, allow_nan=False, allow_infinity=False)
vec3 = st.tuples(finite, finite, finite)


@given(eye=vec3, target=vec3, up=vec3, fov=st.floats(1.0, 170.0),
       ts=st.lists(st.floats(0.05, 20.0), min_size=1, max_size=5), p=vec3)
def test_property_target_centre_and_view_rays_project_to_one_pixel(eye, target, up, fov, ts, p):
    """For any camera: the target projects to the image centre, and every
    point ``eye + t (p - eye)``, t > 0, of the view ray through ``p``
    projects to the same pixel as ``p``, its depth scaling with t."""
    eye, target, up, p = (np.array(v) for v in (eye, target, up, p))
    dist = np.linalg.norm(target - eye)
    assume(dist > 1e-3)
    fwd = (target - eye) / dist
    assume(np.linalg.norm(up) > 1e-3)
    assume(np.linalg.norm(np.cross(fwd, up / np.linalg.norm(up))) > 1e-3)
    cam = Camera.look_at(eye, target, up, fov=fov, size=(W, H))
    px, z = cam.project(target)
    np.testing.assert_allclose(px[0], [W / 2, H / 2], atol=1e-6 * (1 + np.linalg.norm(eye)))
    assert z[0] == pytest.approx(dist, rel=1e-9)
    depth = (p - eye) @ fwd
    assume(depth > 1e-3 * (1 + np.linalg.norm(p - eye)))
    ray = eye + np.array(ts)[:, None] * (p - eye)
    rpx, rz = cam.project(np.vstack([p, ray]))
    scale = 1e-7 * (1 + np.abs(rpx[0]).max())
    np.testing.assert_allclose(rpx[1:], np.broadcast_to(rpx[0], rpx[1:].shape), atol=scale)
    np.testing.assert_allclose(rz[1:], np.array(ts) * rz[0], rtol=1e-9)
    # orthographic: shifting a point along the view direction keeps its pixel
    ortho = Camera.ortho(eye, target, up, height=3.0, size=(W, H))
    opx, oz = ortho.project(np.vstack([p, p + np.array(ts)[:, None] * fwd]))
    np.testing.assert_allclose(opx[1:], np.broadcast_to(opx[0], opx[1:].shape), atol=1e-7 * (1 + np.abs(opx[0]).max()))
    np.testing.assert_allclose(oz[1:] - oz[0], ts, atol=1e-9 * (1 + abs(oz[0])))
    np.testing.assert_allclose(ortho.project(target)[0][0], [W / 2, H / 2], atol=1e-6 * (1 + np.linalg.norm(eye)))


# ------------------------------------------------------------ bad input


def test_camera_error_is_a_linegeo_error_and_a_value_error():
    assert issubclass(CameraError, LinegeoError) and issubclass(CameraError, ValueError)


BAD_LOOK_AT = {
    "eye at target": dict(eye=(1, 2, 3), target=(1, 2, 3)),
    "up parallel": dict(eye=(0, 0, 5), target=(0, 0, 0), up=(0, 0, 1)),
    "up antiparallel": dict(eye=(1, 1, 1), target=(0, 0, 0), up=(-2, -2, -2)),
    "up zero": dict(eye=(0, -5, 0), target=(0, 0, 0), up=(0, 0, 0)),
    "fov zero": dict(fov=0.0),
    "fov 180": dict(fov=180.0),
    "fov negative": dict(fov=-30.0),
    "fov inf": dict(fov=math.inf),
    "fov nan": dict(fov=math.nan),
    "fov text": dict(fov="wide"),
    "eye nan": dict(eye=(math.nan, 0, 0)),
    "eye inf": dict(eye=(0, -math.inf, 0)),
    "target inf": dict(target=(0, 0, math.inf)),
    "up nan": dict(up=(0, math.nan, 1)),
    "eye two numbers": dict(eye=(1, 2)),
    "eye text": dict(eye="here"),
    "size zero": dict(size=(0, 240)),
    "size negative": dict(size=(320, -240)),
    "size one number": dict(size=(320,)),
    "size none": dict(size=None),
    "size text": dict(size=("a", "b")),
    "size huge": dict(size=(10**6, 240)),
    "size nan": dict(size=(math.nan, 240)),
}


@pytest.mark.parametrize("case", list(BAD_LOOK_AT))
def test_bad_look_at_raises_camera_error(case):
    args = dict(eye=(0, -5, 0), target=(0, 0, 0), up=(0, 0, 1), fov=45.0, size=(W, H))
    args.update(BAD_LOOK_AT[case])
    with pytest.raises(CameraError):
        Camera.look_at(**args)


@pytest.mark.parametrize("height", [0.0, -1.0, math.inf, math.nan, "tall", None])
def test_bad_ortho_height_raises_camera_error(height):
    with pytest.raises(CameraError, match="(?i)height"):
        Camera.ortho((0, -5, 0), (0, 0, 0), (0, 0, 1), height=height, size=(W, H))


@pytest.mark.parametrize("case", ["eye at target", "up parallel", "eye nan", "size zero"])
def test_bad_ortho_frame_raises_camera_error(case):
    args = dict(eye=(0, -5, 0), target=(0, 0, 0), up=(0, 0, 1), size=(W, H))
    args.update(BAD_LOOK_AT[case])
    with pytest.raises(CameraError):
        Camera.ortho(**args)


def _good_matrices(ortho=False):
    cam = Camera.ortho(*VIEWS[0], 2.0, (W, H)) if ortho else Camera.look_at(*VIEWS[0], 40.0, (W, H))
    return cam.view_matrix(), cam.projection_matrix(0.1, 10.0)


def _bad_matrices():
    V, P = _good_matrices()
    _, Po = _good_matrices(ortho=True)
    cases = {}
    cases["view 3x3"] = (V[:3, :3], P)
    cases["projection text"] = (V, "perspective")
    Vn = V.copy(); Vn[0, 3] = math.nan; cases["view nan"] = (Vn, P)  # noqa: E702
    Pn = P.copy(); Pn[1, 1] = math.inf; cases["projection inf"] = (V, Pn)  # noqa: E702
    cases["view scaled"] = (np.diag([2.0, 2.0, 2.0, 1.0]) @ V, P)
    cases["view mirrored"] = (np.diag([-1.0, 1.0, 1.0, 1.0]) @ V, P)
    Pc = P.copy(); Pc[0, 2] = 0.3; cases["off-centre"] = (V, Pc)  # noqa: E702
    Pa = P.copy(); Pa[0, 0] *= 1.5; cases["aspect mismatch"] = (V, Pa)  # noqa: E702
    Pz = P.copy(); Pz[1, 1] = -Pz[1, 1]; Pz[0, 0] = -Pz[0, 0]; cases["negative focal"] = (V, Pz)  # noqa: E702
    Pm = P.copy(); Pm[3, 3] = 0.5; cases["neither"] = (V, Pm)  # noqa: E702
    Pom = Po.copy(); Pom[3, 2] = 0.2; cases["neither (ortho)"] = (V, Pom)  # noqa: E702
    return cases


BAD_MATRICES = _bad_matrices()


@pytest.mark.parametrize("case", list(BAD_MATRICES))
def test_bad_matrices_raise_camera_error(case):
    V, P = BAD_MATRICES[case]
    with pytest.raises(CameraError):
        Camera.from_matrices(V, P, (W, H))


def test_from_matrices_bad_size_raises():
    V, P = _good_matrices()
    with pytest.raises(CameraError):
        Camera.from_matrices(V, P, (0, 0))
    # and the good ones, for contrast, are accepted
    assert Camera.from_matrices(V, P, (W, H)).perspective


def test_top_level_exports():
    assert linegeo.Camera is Camera and linegeo.CameraError is CameraError


# ------------------------------------------------------------ from_options

#: option sets of ``linegeo draw`` and the keyword arguments that say the same
OPTION_SETS = {
    "none": ([], {}),
    "fov and size": (["--fov", "50", "--size", "640x480"], dict(fov=50.0, size=(640, 480))),
    "up": (["--up", "0,1,0"], dict(up=[0.0, 1.0, 0.0])),
    "ortho": (["--ortho", "3"], dict(ortho=3.0)),
    "eye": (["--eye", "2.5,-3.2,1.9"], dict(eye=[2.5, -3.2, 1.9])),
    "eye target up fov": (["--eye", "4,1,2", "--target", "0.1,0,0.2", "--up", "0,0.2,1", "--fov", "20"],
                          dict(eye=[4.0, 1.0, 2.0], target=[0.1, 0.0, 0.2], up=[0.0, 0.2, 1.0], fov=20.0)),
    "eye ortho": (["--eye", "0,-5,0", "--ortho", "2", "--size", "400x400"],
                  dict(eye=[0.0, -5.0, 0.0], ortho=2.0, size=(400, 400))),
}


@pytest.fixture(scope="module")
def offset_box(tmp_path_factory):
    """A box off the origin, so the default target (the box's centre) and
    the framing both matter."""
    path = tmp_path_factory.mktemp("mesh") / "box.obj"
    box = trimesh.creation.box(extents=(1.2, 0.5, 0.8))
    box.apply_translation((0.3, -0.2, 0.7))
    box.export(path)
    return path


@pytest.mark.parametrize("case", list(OPTION_SETS))
def test_from_options_is_the_camera_of_linegeo_draw(case, offset_box, tmp_path, capsys):
    from linegeo.cli import main

    argv, kwargs = OPTION_SETS[case]
    out = tmp_path / "summary.json"
    assert main(["draw", str(offset_box), "-o", str(tmp_path / "d.svg"), "--json", str(out), *argv]) == 0
    capsys.readouterr()
    model = linegeo.load(offset_box)
    cam = Camera.from_options(model, **kwargs)
    assert json.loads(out.read_text())["camera"] == json.loads(json.dumps(cam.describe()))


def test_from_options_frames_the_points_without_an_eye():
    rng = np.random.default_rng(3)
    P = rng.normal(size=(200, 3)) * (2.0, 1.0, 0.5) + (10.0, -4.0, 3.0)
    cam = Camera.from_options(P, size=(W, H))
    ref = Camera.frame(P, size=(W, H), fov=35.0)
    assert np.array_equal(cam.eye, ref.eye) and np.array_equal(cam.rotation, ref.rotation)
    assert cam.fov == 35.0 and cam.size == (W, H)
    px, _ = cam.project(P)
    assert np.all((px >= 0) & (px <= (W, H)))  # the whole set is in view
    ortho = Camera.from_options(P, ortho=4.0, size=(W, H))
    assert ortho.ortho_height == 4.0 and ortho.fov is None
    framed = Camera.frame(P, size=(W, H), ortho=True)
    np.testing.assert_array_equal(ortho.eye, framed.eye)
    np.testing.assert_allclose(ortho.rotation, framed.rotation, atol=1e-15)


def test_from_options_aims_at_the_centre_of_the_box_without_a_target():
    P = np.array([[0.0, 0.0, 0.0], [2.0, 4.0, 6.0], [1.0, 1.0, 1.0]])
    cam = Camera.from_options(P, eye=(10.0, -10.0, 3.0))
    ref = Camera.look_at((10.0, -10.0, 3.0), (1.0, 2.0, 3.0), (0, 0, 1), 35.0, (800, 600))
    assert np.array_equal(cam.eye, ref.eye) and np.array_equal(cam.rotation, ref.rotation)
    # given both, no points are needed
    assert Camera.from_options(eye=(0, -5, 0), target=(0, 0, 0), ortho=2.0).ortho_height == 2.0


BAD_OPTIONS = {
    "fov and ortho": (dict(fov=30.0, ortho=3.0), "--fov and --ortho exclude each other"),
    "target without eye": (dict(target=(0, 0, 0)), "--target needs --eye"),
    "no points to frame": (dict(points=None), "needs the mesh's points"),
    "no points to aim at": (dict(points=None, eye=(0, -5, 0)), "needs the mesh's points"),
    "empty points": (dict(points=np.zeros((0, 3))), "empty"),
    "points of two columns": (dict(points=np.zeros((5, 2))), r"\(N, 3\)"),
    "eye at target": (dict(eye=(1, 2, 3), target=(1, 2, 3)), "same point"),
    "eye at the default target": (dict(eye=(0.5, 0.5, 0.5)), "same point"),
    "up along the view": (dict(eye=(5, 0.5, 0.5), up=(1, 0, 0)), "parallel"),
    "up zero": (dict(eye=(5, 0, 0), up=(0, 0, 0)), "zero vector"),
    "eye of two numbers": (dict(eye=(1, 2)), "three numbers"),
    "eye not finite": (dict(eye=(math.nan, 0, 0)), "finite"),
    "fov 0": (dict(fov=0.0), "between 0 and 180"),
    "fov 180 with an eye": (dict(eye=(0, -5, 0), fov=180.0), "between 0 and 180"),
    "ortho 0": (dict(ortho=0.0), "positive"),
    "ortho negative with an eye": (dict(eye=(0, -5, 0), ortho=-1.0), "positive"),
    "size 0x10": (dict(size=(0, 10)), "size"),
    "size huge": (dict(size=(100000, 10)), "size"),
}


@pytest.mark.parametrize("case", list(BAD_OPTIONS))
def test_bad_options_raise_camera_error(case):
    kwargs, words = BAD_OPTIONS[case]
    kwargs = {"points": np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]), **kwargs}
    with pytest.raises(CameraError, match=words):
        Camera.from_options(**kwargs)
