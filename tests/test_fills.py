"""Filled and hatched SVG (``linegeo.fills``): vector toon shading against
the toon viewer's own raster image, fills against the planar map and the
material colours, hatching clipped to its regions and clear of every line,
and the bad inputs."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely
import trimesh
from scipy import ndimage

import linegeo
from linegeo.compare import rasterize
from linegeo.errors import LinegeoError
from linegeo.fills import HATCH_LAYER, face_colors, hatch_lines
from linegeo.lights import TOON_LEVELS, Light
from linegeo.materials import model_colors

import meshes
import oracle
from clitools import assert_clean_failure, files_under, run_linegeo
from glskip import context_or_skip

SVG = "{http://www.w3.org/2000/svg}"
INK = "{http://www.inkscape.org/namespaces/inkscape}label"


def character():
    from linegeo.bundled import bundled_character

    return linegeo.load(bundled_character())


def toon_views(m):
    lo, hi = m.bounds
    c, R = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    return oracle.cameras(1.25 * R, c, False), c + R * np.array([0.8, 1.2, 0.9])


def viewer_bands(h, m, cam, light_pos):
    """The toon band of every pixel of the viewer's own image: every
    material white and no ambient, so a pixel's grey is its band's level."""
    from viewer.settings import Settings

    s = Settings(mode="toon", ambient=0.0, colors={n: (1.0, 1.0, 1.0) for n in m.label_names},
                 base_color=(1.0, 1.0, 1.0), light_position=tuple(light_pos), outlines=frozenset(), specular=False,
                 show_light=False, msaa=0).validate()
    grey = h.frame(cam, s)[..., 0].astype(np.float64) / 255.0
    return np.argmin(np.abs(grey[..., None] - np.asarray(TOON_LEVELS)), axis=-1)


@pytest.mark.parametrize("name", ["character", "torus"])
def test_band_fill_agrees_with_the_viewers_toon_image(name):
    from viewer.headless import Headless
    from viewer.scene import Scene

    ctx = context_or_skip()
    m = character() if name == "character" else linegeo.load(meshes.torus())
    cams, light_pos = toon_views(m)
    worst = 1.0
    try:
        h = Headless(Scene.from_model(m), ctx=ctx)
        for cam in cams:
            d = linegeo.draw(m, cam, lines=list(linegeo.DRAW_KINDS) + ["isophote"], light=Light.point(light_pos))
            vec = linegeo.planar_map(d, m).rasterize("band")
            gb = linegeo.screen.gbuffer(m, cam, ctx)
            ras = np.where(gb.mask, viewer_bands(h, m, cam, light_pos), -1)
            # away from the lines and from the raster's own band edges by 1.5 px
            edge = np.zeros(ras.shape, bool)
            edge[:, 1:] |= ras[:, 1:] != ras[:, :-1]
            edge[1:, :] |= ras[1:, :] != ras[:-1, :]
            far = (ndimage.distance_transform_edt(~(edge | (rasterize(d) > 0))) > 1.5) & gb.mask
            worst = min(worst, float((vec == ras)[far].mean()))
        h.release()
    finally:
        ctx.release()
    assert worst >= 0.99


def paths_of(svg_text):
    root = ET.fromstring(svg_text)
    layers = {g.get(INK): g for g in root.iter(SVG + "g") if g.get(INK)}
    return root, layers


def test_label_fill_is_the_maps_faces_in_their_material_colours():
    m = character()
    cam = linegeo.Camera.from_options(m, size=(400, 300))
    d = linegeo.draw(m, cam)
    pm = linegeo.planar_map(d, m)
    text, _ = linegeo.svg.svg_document(d, fill="label", regions=pm, model=m)
    root, layers = paths_of(text)
    fill = layers["% fill"]
    assert fill.get("fill-rule") == "evenodd"
    # one path per face seen (the background is not filled), in its material's colour
    faces = [(int(p.get("data-face")), p.get("fill")) for p in fill.iter(SVG + "path")]
    seen = np.flatnonzero(~pm.background)
    assert sorted(f for f, _ in faces) == seen.tolist()
    colours = model_colors(m)
    for f, c in faces:
        want = "#%02x%02x%02x" % tuple(int(round(255 * x)) for x in colours[pm.face_labels[f]])
        assert c == want
    # the fill comes before (under) the lines
    order = [g.get(INK) for g in root if g.get(INK)]
    assert order[0] == "% fill" and order.index("1 silhouette") > 0
    # a face with holes keeps them: as many closed sub-paths as rings
    holed = [f for f in seen if len(pm.faces[f].interiors)]
    d_of = {int(p.get("data-face")): p.get("d") for p in fill.iter(SVG + "path")}
    for f in holed:
        assert d_of[f].count("Z") == 1 + len(pm.faces[f].interiors)


def test_rendered_fill_shows_each_regions_label():
    m = character()
    cam = linegeo.Camera.from_options(m, size=(320, 240))
    d = linegeo.draw(m, cam)
    pm = linegeo.planar_map(d, m)
    labels = pm.label_names
    palette = {n: "#%02x%02x%02x" % (40 * i + 20, 255 - 40 * i, 128) for i, n in enumerate(labels)}
    text, _ = linegeo.svg.svg_document(d.select(np.zeros(len(d), bool)), fill="label", palette=palette, regions=pm)
    import io

    import cairosvg
    from PIL import Image

    png = cairosvg.svg2png(bytestring=text.encode(), output_width=320, output_height=240, background_color="white")
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    table = np.array([[int(palette[n][k:k + 2], 16) for k in (1, 3, 5)] for n in labels])
    got = np.argmin(np.abs(img[:, :, None, :] - table[None, None]).sum(axis=-1), axis=-1)
    want = pm.rasterize("label")
    far = ndimage.distance_transform_edt(rasterize(d) == 0) > 1.5
    inside = far & (want >= 0)
    assert (got == want)[inside].mean() > 0.99


def test_palette_by_object_and_the_background():
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(), node_name="box")
    scene.add_geometry(trimesh.creation.icosphere(2, radius=0.4).apply_translation((0.9, 0.5, 0.6)), node_name="ball")
    m = linegeo.load(scene)
    cam = linegeo.Camera.look_at((3.0, 2.2, 1.9), (0, 0, 0), fov=40, size=(200, 150))
    pm = linegeo.planar_map(linegeo.draw(m, cam), m)
    c = face_colors(pm, m, "object", {"box": "#ff0000", "ball": (0.0, 0.0, 1.0), "background": "#00ff00"})
    assert (c[pm.face_objects == 0] == [1, 0, 0]).all()
    assert (c[pm.face_objects == 1] == [0, 0, 1]).all()
    assert (c[pm.background] == [0, 1, 0]).all()
    with pytest.raises(LinegeoError, match="no colour for object 'ball'"):
        face_colors(pm, m, "object", {"box": "#ff0000"})
    with pytest.raises(LinegeoError, match="is not #rrggbb"):
        face_colors(pm, m, "object", {"box": "#ff00", "ball": "#000000"})


def test_hatching_stays_in_its_regions_and_clear_of_every_line():
    m = linegeo.load(meshes.torus())
    cam = linegeo.Camera.look_at((3.0, -2.0, 2.5), (0, 0, 0), fov=40, size=(320, 240))
    d = linegeo.draw(m, cam, lines=["silhouette", "isophote", "crease"], light=Light.directional((0.3, -0.5, 0.8)))
    pm = linegeo.planar_map(d, m)
    runs, h = hatch_lines(pm, {"spacing": 3.0, "angle": 30.0, "margin": 1.0})
    assert h["by"] == "band" and set(runs) <= {0, 1, 2}
    assert 0 in runs and 2 in runs
    lines = [pm.edge_pixels[pm.edge_offsets[e]:pm.edge_offsets[e + 1]] for e in np.flatnonzero(pm.edge_kinds >= 0)]
    strokes = shapely.union_all([shapely.LineString(p) for p in lines if len(p) > 1])
    for band, (xy, off) in runs.items():
        hatch = shapely.MultiLineString(np.split(xy, off[1:-1]))
        # never over a line: at least the margin from every visible line
        assert shapely.distance(hatch, strokes) >= 1.0 - 1e-6
        # inside the faces of its band
        region = shapely.union_all(pm.faces[pm.face_bands == band]).buffer(1e-6)
        assert region.contains(hatch)
        # parallel at the angle (and at 90 degrees more where cross-hatched), 3 px apart times the band's factor
        seg = xy[off[1:] - 1] - xy[off[:-1]]
        angle = np.degrees(np.arctan2(seg[:, 1], seg[:, 0])) % 180
        wanted = {30.0, 120.0} if band == 0 else {30.0}
        assert all(min(abs(a - w) for w in wanted) < 1e-6 for a in angle)
        along = angle < 75
        normal = np.array([-np.sin(np.radians(30)), np.cos(np.radians(30))])
        spacing = 3.0 * (1.0, 1.5, 2.5)[band]
        phase = (xy[off[:-1]][along] @ normal) / spacing
        assert np.allclose(phase, np.round(phase), atol=1e-6)


def test_hatch_layers_are_numbered_and_ordered():
    m = character()
    cam = linegeo.Camera.from_options(m, size=(300, 400))
    d = linegeo.draw(m, cam, lines=list(linegeo.DRAW_KINDS) + ["isophote"], light=(2.0, 3.0, 4.0))
    text, report = linegeo.svg.svg_document(d, hatch={"by": "label", "spacing": 4}, model=m)
    root, layers = paths_of(text)
    names = [k for k in layers if " hatch " in k]
    assert names and all(int(k.split()[0]) == HATCH_LAYER + m.label_names.index(k.split()[-1]) for k in names)
    assert report.penup_after < report.penup_before


@pytest.mark.parametrize("kwargs, match", [
    ({"fill": "band"}, "needs a light"),
    ({"fill": "colour"}, "fill must be one of"),
    ({"hatch": {"spacing": 0}}, "spacing must be > 0"),
    ({"hatch": {"spacing": -2}}, "spacing must be > 0"),
    ({"hatch": {"density": 2}}, "unknown hatch key 'density'"),
    ({"hatch": {"by": "band"}}, "needs a light"),
    ({"fill": "label", "palette": {"skin": "#ffffff"}}, "no colour for label"),
    ({"palette": {"skin": "#ffffff"}}, "a palette colours a fill"),
    ({"style": {"silhouette": {"wdth": 2}}}, "unknown style key silhouette.wdth"),
    ({"style": {"colour": {}}}, "unknown style key 'colour'"),
    ({"style": {"taper": {"length": -1}}}, "taper.length must be a number >= 0"),
])
def test_bad_region_and_style_input(tmp_path, kwargs, match):
    m = character()
    cam = linegeo.Camera.from_options(m, size=(160, 120))
    d = linegeo.draw(m, cam)
    out = tmp_path / "x.svg"
    with pytest.raises(LinegeoError, match=match):
        linegeo.write_svg(d, out, model=m, **kwargs)
    assert not out.exists()


@pytest.mark.parametrize("args, match", [
    (["--fill", "band", "--lines", "silhouette", "--light-direction", "0,0,0"], "non-zero direction"),
    (["--hatch", "spacing=0"], "spacing must be > 0"),
    (["--hatch", "density=3"], "unknown hatch key"),
    (["--style", "STYLE"], "unknown style key silhouette.wdth"),
    (["--fill", "label", "--palette", "PALETTE"], "no colour for label"),
])
def test_cli_bad_region_input_is_one_line(tmp_path, args, match):
    (tmp_path / "style.toml").write_text("[silhouette]\nwdth = 2\n")
    (tmp_path / "palette.json").write_text('{"skin": "#ff0000"}')
    args = [str(tmp_path / "style.toml") if a == "STYLE" else str(tmp_path / "palette.json") if a == "PALETTE"
            else a for a in args]
    before = files_under(tmp_path)
    proc = run_linegeo("draw", "-o", tmp_path / "x.svg", *args, cwd=tmp_path)
    assert_clean_failure(proc, 2)
    assert match in proc.stderr
    assert files_under(tmp_path) == before  # nothing written


def test_cli_vector_toon_shading(tmp_path):
    out = tmp_path / "toon.svg"
    proc = run_linegeo("draw", "-o", out, "--fill", "band", "--light", "2,3,4", "--size", "200x150", "--json",
                       tmp_path / "s.json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    root, layers = paths_of(out.read_text())
    fills = [p.get("fill") for p in layers["% fill"].iter(SVG + "path")]
    assert len(set(fills)) >= 4  # several materials in several bands
    # the bands' boundaries bound the regions but are not stroked
    assert not any("isophote" in k for k in layers)
    import json

    assert json.loads((tmp_path / "s.json").read_text())["planar_map"]["faces"] > 10
