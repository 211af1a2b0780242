"""Stroke styles (``linegeo.styles``, ``linegeo.strokes``): widths that vary
along a line as filled outlines of the right width, the plain-stroke
fallback for plotters, hidden lines by QI level, the heavier outline, and
style files."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely

import linegeo
from linegeo.errors import LinegeoError
from linegeo.strokes import outline_elements, path_widths, resample
from linegeo.styles import DEFAULT_STYLE, check_style

import meshes

SVG = "{http://www.w3.org/2000/svg}"
INK = "{http://www.inkscape.org/namespaces/inkscape}label"


def layers(text):
    root = ET.fromstring(text)
    return {g.get(INK): g for g in root.iter(SVG + "g") if g.get(INK)}


def polygons_of(d):
    """The filled rings of a path's ``d`` (``M x,y ... Z`` sub-paths)."""
    out = []
    for part in d.split("Z"):
        part = part.strip().lstrip("M")
        if part:
            out.append(np.array([[float(v) for v in p.split(",")] for p in part.split()]))
    return out


def test_a_taper_is_an_outline_as_wide_as_asked():
    # a straight 100 px line, 4 px wide, tapered over 20 px at each end: area 4 * (100 - 20)
    xy = np.array([[10.0, 50.0], [110.0, 50.0]])
    st = check_style({"taper": {"length": 20.0}})
    p, z, off = resample(xy, np.zeros(2), np.array([0, 2]), np.array([False]), 5.0)
    assert np.diff(off)[0] == 21 and np.allclose(np.diff(p[:, 0]), 5.0)
    w = path_widths(p, z, off, np.array([False]), 4.0, st, (0.0, 1.0))
    assert w[0] == w[-1] == 0.0 and w[10] == 4.0 and w[2] == pytest.approx(2.0)
    d = outline_elements(p, off, np.array([False]), w, "<path").split('d="')[1].split('"')[0]
    ring = polygons_of(d)[0]
    assert shapely.Polygon(ring).area == pytest.approx(4.0 * 80.0, rel=1e-9)


def test_depth_makes_the_near_lines_heavier():
    st = check_style({"depth": {"near": 2.0, "far": 0.5}})
    xy = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]])
    w = path_widths(xy, np.array([1.0, 2.0, 3.0]), np.array([0, 3]), np.array([False]), 2.0, st, (1.0, 3.0))
    np.testing.assert_allclose(w, [4.0, 2.5, 1.0])


def test_a_closed_line_is_a_ring_with_its_hole():
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    xy = np.column_stack([50 + 20 * np.cos(t), 50 + 20 * np.sin(t)])
    w = np.full(len(xy), 2.0)
    d = outline_elements(xy, np.array([0, len(xy)]), np.array([True]), w, "<path").split('d="')[1].split('"')[0]
    a, b = (shapely.Polygon(r) for r in polygons_of(d))
    # one ring each side of the circle, a width of 2 between them, wound
    # against each other (the non-zero rule leaves the middle empty)
    assert abs(a.area - b.area) == pytest.approx(2 * np.pi * 20 * 2, rel=1e-3)
    assert shapely.is_ccw(a.exterior) != shapely.is_ccw(b.exterior)


def character_drawing(hidden=True, size=(400, 300)):
    from linegeo.bundled import bundled_character

    m = linegeo.load(bundled_character())
    return linegeo.draw(m, linegeo.Camera.from_options(m, size=size), hidden=hidden)


def test_variable_widths_are_filled_and_plotters_get_one_width_per_layer():
    d = character_drawing()
    varying = {"depth": {"near": 1.6, "far": 0.6}, "taper": {"length": 8.0}}
    text, _ = linegeo.svg.svg_document(d, style=varying)
    sil = layers(text)["1 silhouette"]
    assert sil.get("stroke") == "none" and sil.get("fill") == "#000000"
    assert all(p.get("d").endswith("Z") for p in sil.iter(SVG + "path"))
    plotter = dict(varying, output={"variable": "stroke"})
    text, _ = linegeo.svg.svg_document(d, style=plotter)
    for name, g in layers(text).items():
        assert g.get("fill") == "none" and g.get("stroke-width") is not None
        # every path of a layer drawn with the layer's one pen, but the outline group's heavier one
        widths = {e.get("stroke-width") for e in g.iter() if e.get("stroke-width")}
        assert len(widths) <= 2


def test_the_outline_is_heavier():
    d = character_drawing()
    assert d.outline.any()
    text, _ = linegeo.svg.svg_document(d)
    sil = layers(text)["1 silhouette"]
    rim = [g for g in sil.iter(SVG + "g") if g.get("data-outline") == "true"]
    assert rim and float(rim[0].get("stroke-width")) == pytest.approx(1.5 * DEFAULT_STYLE["silhouette"]["width"])
    text, _ = linegeo.svg.svg_document(d, style={"outline": {"width_scale": 1.0}})
    rim = [g for g in layers(text)["1 silhouette"].iter(SVG + "g") if g.get("data-outline") == "true"]
    assert rim[0].get("stroke-width") is None


def test_hidden_lines_by_level_each_in_a_layer():
    m = linegeo.load(meshes.torus())
    cam = linegeo.Camera.look_at((3.0, -2.0, 1.0), (0, 0, 0), fov=40, size=(320, 240))
    d = linegeo.draw(m, cam)
    assert (d.qi >= 2).any()
    text, _ = linegeo.svg.svg_document(d, hidden="thin", style={"hidden": {"levels": True}})
    got = layers(text)
    for name, g in got.items():
        number = int(name.split()[0])
        level = number // 20
        paths = list(g.iter(SVG + "path"))
        qi = {int(p.get("data-qi")) for p in paths}
        assert qi == {0} if level == 0 else (qi == {level} if level < 4 else min(qi) >= 4)
        if level:
            width = DEFAULT_STYLE[name.split()[-1]]["width"] * 0.5 ** level
            assert float(g.get("stroke-width")) == pytest.approx(width, rel=1e-4)
    assert any(n.startswith("41 hidden 2") for n in got)


def test_style_files(tmp_path):
    (tmp_path / "s.toml").write_text('[silhouette]\nstroke = "#ff0000"\nwidth = 3\n[taper]\nlength = 6\n')
    st = check_style(tmp_path / "s.toml")
    assert st["silhouette"] == {"stroke": "#ff0000", "width": 3.0} and st["taper"]["length"] == 6.0
    (tmp_path / "s.json").write_text('{"hidden": {"levels": true, "dash": "2 2"}}')
    assert check_style(str(tmp_path / "s.json"))["hidden"]["levels"] is True
    for text, match in (("[silhouette]\nwdth = 3\n", "unknown style key silhouette.wdth"),
                        ("[pen]\nwidth = 3\n", "unknown style key 'pen'"),
                        ("[silhouette]\nwidth = -1\n", "must be a number > 0"),
                        ("[hidden]\nlevels = 2\n", "true or false"),
                        ("[output]\nvariable = 'wide'\n", "one of outline, stroke"),
                        ("[silhouette\n", "cannot read style file")):
        (tmp_path / "bad.toml").write_text(text)
        with pytest.raises(LinegeoError, match=match):
            check_style(tmp_path / "bad.toml")
    with pytest.raises(LinegeoError, match="must end in .json or .toml"):
        (tmp_path / "s.yaml").write_text("x: 1")
        check_style(tmp_path / "s.yaml")
