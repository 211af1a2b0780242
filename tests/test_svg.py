"""``write_svg`` / ``svg_document`` / ``svg_to_png``: the SVG is read back the
way its users read it and checked against the ``Drawing`` it came from.

* as XML (``xml.etree``): page size in mm, ``viewBox`` in pixels, numbered
  Inkscape layers, ``fill="none"``, ``data-kind`` / ``data-qi`` on paths;
* by vpype (a plotter tool): layers by number, line counts and lengths;
* by a real renderer (cairosvg, then Pillow): ink lies on the lines and the
  lines are inked;
* against geometry: a sphere's silhouette is one closed circle of the
  analytic image radius;
* for plotters: no segment (nor any stretch of line) is drawn twice, even
  for coincident duplicated geometry; ``join`` and ``order`` keep the
  drawn segments and do what they say.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import linegeo
from linegeo import Kind
from linegeo.lines import kind_code
from linegeo.cli import BUNDLED
from linegeo.svg import DEFAULT_STYLE, HIDDEN_LAYER, svg_document, svg_to_png, write_svg

import meshes

SVG_NS = "http://www.w3.org/2000/svg"
INK_NS = "http://www.inkscape.org/namespaces/inkscape"
HIDDEN = ("omit", "dashed", "thin")


# ------------------------------------------------------------------ reading


@dataclass
class SvgPath:
    kind: str
    qi: int
    points: np.ndarray  # (n, 2) pixels
    closed: bool
    layer: int

    def segments(self) -> np.ndarray:
        """(k, 2, 2): consecutive points, and last -> first if closed."""
        p = self.points
        segs = np.stack([p[:-1], p[1:]], axis=1)
        if self.closed:
            segs = np.concatenate([segs, [[p[-1], p[0]]]])
        return segs

    def length(self) -> float:
        s = self.segments()
        return float(np.linalg.norm(s[:, 1] - s[:, 0], axis=1).sum())


@dataclass
class SvgLayer:
    number: int
    label: str
    kind: str
    hidden: bool
    attrs: dict
    paths: list = field(default_factory=list)

    def length(self) -> float:
        return sum(p.length() for p in self.paths)


@dataclass
class Svg:
    width_mm: float
    height_mm: float
    viewbox: tuple
    layers: dict  # number -> SvgLayer, in document order

    @property
    def paths(self):
        return [p for layer in self.layers.values() for p in layer.paths]

    def segments(self, layers=None) -> np.ndarray:
        ps = [p for n, layer in self.layers.items() if layers is None or n in layers for p in layer.paths]
        return np.concatenate([p.segments() for p in ps]) if ps else np.zeros((0, 2, 2))

    def length(self, layers=None) -> float:
        return sum(layer.length() for n, layer in self.layers.items() if layers is None or n in layers)


_TOKEN = re.compile(r"[A-Za-z]|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def parse_path_d(d):
    """Points and closedness of one ``d``: a single subpath of absolute
    ``M x y L x y ... [Z]`` (which is all a line drawing needs)."""
    tokens = _TOKEN.findall(d)
    assert "".join(tokens) == re.sub(r"[\s,]", "", d), f"unparsed text in d={d!r}"
    assert tokens and tokens[0] == "M", d
    pts, closed, i, cmd = [], False, 0, None
    while i < len(tokens):
        t = tokens[i]
        if t.isalpha():
            assert t in "MLZ", f"unexpected path command {t!r} in {d!r}"
            assert not closed, f"commands after Z in {d!r}"
            if t == "M":
                assert not pts, f"more than one subpath in {d!r}"
            if t == "Z":
                closed = True
            cmd = t
            i += 1
            continue
        assert cmd in ("M", "L"), d
        pts.append((float(tokens[i]), float(tokens[i + 1])))
        i += 2
    pts = np.array(pts, np.float64).reshape(-1, 2)
    assert len(pts) >= 2, f"a path of fewer than two points: {d!r}"
    assert np.isfinite(pts).all(), d
    return pts, closed


def _length_mm(value):
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][-+]?\d+)?)mm\s*", value or "")
    assert m, f"page size not in mm: {value!r}"
    return float(m.group(1))


def read_svg(text, size, mm_per_px=0.25) -> Svg:
    """Parse SVG text (or bytes) with ``xml.etree`` and check everything a
    plotter or Inkscape relies on; returns the layers and paths."""
    if isinstance(text, str):
        text = text.encode("utf-8")
    root = ET.fromstring(text)
    assert root.tag == f"{{{SVG_NS}}}svg"
    W, H = size
    width, height = _length_mm(root.get("width")), _length_mm(root.get("height"))
    assert width == pytest.approx(W * mm_per_px, rel=1e-9, abs=1e-6)
    assert height == pytest.approx(H * mm_per_px, rel=1e-9, abs=1e-6)
    vb = tuple(float(v) for v in root.get("viewBox").replace(",", " ").split())
    assert vb == (0.0, 0.0, float(W), float(H))

    layers, ids = {}, set()
    groups = root.findall(f"{{{SVG_NS}}}g")
    for g in groups:
        assert g.get(f"{{{INK_NS}}}groupmode") == "layer"
        label = g.get(f"{{{INK_NS}}}label")
        m = re.fullmatch(r"(\d+) (hidden )?([a-z-]+)", label or "")
        assert m, f"layer label {label!r} is not 'N [hidden ]kind'"
        number, hidden, kind = int(m.group(1)), bool(m.group(2)), m.group(3)
        assert kind in [k.label for k in Kind]
        assert number == int(kind_code(kind)) + (HIDDEN_LAYER if hidden else 0), label
        assert number not in layers, f"layer {number} twice"
        assert g.get("fill") == "none", label
        assert g.get("stroke"), label
        assert float(g.get("stroke-width")) > 0, label
        gid = g.get("id")
        assert gid and gid not in ids
        ids.add(gid)
        layer = SvgLayer(number, label, kind, hidden, dict(g.attrib))
        for child in _layer_paths(g):
            assert child.tag == f"{{{SVG_NS}}}path", child.tag
            assert child.get("data-kind") == kind
            qi = child.get("data-qi")
            assert qi is not None and re.fullmatch(r"\d+", qi), qi
            assert child.get("fill") in (None, "none")
            pts, closed = parse_path_d(child.get("d"))
            layer.paths.append(SvgPath(kind, int(qi), pts, closed, number))
        assert layer.paths, f"empty layer {label}"
        layers[number] = layer
    # Every path is in a layer.
    assert len(list(root.iter(f"{{{SVG_NS}}}path"))) == sum(len(v.paths) for v in layers.values())
    return Svg(width, height, vb, layers)


def _layer_paths(layer):
    """The paths of a layer: its children, or those of its groups (an
    object's lines, the outline), each path saying what its group says."""
    for child in layer:
        if child.tag != f"{{{SVG_NS}}}g":
            yield child
            continue
        said = {k: v for k, v in child.attrib.items() if k.startswith("data-")}
        assert said and set(said) <= {"data-object", "data-outline"}, child.attrib
        for path in child:
            assert path.tag == f"{{{SVG_NS}}}path", path.tag  # one level of groups
            assert {k: path.get(k) for k in said} == said
            yield path


def check_report(svg: Svg, report):
    """The ``SvgReport`` counts what was written."""
    assert report.layers == {layer.label: len(layer.paths) for layer in svg.layers.values()}
    assert report.paths == len(svg.paths)
    assert report.segments == len(svg.segments())


def document(drawing, **kw):
    """``svg_document`` and its parse, checked (the page size defaults to
    ``mm_per_px=0.25``)."""
    text, report = svg_document(drawing, **kw)
    svg = read_svg(text, drawing.camera.size, kw.get("mm_per_px", 0.25))
    check_report(svg, report)
    return text, svg, report


# ------------------------------------------------------------ comparisons


def drawing_segments(drawing, mask=None):
    """(k, 2, 2) pixel segments of the drawing's pieces (closing ones
    included) and the piece of each."""
    segs, piece = [], []
    for i in range(len(drawing)):
        if mask is not None and not mask[i]:
            continue
        p = drawing.pixels[drawing.offsets[i]:drawing.offsets[i + 1]]
        s = np.stack([p[:-1], p[1:]], axis=1)
        if drawing.closed[i]:
            s = np.concatenate([s, [[p[-1], p[0]]]])
        segs.append(s)
        piece.append(np.full(len(s), i))
    if not segs:
        return np.zeros((0, 2, 2)), np.zeros(0, np.int64)
    return np.concatenate(segs), np.concatenate(piece)


def match_segments(A, B, tol=2e-3):
    """For every segment of ``A``, the index of the segment of ``B`` with the
    same end points (either way round) within ``tol`` px, or -1 (the SVG
    has 3 decimals; of several candidates, the closest)."""
    out = np.full(len(A), -1, np.int64)
    if len(A) == 0 or len(B) == 0:
        return out
    tree = cKDTree(B.mean(axis=1))
    for i, cands in enumerate(tree.query_ball_point(A.mean(axis=1), tol)):
        if not cands:
            continue
        err = [min(np.abs(A[i] - B[j]).max(), np.abs(A[i] - B[j][::-1]).max()) for j in cands]
        k = int(np.argmin(err))
        if err[k] <= tol:
            out[i] = cands[k]
    return out


def duplicate_pairs(S, tol=2e-3):
    """Pairs of segments of ``S`` with the same end points (either way), to
    the SVG's precision."""
    if len(S) < 2:
        return []
    tree = cKDTree(S.mean(axis=1))
    long = np.linalg.norm(S[:, 1] - S[:, 0], axis=1) > 0.05  # not a sub-pixel zig-zag (no plotter sees it)
    out = []
    for i, j in tree.query_pairs(tol):
        if not (long[i] and long[j]):
            continue
        if np.abs(S[i] - S[j]).max() <= tol or np.abs(S[i] - S[j][::-1]).max() <= tol:
            out.append((i, j))
    return out


def overlapping_pairs(S, tol=1e-3, step=0.5):
    """Pairs of segments that lie on top of each other over a stretch (not
    only at a point): an interior point of one, away from its ends, lies on
    the other, and the two are parallel."""
    if len(S) < 2:
        return set()
    d = S[:, 1] - S[:, 0]
    L = np.linalg.norm(d, axis=1)
    u = d / np.maximum(L, 1e-12)[:, None]
    n = np.maximum(np.ceil(L / step).astype(int), 1)
    seg = np.repeat(np.arange(len(S)), n + 1)
    t = np.concatenate([np.linspace(0, 1, k + 1) for k in n])
    pts = S[seg, 0] + t[:, None] * d[seg]
    tree = cKDTree(pts)
    interior = (t * L[seg] > 0.05) & ((1 - t) * L[seg] > 0.05)
    found = set()
    for q in np.flatnonzero(interior):
        i = seg[q]
        for s in {int(seg[c]) for c in tree.query_ball_point(pts[q], step)}:
            if s == i or (min(i, s), max(i, s)) in found:
                continue
            if abs(u[i, 0] * u[s, 1] - u[i, 1] * u[s, 0]) > 1e-3:
                continue  # not parallel: they cross at most at a point
            w = pts[q] - S[s, 0]
            along = float(w @ u[s])
            off = abs(w[0] * u[s, 1] - w[1] * u[s, 0])
            if off <= tol and -tol <= along <= L[s] + tol:
                found.add((min(i, s), max(i, s)))
    return found


def pen_up_travel(svg: Svg, start=(0.0, 0.0)):
    """Pen-up travel (px) of the document as drawn: from ``start`` to each
    path's first point from where the previous path ended."""
    pos, total = np.asarray(start, float), 0.0
    for p in svg.paths:
        total += float(np.linalg.norm(p.points[0] - pos))
        pos = p.points[0] if p.closed else p.points[-1]
    return total


def segment_multiset(S, decimals=2):
    """Segments as a sorted list of unordered rounded end point pairs."""
    keys = []
    for a, b in np.round(S, decimals) + 0.0:
        keys.append(tuple(sorted([tuple(a), tuple(b)])))
    return sorted(keys)


# ----------------------------------------------------------------- scenes


@pytest.fixture(scope="module")
def character_model():
    return linegeo.load(BUNDLED)


@pytest.fixture(scope="module")
def character(character_model):
    camera = linegeo.Camera.frame(character_model, size=(800, 600), fov=35)  # what `linegeo draw` uses
    return linegeo.draw(character_model, camera)


def cube_camera(size=(400, 300)):
    return linegeo.Camera.look_at((2.5, -3.2, 1.9), (0, 0, 0), fov=35, size=size)


@pytest.fixture(scope="module")
def cube():
    return linegeo.draw(linegeo.load(meshes.unit_cube()), cube_camera())


@pytest.fixture(scope="module")
def double_cube():
    """Two identical cubes on top of each other, not welded: every line twice."""
    return linegeo.draw(linegeo.load(meshes.doubled(*meshes.unit_cube()), weld=False), cube_camera())


@pytest.fixture(scope="module")
def soup_cube():
    """A cube as triangle soup, not welded: every triangle edge is a boundary,
    and each lies on top of its neighbour's copy."""
    return linegeo.draw(linegeo.load(meshes.soup(*meshes.unit_cube()), weld=False), cube_camera())


@pytest.fixture(scope="module")
def double_character(character_model):
    """The character's welded arrays (no labels) once, and twice over."""
    V, F = character_model.vertices, character_model.faces
    camera = linegeo.Camera.frame(character_model, size=(800, 600), fov=35)
    single = linegeo.draw(linegeo.load((V, F)), camera)
    double = linegeo.draw(linegeo.load(meshes.doubled(V, F), weld=False), camera)
    return single, double


def sphere_drawing(distance=4.0, size=(500, 400), fov=40.0, ortho=None):
    V, F = meshes.icosphere(4)  # unit sphere
    direction = np.array([1.0, -2.0, 0.7])
    eye = distance * direction / np.linalg.norm(direction)
    if ortho is None:
        camera = linegeo.Camera.look_at(eye, (0, 0, 0), fov=fov, size=size)
    else:
        camera = linegeo.Camera.ortho(eye, (0, 0, 0), height=ortho, size=size)
    return linegeo.draw(linegeo.load((V, F)), camera)


# ---------------------------------------------------------- the document


@pytest.mark.parametrize("hidden", HIDDEN)
@pytest.mark.parametrize("mm_per_px", [0.25, 0.1])
def test_character_svg_is_well_formed(character, hidden, mm_per_px):
    text, svg, _ = document(character, hidden=hidden, mm_per_px=mm_per_px)
    assert text.startswith("<?xml")
    # One layer per kind drawn, numbered by kind, hidden ones +10.
    vis = character.visible
    want = {int(k) for k in character.kinds[vis]}
    if hidden != "omit":
        want |= {int(k) + HIDDEN_LAYER for k in character.kinds[~vis]}
    assert set(svg.layers) == want
    assert {1, 3, 4} <= want  # the character has silhouettes, creases and materials
    for layer in svg.layers.values():
        for p in layer.paths:
            assert (p.qi > 0) == layer.hidden
            assert ((p.points >= -1) & (p.points <= np.array(character.camera.size) + 1)).all()


def test_write_svg_writes_what_svg_document_returns(character, tmp_path):
    path = tmp_path / "c.svg"
    report = write_svg(character, path, hidden="dashed")
    text, report2 = svg_document(character, hidden="dashed")
    assert path.read_text(encoding="utf-8") == text
    assert report == report2
    check_report(read_svg(path.read_bytes(), character.camera.size), report)


def test_style_overrides_reach_the_layers(character):
    style = {"crease": {"stroke": "#00ff00", "width": 3.5}, "hidden": {"dash": "2 1"}}
    _, svg, _ = document(character, style=style, hidden="dashed")
    assert svg.layers[3].attrs["stroke"] == "#00ff00"
    assert float(svg.layers[3].attrs["stroke-width"]) == 3.5
    assert svg.layers[23].attrs["stroke-dasharray"] == "2 1"
    assert svg.layers[1].attrs["stroke"] == DEFAULT_STYLE["silhouette"]["stroke"]
    assert DEFAULT_STYLE["crease"]["stroke"] != "#00ff00"  # the default itself is untouched


@pytest.mark.parametrize("kw", [{"hidden": "dotted"}, {"mm_per_px": 0.0}, {"mm_per_px": float("nan")},
                                {"mm_per_px": -1.0}, {"style": {"crayon": {"stroke": "#000"}}},
                                {"join": -1.0}, {"join": float("nan")}],
                         ids=["hidden-dotted", "mm-0", "mm-nan", "mm-negative", "style-key", "join-negative",
                              "join-nan"])
def test_bad_options_raise_linegeo_error(cube, kw):
    with pytest.raises(linegeo.LinegeoError):
        svg_document(cube, **kw)


def test_empty_drawing_is_a_valid_empty_page(tmp_path):
    import vpype

    d = linegeo.draw(linegeo.load(meshes.unit_cube()), cube_camera(), lines=("boundary",))
    assert len(d) == 0  # a closed cube has no boundary
    path = tmp_path / "empty.svg"
    report = write_svg(d, path)
    svg = read_svg(path.read_bytes(), (400, 300))
    assert svg.layers == {} and report.paths == 0
    assert vpype.read_multilayer_svg(str(path), quantization=0.1).is_empty()


# ------------------------------------------------------------------ vpype


@pytest.mark.parametrize("hidden", HIDDEN)
def test_vpype_reads_the_layers_counts_and_lengths(character, tmp_path, hidden):
    import vpype

    mm = 0.25
    W, H = character.camera.size
    path = tmp_path / "c.svg"
    write_svg(character, path, hidden=hidden, mm_per_px=mm)
    svg = read_svg(path.read_bytes(), (W, H), mm)
    doc = vpype.read_multilayer_svg(str(path), quantization=0.1)

    css = 96 / 25.4  # vpype works in CSS pixels: the page is W * mm mm
    assert doc.page_size == pytest.approx((W * mm * css, H * mm * css))
    scale = (W * mm * css) / W  # vpype units per drawing pixel
    assert set(doc.layers) == set(svg.layers)
    for n, lc in doc.layers.items():
        layer = svg.layers[n]
        assert lc.property("vp_name") == layer.label
        assert len(lc) == len(layer.paths)
        assert lc.length() / scale == pytest.approx(layer.length(), rel=1e-5)

    # Against the drawing: visible layers hold the visible lines, hidden
    # layers the hidden ones (1e-3 px rounding per point at most).
    lengths = character.lengths()
    vis_len = sum(doc.layers[n].length() for n in doc.layers if n < HIDDEN_LAYER) / scale
    tol = 2e-3 * len(character.pixels)
    assert vis_len == pytest.approx(lengths[character.visible].sum(), abs=tol)
    hid_len = sum(doc.layers[n].length() for n in doc.layers if n > HIDDEN_LAYER) / scale
    assert hid_len == pytest.approx(0.0 if hidden == "omit" else lengths[~character.visible].sum(), abs=tol)
    # ... per kind, as Drawing.summary() reports them.
    for kind, row in character.summary().items():
        n = int(kind_code(kind))
        got = doc.layers[n].length() / scale if n in doc.layers else 0.0
        assert got == pytest.approx(row["visible_px"], abs=tol)
        if hidden != "omit":
            got = doc.layers[n + HIDDEN_LAYER].length() / scale if n + HIDDEN_LAYER in doc.layers else 0.0
            assert got == pytest.approx(row["hidden_px"], abs=tol)
    # A welded mesh has no line twice, so no piece was cut by de-duplication:
    # one vpype line per drawn piece.
    drawn = character.visible if hidden == "omit" else np.ones(len(character), bool)
    assert sum(len(lc) for lc in doc.layers.values()) == int(drawn.sum())


# ----------------------------------------------------------- rasterised


def ink_mask(png_path):
    from PIL import Image

    img = np.asarray(Image.open(png_path).convert("RGB")).astype(np.int64)
    return img, img.min(axis=2) <= 200


def sample_lines(svg: Svg, layers=None, step=0.25):
    S = svg.segments(layers)
    d = S[:, 1] - S[:, 0]
    n = np.maximum(np.ceil(np.linalg.norm(d, axis=1) / step).astype(int), 1)
    seg = np.repeat(np.arange(len(S)), n + 1)
    t = np.concatenate([np.linspace(0, 1, k + 1) for k in n])
    return S[seg, 0] + t[:, None] * d[seg]


@pytest.mark.parametrize("hidden", HIDDEN)
def test_rendered_ink_lies_on_the_lines(character, tmp_path, hidden):
    """cairosvg renders the page at the camera's size: every inked pixel is
    within 2 px of a line, and (solid lines) nearly every line point has
    ink within 2 px."""
    W, H = character.camera.size
    text, svg, _ = document(character, hidden=hidden)
    png = tmp_path / "c.png"
    svg_to_png(text, png, width=W, height=H)
    img, ink = ink_mask(png)
    assert img.shape == (H, W, 3)
    ys, xs = np.nonzero(ink)
    centres = np.column_stack([xs + 0.5, ys + 0.5])
    assert len(centres) > 1000
    pts = sample_lines(svg)
    dist, _ = cKDTree(pts).query(centres)
    assert dist.max() <= 2.0, f"ink {dist.max():.2f} px from any line at {centres[dist.argmax()]}"
    # The background is white away from the lines.
    assert (img[~ink] >= 200).all()

    # Dashed lines have gaps and thin hidden ones are faint: count on the
    # visible layers.
    solid = [n for n in svg.layers if n < 10]
    line_pts = sample_lines(svg, solid)
    near, _ = cKDTree(centres).query(line_pts, distance_upper_bound=2.0)
    inked = np.isfinite(near).mean()
    assert inked >= 0.99, f"only {inked:.1%} of the line points have ink within 2 px"


def test_rendered_layers_have_their_colours(character, tmp_path):
    """Where a visible layer's line is alone (4 px from other layers), the
    darkest pixel near it is nearest in colour to that layer's stroke."""
    W, H = character.camera.size
    text, svg, _ = document(character)
    png = tmp_path / "c.png"
    svg_to_png(text, png, width=W, height=H)
    img, _ = ink_mask(png)
    palette = {n: np.array([int(svg.layers[n].attrs["stroke"][i:i + 2], 16) for i in (1, 3, 5)])
               for n in svg.layers}
    assert len({tuple(c) for c in palette.values()}) == len(palette) > 1
    for n in svg.layers:
        mine = sample_lines(svg, [n], step=1.0)
        others = sample_lines(svg, [m for m in svg.layers if m != n], step=0.25)
        far, _ = cKDTree(others).query(mine)
        mine = mine[far > 4.0]
        assert len(mine) > 20
        hits = 0
        for x, y in mine:
            i0, j0 = int(y), int(x)
            win = img[max(i0 - 1, 0):i0 + 2, max(j0 - 1, 0):j0 + 2].reshape(-1, 3)
            c = win[win.sum(axis=1).argmin()]
            # Compare the tint, not the darkness: the pixel is white mixed
            # with the stroke colour at some coverage a.
            resid = {}
            for m, col in palette.items():
                ink = 255.0 - col
                a = float(np.clip((255.0 - c) @ ink / max(ink @ ink, 1.0), 0.0, 1.0))
                resid[m] = np.abs(255.0 - a * ink - c).sum()
            best = min(resid, key=resid.get)
            hits += best == n
        assert hits >= 0.9 * len(mine), f"layer {n}: {hits}/{len(mine)} samples in its colour"


# ----------------------------------------------------------------- sphere


@pytest.mark.parametrize("distance", [3.0, 6.0])
def test_sphere_silhouette_is_one_closed_circle_of_the_analytic_radius(distance, tmp_path):
    import vpype

    d = sphere_drawing(distance)
    cam = d.camera
    W, H = cam.size
    path = tmp_path / "sphere.svg"
    write_svg(d, path, hidden="dashed")
    svg = read_svg(path.read_bytes(), (W, H))
    assert list(svg.layers) == [1]  # a convex body: its contour is all visible, no other lines
    (p,) = svg.layers[1].paths
    assert p.closed and p.kind == "silhouette" and p.qi == 0
    assert 'Z"' in path.read_text()
    # The image of a sphere of radius r seen from distance d is a circle of
    # radius f tan(asin(r / d)) about the image centre (the centre is looked at).
    R = cam.focal * math.tan(math.asin(1.0 / distance))
    rel = p.points - [W / 2, H / 2]
    rad = np.linalg.norm(rel, axis=1)
    assert np.abs(rad - R).max() <= 1.0, (R, rad.min(), rad.max())
    assert rad.max() <= R + 1e-3  # inscribed mesh: never outside the true outline
    # It goes round once, in small steps.
    ang = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    cross = rel[-1, 0] * rel[0, 1] - rel[-1, 1] * rel[0, 0]
    turn = ang[-1] - ang[0] + math.atan2(cross, rel[-1] @ rel[0])
    assert abs(abs(turn) - 2 * math.pi) < 1e-6
    steps = np.linalg.norm(np.diff(np.vstack([p.points, p.points[:1]]), axis=0), axis=1)
    assert steps.max() < 0.1 * R
    # vpype sees one closed line.
    doc = vpype.read_multilayer_svg(str(path), quantization=0.1)
    (line,) = doc.layers[1].lines
    assert line[0] == line[-1] and len(line) == len(p.points) + 1


def test_ortho_sphere_silhouette_radius():
    d = sphere_drawing(5.0, size=(400, 400), ortho=3.0)
    _, svg, _ = document(d)
    (p,) = svg.layers[1].paths
    assert p.closed
    rad = np.linalg.norm(p.points - [200, 200], axis=1)
    R = 1.0 * 400 / 3.0  # r * H / view height
    assert np.abs(rad - R).max() <= 1.0 and rad.max() <= R + 1e-3


# ------------------------------------------------------------ hidden lines


@pytest.mark.parametrize("hidden", HIDDEN)
def test_hidden_lines_only_in_their_own_layers(character, hidden):
    _, svg, _ = document(character, hidden=hidden)
    for n, layer in svg.layers.items():
        if n < 10:
            assert 1 <= n <= 5 and not layer.hidden
            assert all(p.qi == 0 for p in layer.paths), layer.label
            assert "stroke-dasharray" not in layer.attrs
        else:
            assert 21 <= n <= 25 and layer.hidden and hidden != "omit"
            assert all(p.qi > 0 for p in layer.paths), layer.label
            visible_twin = svg.layers.get(n - 10)
            if hidden == "dashed":
                assert layer.attrs.get("stroke-dasharray"), layer.label
            else:
                assert "stroke-dasharray" not in layer.attrs
                w = float(layer.attrs["stroke-width"])
                assert w < float(DEFAULT_STYLE[layer.kind]["width"])
                if visible_twin is not None:
                    assert w < float(visible_twin.attrs["stroke-width"])
    hidden_layers = [n for n in svg.layers if n > 10]
    if hidden == "omit":
        assert not hidden_layers
    else:
        assert set(hidden_layers) == {int(k) + HIDDEN_LAYER for k in character.kinds[~character.visible]}
        # The path's QI is that of the piece it was drawn from.
        segs, piece = drawing_segments(character)
        for p in svg.paths:
            j = match_segments(p.segments(), segs)
            assert (j >= 0).all()
            assert set(character.qi[piece[j]]) == {p.qi}


# ------------------------------------------------------------ plotter care


def assert_nothing_drawn_twice(svg: Svg):
    S = svg.segments()
    assert not duplicate_pairs(S), f"{len(duplicate_pairs(S))} segments drawn twice"
    ov = overlapping_pairs(S)
    assert not ov, f"{len(ov)} pairs of segments overlap, e.g. {[S[i].tolist() for i in next(iter(ov))]}"
    lengths = np.linalg.norm(S[:, 1] - S[:, 0], axis=1)
    assert lengths.min() > 0, "a zero-length segment"


@pytest.mark.parametrize("hidden", HIDDEN)
@pytest.mark.parametrize("join", [None, 0.01])
@pytest.mark.parametrize("scene", ["character", "cube", "double_cube", "soup_cube"])
def test_no_segment_drawn_twice(request, scene, hidden, join):
    d = request.getfixturevalue(scene)
    _, svg, report = document(d, hidden=hidden, join=join)
    assert svg.paths
    assert_nothing_drawn_twice(svg)
    if scene in ("double_cube", "soup_cube") and hidden != "omit":
        assert report.duplicates_removed > 0  # there were duplicates to remove


@pytest.mark.parametrize("hidden", HIDDEN)
def test_duplicated_geometry_draws_like_the_single_copy(cube, double_cube, hidden):
    """Two coincident cubes make the drawing of one cube, layer for layer."""
    _, one, _ = document(cube, hidden=hidden)
    _, two, _ = document(double_cube, hidden=hidden)
    assert set(one.layers) == set(two.layers)
    for n in one.layers:
        assert segment_multiset(two.segments([n])) == segment_multiset(one.segments([n])), n


@pytest.mark.parametrize("hidden", ["omit", "dashed"])
def test_duplicated_character_draws_like_the_single_copy(double_character, hidden):
    single, double = double_character
    _, one, _ = document(single, hidden=hidden)
    _, two, _ = document(double, hidden=hidden)
    assert_nothing_drawn_twice(two)
    if hidden == "omit":  # what is visible is the same
        for n in set(one.layers) | set(two.layers):
            assert segment_multiset(two.segments([n])) == segment_multiset(one.segments([n])), n
    # And all of the lines are there, once each, whatever their layer.
    assert segment_multiset(two.segments()) == segment_multiset(one.segments())


def test_soup_draws_every_triangle_edge_once(soup_cube):
    """Triangle soup: every triangle edge of the cube (12 sides and 6
    diagonals) is one boundary line, drawn once in full."""
    _, svg, _ = document(soup_cube, hidden="dashed")
    V, F = meshes.unit_cube()
    px, _ = soup_cube.camera.project(V)
    edges = {tuple(sorted((int(f[i]), int(f[(i + 1) % 3])))) for f in F for i in range(3)}
    assert len(edges) == 18
    assert abs(svg.length() - sum(np.linalg.norm(px[a] - px[b]) for a, b in edges)) < 0.05
    assert_nothing_drawn_twice(svg)


@pytest.mark.parametrize("scene", ["character", "cube"])
@pytest.mark.parametrize("hidden", ["omit", "dashed"])
def test_join_merges_paths_that_meet_end_to_end(request, scene, hidden):
    d = request.getfixturevalue(scene)
    _, plain, r0 = document(d, hidden=hidden)
    _, joined, r1 = document(d, hidden=hidden, join=0.01)
    assert r0.joined == 0
    assert r1.joined > 0
    assert len(joined.paths) == len(plain.paths) - r1.joined
    assert set(joined.layers) == set(plain.layers)
    for n in plain.layers:  # the same segments, layer by layer, up to the snapped ends
        a, b = joined.segments([n]), plain.segments([n])
        assert len(a) == len(b)
        j = match_segments(a, b, tol=0.01 + 2e-3)
        assert (j >= 0).all() and len(np.unique(j)) == len(b)
        # (ends are snapped together within the join tolerance)
        assert joined.layers[n].length() == pytest.approx(plain.layers[n].length(), abs=0.01 * r1.joined + 1e-6)
    # Joining went as far as it could: no two open paths of a layer with the
    # same QI still meet (paths of different QI stay apart, so data-qi is true).
    for layer in joined.layers.values():
        ends = [(p.points[0], p.points[-1], p.qi) for p in layer.paths if not p.closed]
        for i in range(len(ends)):
            for j in range(i + 1, len(ends)):
                if ends[i][2] != ends[j][2]:
                    continue
                gaps = [np.linalg.norm(a - b) for a in ends[i][:2] for b in ends[j][:2]]
                assert min(gaps) > 0.01, layer.label


def test_join_closes_a_loop_it_completes(cube):
    """The cube's outline is six silhouette edges, a hexagon; joined end to
    end it is a closed loop and should be written as one closed path (Z),
    like every other closed loop."""
    _, plain, _ = document(cube)
    assert len(plain.layers[1].paths) == 6
    _, joined, _ = document(cube, join=0.01)
    (p,) = joined.layers[1].paths
    assert p.closed, "the joined outline ends where it starts but is not closed with Z"
    assert len(p.points) == 6  # the first point is not repeated


def test_join_keeps_each_paths_qi(character):
    """With ``join``, a path keeps the QI of the pieces it is made of (the
    smallest, where pieces of several QIs were joined); paths that were not
    joined with anything keep their own."""
    segs, piece = drawing_segments(character)
    _, svg, _ = document(character, hidden="dashed", join=0.01)
    wrong = []
    for p in svg.paths:
        j = match_segments(p.segments(), segs, tol=0.01 + 2e-3)  # joined ends snap within 0.01 px
        assert (j >= 0).all()
        want = int(character.qi[piece[j]].min())
        if p.qi != want:
            wrong.append((p.layer, p.qi, want))
    assert not wrong, f"{len(wrong)} paths with a wrong data-qi (layer, written, true): {wrong[:5]}"


@pytest.mark.parametrize("hidden", ["omit", "dashed"])
def test_order_cuts_pen_up_travel_and_keeps_the_segments(character, hidden):
    _, ordered, r = document(character, hidden=hidden, order=True)
    _, plain, _ = document(character, hidden=hidden, order=False)
    assert r.penup_after <= r.penup_before
    # The report's travel is the travel of the document as written.
    assert pen_up_travel(ordered) == pytest.approx(r.penup_after, abs=0.01 * len(ordered.paths))
    assert pen_up_travel(ordered) < pen_up_travel(plain)
    assert list(ordered.layers) == list(plain.layers)  # layers stay in their order
    for n in plain.layers:
        assert segment_multiset(ordered.segments([n])) == segment_multiset(plain.segments([n]))
        assert sorted(p.closed for p in ordered.layers[n].paths) == sorted(p.closed for p in plain.layers[n].paths)


@pytest.mark.parametrize("scene", ["sphere", "torus"])
def test_closed_loops_are_closed_paths(scene):
    """Every closed piece is written as one closed path (``Z``) of the same
    points, first point not repeated; every ``Z`` path is such a piece."""
    if scene == "sphere":
        d = sphere_drawing(4.0)
    else:
        V, F = meshes.torus(1.0, 0.35, 32, 16)
        cam = linegeo.Camera.look_at((0.3, -1.0, 3.2), (0, 0, 0), fov=40, size=(500, 400))
        d = linegeo.draw(linegeo.load((V, F)), cam, smooth=True)
    closed = np.flatnonzero(d.closed & d.visible)
    assert len(closed) >= 1
    _, svg, _ = document(d)
    segs, piece = drawing_segments(d)
    z_paths = [p for p in svg.paths if p.closed]
    assert len(z_paths) == len(closed)
    for p in svg.paths:
        j = match_segments(p.segments(), segs, tol=0.01 + 2e-3)  # joined ends snap within 0.01 px
        assert (j >= 0).all()
        pieces = set(piece[j])
        if p.closed:
            (i,) = pieces
            assert d.closed[i]
            assert len(p.points) == d.offsets[i + 1] - d.offsets[i]
            assert np.abs(p.points[0] - p.points[-1]).max() > 1e-6
        else:
            assert not any(d.closed[i] for i in pieces)


@pytest.mark.parametrize("n", [10, 37])
def test_lines_partly_behind_the_camera_keep_their_part_in_front(n):
    """A floor that runs under and behind the camera: its boundary loop has
    points behind the eye, but its far edge is plainly in view and must be
    drawn (only what cannot be projected may be left out)."""
    V, F = meshes.floor_grid(5.0, n)
    cam = linegeo.Camera.look_at((0, -4, 1), (0, 0, 0), fov=50, size=(400, 300))
    d = linegeo.draw(linegeo.load((V, F)), cam)
    far = np.column_stack([np.linspace(-5, 5, n + 1), np.full(n + 1, 5.0), np.zeros(n + 1)])
    px, z = cam.project(far)
    assert (z > 0).all() and (px >= 0).all() and (px[:, 0] <= 400).all() and (px[:, 1] <= 300).all()
    _, svg, _ = document(d)
    far_segs = np.stack([px[:-1], px[1:]], axis=1)
    got = match_segments(far_segs, svg.segments())
    assert (got >= 0).all(), f"{(got < 0).sum()} of the {n} segments of the far edge are missing from the SVG"
    # In general: every visible segment in front of the eye is drawn.
    segs, piece = drawing_segments(d, d.visible)
    front = np.isfinite(segs).all(axis=(1, 2)) & (np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1) > 0.01)
    assert front.sum() >= n
    got = match_segments(segs[front], svg.segments())
    assert (got >= 0).all(), f"{(got < 0).sum()} of {front.sum()} visible segments in front of the eye are missing"


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 300), st.integers(0, 2**40), st.sampled_from([3, 1000, 2**33]))
def test_first_of_each_is_numpy_unique(n, seed, span):
    """The packed-key dedupe finds the same first rows as np.unique(axis=0),
    also past 32-bit coordinates (where it falls back)."""
    from linegeo.svg import _first_of_each

    rng = np.random.default_rng(seed)
    lo, hi = rng.integers(-span, span, (n, 2)), rng.integers(-span, span, (n, 2))
    dup = rng.integers(0, n, n // 2)
    lo[: len(dup)], hi[: len(dup)] = lo[dup], hi[dup]
    want = np.unique(np.column_stack([lo, hi]), axis=0, return_index=True)[1]
    np.testing.assert_array_equal(np.sort(_first_of_each(lo, hi)), np.sort(want))


_NEAR_TIES = st.integers(-10**7, 10**7).map(lambda k: (k + 0.5) / 1000)  # halves, as close as doubles get


@settings(max_examples=200, deadline=None)
@given(st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64), _NEAR_TIES,
                          st.floats(-2e6, 2e6), st.floats(-1e-3, 1e-3)), min_size=2, max_size=40),
       st.booleans(), st.integers(0, 70))
def test_path_elements_write_numbers_as_printf_does(values, closed, qi):
    """The path elements' numbers are exactly Python's (printf's) "%.3f",
    for any double: ties of the exact binary value, "-0.000", huge values,
    NaN and infinities; the element around them as the SVG writer makes it."""
    from linegeo import _kernels

    xy = np.array(values[: len(values) // 2 * 2], np.float64).reshape(-1, 2)
    ids = np.arange(len(xy))[::-1].copy()
    text = _kernels.path_elements(xy, ids, np.array([0, len(ids)]), np.array([closed]), np.array([qi]), '<p q="')
    data = " L".join(f"{x:.3f} {y:.3f}" for x, y in xy[ids])
    assert text == f'<p q="{qi}" d="M{data}{" Z" if closed else ""}"/>'
