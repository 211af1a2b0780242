"""Textured scenes in the viewer: a glTF built here with trimesh (a sphere
with a UV-mapped checker texture, a box with a plain base colour, two nodes
with transforms, +Y up); texels appear where the UVs say, the scene stands
upright, alpha modes, vertex colours, and a texture that fails to load."""

import numpy as np
import pytest
import trimesh
from PIL import Image

import linegeo
from linegeo import Camera

from glskip import context_or_skip

RED, BLUE, GREEN = (230, 40, 40), (40, 40, 230), (40, 200, 40)
CELLS = 8
BALL = np.array([0.0, 1.0, 0.0])  # the ball's node: translated up (+Y)


def checker(size=64):
    i, j = np.meshgrid(np.arange(size), np.arange(size))
    odd = ((i * CELLS // size + j * CELLS // size) % 2).astype(bool)
    img = np.zeros((size, size, 3), np.uint8)
    img[odd], img[~odd] = RED, BLUE
    return Image.fromarray(img)


def sphere_uv(p):
    """The texture coordinates the test gives a unit-sphere point (trimesh's
    convention: v up, as OpenGL's)."""
    return np.column_stack([(np.arctan2(p[:, 2], p[:, 0]) / (2 * np.pi)) % 1.0,
                            1.0 - np.arccos(np.clip(p[:, 1], -1, 1)) / np.pi])


def texel_colour(uv):
    """The checker's colour at ``uv`` (the image's row 0 is v = 1)."""
    col = np.floor(uv[:, 0] * CELLS).astype(int)
    row = np.floor((1.0 - uv[:, 1]) * CELLS).astype(int)
    return np.where(((row + col) % 2)[:, None] == 1, RED, BLUE)


def textured_scene(path, alpha=None):
    ball = trimesh.creation.uv_sphere(radius=1.0, count=[48, 48])
    mat = trimesh.visual.material.PBRMaterial(baseColorTexture=checker(), baseColorFactor=[255, 255, 255, 255],
                                              name="checker")
    ball.visual = trimesh.visual.TextureVisuals(uv=sphere_uv(ball.vertices), material=mat)
    box = trimesh.creation.box((0.6, 1.2, 0.6))
    green = trimesh.visual.material.PBRMaterial(baseColorFactor=[*GREEN, 255 if alpha is None else 100],
                                                name="green", alphaMode=alpha)
    box.visual = trimesh.visual.TextureVisuals(material=green)
    scene = trimesh.Scene()
    scene.add_geometry(ball, node_name="ball", transform=trimesh.transformations.translation_matrix(BALL))
    scene.add_geometry(box, node_name="hat", transform=trimesh.transformations.translation_matrix((0, 2.4, 0)))
    scene.export(str(path))
    return path


def flat(**changes):
    """Colour = base colour (ambient 1): every pixel shows its texel."""
    from viewer.settings import Settings

    return Settings(mode="toon", ambient=1.0, outlines=frozenset(), specular=False, show_light=False, msaa=0,
                    **changes).validate()


@pytest.fixture(scope="module")
def ctx():
    c = context_or_skip()
    yield c
    c.release()


def test_texels_appear_where_the_uvs_say_and_the_scene_stands_up(tmp_path, ctx):
    from viewer.headless import Headless
    from viewer.scene import Scene

    scene = Scene.from_path(textured_scene(tmp_path / "tex.glb"))
    assert scene.surface is not None and scene.surface.textured and tuple(scene.model.up) == (0.0, 1.0, 0.0)
    cam = Camera.look_at((0.3, 1.4, 4.0), BALL, up=(0, 1, 0), fov=40.0, size=(240, 240))
    with Headless(scene, flat(), ctx) as h:
        img = h.frame(cam, flat()).reshape(-1, 3).astype(int)
    # the ball's point under each pixel centre, exactly (ray and sphere)
    px = np.stack(np.meshgrid(np.arange(240) + 0.5, np.arange(240) + 0.5), -1).reshape(-1, 2)
    o, d = cam.rays(px)
    oc = o - BALL
    b = np.einsum("ij,ij->i", oc, d)
    disc = b * b - (np.einsum("ij,ij->i", oc, oc) - 1.0)
    hit = disc > 0
    t = -b[hit] - np.sqrt(disc[hit])
    p = oc[hit] + t[:, None] * d[hit]
    uv = sphere_uv(p)
    # away from the cells' edges, the seam, the poles and the outline
    f = uv * CELLS
    edge = np.minimum(np.abs(f - np.round(f)), 1.0).min(axis=1)
    keep = (edge > 0.2) & (uv[:, 0] > 0.03) & (uv[:, 0] < 0.97) & (np.abs(uv[:, 1] - 0.5) < 0.4)
    keep &= np.abs(np.einsum("ij,ij->i", p, d[hit])) > 0.3  # (not grazing)
    want = texel_colour(uv[keep])
    got = img[hit][keep]
    assert keep.sum() > 2000
    assert (np.abs(got - want).max(axis=1) < 40).mean() > 0.97
    # upright: the hat (+Y above the ball) is drawn above it
    rows = np.arange(240 * 240) // 240
    green = (np.abs(img - GREEN).max(axis=1) < 30)
    assert green.sum() > 200 and rows[green].mean() < rows[hit].mean()


def test_blend_draws_over_and_a_broken_texture_is_noted(tmp_path, ctx):
    from viewer.headless import Headless
    from viewer.scene import Scene

    scene = Scene.from_path(textured_scene(tmp_path / "blend.glb", alpha="BLEND"))
    assert scene.surface.alpha[scene.surface.names.index("green")] == 2
    cam = Camera.look_at((0.0, 2.4, 4.0), (0.0, 2.4, 0.0), up=(0, 1, 0), fov=30.0, size=(120, 120))
    with Headless(scene, flat(), ctx) as h:
        img = h.frame(cam, flat()).astype(int)
    centre = img[55:65, 55:65].reshape(-1, 3)
    # 100/255 of the green over the white background, once or twice (the
    # box's near and far sides both blend: nothing culls a see-through box)
    a = 100 / 255
    once = np.array(GREEN) * a + 255 * (1 - a)
    twice = np.array(GREEN) * a + once * (1 - a)
    near = np.minimum(np.abs(centre - once).max(axis=1), np.abs(centre - twice).max(axis=1))
    assert near.max() < 6
    # a texture object that is no image: not loaded, said in a note
    from viewer import textures

    broken = textures._material(type("M", (), {"baseColorTexture": object(), "name": "checker",
                                               "baseColorFactor": [255, 0, 0, 255]})())
    assert broken[0] is None and "not loaded" in broken[4][0]


def test_vertex_colours_multiply_the_shading(ctx):
    from viewer.headless import Headless
    from viewer.scene import Scene

    box = trimesh.creation.box()
    box.visual.vertex_colors = np.tile([255, 128, 0, 255], (len(box.vertices), 1))
    m = linegeo.load(box)
    assert m.vertex_colors is not None
    scene = Scene.from_model(m, flat(base_color=(1.0, 1.0, 1.0)))
    cam = Camera.look_at((2.0, -3.0, 1.5), (0, 0, 0), fov=40.0, size=(64, 64))
    with Headless(scene, flat(), ctx) as h:
        img = h.frame(cam, flat(base_color=(1.0, 1.0, 1.0))).astype(int)
    assert np.abs(img[32, 32] - (255, 128, 0)).max() <= 2


def test_an_obj_with_map_kd_is_textured(tmp_path, ctx):
    from viewer.headless import Headless
    from viewer.scene import Scene

    ball = trimesh.creation.uv_sphere(radius=1.0, count=[48, 48])
    mat = trimesh.visual.material.SimpleMaterial(image=checker(), diffuse=[255, 255, 255, 255], name="checker")
    ball.visual = trimesh.visual.TextureVisuals(uv=sphere_uv(ball.vertices), material=mat)
    ball.export(str(tmp_path / "ball.obj"))
    assert "map_Kd" in (tmp_path / "material.mtl").read_text()
    scene = Scene.from_path(tmp_path / "ball.obj", up="z")
    assert scene.surface is not None and scene.surface.textured
    cam = Camera.look_at((0.0, -4.0, 0.5), (0, 0, 0), up=(0, 0, 1), fov=40.0, size=(120, 120))
    with Headless(scene, flat(), ctx) as h:
        img = h.frame(cam, flat()).reshape(-1, 3).astype(int)
    red = (np.abs(img - RED).max(axis=1) < 40).sum()
    blue = (np.abs(img - BLUE).max(axis=1) < 40).sum()
    assert red > 1000 and blue > 1000 and 0.6 < red / blue < 1.6


def test_a_y_up_file_orbits_its_up_axis_and_resets_to_its_framed_view(tmp_path):
    from viewer.controls import Controller
    from viewer.scene import Scene
    from viewer.settings import Settings

    scene = Scene.from_path(textured_scene(tmp_path / "up.glb"))
    up = np.asarray(scene.model.up)
    assert tuple(up) == (0.0, 1.0, 0.0)
    start = Camera.frame(scene.model, size=(200, 150))
    assert np.dot(start.rotation[1], up) > 0.9  # framed upright in +Y
    c = Controller(scene, Settings().validate(), start)
    h0 = np.dot(c.camera().eye - c.target, up)
    c.drag(120, 0)  # a sideways drag turns the camera about +Y: its height stays
    assert abs(np.dot(c.camera().eye - c.target, up) - h0) < 1e-9
    assert not np.allclose(c.camera().eye, start.eye)
    c.reset()
    assert np.allclose(c.camera().eye, start.eye) and np.allclose(c.camera().forward, start.forward)
    # the light's orbit turns about +Y too: its height along +Y is light_height radii above the centre
    for angle in (0.0, 90.0, 200.0):
        pos = scene.light_position(Settings(light_angle=angle).validate())
        assert np.dot(pos - scene.centre, up) == pytest.approx(Settings().light_height * scene.radius)


def test_mask_cuts_out_below_its_cutoff_and_a_bad_texture_is_noted(tmp_path, ctx):
    from viewer.headless import Headless
    from viewer.scene import Scene

    # a quad whose texture is opaque on its left half and 20% opaque on its right
    quad = trimesh.Trimesh([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], [[0, 2, 1], [0, 3, 2]], process=False)
    img = np.zeros((8, 8, 4), np.uint8)
    img[..., :3] = GREEN
    img[:, :4, 3], img[:, 4:, 3] = 255, 50
    mat = trimesh.visual.material.PBRMaterial(baseColorTexture=Image.fromarray(img, "RGBA"), name="leaf",
                                              alphaMode="MASK", alphaCutoff=0.5)
    quad.visual = trimesh.visual.TextureVisuals(uv=[[0, 0], [1, 0], [1, 1], [0, 1]], material=mat)
    scene = trimesh.Scene()
    scene.add_geometry(quad, node_name="leaf")
    scene.export(str(tmp_path / "leaf.glb"))
    s = Scene.from_path(tmp_path / "leaf.glb")
    assert s.surface.alpha[0] == 1
    cam = Camera.look_at((0.0, 3.0, 0.0), (0, 0, 0), up=(0, 0, -1), fov=50.0, size=(100, 100))
    with Headless(s, flat(), ctx) as h:
        out = h.frame(cam, flat()).astype(int)
    green = np.abs(out - GREEN).max(axis=-1) < 10
    white = (out == 255).all(axis=-1)
    cols = np.flatnonzero(green.sum(axis=0) > 5)  # (glTF's default sampler repeats: the far edge wraps)
    # one half drawn, the other cut out (not blended): green and white only, the green a half
    assert green.sum() > 800 and (green | white).mean() > 0.98
    assert 30 < len(cols) < 45  # about half of the quad's 72 columns
    # a texture that cannot be decoded: one warning line, the flat colour
    from viewer import textures

    class Broken:
        name = "skin"
        baseColorFactor = [255, 0, 0, 255]

        @property
        def baseColorTexture(self):
            return self

        def convert(self, mode):
            raise OSError("truncated PNG")

    rgba, factor, mode, cutoff, notes = textures._material(Broken())
    assert rgba is None and factor == (1.0, 0.0, 0.0, 1.0)
    assert notes == ["texture of 'skin' not loaded (truncated PNG): its flat colour is used"]
