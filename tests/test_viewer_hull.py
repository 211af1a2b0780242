"""The viewer's pixel-wide inverted hull without specks: on the bundled
character and on a multi-part figure the tests build (interpenetrating
parts, concave junctions everywhere), from the 26 protocol views, the
hull-coloured pixels farther than the hull width plus 1 px from the
model's silhouette (``linegeo.draw``'s silhouette lines, rasterised) are
under 0.1% of the model's pixels, and the outline itself stays.  The
figure is written as a textured glTF and read as the viewer reads it."""

import numpy as np
import pytest
import trimesh
from PIL import Image
from scipy import ndimage

import linegeo
from linegeo.compare import rasterize

import oracle
from glskip import context_or_skip

MAGENTA = (1.0, 0.0, 1.0)
SIZE = (200, 150)


def figure(path=None):
    """Head, body, arms, nose and a hat: seven parts pushed into each other,
    the body and head textured (a checker on their own UVs); written as a
    glTF to ``path`` (and read back through the viewer's scene) when given."""
    tf = trimesh.transformations
    parts = [trimesh.creation.icosphere(3, radius=0.5).apply_translation((0, 0, 0.5)),
             trimesh.creation.icosphere(3, radius=0.32).apply_translation((0, 0, 1.2)),
             trimesh.creation.capsule(0.6, 0.12).apply_transform(tf.rotation_matrix(1.1, (0, 1, 0)))
             .apply_translation((0.45, 0, 0.6)),
             trimesh.creation.capsule(0.6, 0.12).apply_transform(tf.rotation_matrix(-1.1, (0, 1, 0)))
             .apply_translation((-0.45, 0, 0.6)),
             trimesh.creation.cone(0.08, 0.3).apply_transform(tf.rotation_matrix(1.57, (1, 0, 0)))
             .apply_translation((0, -0.28, 1.2)),
             trimesh.creation.cylinder(0.35, 0.05).apply_translation((0, 0, 1.42)),
             trimesh.creation.cylinder(0.2, 0.3).apply_translation((0, 0, 1.6))]
    scene = trimesh.Scene()
    tile = np.zeros((32, 32, 3), np.uint8)
    tile[::2, ::2] = tile[1::2, 1::2] = (220, 160, 90)
    tile[1::2, ::2] = tile[::2, 1::2] = (120, 70, 40)
    for i, p in enumerate(parts):
        if i < 2:  # the body and the head: textured
            v = p.vertices - p.vertices.mean(axis=0)
            uv = np.column_stack([np.arctan2(v[:, 1], v[:, 0]) / (2 * np.pi) + 0.5, v[:, 2] / 2 + 0.5])
            mat = trimesh.visual.material.PBRMaterial(baseColorTexture=Image.fromarray(tile), name=f"skin{i}")
            p.visual = trimesh.visual.TextureVisuals(uv=uv, material=mat)
        scene.add_geometry(p, node_name=f"part{i}")
    if path is None:
        return linegeo.load(scene)
    scene.export(str(path))
    return path


def hull_pixels(scene, push, ctx):
    """Over the 26 views: specks, model pixels, and hull pixels at the outline."""
    from viewer.headless import Headless
    from viewer.settings import Settings

    model = scene.model
    lo, hi = model.bounds
    c, R = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    specks = covered = rim = 0
    with Headless(scene, ctx=ctx) as h:
        s = Settings(mode="toon", outlines=frozenset({"hull"}), outline_color=MAGENTA, hull_width=2.0,
                     hull_push=push, show_light=False, specular=False, msaa=0).validate()
        for cam in oracle.cameras(1.25 * R, c, False, size=SIZE):
            img = h.frame(cam, s)
            hull = (img[..., 0] == 255) & (img[..., 1] == 0) & (img[..., 2] == 255)
            mask = linegeo.screen.gbuffer(model, cam, ctx).mask
            near = ndimage.distance_transform_edt(rasterize(linegeo.draw(model, cam, lines=["silhouette",
                                                                                            "boundary"])) == 0)
            specks += int((hull & mask & (near > 3.0)).sum())
            rim += int((hull & (near <= 3.0)).sum())
            covered += int(mask.sum())
    return specks, covered, rim


@pytest.mark.parametrize("name", ["character", "figure"])
def test_the_hull_leaves_no_specks_and_keeps_the_outline(name, tmp_path):
    from viewer.scene import Scene

    ctx = context_or_skip()
    try:
        scene = Scene.from_path(None if name == "character" else figure(tmp_path / "figure.glb"))
        if name == "figure":
            assert scene.surface.textured and len(scene.model.object_names) == 7
        specks, covered, rim = hull_pixels(scene, None, ctx)  # the default push
        old_specks, _, old_rim = hull_pixels(scene, 0.0, ctx)  # the hull as it was: no push
    finally:
        ctx.release()
    assert specks / covered < 0.001
    assert specks < old_specks or old_specks == 0
    assert rim > 0.85 * old_rim
