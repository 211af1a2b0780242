"""Skinned animation in the viewer: the vertex shaders' linear blend
skinning against linegeo's on the CPU (read back by transform feedback),
the posed silhouette against ``linegeo.draw`` of the CPU-posed mesh, the
animation's keys and clock.  The rig is the tests' own (``rigs.py``)."""

import numpy as np
import pytest
from scipy import ndimage

import linegeo
from linegeo import Camera
from linegeo.compare import match, rasterize
from linegeo.skins import posed, read_rig

import rigs
from glskip import context_or_skip

pytest.importorskip("pygltflib")


@pytest.fixture(scope="module")
def rigged(tmp_path_factory):
    from viewer.scene import Scene

    path = rigs.write_rig(tmp_path_factory.mktemp("rig") / "arm.glb")
    return path, Scene.from_path(path)


@pytest.fixture(scope="module")
def ctx():
    c = context_or_skip()
    yield c
    c.release()


def settings(t, **changes):
    from viewer.settings import Settings

    base = dict(mode="toon", ambient=1.0, outlines=frozenset(), specular=False, show_light=False, msaa=0,
                animation=0, animation_time=t, animation_paused=True)
    return Settings(**{**base, **changes}).validate()


@pytest.mark.parametrize("t", [0.0, 0.3, 0.75, 1.0])
def test_gpu_skinning_is_the_cpus(rigged, ctx, t):
    from viewer.headless import Headless

    path, scene = rigged
    assert scene.skinning is not None and scene.skinning.names() == ["bend"]
    with Headless(scene, settings(t), ctx) as h:
        gpu = h.renderer.skinned_positions(settings(t))
        rec, _ = scene.corners(30.0)
    # the CPU's pose of each corner's vertex (the rig's own input vertex behind it)
    V, _, _, _ = posed(read_rig(path), 0, t)
    first = np.full(len(scene.model.vertices), -1)
    first[scene.model.vertex_map[::-1]] = np.arange(len(scene.model.vertex_map))[::-1]
    faces = scene.model.faces[rec["f"][0::3]]
    cpu = V[first[faces.reshape(-1)]]
    assert np.abs(gpu - cpu).max() <= 1e-5 * scene.model.scale


def test_the_posed_silhouette_is_the_cpu_posed_meshs(rigged, ctx):
    from viewer.headless import Headless

    path, scene = rigged
    t = 1.0
    cam = Camera.look_at((0.6, 1.2, 5.0), (0.5, 1.2, 0.0), up=(0, 1, 0), fov=40.0, size=(240, 240))
    with Headless(scene, settings(t), ctx) as h:
        img = h.frame(cam, settings(t))
    covered = (img != 255).any(axis=-1)
    edge = covered & ~ndimage.binary_erosion(covered)
    cpu = linegeo.load(path, pose=("bend", t))
    ref = rasterize(linegeo.draw(cpu, cam, lines=["silhouette", "boundary"])) > 0
    got = match(edge, ref, 1.5)
    assert got.precision > 0.9 and got.recall > 0.9, got
    # and it moved: the rest pose's outline is elsewhere
    with Headless(scene, settings(0.0), ctx) as h:
        rest = (h.frame(cam, settings(0.0)) != 255).any(axis=-1)
    assert (rest != covered).sum() > 500


def test_the_animations_keys_and_clock(rigged):
    from viewer.controls import Controller
    from viewer.headless import advance

    path, scene = rigged
    s = settings(0.0).replace(animation_paused=False)
    assert advance(s, 0.25).animation_time == pytest.approx(0.25)
    assert scene.pose(advance(s, 1.25)) == (0, pytest.approx(0.25))  # wraps at the end (1 s)
    c = Controller(scene, s, Camera.frame(scene.model, size=(100, 100)))
    c.press("A")
    assert c.settings.animation_paused and advance(c.settings, 1.0).animation_time == 0.0
    c.press("PERIOD")
    c.press("PERIOD")
    assert c.settings.animation_time == pytest.approx(0.2)
    c.press("COMMA")
    assert c.settings.animation_time == pytest.approx(0.1)
    c.press("N")  # one animation: the next is itself, from its start
    assert scene.pose(c.settings) == (0, 0.0)


def test_the_lines_follow_the_pose(rigged, ctx):
    from viewer.headless import Headless

    path, scene = rigged
    cam = Camera.look_at((0.6, 1.2, 5.0), (0.5, 1.2, 0.0), up=(0, 1, 0), fov=40.0, size=(240, 240))
    s = settings(1.0, outlines=frozenset({"lines"}), outline_color=(1.0, 0.0, 1.0), line_width=1.0,
                 line_kinds=("silhouette", "boundary"))
    with Headless(scene, s, ctx) as h:
        img = h.frame(cam, s)
    ours = (img[..., 0] == 255) & (img[..., 1] == 0) & (img[..., 2] == 255)
    ref = rasterize(linegeo.draw(linegeo.load(path, pose=("bend", 1.0)), cam, lines=["silhouette", "boundary"])) > 0
    got = match(ours, ref, 1.5)
    assert got.precision > 0.9 and got.recall > 0.9, got


def test_the_screen_space_outline_follows_the_pose(rigged, ctx):
    from viewer.headless import Headless

    path, scene = rigged
    cam = Camera.look_at((0.6, 1.2, 5.0), (0.5, 1.2, 0.0), up=(0, 1, 0), fov=40.0, size=(240, 240))
    s = settings(1.0, outlines=frozenset({"screen"}), outline_color=(1.0, 0.0, 1.0), screen_width=1)
    with Headless(scene, s, ctx) as h:
        img = h.frame(cam, s)
    ours = (img[..., 0] == 255) & (img[..., 1] == 0) & (img[..., 2] == 255)
    ref = rasterize(linegeo.draw(linegeo.load(path, pose=("bend", 1.0)), cam, lines=["silhouette", "boundary"])) > 0
    got = match(ours, ref, 1.5)
    assert got.precision > 0.8 and got.recall > 0.8, got


def test_a_paused_pose_gets_the_exact_drawing_a_playing_one_live_lines(rigged, ctx):
    from viewer.headless import Headless

    path, scene = rigged
    cam = Camera.look_at((0.6, 1.2, 5.0), (0.5, 1.2, 0.0), up=(0, 1, 0), fov=40.0, size=(160, 160))
    s = settings(0.6, outlines=frozenset({"lines"}), line_kinds=("silhouette",))
    with Headless(scene, s, ctx) as h:
        h.frame(cam, s)
        cache = h.renderer.lines
        assert cache.model is scene.model_at(scene.pose(s)) and cache.get(cam) is not None
        playing = s.replace(animation_paused=False)
        h.frame(cam, playing)  # (live lines: nothing asked of linegeo.draw)
        assert h.renderer._posed_live is not None


def test_an_animation_the_file_lacks_is_a_one_line_error(rigged, tmp_path, capfd):
    from viewer.__main__ import main

    path, _ = rigged
    out = tmp_path / "x.png"
    for args, said in ((["--animation", "5", str(path)], "the file has 1 (0 bend)"),
                       (["--animation", "0"], "has no skinned animation"),
                       (["--animation-time", "-1", str(path)], "animation_time must be")):
        assert main(["--headless", "--out", str(out), *args]) == 2
        err = capfd.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("linegeo-view: error: ") and said in err[0]
        assert not out.exists()
