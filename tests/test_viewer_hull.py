"""The viewer's pixel-wide inverted hull without specks: on the bundled
character and on a multi-part figure the tests build (interpenetrating
parts, concave junctions everywhere), from the 26 protocol views, the
hull-coloured pixels farther than the hull width plus 1 px from the
model's silhouette (``linegeo.draw``'s silhouette lines, rasterised) are
under 0.1% of the model's pixels, and the outline itself stays."""

import numpy as np
import pytest
import trimesh
from scipy import ndimage

import linegeo
from linegeo.compare import rasterize

import oracle
from glskip import context_or_skip

MAGENTA = (1.0, 0.0, 1.0)
SIZE = (200, 150)


def figure():
    """Head, body, arms, nose and a hat: seven parts pushed into each other."""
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
    for i, p in enumerate(parts):
        scene.add_geometry(p, node_name=f"part{i}")
    return linegeo.load(scene)


def hull_pixels(model, push, ctx):
    """Over the 26 views: specks, model pixels, and hull pixels at the outline."""
    from viewer.headless import Headless
    from viewer.scene import Scene
    from viewer.settings import Settings

    lo, hi = model.bounds
    c, R = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    specks = covered = rim = 0
    with Headless(Scene.from_model(model), ctx=ctx) as h:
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
def test_the_hull_leaves_no_specks_and_keeps_the_outline(name):
    from linegeo.bundled import bundled_character

    ctx = context_or_skip()
    try:
        model = linegeo.load(bundled_character()) if name == "character" else figure()
        specks, covered, rim = hull_pixels(model, None, ctx)  # the default push
        old_specks, _, old_rim = hull_pixels(model, 0.0, ctx)  # the hull as it was: no push
    finally:
        ctx.release()
    assert specks / covered < 0.001
    assert specks < old_specks or old_specks == 0
    assert rim > 0.85 * old_rim
