"""The toon viewer, checked on pixels of headless renders (EGL, llvmpipe).

Shading and outlines are measured against analytic geometry: a unit
sphere seen by a pinhole camera, with L.N computed per pixel from a float64
ray cast to the exact sphere; the bundled character checks materials,
labels and the object-space lines against ``linegeo draw``'s SVG.  One GL
context serves the whole module.
"""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image
from scipy import ndimage

import linegeo
import linegeo.cli
from linegeo import Camera
from linegeo.compare import match, rasterize
from linegeo.screen import combined_edges, depth_edges, gbuffer, label_edges, normal_edges

from glskip import context_or_skip, require_context
from viewer import Headless, Scene, Settings
from viewer.__main__ import main as view_main
from viewer.controls import Controller, Orbit
from viewer.lines import segment_records
from viewer.scene import corner_normals
from viewer.settings import ViewerError, load_settings, parse_color

ROOT = Path(__file__).resolve().parents[1]
SIZE = (256, 256)
MAGENTA = (255, 0, 255)
SPHERE_EYE = (0.0, -4.0, 0.0)
LIGHT = (3.0, -2.5, 2.0)


# -- fixtures and helpers --------------------------------------------------------
@pytest.fixture(scope="module")
def ctx():
    c = context_or_skip()  # (a skip of one line where no GL context can be made)
    yield c
    c.release()


@pytest.fixture(scope="module")
def sphere(ctx):
    s = trimesh.creation.icosphere(subdivisions=5)  # 20480 faces: 2e-4 from the unit sphere
    model = linegeo.load((np.asarray(s.vertices), np.asarray(s.faces)))
    scene = Scene.from_model(model)
    with Headless(scene, base_settings(), ctx) as h:
        yield h


@pytest.fixture(scope="module")
def character(ctx):
    with Headless(Scene.from_path(None), base_settings(), ctx) as h:
        yield h


def gbuf(model, camera, ctx):
    """``linegeo.screen.gbuffer`` on the module's context, made current first
    (the command-line tests create contexts of their own)."""
    ctx.__enter__()
    return gbuffer(model, camera, ctx)


MAGENTA_F = (1.0, 0.0, 1.0)


def base_settings(**changes) -> Settings:
    """No outline, no light cube, the light at ``LIGHT``: shading alone;
    one sample per pixel, so every pixel is one of the shading's exact
    colours (multisampling is tested on its own)."""
    s = Settings(outlines=frozenset(), show_light=False, light_position=LIGHT, light_paused=True, msaa=0)
    return s.replace(**changes) if changes else s.validate()


def resolved(h, **changes) -> Settings:
    return h.scene.resolve_light(base_settings(**changes))


def sphere_camera(eye=SPHERE_EYE, fov=40.0):
    return Camera.look_at(eye, (0, 0, 0), (0, 0, 1), fov, SIZE)


def raycast_sphere(camera, radius=1.0):
    """Float64 hit points ``(H, W, 3)`` of each pixel centre's ray on the
    sphere of ``radius`` at the origin, and the hit mask."""
    W, H = camera.size
    col, row = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    f = camera.focal
    d_cam = np.stack([(col - W / 2) / f, -(row - H / 2) / f, np.ones_like(col)], axis=-1)
    d = d_cam @ camera.rotation  # camera -> world (rows of rotation are the axes)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    o = camera.eye
    b = d @ o
    c = o @ o - radius**2
    disc = b * b - c
    hit = disc > 0
    t = -b - np.sqrt(np.where(hit, disc, 0.0))
    return o + t[..., None] * d, hit


def lambert(points, light):
    n = points / np.linalg.norm(points, axis=-1, keepdims=True)
    L = np.asarray(light) - points
    L /= np.linalg.norm(L, axis=-1, keepdims=True)
    return np.einsum("...k,...k->...", n, L)


def silhouette_radius(camera, radius=1.0):
    """Radius in pixels of the sphere's silhouette circle (sphere centred on
    the view axis)."""
    D = float(np.linalg.norm(camera.eye))
    return camera.focal * math.tan(math.asin(radius / D))


def colour_mask(img, rgb):
    return np.all(img == np.asarray(rgb, np.uint8), axis=-1)


def polar(camera, mask):
    """Distance from the image centre and angle of the pixel centres in ``mask``."""
    rows, cols = np.nonzero(mask)
    x, y = cols + 0.5 - camera.width / 2, rows + 0.5 - camera.height / 2
    return np.hypot(x, y), np.arctan2(y, x)


def disk(r):
    y, x = np.mgrid[-r:r + 1, -r:r + 1]
    return x * x + y * y <= r * r


# -- settings ---------------------------------------------------------------------
def test_settings_from_toml_and_json(tmp_path):
    toml = tmp_path / "v.toml"
    toml.write_text('mode = "diffuse"\nthresholds = [0.1, 0.6]\nlevels = [0.0, 0.5, 1.0]\n'
                    'outline-color = "#ff0000"\n[colors]\neyes = "0,0,1"\n')
    s = load_settings(toml)
    assert s.mode == "diffuse" and s.thresholds == (0.1, 0.6) and s.levels == (0.0, 0.5, 1.0)
    assert s.outline_color == (1.0, 0.0, 0.0) and s.colors == {"eyes": (0.0, 0.0, 1.0)}
    js = tmp_path / "v.json"
    js.write_text('{"outlines": ["hull", "screen"], "hull_units": "world"}')
    assert load_settings(js).outlines == {"hull", "screen"}
    js.write_text('{"bogus": 1}')
    with pytest.raises(ViewerError, match="unknown setting 'bogus'"):
        load_settings(js)
    for bad in ({"thresholds": [0.5, 0.2], "levels": [0, 0.5, 1]}, {"levels": [0, 1]}, {"mode": "cel"},
                {"outlines": ["hull", "ink"]}):
        with pytest.raises(ViewerError):
            load_settings(bad)
    assert parse_color("#fff") == (1.0, 1.0, 1.0) and parse_color("black") == (0.0, 0.0, 0.0)


def test_corner_normals_split_at_creases_only():
    cube = linegeo.load(trimesh.creation.box())
    n = corner_normals(cube, 30.0)
    assert np.allclose(n, cube.face_normals[:, None, :])  # every cube edge is a crease
    ball = linegeo.load(trimesh.creation.icosphere(3))
    n = corner_normals(ball, 30.0)
    radial = ball.vertices[ball.faces]
    assert np.degrees(np.arccos(np.clip(np.einsum("ijk,ijk->ij", n, radial), -1, 1))).max() < 1.0


# -- shading ----------------------------------------------------------------------
def test_toon_has_exactly_one_shade_per_band(sphere, ctx):
    cam = sphere_camera()
    s = resolved(sphere, mode="toon")
    img = sphere.frame(cam, s)
    mask = gbuf(sphere.scene.model, cam, ctx).mask
    shades = np.unique(img[mask], axis=0)
    assert len(shades) == len(s.levels) == 4
    # each shade is kd * (ambient + (1 - ambient) * level): the ambient lifts
    # every band after quantisation, so no band merges and none is added
    kd = np.asarray(s.base_color)
    expected = np.array([kd * (s.ambient + (1 - s.ambient) * lv) for lv in s.levels]) * 255
    assert np.abs(np.sort(shades[:, 0]) - np.sort(expected[:, 0])).max() <= 1.0
    # five bands from the command line's kind of values
    five = dataclasses.replace(s, thresholds=(-0.2, 0.1, 0.3, 0.7), levels=(0.0, 0.25, 0.5, 0.75, 1.0))
    assert len(np.unique(sphere.frame(cam, five)[mask], axis=0)) == 5


def band_image(img, settings):
    """Band index of every pixel from its shade (nearest expected shade)."""
    kd = np.asarray(settings.base_color)
    shades = np.array([kd * (settings.ambient + (1 - settings.ambient) * lv) for lv in settings.levels]) * 255
    d = np.abs(img[..., None, :].astype(float) - shades[None, None]).sum(-1)
    return d.argmin(-1)


@pytest.mark.parametrize("eye", [SPHERE_EYE, (2.5, -3.0, 1.2)])
def test_toon_band_boundaries_follow_the_analytic_light(sphere, ctx, eye):
    cam = sphere_camera(eye)
    s = resolved(sphere, mode="toon")
    img = sphere.frame(cam, s)
    pts, hit = raycast_sphere(cam)
    U = lambert(pts, LIGHT)
    expected = np.searchsorted(np.asarray(s.thresholds), U, side="right")
    got = band_image(img, s)
    both = hit & gbuf(sphere.scene.model, cam, ctx).mask
    for b in range(len(s.levels)):  # a rendered band lies within 2 px of where U says it is
        near = ndimage.binary_dilation(hit & (expected == b), disk(2))
        assert np.all(near[both & (got == b)]), f"band {b} off its analytic place by more than 2 px"
        assert (both & (got == b)).sum() > 100  # every band is really on the picture
    assert (got[both] == expected[both]).mean() > 0.98


def test_moving_the_camera_keeps_the_shading_moving_the_light_changes_it(sphere):
    cam_a, cam_b = sphere_camera(), sphere_camera((2.5, -3.0, 1.2))
    s = resolved(sphere, mode="toon")
    img_a, img_b = sphere.frame(cam_a, s), sphere.frame(cam_b, s)
    pts, hit = raycast_sphere(cam_a)
    U = lambert(pts, LIGHT)
    th = np.asarray(s.thresholds)
    # surface points seen well by both cameras, away from band edges
    to_b = np.asarray(cam_b.eye) - pts
    facing_b = np.einsum("...k,...k->...", pts, to_b) / np.linalg.norm(to_b, axis=-1) > 0.3  # not grazing
    clear = np.abs(U[..., None] - th).min(-1) > 0.03
    sel = hit & facing_b & clear
    rows, cols = np.nonzero(sel)
    px, _ = cam_b.project(pts[sel])
    shade_a = img_a[rows, cols]
    shade_b = img_b[np.floor(px[:, 1]).astype(int), np.floor(px[:, 0]).astype(int)]
    assert len(rows) > 5000
    assert np.array_equal(shade_a, shade_b)  # the same point, the same shade, from another view
    # continuous Lambert: equal up to the half-pixel of sampling
    d = dataclasses.replace(s, mode="diffuse")
    da, db = sphere.frame(cam_a, d), sphere.frame(cam_b, d)
    diff = np.abs(da[rows, cols].astype(int) - db[np.floor(px[:, 1]).astype(int), np.floor(px[:, 0]).astype(int)])
    assert np.percentile(diff.max(-1), 99) <= 3
    # the light moved, the camera not: the same pixels change
    moved = sphere.frame(cam_a, dataclasses.replace(s, light_angle=s.light_angle + 90.0))
    changed = np.any(moved[rows, cols] != shade_a, axis=-1).mean()
    assert changed > 0.3


def test_specular_off_is_never_brighter_than_the_top_band(sphere, ctx):
    cam = sphere_camera()
    mask = gbuf(sphere.scene.model, cam, ctx).mask
    s = resolved(sphere, mode="specular", specular=False)
    top = np.round(np.asarray(s.base_color) * 255)
    off = sphere.frame(cam, s)[mask].astype(int)
    assert np.all(off <= top + 0.5)
    on = sphere.frame(cam, dataclasses.replace(s, specular=True))[mask].astype(int)
    assert (on.sum(-1) > top.sum() + 3).sum() > 20  # a highlight where specular is on
    phong = sphere.frame(cam, dataclasses.replace(s, specular=True, specular_model="phong"))[mask].astype(int)
    assert not np.array_equal(on, phong)  # the uniform switches the model


def test_flat_specular_limited_to_the_eyes(character, ctx):
    cam = Camera.look_at((0.35, -2.2, 1.75), (0.0, -0.35, 1.5), (0, 0, 1), 30.0, SIZE)
    green = (0.0, 1.0, 0.0)
    light = tuple(cam.eye + np.array([0.3, 0.0, 0.4]))
    s = character.scene.resolve_light(base_settings(mode="flat-specular", light_position=light, flat_color=green,
                                                    shininess=10.0, specular_labels=("eyes",)))
    img = character.frame(cam, s)
    high = colour_mask(img, (0, 255, 0))
    model = character.scene.model
    eyes = gbuf(model, cam, ctx).label == model.label_names.index("eyes")
    assert high.sum() >= 10
    assert np.all(ndimage.binary_dilation(eyes)[high])  # highlight pixels only on the eyes
    everywhere = colour_mask(character.frame(cam, dataclasses.replace(s, specular_labels=None)), (0, 255, 0))
    assert (everywhere & ~ndimage.binary_dilation(eyes)).sum() > 10  # without the limit, skin shines too
    # a hard edge: one flat colour, no blend into the eye's own colour
    eye_colours = np.unique(img[eyes & ~high], axis=0)
    assert len(eye_colours) <= len(s.levels)


def test_materials_give_the_colours(character):
    sc = character.scene
    kd = dict(zip(sc.model.label_names, sc.colors.tolist()))
    assert kd["clothes"] == pytest.approx([0.2, 0.45, 0.75]) and kd["eyes"] == pytest.approx([0.05, 0.05, 0.08])
    s = dataclasses.replace(resolved(character, mode="toon"), colors={"clothes": (1.0, 0.0, 0.0)})
    assert Scene.recolor(sc, s)[sc.model.label_names.index("clothes")].tolist() == [1.0, 0.0, 0.0]


def test_light_cube_is_drawn_where_the_light_projects(sphere):
    cam = sphere_camera()
    light = (0.5, -2.2, 0.35)  # in view, beside the sphere, nearer than it
    s = sphere.scene.resolve_light(base_settings(light_position=light, show_light=True, light_color=(1.0, 0.6, 0.0)))
    img = sphere.frame(cam, s)
    cube = colour_mask(img, (255, 153, 0))
    assert cube.sum() > 20
    rows, cols = np.nonzero(cube)
    (px,), _ = cam.project([light])
    assert np.hypot(cols.mean() + 0.5 - px[0], rows.mean() + 0.5 - px[1]) < 1.0
    assert not colour_mask(sphere.frame(cam, dataclasses.replace(s, show_light=False)), (255, 153, 0)).any()
    # it moves with the light: a quarter turn of the orbit later it is elsewhere
    later = sphere.frame(cam, dataclasses.replace(s, light_angle=s.light_angle + 40.0))
    assert not np.array_equal(colour_mask(later, (255, 153, 0)), cube)


# -- outlines ---------------------------------------------------------------------
OUTLINE_CASES = {
    # method, settings, allowed band of distances from the silhouette circle (px)
    "hull-px": (dict(outlines={"hull"}, hull_units="px", hull_width=3.0), "hull"),
    "hull-world": (dict(outlines={"hull"}, hull_units="world", hull_width=0.04), "hull"),
    "lines": (dict(outlines={"lines"}, line_width=2.0), "lines"),
    "screen": (dict(outlines={"screen"}, screen_width=2), "screen"),
}


@pytest.mark.parametrize("case", sorted(OUTLINE_CASES))
def test_outline_runs_along_the_silhouette_circle(sphere, case):
    cam = sphere_camera()
    changes, method = OUTLINE_CASES[case]
    s = resolved(sphere, mode="toon", outline_color=(1.0, 0.0, 1.0), **changes)
    out = colour_mask(sphere.frame(cam, s), MAGENTA)
    r = silhouette_radius(cam)
    rho, theta = polar(cam, out)
    if method == "hull":  # outside the circle
        width = (silhouette_radius(cam, 1.0 + s.hull_width) - r) if s.hull_units == "world" else s.hull_width
    else:  # across it (lines) or inside it (screen-space: the near side of the depth jump)
        width = s.line_width if method == "lines" else s.screen_width
    lo, hi = r - width - 1.0, r + width + 1.0
    assert out.sum() > 2 * math.pi * r * 0.8 * min(width, 2)
    assert np.all((rho >= lo) & (rho <= hi)), f"{case}: outline pixels {rho.min():.1f}..{rho.max():.1f}, " \
                                              f"circle {r:.1f}, allowed {lo:.1f}..{hi:.1f}"
    assert len(np.unique(np.floor((theta + math.pi) / (2 * math.pi) * 180))) == 180  # all the way round
    if method == "hull":
        assert not np.any(rho < r - 1.0)  # nothing of the hull inside the sphere
        assert rho.max() > r + width - 1.0  # and as wide as asked


def test_screen_space_detectors_are_linegeo_screens(character, ctx):
    cam = Camera.frame(character.scene.model, size=SIZE)
    gb = gbuf(character.scene.model, cam, ctx)
    s = resolved(character, outlines={"screen"})
    cases = [((("depth", "normal", "label"), "sobel"), combined_edges(gb)[0]),
             ((("depth",), "sobel"), depth_edges(gb)[0]),
             ((("depth",), "roberts"), depth_edges(gb, operator="roberts")[0]),
             ((("normal",), "sobel"), normal_edges(gb)[0]),
             ((("label",), "sobel"), label_edges(gb)[0])]
    for (detectors, op), ref in cases:
        ours = character.edge_mask(cam, dataclasses.replace(s, screen_detectors=detectors, screen_operator=op))
        assert ref.sum() > 100
        assert (ours != ref).sum() <= max(3, 0.005 * ref.sum()), f"{detectors} {op}"


def test_object_space_lines_are_the_svg_of_linegeo_draw(tmp_path, character):
    svg, png = tmp_path / "d.svg", tmp_path / "d.png"
    assert linegeo.cli.main(["draw", "-o", str(svg), "--png", str(png), "--size", "256x256"]) == 0
    out = tmp_path / "v.png"
    assert view_main(["--headless", "--out", str(out), "--size", "256x256", "--outline", "lines",
                      "--outline-color", "#ff00ff", "--line-width", "1", "--no-light-cube", "--msaa", "0"]) == 0
    ours = colour_mask(np.asarray(Image.open(out).convert("RGB")), MAGENTA)
    svg_px = np.asarray(Image.open(png).convert("RGB")).min(-1) < 200  # cairosvg's strokes
    m = match(ours, svg_px, 1.5)
    assert m.precision > 0.97 and m.recall > 0.95, m
    # and against the same drawing's exact pixels
    cam = Camera.frame(character.scene.model, size=SIZE, fov=35.0)
    ref = rasterize(linegeo.draw(character.scene.model, cam)) > 0
    m = match(ours, ref, 1.5)
    assert m.precision > 0.97 and m.recall > 0.97, m


def test_hidden_lines_dashed_and_coloured_by_kind(character):
    cam = Camera.frame(character.scene.model, size=SIZE)
    s = resolved(character, outlines={"lines"}, outline_color=(1.0, 0.0, 1.0))
    solid = character.frame(cam, s)
    dashed = character.frame(cam, dataclasses.replace(s, hidden="dashed"))
    assert (np.any(dashed != solid, axis=-1)).sum() > 200  # the hidden lines appear
    d = character.renderer.lines.compute(cam)
    rec = segment_records(d, hidden=True)
    assert rec["hidden"].any() and not segment_records(d)["hidden"].any()
    by_kind = character.frame(cam, dataclasses.replace(s, color_lines_by_kind=True))
    assert colour_mask(by_kind, (0x1f, 0x3a, 0x93)).sum() > 20  # creases in the SVG's blue


def test_split_view_shows_every_method(character):
    cam = Camera.frame(character.scene.model, size=SIZE)
    s = resolved(character, outline_color=(1.0, 0.0, 1.0), split=True)
    img = character.frame(cam, s)
    h, w = SIZE[1] // 2, SIZE[0] // 2
    counts = [colour_mask(img[r * h:(r + 1) * h, c * w:(c + 1) * w], MAGENTA).sum() for r in (0, 1) for c in (0, 1)]
    assert counts[0] == 0 and min(counts[1:]) > 50  # shading only, then hull, lines, screen


# -- the command and the window ---------------------------------------------------------------
def test_cli_help_lists_the_keys(capsys):
    with pytest.raises(SystemExit) as exc:
        view_main(["--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for needle in ("--headless", "--outline", "split view", "screenshot", "Phong / Blinn-Phong", "pause"):
        assert needle in text


@pytest.mark.parametrize("argv, message", [
    (["nothere.obj", "--headless", "--out", "x.png"], "no such file"),
    (["--headless"], "--headless needs --out"),
    (["--headless", "--out", "x.png", "--mode", "cel"], "invalid choice"),
    (["--headless", "--out", "x.png", "--outline", "ink"], "unknown 'ink'"),
    (["--headless", "--out", "x.png", "--color", "tail=red"], "unknown label 'tail'"),
    (["--headless", "--out", "x.png", "--bands", "0.5,0.2", "--levels", "0,0.5,1"], "increase"),
    (["--headless", "--out", "x.png", "--eye", "1,2"], "three numbers"),
])
def test_cli_errors_are_one_line(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    try:
        rc = view_main(argv)
    except SystemExit as exc:  # argparse's own errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2 and message in err and err.count("\n") == 1 and err.startswith("linegeo-view: error:")
    assert not (tmp_path / "x.png").exists()


@pytest.mark.skipif(bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")), reason="a display")
def test_window_without_display_says_so():
    r = subprocess.run([sys.executable, "-m", "viewer"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--headless" in r.stderr


def test_headless_frames_move_the_light(tmp_path, ctx):  # (ctx: skipped without GL)
    s_toml = tmp_path / "c.toml"
    s_toml.write_text('thresholds = [0.3]\nlevels = [0.3, 1.0]\noutlines = ["screen"]\n')
    pattern = tmp_path / "f{frame}.png"
    rc = view_main(["--headless", "--out", str(pattern), "--frames", "3", "--size", "96x96", "--config", str(s_toml),
                    "--eye=0,-5,1.2", "--light-speed", "300"])
    assert rc == 0
    frames = [np.asarray(Image.open(tmp_path / f"f{i}.png")) for i in range(3)]
    assert frames[0].shape == (96, 96, 3)
    assert not np.array_equal(frames[0], frames[2])


def test_console_script_is_declared(tmp_path):
    text = (ROOT / "pyproject.toml").read_text()
    assert 'linegeo-view = "viewer.__main__:main"' in text
    r = subprocess.run([sys.executable, "-m", "viewer", "--help"], cwd=ROOT, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0 and "linegeo-view" in r.stdout
    script = Path(sys.executable).with_name("linegeo-view")
    if script.exists():  # installed (pip install -e .): runs from anywhere
        require_context()
        r = subprocess.run([str(script), "--headless", "--out", "f.png", "--size", "64x48"], cwd=tmp_path,
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0 and (tmp_path / "f.png").exists(), r.stderr


def test_orthographic_camera(sphere, ctx):
    cam = Camera.ortho((0, -4, 0), (0, 0, 0), (0, 0, 1), 3.0, SIZE)
    s = resolved(sphere, mode="toon", outlines={"hull"}, outline_color=(1.0, 0.0, 1.0), hull_width=2.0)
    img = sphere.frame(cam, s)
    covered = gbuf(sphere.scene.model, cam, ctx).mask
    rho, _ = polar(cam, covered)
    assert abs(rho.max() - cam.focal) < 1.0  # the unit sphere is focal pixels wide in radius
    ring, _ = polar(cam, colour_mask(img, MAGENTA))
    assert ring.min() > cam.focal - 1.0 and ring.max() < cam.focal + 3.0


def test_window_layer_drives_the_same_renderer(tmp_path, character):
    """moderngl-window's headless window (EGL) runs the window code: keys,
    mouse, lines after the camera rests, screenshot."""
    pytest.importorskip("moderngl_window")
    from viewer import app

    cam = Camera.frame(character.scene.model, size=(160, 120))
    try:
        win = app.create(character.scene, resolved(character), cam, window_args=["--window", "headless",
                                                                                 "--backend", "egl"])
    except Exception as exc:  # no EGL headless window on this machine
        pytest.skip(f"moderngl-window headless window: {exc}")
    c = win.controller
    c.screenshot_dir = tmp_path
    c._clock = lambda: 100.0  # a clock the test moves
    win.on_render(0.0, 1 / 30)
    for key in ("NUMBER_4", "O", "L", "E", "V", "SPACE", "RIGHT", "B"):
        assert c.press(key)
    assert c.settings.mode == "flat-specular" and c.settings.outlines == {"hull", "lines", "screen"}
    assert c.settings.split and not c.settings.light_paused  # it started paused
    before = c.camera().eye.copy()
    c.drag(30, -10)
    assert not np.allclose(c.camera().eye, before)
    assert c.moving()
    c._clock = lambda: 101.0  # rested: the lines are requested
    win.on_render(0.1, 1 / 30)
    for future in list(c._pending.values()):
        future.result(timeout=30)
    assert all(win.renderer.lines.get(cam) is not None for cam in c.cameras())
    c.press("P")
    win.on_render(0.2, 1 / 30)
    shots = list(tmp_path.glob("linegeo-view-*.png"))
    assert len(shots) == 1 and np.asarray(Image.open(shots[0])).std() > 5
    c.press("R")
    assert np.allclose(c.camera().eye, Orbit.from_camera(cam, c.target).camera().eye)
    win.on_close()
    win.wnd.destroy()


def test_controller_cycle_and_orbit(character):
    cam = Camera.frame(character.scene.model, size=SIZE)
    c = Controller(character.scene, resolved(character), cam)
    seen = []
    for _ in range(5):
        c.press("C")
        seen.append(c.settings.outlines)
    assert set(map(frozenset, seen)) == {frozenset(), frozenset({"hull"}), frozenset({"lines"}),
                                         frozenset({"screen"}), frozenset({"hull", "lines", "screen"})}
    assert np.allclose(c.camera().eye, cam.eye) and np.allclose(c.camera().forward, cam.forward)
    c.scroll(2)
    assert np.linalg.norm(c.camera().eye - c.target) < np.linalg.norm(cam.eye - c.target)


def test_the_viewer_draws_the_curvature_lines_of_linegeo_draw(tmp_path, character):
    """Suggestive contours and ridges in the viewer's object-space lines are
    ``linegeo draw``'s."""
    svg, png = tmp_path / "d.svg", tmp_path / "d.png"
    kinds = "suggestive,ridge"
    assert linegeo.cli.main(["draw", "-o", str(svg), "--png", str(png), "--size", "256x256", "--lines", kinds]) == 0
    out = tmp_path / "v.png"
    assert view_main(["--headless", "--out", str(out), "--size", "256x256", "--outline", "lines", "--lines", kinds,
                      "--outline-color", "#ff00ff", "--line-width", "1", "--no-light-cube", "--msaa", "0"]) == 0
    ours = colour_mask(np.asarray(Image.open(out).convert("RGB")), MAGENTA)
    svg_px = np.asarray(Image.open(png).convert("RGB")).min(-1) < 200
    assert svg_px.sum() > 50
    m = match(ours, svg_px, 1.5)
    assert m.precision > 0.9 and m.recall > 0.9, m


def test_live_lines_are_linegeo_draws_visible_lines(character):
    """While the camera moves the viewer draws the lines made every frame,
    their visibility by the depth test: they lie on ``linegeo.draw``'s
    visible lines for that view."""
    m = character.scene.model
    kinds = ("silhouette", "crease", "material")
    for eye in ((2.0, 3.0, -1.5), (-2.5, 1.5, 2.0)):
        cam = Camera.look_at(eye, (0.0, 1.0, 0.0), up=(0, 1, 0), fov=35.0, size=(256, 256))
        s = resolved(character, outlines={"lines"}, outline_color=MAGENTA_F, line_width=1.0, line_kinds=kinds)
        ours = colour_mask(character.frame(cam, s, lines="live"), MAGENTA)
        ref = rasterize(linegeo.draw(m, cam, lines=kinds)) > 0
        got = match(ours, ref, 1.5)
        assert got.precision > 0.9 and got.recall > 0.9, got


def test_isophotes_follow_the_moving_light(character):
    m = character.scene.model
    cam = Camera.frame(m, size=(256, 256))
    images = []
    for light in ((2.0, 3.0, 2.5), (-2.5, 2.5, -1.0)):
        s = resolved(character, outlines={"lines"}, outline_color=MAGENTA_F, line_width=1.0,
                     line_kinds=("isophote",), light_position=light)
        ours = colour_mask(character.frame(cam, s), MAGENTA)  # (exact mode: the light's lines are live always)
        ref = rasterize(linegeo.draw(m, cam, lines=["isophote"], light=light)) > 0
        got = match(ours, ref, 1.5)
        assert ref.sum() > 100 and got.precision > 0.9 and got.recall > 0.9, got
        images.append(ours)
    assert (images[0] != images[1]).mean() > 0.01


@pytest.mark.parametrize("samples", [0, 4])
def test_msaa_shades_the_silhouette_and_leaves_flat_regions_flat(sphere, samples):
    # flat shading: the sphere lit from the eye in toon mode with one band is
    # one colour inside, white outside; 4x MSAA puts in-between shades on
    # the silhouette only, one sample per pixel none anywhere
    cam = sphere_camera()
    s = resolved(sphere, mode="toon", thresholds=(0.5,), levels=(1.0, 1.0), specular=False, msaa=samples)
    img = sphere.frame(cam, s).astype(int)
    inside = np.hypot(*np.meshgrid(np.arange(cam.width) + 0.5 - cam.width / 2,
                                   np.arange(cam.height) + 0.5 - cam.height / 2)) < silhouette_radius(cam) - 2
    colours = {tuple(c) for c in img[inside].tolist()}
    assert len(colours) == 1  # a flat region: no in-between shade
    body = np.array(colours.pop())
    white = np.array([255, 255, 255])
    t = ((img - body) @ (white - body)) / ((white - body) @ (white - body))
    between = (t > 0.05) & (t < 0.95)
    ring = ndimage.binary_dilation(inside, iterations=6) & ~inside
    if samples:
        assert between[ring].sum() > 2 * silhouette_radius(cam)  # round the edge, most of its length
        assert between[~ring].sum() == 0
    else:
        assert between.sum() == 0
