"""Lines on the surface: isophotes and the terminator, suggestive contours,
ridges and valleys, apparent ridges (``linegeo.isophotes``,
``linegeo.curvature_lines``).

The answers are analytic: a sphere's isophote of level ``c`` is the circle
at angle ``arccos(c)`` from the light (converging as O(h^2)); a sphere has no
suggestive contours (``kappa_r > 0``) and no ridges (umbilic); a torus's
suggestive contours lie on the zero set of the exact ``kappa_r`` and only
where it is hyperbolic; a triaxial ellipsoid's ridges lie on the principal
section through its two longest axes, where the curvature across it
exceeds the threshold; a cylinder's isophotes are straight lines along it.
Visibility is the dense oracle's (``oracle.py``).
"""

import numpy as np
import pytest

import linegeo
from linegeo import Kind
from linegeo.curvature import curvature
from linegeo.curvature_lines import apparent_ridges, radial_curvature, ridges_valleys, suggestive_contours
from linegeo.isophotes import isophotes, terminator
from linegeo.lights import Light, LightError, TOON_THRESHOLDS

import meshes
import oracle

L = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
R, r = 1.0, 0.35
VIEWS = [(3.0, -2.0, 1.5), (0.5, -3.0, 2.5), (-2.5, 1.0, -1.0), (0.2, 0.3, 4.0)]


def camera(eye, target=(0.0, 0.0, 0.0)):
    up = (0, 0, 1) if abs(eye[2]) < 0.9 * np.linalg.norm(eye) else (0, 1, 0)
    return linegeo.Camera.look_at(eye, target, up, 40.0, (400, 300))


def ellipsoid(subdivisions, axes=(2.0, 1.3, 0.8)):
    V, F = meshes.icosphere(subdivisions)
    return linegeo.load((V * np.asarray(axes), F))


def circle_distance(P, c):
    """Distance of points on the unit sphere from its circle ``p . L = c``."""
    along = P @ L
    return np.hypot(along - c, np.linalg.norm(P - np.outer(along, L), axis=1) - np.sqrt(1 - c * c))


def test_sphere_isophotes_are_circles_converging_quadratically():
    errors = []
    for s in (2, 3, 4, 5):
        lines = isophotes(linegeo.load(meshes.icosphere(s)), Light.directional(L), levels=(0.0, 0.2, 0.5))
        P = lines.points[lines.pairs]  # (S, 2, 3)
        mid = P.mean(axis=1)
        c = np.array([0.0, 0.2, 0.5])[np.argmin(np.abs((mid @ L)[:, None] - [0.0, 0.2, 0.5]), axis=1)]
        assert ((lines.kinds == Kind.TERMINATOR) == (c == 0.0)).all()
        errors.append(max(circle_distance(P[:, 0], c).max(), circle_distance(P[:, 1], c).max()))
        for k, cc in enumerate((0.0, 0.2, 0.5)):  # each closes round its circle: length 2 pi sin
            length = lines.lengths()[c == cc].sum()
            assert length == pytest.approx(2 * np.pi * np.sqrt(1 - cc * cc), rel=0.02 if s > 2 else 0.05)
    assert errors[-1] < 1e-3
    assert all(a / b > 3.5 for a, b in zip(errors, errors[1:]))  # O(h^2)


def test_terminator_is_the_great_circle_and_bands_are_recorded():
    model = linegeo.load(meshes.icosphere(4))
    t = terminator(model, Light.directional(L))
    assert (t.kinds == Kind.TERMINATOR).all() and np.abs(t.points[np.unique(t.pairs)] @ L).max() < 2e-3
    assert (t.bands == 0).all()  # inside the darkest band
    iso = isophotes(model, Light.directional(L))
    c = iso.points[iso.pairs].mean(axis=1) @ L
    want = np.argmin(np.abs(c[:, None] - np.asarray(TOON_THRESHOLDS)), axis=1)  # the level nearest each segment
    np.testing.assert_array_equal(iso.bands, np.column_stack([want, want + 1]))


def test_isophote_segments_have_the_lighter_side_on_their_left():
    model = linegeo.load(meshes.icosphere(3))
    iso = isophotes(model, Light.directional(L), levels=(0.3,))
    p, q = iso.points[iso.pairs[:, 0]], iso.points[iso.pairs[:, 1]]
    n = model.topology.face_normals[iso.faces]
    left = np.cross(n, q - p)  # seen from outside
    assert (np.einsum("ij,j->i", left, L) > 0).all()


def test_point_light_isophotes_follow_the_light_from_each_vertex():
    model = linegeo.load(meshes.icosphere(4))
    pos = np.array([3.0, -1.0, 2.0])
    iso = isophotes(model, Light.point(pos), levels=(0.5,))
    P = iso.points[np.unique(iso.pairs)]
    d = (pos - P) / np.linalg.norm(pos - P, axis=1, keepdims=True)
    assert np.abs(np.einsum("ij,ij->i", P, d) - 0.5).max() < 5e-3  # the unit sphere's normal is p


@pytest.mark.parametrize("eye", VIEWS)
def test_a_sphere_has_no_suggestive_contours_and_no_ridges(eye):
    model = linegeo.load(meshes.icosphere(4))
    assert len(suggestive_contours(model, camera(eye), threshold=0.0)) == 0
    assert len(ridges_valleys(model, threshold=0.0)) == 0


def torus_kr(P, eye):
    """The exact radial curvature (times sin^2 theta) at the torus point
    nearest each of ``P``, and ``cos v`` there."""
    rho = np.hypot(P[:, 0], P[:, 1])
    cu, su = P[:, 0] / rho, P[:, 1] / rho
    v = np.arctan2(P[:, 2], rho - R)
    Q = np.stack([(R + r * np.cos(v)) * cu, (R + r * np.cos(v)) * su, r * np.sin(v)], 1)
    around = np.stack([-np.sin(v) * cu, -np.sin(v) * su, np.cos(v)], 1)
    major = np.stack([-su, cu, 0 * su], 1)
    w = np.asarray(eye) - Q
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    a, b = (w * around).sum(1), (w * major).sum(1)
    return a * a / r + np.cos(v) / (R + r * np.cos(v)) * b * b, np.cos(v)


@pytest.mark.parametrize("eye", VIEWS[:3])
def test_torus_suggestive_contours_lie_on_the_exact_zero_set_in_the_hyperbolic_region(eye):
    errors = []
    for n in (96, 192, 384):
        model = linegeo.load(meshes.torus(R, r, n, n // 2))
        sc = suggestive_contours(model, camera(eye), threshold=0.0)
        assert len(sc) > 0
        P = sc.points[np.unique(sc.pairs)]
        kr, cos_v = torus_kr(P, eye)
        assert (cos_v < 0.02).all()  # the inner, hyperbolic half only
        errors.append(np.abs(kr).max() * r)  # relative to the tube's curvature
    assert errors[-1] < 5e-3 and errors[0] / errors[-1] > 8  # converging, about O(h^2)


def test_suggestive_contours_pass_the_rtsc_test_and_thresholds_only_remove():
    model = linegeo.load(meshes.torus(R, r, 192, 96))
    cam = camera(VIEWS[0])
    loose, strict = suggestive_contours(model, cam, 0.0), suggestive_contours(model, cam, 0.01)
    assert strict.lengths().sum() < loose.lengths().sum()
    assert (strict.strength >= 0.01 - 1e-9).all() and (loose.strength >= -1e-9).all()
    assert (loose.kinds == Kind.SUGGESTIVE).all()
    # the radial curvature (times sin^2 theta) they follow is the exact torus's at the vertices
    kr, num, ndotv = radial_curvature(model, cam)
    want, _ = torus_kr(model.vertices, cam.eye)
    assert np.abs(kr - want).max() < 0.002 / r and np.isfinite(num).all() and np.abs(ndotv).max() <= 1 + 1e-12


def test_cylinder_has_no_suggestive_contours_and_straight_isophotes():
    from test_curvature import tube

    model = linegeo.load(tube(radius=1.0, n=96, rows=41))
    for eye in ((3.0, -2.0, 1.0), (0.5, 3.0, -2.0)):
        assert len(suggestive_contours(model, camera(eye), threshold=0.0)) == 0
    d = np.array([0.6, -0.8, 0.0])  # across the axis: lines along it at the analytic angles
    iso = isophotes(model, Light.directional(d), levels=(0.2, 0.5))
    P = iso.points[iso.pairs]
    along = P[:, 1] - P[:, 0]
    straight = np.abs(along[:, :2]).max(axis=1) < 1e-9 * np.linalg.norm(along, axis=1) + 1e-12
    assert straight.mean() > 0.45  # a side of a face's crossing along z is straight up, the rest diagonal
    # every point lies on the line at angle arccos(c) from d (exactly at the rings' vertices' angles)
    ang = np.degrees(np.arctan2(P[..., 1], P[..., 0]) - np.arctan2(d[1], d[0]))
    ang = (ang + 180) % 360 - 180
    c = np.where(np.abs(np.abs(ang) - np.degrees(np.arccos(0.2))) < np.abs(np.abs(ang) - np.degrees(np.arccos(0.5))),
                 np.degrees(np.arccos(0.2)), np.degrees(np.arccos(0.5)))
    assert np.abs(np.abs(ang) - c).max() < 360 / 96  # within a facet


def test_ellipsoid_ridges_lie_on_the_longest_section_where_it_bends_enough():
    a, b, c = 2.0, 1.3, 0.8
    for s in (5, 6):
        model = ellipsoid(s)
        cu = curvature(model)
        rv = ridges_valleys(model)
        assert (rv.kinds == Kind.RIDGE).all()  # a convex ellipsoid has no valleys
        P = rv.points[np.unique(rv.pairs)]
        h = np.sqrt(4 * np.pi / len(model.faces))  # the mesh spacing on the unit sphere
        assert np.abs(P[:, 2]).max() < 2 * h * c  # on the section z = 0 ...
        # ... where the curvature across it, 1 / (c^2 sqrt(x^2 / a^4 + y^2 / b^4)), passes the threshold
        across = 1 / (c * c * np.sqrt(P[:, 0] ** 2 / a ** 4 + P[:, 1] ** 2 / b ** 4))
        thr = 0.1 / cu.feature_size
        assert (across > 0.97 * thr).all()
        phi = np.linspace(0, 2 * np.pi, 721)
        ring = np.column_stack([a * np.cos(phi), b * np.sin(phi), 0 * phi])
        k = 1 / (c * c * np.sqrt(ring[:, 0] ** 2 / a ** 4 + ring[:, 1] ** 2 / b ** 4))
        strong = ring[k > 1.03 * thr]
        gap = np.linalg.norm(strong[:, None, :2] - P[None, :, :2], axis=2).min(axis=1)
        assert gap.max() < 3 * h * a  # every strong part of the section is drawn
        # the curvature across is the larger, and a maximum across the section (a ridge, not a valley)
        assert (np.abs(cu.k1[np.abs(model.vertices[:, 2]) < 1e-12]) > 1.5).all()


def test_apparent_ridges_of_an_ellipsoid_are_view_dependent_maxima():
    model = ellipsoid(5)
    got = [apparent_ridges(model, camera(eye)) for eye in VIEWS[:2]]
    assert all(len(g) > 0 for g in got)
    assert not np.allclose(got[0].lengths().sum(), got[1].lengths().sum())
    assert all((g.strength > 0.1 - 1e-9).any() for g in got)
    # a sphere's view-dependent curvature grows all the way to the contour
    # (Judd et al.: its apparent ridge is its contour): none inside it
    sphere = linegeo.load(meshes.icosphere(4))
    eye = np.asarray(VIEWS[0])
    ar = apparent_ridges(sphere, camera(eye))
    P = ar.points[np.unique(ar.pairs)]
    cos = np.einsum("ij,ij->i", P, (eye - P) / np.linalg.norm(eye - P, axis=1, keepdims=True))
    assert len(ar) and np.abs(cos).max() < 0.2


def fluted(subdivisions=5, lobes=5):
    """A sphere with ``lobes`` crests round the z axis (radius ``1 + 0.12
    cos(lobes theta)``): ridges along the crests, valleys along the troughs."""
    V, F = meshes.icosphere(subdivisions)
    return linegeo.load((V * (1 + 0.12 * np.cos(lobes * np.arctan2(V[:, 1], V[:, 0])))[:, None], F))


def test_a_fluted_sphere_has_ridges_on_its_crests_and_valleys_in_its_troughs():
    rv = ridges_valleys(fluted())
    for kind, at in ((Kind.RIDGE, 0.0), (Kind.VALLEY, 36.0)):
        P = rv.points[np.unique(rv.pairs[rv.kinds == kind])]
        P = P[np.hypot(P[:, 0], P[:, 1]) > 0.3]  # (near the poles the crests meet: no angle)
        off = (np.degrees(np.arctan2(P[:, 1], P[:, 0])) - at + 36.0) % 72.0 - 36.0  # from the nearest crest / trough
        assert len(P) > 100 and np.percentile(np.abs(off), 95) < 6.0, kind


@pytest.mark.parametrize("kind", ["suggestive", "ridge", "valley", "apparent-ridge", "isophote", "terminator"])
def test_each_kind_goes_through_draw_and_the_svg(kind, tmp_path):
    model = fluted(4) if kind in ("ridge", "valley") else linegeo.load(meshes.torus(R, r, 96, 48))
    d = linegeo.draw(model, camera(VIEWS[0]), lines=("silhouette", kind), light=Light.directional(L))
    summary = d.summary()
    assert summary[kind]["visible_px"] > 0 and set(summary) == {"silhouette", kind}
    path = tmp_path / "d.svg"
    linegeo.write_svg(d, path, hidden="dashed")
    text = path.read_text()
    n = int(linegeo.lines.kind_code(kind))
    assert f'inkscape:label="{n} {kind}"' in text and f'data-kind="{kind}"' in text


def test_draw_records_strength_and_bands_per_segment():
    model = linegeo.load(meshes.icosphere(4))
    d = linegeo.draw(model, camera(VIEWS[0]), lines=("isophote", "terminator"), light=Light.directional(L))
    kind_of_row = d.kinds[np.searchsorted(d.offsets, np.arange(len(d.points)), "right") - 1]
    iso = kind_of_row == Kind.ISOPHOTE
    assert iso.any() and set(map(tuple, d.bands[iso].tolist())) <= {(0, 1), (1, 2), (2, 3)}
    assert (d.bands[kind_of_row == Kind.TERMINATOR] == 0).all() and (d.strength == 1).all()


SURFACE_KINDS = ("silhouette", "suggestive", "ridge", "valley", "apparent-ridge", "isophote", "terminator")


@pytest.mark.parametrize("name", ["torus", "character"])
def test_visibility_agrees_with_the_dense_oracle(name):
    """Over the protocol's 52 views.  A torus has no ridges (its tube's
    curvature is the same everywhere), so what the estimate finds there
    is rounding; along the outer equator it lies on the contour itself,
    where visibility is undefined, so the torus is drawn without them."""
    from linegeo.cli import BUNDLED

    model = linegeo.load(meshes.torus(R, r, 96, 48)) if name == "torus" else linegeo.load(BUNDLED)
    lo, hi = model.bounds
    centre = 0.5 * (lo + hi)
    radius = 2.5 * float(np.linalg.norm(hi - lo))
    kinds = tuple(k for k in SURFACE_KINDS if name != "torus" or k not in ("ridge", "valley"))
    fraction, worst, rows = oracle.protocol(model, radius, centre, size=(240, 180), max_qi=None, lines=kinds,
                                            light=Light.directional(L))
    assert sum(v.total_px for _, v in rows) > 1000
    assert fraction < 1e-3, worst


def test_bad_lights_thresholds_and_levels():
    model = linegeo.load(meshes.icosphere(3))
    cam = camera(VIEWS[0])
    with pytest.raises(LightError, match="inside the model's bounding box"):
        linegeo.draw(model, cam, lines=("isophote",), light=(0.0, 0.0, 0.0))
    with pytest.raises(LightError, match="non-zero direction"):
        Light.directional((0, 0, 0))
    with pytest.raises(LightError, match="three finite numbers"):
        Light.point((1, 2))
    for bad in ({"suggestive": -0.1}, {"ridge": float("nan")}, {"silhouette": 1.0}, [0.1]):
        with pytest.raises(linegeo.LinegeoError, match="threshold"):
            linegeo.draw(model, cam, lines=("suggestive",), thresholds=bad)
    with pytest.raises(linegeo.LinegeoError, match="levels"):
        linegeo.draw(model, cam, lines=("isophote",), levels=(0.2, 1.5))
    with pytest.raises(linegeo.LinegeoError, match="curvature_smooth"):
        linegeo.draw(model, cam, lines=("ridge",), curvature_smooth=-1)
    with pytest.raises(linegeo.LinegeoError, match="threshold"):
        suggestive_contours(model, cam, threshold=-1)


def test_open_and_nonmanifold_meshes_draw_no_curvature_lines_at_their_rims():
    V, F = meshes.icosphere(4)
    keep = V[F].mean(axis=1)[:, 2] < 0.5  # a bowl: the sphere with its cap cut off
    model = linegeo.load((V, F[keep]))
    c = curvature(model)
    rim = ~c.reliable
    assert rim.any()
    for lines in (ridges_valleys(model, 0.0), suggestive_contours(model, camera(VIEWS[0]), 0.0),
                  apparent_ridges(model, camera(VIEWS[0]), 0.0)):
        on = model.faces[lines.faces]
        assert not rim[on].any()


@pytest.mark.parametrize("name", ["torus", "fluted", "character"])
def test_suggestive_contours_are_searched_only_where_they_can_be(name):
    """A face whose corners are all convex, or all concave, holds no zero of
    the radial curvature from any view: searching the rest gives the same
    segments as searching every face."""
    from linegeo.cli import BUNDLED
    from linegeo.curvature_lines import _region, _saddle_region, _suggestive

    model = {"torus": lambda: linegeo.load(meshes.torus(R, r, 96, 48)), "fluted": lambda: fluted(4),
             "character": lambda: linegeo.load(BUNDLED)}[name]()
    c = curvature(model)
    part, whole = _saddle_region(model, c), _region(model, c, np.arange(len(model.faces)))
    assert len(part.faces) < len(model.faces)
    for eye in VIEWS:
        cam = camera(np.asarray(eye) * (2.0 if name == "character" else 1.0))
        a, b = _suggestive(model, cam, 0.0, c, part, None), _suggestive(model, cam, 0.0, c, whole, None)
        key = (lambda s: sorted(map(tuple, np.round(s.points[s.pairs].reshape(len(s), 6), 9))))  # (same orientation)
        assert len(a) == len(b) and key(a) == key(b)
        np.testing.assert_allclose(np.sort(a.strength), np.sort(b.strength))
