"""Visibility of ``draw``: the dense oracle protocol, structure invariants
of ``Drawing`` (hypothesis), ``occluder_count`` on analytic scenes, and bad
input.

The oracle (``oracle.py``) samples every drawn segment every half pixel
and casts a ray per sample; ``draw`` casts one ray per piece.  The
protocol views every mesh from the 26 directions of the 3 x 3 x 3 grid,
perspective and orthographic, each direction nudged by a fixed generic
vector (tilt 0.05): exactly axis-aligned views of axis-aligned parts put
lines exactly on top of occluding contours in the image (for instance the
two spheres of the union seen along the line of their centres, or a cube's
far edges behind its near ones), where visibility is undefined and the
oracle disagrees with any answer on about half of such a line.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import linegeo
from linegeo import Camera, Kind, LinegeoError
from linegeo.rays import MAX_HITS, occluder_count

import meshes
import oracle

SIZE = (320, 240)


def _character():
    from pathlib import Path

    return linegeo.load(Path(__file__).resolve().parent.parent / "data" / "character.obj")


def centre(model):
    return 0.5 * (model.vertices.min(axis=0) + model.vertices.max(axis=0))


# mesh name -> (model builder, camera distance)
PROTOCOL = {
    "torus": (lambda: linegeo.load(meshes.torus()), 4.0),
    "two spheres": (lambda: linegeo.load(meshes.two_spheres()), 5.0),
    "holed cube": (lambda: linegeo.load(meshes.holed_cube(segments=48)), 6.0),
    "character": (_character, 6.0),
}

_MODELS = {}


def model_of(name):
    if name not in _MODELS:
        _MODELS[name] = PROTOCOL[name][0]()
    return _MODELS[name]


def run_protocol(name, smooth, max_qi=None):
    model = model_of(name)
    fraction, (worst, worst_view), rows = oracle.protocol(model, PROTOCOL[name][1], centre(model), smooth=smooth,
                                                          size=SIZE, max_qi=max_qi)
    hidden = sum(float(v.weight[v.drawn_qi > 0].sum()) for _, v in rows)
    total = sum(v.total_px for _, v in rows)
    return fraction, worst, worst_view, hidden / total, rows


@pytest.mark.parametrize("name", list(PROTOCOL))
def test_oracle_protocol_mesh_contours(name):
    """draw() with the default lines and mesh contours: at most 0.1% of the
    total drawn length (all 52 views) disagrees with the dense oracle.
    Measured: 0 on all four meshes (an earlier linegeo, which cut at every
    image crossing and used image parameters as 3D ones: 0 on the first
    three, 7e-6 of the total and 3e-4 of the worst view on the character)."""
    fraction, worst, worst_view, hidden, rows = run_protocol(name, smooth=False)
    assert len(rows) == 52
    assert 0.05 < hidden < 0.7, hidden  # the views do hide lines: the test is not trivial
    assert fraction <= 1e-3, f"{name}: {fraction:.3%} of the length disagrees; worst view {worst:.3%} ({worst_view})"


@pytest.mark.parametrize("name", list(PROTOCOL))
def test_oracle_protocol_visible_or_hidden(name):
    """max_qi=1, as ``linegeo draw`` asks when hidden lines are left out:
    on a closed mesh its rays meet only the faces they can leave a solid
    through (``rays.exit_faces``), and edges known hidden get no ray
    (``test_edges_known_hidden_are_hidden``).  The oracle, which counts
    every face, still agrees on all but 0.1% of the length (mesh contours).
    Measured: 0 on the first three meshes; 0.0028% on the character, 6
    samples on valley contours, where an exact float64 ray test agrees with
    draw (hidden) and the oracle's float32 rays miss an exit a hair away."""
    from linegeo.rays import exit_faces

    model = model_of(name)
    assert exit_faces(model, oracle.cameras(PROTOCOL[name][1], centre(model))[0]) is not None  # all closed
    fraction, worst, worst_view, hidden, rows = run_protocol(name, smooth=False, max_qi=1)
    assert 0.05 < hidden < 0.7, hidden
    assert fraction <= 1e-3, f"{name}: {fraction:.3%} of the length disagrees; worst view {worst:.3%} ({worst_view})"
    wrong = [(label, v, r) for label, v in rows for r in np.flatnonzero(v.wrong)]
    assert len(wrong) <= 100
    for ortho in (False, True):  # every disagreement is the oracle's: the exact test sides with draw
        for i, cam in enumerate(oracle.cameras(PROTOCOL[name][1], centre(model), ortho, SIZE)):
            label = f"{'ortho' if ortho else 'persp'} #{i}"
            rows_here = [r for lab, _, r in wrong if lab.startswith(label + " ")]
            if not rows_here:
                continue
            d = linegeo.draw(model, cam, max_qi=1)
            P, first, piece, _ = oracle.samples(d)
            for r in rows_here:
                ray = cam.eye - P[r] if cam.perspective else -cam.forward
                assert oracle.crosses_exactly(model, P[r], ray / np.linalg.norm(ray), d.exclude[first[r]]) == \
                    (d.qi[piece[r]] > 0), (label, r)


@pytest.mark.parametrize("name", list(PROTOCOL))
def test_oracle_protocol_smooth_contours(name):
    """smooth=True: interpolated contours run through faces that may face
    away from the eye, so they are not consistent with the mesh the rays
    meet, and near the contour's ends and cusps the oracle and the one ray
    per piece can disagree.  Measured (total / worst view): torus 0.04% /
    0.37%, union 0.07% / 0.26%, holed cube 0.06% / 0.26%, character 0.21% /
    0.96%; the bounds (0.5% of the total, 2% of any view) are about twice
    the worst measured figures.

    Regression caught: once classify() kept only the image crossings where
    the occluding line is nearer than the line (``zb < za``), the figures
    became 0.44% / 16.5%, 2.1% / 10.8%, 0.97% / 1.8%, 2.9% / 5.6%: a smooth
    contour lies off the mesh sheet that hides it (inside faces that may
    face away, its rays ignoring hits within ``min_dist``), so its QI
    changes where it crosses a mesh contour lying 1 to 3 edge lengths
    *behind* it, and those cuts were dropped.  Keeping crossings with
    ``zb < za + min_dist`` restores the figures above."""
    fraction, worst, worst_view, hidden, rows = run_protocol(name, smooth=True)
    assert hidden > 0.05
    assert fraction <= 5e-3, f"{name}: {fraction:.3%} disagrees; worst view {worst:.3%} ({worst_view})"
    assert worst <= 2e-2, f"{name}: worst view {worst:.3%} ({worst_view}); total {fraction:.3%}"


def test_tilt_matters_for_the_union_of_two_spheres():
    """Why the protocol tilts its cameras: seen exactly along the line of
    the centres (orthographic), the far sphere's contour lies exactly on
    the near sphere's in the image and visibility is a coin toss; the
    oracle then disagrees on a large share of that view.  Tilted, it
    agrees."""
    model = model_of("two spheres")
    c = centre(model)
    straight = Camera.ortho(c + (-5.0, 0, 0), c, (0, 0, 1), height=5.0, size=SIZE)
    v = np.array([-1.0, 0, 0]) + 0.05 * oracle.NUDGE
    tilted = Camera.ortho(c + 5 * v / np.linalg.norm(v), c, (0, 0, 1), height=5.0, size=SIZE)
    assert oracle.disagreement(model, linegeo.draw(model, straight)).fraction > 0.02
    assert oracle.disagreement(model, linegeo.draw(model, tilted)).fraction <= 1e-3


@pytest.mark.parametrize("lines", [("crease",), ("boundary", "crease")])
def test_lines_without_silhouettes_are_still_hidden_by_contours(lines):
    """Contours occlude whether or not they are drawn: creases alone, seen
    from the protocol's views of the holed cube, agree with the oracle."""
    model = model_of("holed cube")
    wrong = total = hidden = 0.0
    for cam in oracle.cameras(6.0)[::3] + oracle.cameras(6.0, ortho=True)[1::3]:
        d = linegeo.draw(model, cam, lines=lines)
        assert set(d.kinds.tolist()) <= {int(Kind.CREASE), int(Kind.BOUNDARY)}
        v = oracle.disagreement(model, d)
        wrong, total = wrong + v.wrong_px, total + v.total_px
        hidden += float(v.weight[v.drawn_qi > 0].sum())
    assert hidden > 0.1 * total
    assert wrong <= 1e-3 * total, wrong / total


# ------------------------------------------------------------ the oracle itself


def test_oracle_catches_wrong_visibility():
    """The oracle can fail: with every piece's visibility inverted, it
    disagrees everywhere it agreed; with every hidden piece marked visible,
    it disagrees on (about) the hidden share of the length."""
    model = model_of("torus")
    el = math.radians(35)
    cam = Camera.look_at((5 * math.cos(el), 0.3, 5 * math.sin(el)), (0, 0, 0), fov=40.0, size=SIZE)
    d = linegeo.draw(model, cam)
    good = oracle.disagreement(model, d)
    assert good.fraction <= 1e-3
    inverted = dataclasses.replace(d, qi=np.where(d.qi == 0, 1, 0))
    assert oracle.disagreement(model, inverted).fraction == pytest.approx(1 - good.fraction, abs=1e-12)
    lengths = d.lengths()
    hidden_share = lengths[d.qi > 0].sum() / lengths.sum()
    assert hidden_share > 0.05
    all_visible = dataclasses.replace(d, qi=np.zeros_like(d.qi))
    assert oracle.disagreement(model, all_visible).fraction == pytest.approx(hidden_share, abs=good.fraction + 1e-9)


def test_oracle_samples_cover_the_drawing():
    """Samples every half pixel at most; their weights add up to the drawn
    pixel length; each sample lies on its piece's segment."""
    model = model_of("holed cube")
    cam = oracle.cameras(6.0)[3]
    d = linegeo.draw(model, cam)
    P, first, piece, w = oracle.samples(d, spacing=0.5)
    assert w.sum() == pytest.approx(d.lengths().sum(), rel=1e-12)
    assert w.max() <= 0.5 + 1e-12
    assert np.all(np.searchsorted(d.offsets, first, side="right") - 1 == piece)
    px, _ = cam.project(P)
    nxt = np.where(first + 1 < d.offsets[piece + 1], first + 1, d.offsets[piece])  # closed pieces wrap
    a, b = d.pixels[first], d.pixels[nxt]
    cross = (b - a)[:, 0] * (px - a)[:, 1] - (b - a)[:, 1] * (px - a)[:, 0]
    assert np.abs(cross).max() <= 1e-6 * max(1.0, np.abs(b - a).max()) ** 2


def test_protocol_cameras():
    cams = oracle.cameras(4.0, target=(1.0, 2.0, 3.0))
    assert len(cams) == 26
    dirs = np.array([(c.eye - [1.0, 2.0, 3.0]) / 4.0 for c in cams])
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=1), 1.0)
    assert len({tuple(np.round(d, 9)) for d in dirs}) == 26
    # tilted: no direction is axis aligned, and every one is 0.05 NUDGE off a grid point
    assert np.all(np.abs(dirs) > 1e-3)
    for c in cams:
        px, _ = c.project([[1.0, 2.0, 3.0]])
        np.testing.assert_allclose(px[0], [SIZE[0] / 2, SIZE[1] / 2], atol=1e-9)


# ------------------------------------------------------------ occluder_count


def test_occluder_count_counts_surfaces_on_the_way_to_the_eye():
    """A unit sphere between a point and the eye is crossed twice; two
    nested spheres four times; the point's own faces and hits nearer than
    min_dist do not count."""
    V, F = meshes.icosphere(3)
    model = linegeo.load((V, F))
    nested = linegeo.load((np.vstack([V, 0.5 * V]), np.vstack([F, F[:, ::-1] + len(V)])))
    for cam in (Camera.look_at((0.01, 0.02, 5.0), (0, 0, 0), (0, 1, 0)),
                Camera.ortho((0.01, 0.02, 5.0), (0, 0, 0), (0, 1, 0))):
        pts = np.array([[0.0, 0.0, -3.0], [0.0, 0.0, 3.0], [2.0, 0.0, -3.0], [0.1, 0.05, 0.0]])
        none = np.full((len(pts), 1), -1)
        np.testing.assert_array_equal(occluder_count(model, cam, pts, none), [2, 0, 0, 1])
        np.testing.assert_array_equal(occluder_count(nested, cam, pts, none), [4, 0, 0, 2])
        # a point on the far side, on a face: its own face excluded, the front one counts
        f = int(np.argmin(model.face_normals[:, 2]))  # the face facing -z most
        p = model.vertices[model.faces[f]].mean(axis=0)
        assert occluder_count(model, cam, p[None], np.array([[f]]))[0] == 1
        # min_dist beyond the front surface: nothing counts
        assert occluder_count(model, cam, p[None], np.array([[f]]), min_dist=np.array([3.0]))[0] == 0


def test_occluder_count_behind_a_perspective_eye_is_max_hits():
    """Documented: "Points behind a perspective eye get MAX_HITS" (as they
    do for an orthographic camera, behind the plane of the eye).

    (Found with an earlier linegeo, where for a perspective camera the
    distance to travel was |eye - p|, always positive, so a point behind the
    eye was never flagged: its ray ran forwards to the eye, meeting
    nothing, QI 0.)"""
    model = linegeo.load(meshes.unit_cube())
    pts = np.array([[0.0, -8.0, 0.0], [0.2, -9.0, 0.1]])
    none = np.full((2, 1), -1)
    ortho = Camera.ortho((0, -5, 0), (0, 0, 0))
    np.testing.assert_array_equal(occluder_count(model, ortho, pts, none), [MAX_HITS, MAX_HITS])
    persp = Camera.look_at((0, -5, 0), (0, 0, 0))
    np.testing.assert_array_equal(occluder_count(model, persp, pts, none), [MAX_HITS, MAX_HITS])


def test_lines_behind_a_perspective_eye_are_not_drawn_visible():
    """An eye inside a cube, looking along +x: the crease edges behind the
    eye cannot be visible, and the summary's visible length is a number;
    the pieces still cover the 12 unit edges.

    (Found with an earlier linegeo: the edges behind the eye came out with
    QI 0, see the previous test, and NaN pixels, so
    summary()["crease"]["visible_px"] was NaN.)"""
    model = linegeo.load(meshes.unit_cube())
    cam = Camera.look_at((0.1, 0.05, 0.02), (1, 0, 0), size=SIZE)
    d = linegeo.draw(model, cam)
    assert d.lengths(pixels=False).sum() == pytest.approx(12.0, rel=1e-12)
    assert np.all(d.kinds == Kind.CREASE)
    behind = np.add.reduceat((d.depth <= 0).astype(int), d.offsets[:-1]) > 0
    assert behind.any()
    assert not np.any(d.visible & behind), f"{int(np.sum(d.visible & behind))} visible pieces behind the eye"
    assert all(math.isfinite(row["visible_px"]) for row in d.summary().values())


# ------------------------------------------------------------ Drawing invariants


def expected_lengths(model, cam, smooth):
    """3D length per kind of the lines draw should draw, from the public
    building blocks: silhouette_edges (or smooth_contours) and
    feature_edges, each edge once with the priority kind."""
    sil = linegeo.silhouette_edges(model, cam, boundary=False)
    fe = linegeo.feature_edges(model, 30.0, kinds=("boundary", "crease", "material"))
    kind = {}
    for eid, k in zip(fe.edge_ids.tolist(), fe.kinds.tolist()):
        kind[eid] = k
    if not smooth:
        for eid in sil.edge_ids.tolist():
            kind[eid] = int(Kind.SILHOUETTE)
    ids = np.array(sorted(kind), np.int64)
    kinds = np.array([kind[i] for i in ids.tolist()], np.int8)
    out = {}
    if len(ids):
        lines = linegeo.chain(model.edges[ids], model.vertices, kinds)
        for k in np.unique(lines.kinds):
            out[int(k)] = float(lines.lengths()[lines.kinds == k].sum())
    if smooth:
        sc = linegeo.smooth_contours(model, cam)
        if len(sc):
            out[int(Kind.SILHOUETTE)] = float(sc.lengths().sum())
    return out


def check_drawing(model, cam, d, smooth):
    L = len(d)
    counts = d.counts()
    assert d.offsets[0] == 0 and d.offsets[-1] == len(d.points) and np.all(counts >= 2)
    assert len(d.kinds) == len(d.qi) == len(d.closed) == len(d.chain) == L
    assert d.exclude.shape == (len(d.points), 4) and d.min_dist.shape == (len(d.points),)
    assert np.all(d.qi >= 0)
    px, z = cam.project(d.points)
    np.testing.assert_allclose(d.pixels, px, rtol=0, atol=1e-9)
    np.testing.assert_allclose(d.depth, z, rtol=0, atol=1e-12)
    # pieces of a chain are consecutive, join end to start, change QI at
    # each join; a closed piece is a whole chain
    if L:
        starts = np.flatnonzero(np.r_[True, d.chain[1:] != d.chain[:-1]])
        assert len(np.unique(d.chain)) == len(starts), "pieces of a chain are not consecutive"
        same = d.chain[1:] == d.chain[:-1]
        for i in np.flatnonzero(same):
            np.testing.assert_allclose(d.points[d.offsets[i + 1] - 1], d.points[d.offsets[i + 1]], atol=1e-12)
            assert d.qi[i] != d.qi[i + 1]
            assert d.kinds[i] == d.kinds[i + 1]
        pieces_per_chain = np.bincount(d.chain)[d.chain]
        assert np.all(pieces_per_chain[d.closed] == 1)
    # the drawn length per kind is that of the lines drawn
    got = {}
    length3 = d.lengths(pixels=False)
    for k in np.unique(d.kinds):
        got[int(k)] = float(length3[d.kinds == k].sum())
    want = expected_lengths(model, cam, smooth)
    assert got.keys() == want.keys()
    for k in want:
        assert got[k] == pytest.approx(want[k], rel=1e-9), Kind(k).label
    # visible + hidden = total (pixels)
    total = d.lengths()
    for label, row in d.summary().items():
        sel = d.kinds == Kind[label.upper()]
        assert row["visible_px"] + row["hidden_px"] == pytest.approx(total[sel].sum(), rel=1e-12)
        assert row["pieces"] == sel.sum()
        assert row["visible_px"] == pytest.approx(total[sel & (d.qi == 0)].sum(), rel=1e-12)
    # every segment lies on the faces it excludes (mesh lines: on their edge)
    seg, piece = d.polylines().segments()
    for col in range(2):
        f = d.exclude[seg[:, 0], col]
        ok = f >= 0
        if smooth:
            ok &= d.kinds[piece] != Kind.SILHOUETTE
        n = model.face_normals[f[ok]]
        p0 = model.vertices[model.faces[f[ok], 0]]
        for end in (0, 1):
            off = np.einsum("ij,ij->i", n, d.points[seg[ok, end]] - p0)
            assert np.abs(off).max(initial=0.0) <= 1e-9 * model.scale


INVARIANT_MODELS = ["holed cube", "character", "torus"]


@given(name=st.sampled_from(INVARIANT_MODELS),
       direction=st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 3),
       dist=st.floats(1.2, 3.0), ortho=st.booleans(), smooth=st.booleans(), fov=st.floats(15.0, 90.0))
def test_property_drawing_structure(name, direction, dist, ortho, smooth, fov):
    """Random cameras outside the model: pieces of a chain are
    consecutive and continuous; every piece has two points or more; a
    closed piece is a whole chain of one QI; pixels and depth are
    camera.project(points); QI >= 0; the drawn 3D length per kind equals
    that of the chained lines; visible + hidden = total."""
    model = model_of(name)
    v = np.array(direction)
    if np.linalg.norm(v) < 1e-3:
        v = np.array([0.2, -0.7, 0.4])
    v /= np.linalg.norm(v)
    c = centre(model)
    eye = c + dist * model.scale * v
    up = (0, 0, 1) if abs(v[2]) < 0.95 else (0, 1, 0)
    cam = (Camera.ortho(eye, c, up, height=model.scale, size=SIZE) if ortho
           else Camera.look_at(eye, c, up, fov=fov, size=SIZE))
    d = linegeo.draw(model, cam, smooth=smooth)
    assert len(d) > 0
    check_drawing(model, cam, d, smooth)


def _reference_pieces(off, closed, P, z, zn, cut, ia, t, camera):
    """``_kernels.pieces`` written out chain by chain, from its definition."""
    out = {k: [] for k in ("pc", "npts", "mseg", "X", "P3", "si", "ties")}
    start = 0
    for l in range(len(off) - 1):
        p0, n = int(off[l]), int(off[l + 1] - off[l])
        ns = max(n - 1 + int(closed[l]), 0)
        s0, s1 = start, start + ns
        start = s1
        if ns == 0:
            continue

        def ends(q):  # point ids of the chain's local segment q
            a = p0 + q
            return a, (a + 1 if q + 1 < n else p0)

        def at(s):
            i = min(max(math.floor(s), s0), s1 - 1)
            a, b = ends(i - s0)
            return (P[b] - P[a]) * (s - i) + P[a], i

        cuts = [float(s0), float(s1)]
        for k in np.flatnonzero((ia >= s0) & (ia < s1)):
            tk = 0.0 if t[k] < 1e-7 else (1.0 if t[k] > 1 - 1e-7 else float(t[k]))
            cuts.append(float(ia[k]) + tk)
        for q in range(ns):
            a, b = ends(q)
            if (z[a] - zn) * (z[b] - zn) < 0:
                cuts.append((s0 + q) + (zn - z[a]) / (z[b] - z[a]))
        cuts += [float(s0 + i) for i in range(n) if cut[p0 + i]]
        cuts.sort()
        kept = [c for i, c in enumerate(cuts) if i == 0 or c - cuts[i - 1] > 1e-9]
        for a_, b_ in zip(kept[:-1], kept[1:]):
            pos = [a_] + [float(j) for j in range(math.floor(a_) + 1, math.ceil(b_))] + [b_]
            pts = [at(s) for s in pos]
            pix = camera.project(np.array([p for p, _ in pts]))[0]
            step = np.nan_to_num(np.diff(pix, axis=0), nan=0.0)
            lens = np.hypot(step[:, 0], step[:, 1]) + 1e-9 * np.linalg.norm(
                np.diff([p for p, _ in pts], axis=0), axis=1)
            # (sub-segments as long as the longest to rounding are a tie: a
            # closed chain of two points runs the same segment both ways, and
            # C's lengths round otherwise than numpy's; any of them may carry
            # the ray)
            ties = np.flatnonzero(lens >= lens.max() * (1 - 1e-12))
            X, mseg = at(0.5 * (pos[ties[0]] + pos[ties[0] + 1]))
            out["pc"].append(l)
            out["npts"].append(len(pos))
            out["mseg"].append(mseg)
            out["X"].append(X)
            out["ties"].append([at(0.5 * (pos[j] + pos[j + 1])) for j in ties])
            out["P3"] += [p for p, _ in pts]
            out["si"] += [s0 if closed[l] and s >= s1 else i for s, (_, i) in zip(pos, pts)]
    return out


@given(data=st.data(), ortho=st.booleans())
def test_property_pieces_kernel_matches_its_definition(data, ortho):
    """The C line cutter (``_kernels.pieces``) against a chain-by-chain
    Python reading of what it computes: cuts at chain ends, crossings
    (snapped to segment ends within 1e-7), passes of the near plane and
    flagged points, merged within 1e-9; piece points; the ray point in the
    middle of the longest sub-segment in pixels."""
    from linegeo import _kernels

    counts = data.draw(st.lists(st.integers(0, 7), min_size=1, max_size=6))
    closed = np.array(data.draw(st.lists(st.booleans(), min_size=len(counts), max_size=len(counts))))
    off = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    P = rng.normal(size=(int(off[-1]), 3))
    cam = (Camera.ortho((4, -3, 2), (0, 0, 0), height=4.0, size=(200, 150)) if ortho else
           Camera.look_at((1.5, -1.0, 0.8), (0, 0, 0), fov=70.0, size=(200, 150)))
    _, z = cam.project(P)
    zn = 0.5 if not ortho else float(np.median(z)) if len(z) else 0.0
    nseg = int(np.maximum(np.array(counts) - 1 + closed, 0).sum())
    K = data.draw(st.integers(0, 3 * nseg)) if nseg else 0
    ia = np.sort(rng.integers(0, max(nseg, 1), K)).astype(np.int64)
    t = rng.choice([0.0, 1.0, 5e-8, 1 - 5e-8, 0.5], K) if data.draw(st.booleans()) else rng.random(K)
    cut = rng.random(len(P)) < 0.3
    pc, npts, mseg, X, P3, pix, depth, si = _kernels.pieces(off, closed, P, z, zn, cut, ia, t, cam)
    ref = _reference_pieces(off, closed, P, z, zn, cut, ia, t, cam)
    for name, got in (("pc", pc), ("npts", npts), ("si", si)):
        np.testing.assert_array_equal(got, np.array(ref[name], np.int64).reshape(-1), err_msg=name)
    assert len(mseg) == len(ref["ties"])
    for k, ties in enumerate(ref["ties"]):  # the ray point: the middle of one of the longest sub-segments
        assert any(m == mseg[k] and np.abs(x - X[k]).max() <= 1e-12 for x, m in ties), (k, mseg[k], X[k], ties)
    np.testing.assert_allclose(P3, np.array(ref["P3"]).reshape(-1, 3), rtol=0, atol=1e-12)
    px_ref, z_ref = cam.project(P3)
    np.testing.assert_array_equal(pix, px_ref)
    np.testing.assert_array_equal(depth, z_ref)


@given(pieces=st.lists(st.tuples(st.integers(0, 4), st.lists(st.tuples(st.integers(0, 2), st.integers(2, 4)),
                                                            max_size=6)), min_size=1, max_size=5))
def test_property_merge_pieces_matches_its_definition(pieces):
    """``_kernels.merge_pieces`` against a chain-by-chain reading: runs of
    equal QI; on a closed chain whose last piece has its first's QI, the
    last run leads; a piece that goes on with a run drops its first point;
    a closed chain of one QI is one closed run without its last point; each
    run's image length and segments; and without the hidden runs' points."""
    from linegeo import _kernels

    closed = np.array([c % 2 == 1 for c, _ in pieces])
    pc = np.array([l for l, (_, ps) in enumerate(pieces) for _ in ps], np.int64)
    qi = np.array([q for _, ps in pieces for q, _ in ps], np.int64)
    npts = np.array([n for _, ps in pieces for _, n in ps], np.int64)
    first = np.concatenate([[0], np.cumsum(npts)])
    rng = np.random.default_rng(len(pc))
    pix = rng.normal(size=(int(npts.sum()), 2)) * 10
    pix[rng.random(len(pix)) < 0.1] = np.nan  # (behind the eye)
    ref_src, ref_runs, ref_len, ref_seg = [], [], [], []
    k0 = 0
    for l, (_, ps) in enumerate(pieces):
        ids = list(range(k0, k0 + len(ps)))
        k0 += len(ps)
        if not ids:
            continue
        if closed[l] and qi[ids[0]] == qi[ids[-1]]:
            j = len(ids) - 1
            while j > 0 and qi[ids[j - 1]] == qi[ids[-1]]:
                j -= 1
            ids = ids[j:] + ids[:j]
        runs = [[ids[0]]]
        for k in ids[1:]:
            (runs[-1].append(k) if qi[k] == qi[runs[-1][-1]] else runs.append([k]))
        for run in runs:
            d = [np.hypot(*(pix[j + 1] - pix[j])) for k in run for j in range(first[k], first[k + 1] - 1)]
            ref_len.append(float(np.nansum(d)))
            ref_seg.append(len(d))
            pts = []
            for i, k in enumerate(run):
                pts += list(range(first[k] + (i > 0), first[k + 1]))
            whole = closed[l] and len(runs) == 1
            ref_runs.append((len(pts) - whole, int(qi[run[0]]), l, whole))
            ref_src += pts[: len(pts) - whole]
    src, off, rq, rc, rcl, rlen, rseg = _kernels.merge_pieces(closed, pc, qi, npts, pix)
    np.testing.assert_array_equal(src, np.array(ref_src, np.int64))
    np.testing.assert_array_equal(np.diff(off), [r[0] for r in ref_runs])
    np.testing.assert_array_equal(rq, [r[1] for r in ref_runs])
    np.testing.assert_array_equal(rc, [r[2] for r in ref_runs])
    np.testing.assert_array_equal(rcl, [r[3] for r in ref_runs])
    np.testing.assert_allclose(rlen, ref_len, rtol=1e-12)
    np.testing.assert_array_equal(rseg, ref_seg)
    # Without the hidden runs' points: the same runs, with the visible runs' points only.
    vsrc, voff, *rest = _kernels.merge_pieces(closed, pc, qi, npts, pix, keep_hidden=False)
    for a, b in zip(rest, (rq, rc, rcl, rlen, rseg)):
        np.testing.assert_array_equal(a, b)
    keep = np.repeat(rq == 0, np.diff(off))
    np.testing.assert_array_equal(vsrc, src[keep])
    np.testing.assert_array_equal(np.diff(voff), np.where(rq == 0, np.diff(off), 0))


def test_drawing_select_keeps_pieces():
    model = model_of("holed cube")
    d = linegeo.draw(model, oracle.cameras(6.0)[5])
    vis = d.select(d.visible)
    assert len(vis) == int(d.visible.sum()) and np.all(vis.qi == 0)
    assert vis.lengths().sum() == pytest.approx(d.lengths()[d.visible].sum(), rel=1e-12)
    np.testing.assert_array_equal(vis.counts(), d.counts()[d.visible])


@pytest.mark.parametrize("name, cam_index, max_qi", [("holed cube", 5, None), ("character", 3, 1), ("torus", 11, None),
                                                     ("holed cube", 5, 1)])
def test_draw_without_hidden_pieces_is_the_visible_part(monkeypatch, name, cam_index, max_qi):
    """``hidden=False`` keeps exactly the visible pieces of the full drawing
    (same points, chains and order), batch by batch, and its summary still
    counts the hidden ones."""
    import linegeo.visibility

    monkeypatch.setattr(linegeo.visibility, "CHUNK", 40)  # many batches
    model = model_of(name)
    cam = oracle.cameras(6.0 if name != "character" else 4.0)[cam_index]
    full = linegeo.draw(model, cam, max_qi=max_qi)
    seen = linegeo.draw(model, cam, max_qi=max_qi, hidden=False)
    assert 0 < len(seen) < len(full) and full.omitted is None
    want = full.select(full.visible)
    for key in ("points", "pixels", "depth", "offsets", "kinds", "qi", "closed", "chain", "exclude", "min_dist"):
        np.testing.assert_array_equal(getattr(seen, key), getattr(want, key), err_msg=key)
    assert len(seen.omitted["kinds"]) == int((~full.visible).sum())
    got, exact = seen.summary(), full.summary()
    assert set(got) == set(exact)
    for kind, row in exact.items():
        for key, value in row.items():
            assert got[kind][key] == pytest.approx(value, rel=1e-12), (kind, key)


@pytest.mark.parametrize("name", list(PROTOCOL))
def test_edges_known_hidden_are_hidden(name):
    """Why ``draw(..., max_qi=1)`` may decide, without rays or image
    crossings, that two kinds of edges are hidden: on a closed mesh wound
    outwards, seen from outside its box, a ray from them starts into a
    solid.
    - Edges whose two faces both turn away from the eye (crease or not).
    - Contour edges in a valley: the ray to the eye enters, at the edge
      itself, the solid the two faces enclose.
    Over the 52 protocol views the oracle (a ray every half pixel, all
    faces counted) finds every sample along such edges hidden, except, on
    the character, 2 of 651,287 turned-away samples and 37 of 196,098
    valley samples.  Each of those rays grazes a face and leaves the solid
    within a ten-thousandth of the model, where the float32 rays'
    tolerances decide: an exact float64 test finds every one of them
    crossing a face."""
    from linegeo import _kernels
    from linegeo.contours import contour_ids
    from linegeo.drawing import VALLEY

    model = model_of(name)
    t = model.topology
    total = {"turned away": 0, "valley contour": 0}
    seen = dict.fromkeys(total, 0)
    for ortho in (False, True):
        for cam in oracle.cameras(PROTOCOL[name][1], centre(model), ortho, SIZE):
            _, contour, toward = contour_ids(model, cam, toward=True)
            ids = np.arange(len(t.edges))[::3]  # a third of the edges, to keep the rays few
            ef = t.edge_faces[ids]
            turned = ~toward[ef[:, 0]] & ~toward[ef[:, 1]]
            valley = _kernels.edge_rows(contour, True, t, valley_tol=VALLEY * model.scale)[3] < 0
            for key, edge_ids in (("turned away", ids[turned]), ("valley contour", contour[valley])):
                a, b = model.vertices[t.edges[edge_ids, 0]], model.vertices[t.edges[edge_ids, 1]]
                s = np.linspace(0.05, 0.95, 7)
                P = (a[:, None] + s[None, :, None] * (b - a)[:, None]).reshape(-1, 3)
                own = np.repeat(t.edge_faces[edge_ids], len(s), axis=0)
                qi = occluder_count(model, cam, P, own)
                total[key] += len(P)
                for r in np.flatnonzero(qi == 0):
                    seen[key] += 1
                    d = cam.eye - P[r] if cam.perspective else -cam.forward
                    assert oracle.crosses_exactly(model, P[r], d / np.linalg.norm(d), own[r]), (key, cam)
    assert total["turned away"] > 10_000 and total["valley contour"] > 500  # the views do have such edges
    assert seen["turned away"] <= 1e-4 * total["turned away"], (total, seen)
    assert seen["valley contour"] <= 1e-3 * total["valley contour"], (total, seen)


def test_exit_faces_only_where_the_parity_argument_holds():
    """``exit_faces``: on a closed sphere seen from outside, the faces not
    turned away (the cap the eye sees); None for an open mesh, an eye inside the
    model's box, or an orthographic eye plane that cuts it."""
    from linegeo.contours import contour_ids
    from linegeo.rays import exit_faces

    sphere = linegeo.load(meshes.icosphere(3))
    cam = Camera.look_at((0.0, -4.0, 1.0), (0, 0, 0), fov=40.0, size=(320, 240))
    faces = exit_faces(sphere, cam)
    assert faces is not None and 0.3 < len(faces) / len(sphere.faces) < 0.45  # the cap seen: (1 - r/d) / 2
    n = sphere.topology.face_normals
    facing = n @ cam.eye - np.einsum("ij,ij->i", n, sphere.vertices[sphere.faces[:, 0]])
    chosen = np.zeros(len(n), bool)
    chosen[faces] = True
    assert chosen[facing > 1e-3].all() and not chosen[facing < -1e-3].any()
    for c in (cam, Camera.ortho((0, 0, 3.0), (0, 0, -1), (0, 1, 0), height=3.0, size=(320, 240))):
        # the faces from the view's contour pass, as draw takes them, are the same
        toward = contour_ids(sphere, c, toward=True)[2]
        np.testing.assert_array_equal(exit_faces(sphere, c, toward), exit_faces(sphere, c))
    assert exit_faces(sphere, Camera.look_at((0.1, 0.0, 0.0), (1, 0, 0), fov=40.0, size=(320, 240))) is None
    assert exit_faces(sphere, Camera.ortho((0, 0, 0.5), (0, 0, -1), (0, 1, 0), height=3.0, size=(320, 240))) is None
    assert exit_faces(sphere, Camera.ortho((0, 0, 3.0), (0, 0, -1), (0, 1, 0), height=3.0, size=(320, 240))) is not None
    assert exit_faces(linegeo.load(meshes.open_cylinder()), cam) is None


# ------------------------------------------------------------ bad input


@pytest.fixture(scope="module")
def cube_model():
    return linegeo.load(meshes.unit_cube())


@pytest.mark.parametrize("lines", [(), [], "", ",", set()])
def test_draw_empty_line_selection_raises(cube_model, lines):
    cam = Camera.look_at((3, -2, 1.5), (0, 0, 0))
    with pytest.raises(LinegeoError, match="(?i)no line kinds"):
        linegeo.draw(cube_model, cam, lines=lines)


@pytest.mark.parametrize("lines", [("outline",), ("silhouette", "creases"), "silhouette,contour", (99,)])
def test_draw_unknown_line_kind_raises_a_linegeo_error(cube_model, lines):
    """The package promises that every bad input raises a LinegeoError (the
    command line catches only that).  (Found with an earlier linegeo, where
    lines.kind_code raised a plain ValueError.)"""
    cam = Camera.look_at((3, -2, 1.5), (0, 0, 0))
    with pytest.raises(LinegeoError, match="(?i)kind"):
        linegeo.draw(cube_model, cam, lines=lines)


def test_draw_rejects_non_model_and_non_camera(cube_model):
    cam = Camera.look_at((3, -2, 1.5), (0, 0, 0))
    with pytest.raises(LinegeoError, match="(?i)model"):
        linegeo.draw(meshes.unit_cube(), cam)
    with pytest.raises(LinegeoError, match="(?i)camera"):
        linegeo.draw(cube_model, cam.view_matrix())
    with pytest.raises(LinegeoError, match="(?i)crease_angle"):
        linegeo.draw(cube_model, cam, crease_angle=-5)


@pytest.mark.parametrize("args", [
    dict(eye=(0, 0, 0), target=(0, 0, 0)),
    dict(eye=(3, -2, 1.5), target=(0, 0, 0), fov=0.0),
    dict(eye=(3, -2, 1.5), target=(0, 0, 0), fov=math.inf),
    dict(eye=(math.nan, -2, 1.5), target=(0, 0, 0)),
    dict(eye=(3, -2, 1.5), target=(0, 0, -math.inf)),
])
def test_no_camera_for_bad_values(args):
    """The cameras draw() would need cannot be made: CameraError."""
    with pytest.raises(linegeo.CameraError):
        Camera.look_at(**args)


@pytest.mark.parametrize("name", list(PROTOCOL))
def test_visible_or_hidden_sees_what_the_full_count_sees(name):
    """``max_qi=1`` (exit faces, lines known hidden, and the other lines cut
    only behind the silhouettes' visible pieces) draws visible what the full
    count draws visible, per kind, over the 52 protocol views.  Measured: the
    same length to 3e-16 on the first three meshes; 6e-5 of it on the
    character, on valley contours the full count's float32 rays call seen
    (see ``test_edges_known_hidden_are_hidden``)."""
    model = model_of(name)
    total = differ = 0.0
    for ortho in (False, True):
        for cam in oracle.cameras(PROTOCOL[name][1], centre(model), ortho, SIZE):
            fast, full = linegeo.draw(model, cam, max_qi=1), linegeo.draw(model, cam)
            for k in np.unique(full.kinds):
                a = fast.lengths()[(fast.kinds == k) & fast.visible].sum()
                b = full.lengths()[(full.kinds == k) & full.visible].sum()
                total, differ = total + b, differ + abs(a - b)
    assert total > 0 and differ <= 1e-4 * total, (name, differ / total)


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 120), st.integers(0, 2**31), st.booleans())
def test_property_self_crossings_are_the_crossings_among_the_segments(n, seed, perspective):
    """``_kernels.self_crossings`` (each pair once) finds what ``crossings``
    finds for the same segments as both A and the occluders: every place
    where one passes behind another, with the same 3D parameter."""
    from linegeo import _kernels
    from linegeo.visibility import image_occluders

    rng = np.random.default_rng(seed)
    px = rng.uniform(0, 40, (n, 2, 2))
    px[: n // 4, 1] = px[: n // 4, 0] + rng.normal(0, 1, (n // 4, 2))  # some short ones
    z = rng.uniform(1, 5, (n, 2))
    grid = image_occluders(px, z)
    j, t = _kernels.self_crossings(grid.grid, perspective)
    ia, ta = _kernels.crossings(grid.grid, px, z, None, perspective)
    assert np.all(np.diff(j) >= 0)
    got = sorted(zip(j.tolist(), t.tolist()))
    want = sorted(zip(ia.tolist(), ta.tolist()))
    assert len(got) == len(want)
    np.testing.assert_array_equal([g[0] for g in got], [w[0] for w in want])
    np.testing.assert_allclose([g[1] for g in got], [w[1] for w in want], atol=1e-9)
