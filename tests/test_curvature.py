"""Curvature against the analytic values of primitives, and against libigl.

The estimate is Rusinkiewicz's (2004) per-face fit (``linegeo.curvature``).
Its answers here: a sphere's ``1 / r`` (exact with Max's normals, whatever
the resolution), a cylinder's ``1 / r`` and 0 with the directions around and
along it, a torus's ``1 / r`` and ``cos v / (R + r cos v)`` converging as
O(h^2), and the derivative of curvature on the torus (the one non-zero
component, ``C(d1, d2, d2) = -R sin v / (r (R + r cos v)^2)``) converging
too.  ``igl.principal_curvature`` gives a second opinion within its own
(coarser) accuracy.
"""

import numpy as np
import pytest

import linegeo
from linegeo.curvature import curvature

import meshes

R, r = 1.0, 0.35


def torus_truth(V):
    rho = np.hypot(V[:, 0], V[:, 1])
    v = np.arctan2(V[:, 2], rho - R)
    tube, around = np.full(len(V), 1 / r), np.cos(v) / (R + r * np.cos(v))
    return v, tube, around


def tube(radius=1.0, n=64, rows=65, length=4.0):
    """An open tube along z, ``rows`` rings of ``n`` vertices."""
    h = np.linspace(-length / 2, length / 2, rows)
    th = 2 * np.pi * np.arange(n) / n
    P = np.stack([radius * np.cos(th)[None].repeat(rows, 0), radius * np.sin(th)[None].repeat(rows, 0),
                  h[:, None].repeat(n, 1)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(n), indexing="ij")
    a, b, c, d = i * n + j, i * n + (j + 1) % n, (i + 1) * n + (j + 1) % n, (i + 1) * n + j
    F = np.vstack([np.column_stack([a.ravel(), b.ravel(), c.ravel()]),
                   np.column_stack([a.ravel(), c.ravel(), d.ravel()])])
    return P, F


@pytest.mark.parametrize("radius", [0.5, 2.0])
def test_a_sphere_has_one_over_r_everywhere(radius):
    V, F = meshes.icosphere(3)
    c = curvature(linegeo.load((V * radius, F)))
    np.testing.assert_allclose(c.k1, 1 / radius, rtol=1e-9)
    np.testing.assert_allclose(c.k2, 1 / radius, rtol=1e-9)
    assert np.abs(c.dcurv).max() < 1e-9 / radius ** 2
    np.testing.assert_allclose(np.cross(c.d1, c.d2), c.normals, atol=1e-12)
    assert c.feature_size == pytest.approx(0.01 * radius)  # rtsc's 0.01 / |k|


def test_a_cylinder_bends_around_and_not_along():
    P, F = tube(radius=1.5)
    c = curvature(linegeo.load((P, F)))
    mid = c.reliable
    assert mid.sum() == len(P) - 2 * 64  # the two open rims are not reliable
    np.testing.assert_allclose(c.k1[mid], 1 / 1.5, rtol=1e-9)
    np.testing.assert_allclose(c.k2[mid], 0.0, atol=1e-9)
    assert np.abs(c.d1[mid, 2]).max() < 1e-9  # around the axis
    assert np.abs(np.abs(c.d2[mid, 2]) - 1).max() < 1e-9  # along it


def test_torus_curvatures_converge_quadratically():
    errors = []
    for n in (48, 96, 192):
        V, F = meshes.torus(R, r, 2 * n, n)
        c = curvature(linegeo.load((V, F)))
        v, k_tube, k_around = torus_truth(V)
        assert np.abs(c.k1 - k_tube).max() < 0.05 / r  # the tube's 1 / r is the larger, everywhere
        errors.append(max(np.abs(c.k1 - k_tube).max(), np.abs(c.k2 - k_around).max()))
    assert errors[-1] < 0.01 * (1 / r)  # within a few percent at moderate resolution
    assert errors[0] / errors[1] > 3.5 and errors[1] / errors[2] > 3.5  # O(h^2)


def test_the_derivative_of_curvature_on_the_torus_converges():
    errors = []
    for n in (48, 96, 192):
        V, F = meshes.torus(R, r, 2 * n, n)
        c = curvature(linegeo.load((V, F)))
        v, _, _ = torus_truth(V)
        rho = np.hypot(V[:, 0], V[:, 1])
        along_v = np.stack([-np.sin(v) * V[:, 0] / rho, -np.sin(v) * V[:, 1] / rho, np.cos(v)], 1)
        sign = np.sign(np.einsum("ij,ij->i", c.d1, along_v))  # d1 (around the tube) is signed per vertex
        want = -R * np.sin(v) / (r * (R + r * np.cos(v)) ** 2)
        errors.append(max(np.abs(c.dcurv[:, 2] * sign - want).max(), np.abs(c.dcurv[:, [0, 1, 3]]).max()))
    assert errors[-1] < 0.01 * np.abs(want).max()
    assert errors[0] / errors[1] > 3.5 and errors[1] / errors[2] > 3.5


def test_libigl_agrees_within_its_accuracy():
    igl = pytest.importorskip("igl")
    V, F = meshes.torus(R, r, 192, 96)
    model = linegeo.load((V, F))
    c = curvature(model)
    _, _, kmax, kmin, _ = igl.principal_curvature(model.vertices, model.faces)
    _, k_tube, k_around = torus_truth(model.vertices)
    ours = np.abs(np.maximum(c.k1, c.k2) - k_tube)
    theirs = np.abs(kmax - k_tube)
    assert np.median(np.abs(np.maximum(c.k1, c.k2) - kmax)) < 0.02 * (1 / r)  # the same answer, roughly
    assert np.median(ours) < np.median(theirs)  # and nearer the truth
    np.testing.assert_allclose(np.minimum(c.k1, c.k2), kmin, atol=0.05 * (1 / r))


def test_curvature_is_kept_per_smoothing_and_smoothing_calms_noise():
    V, F = meshes.icosphere(5)
    V = V * (1 + 0.01 * np.random.default_rng(0).standard_normal((len(V), 1)))
    model = linegeo.load((V, F))
    raw, calm, auto = curvature(model, 0), curvature(model, smooth=3), curvature(model)
    assert curvature(model, 0) is raw and calm is not raw and calm.smooth == 3
    assert np.std(calm.k1) < 0.5 * np.std(raw.k1)
    # "auto" finds the noise and smooths it out: the unit sphere's curvature comes back
    assert auto.smooth >= 4 and abs(np.median(auto.k1) - 1.0) < 0.2 < abs(np.median(raw.k1) - 1.0)


@pytest.mark.parametrize("mesh", ["sphere", "torus", "tube", "character"])
def test_auto_smoothing_leaves_clean_meshes_alone(mesh):
    from linegeo.cli import BUNDLED

    source = {"sphere": lambda: meshes.icosphere(4), "torus": lambda: meshes.torus(R, r, 96, 48),
              "tube": lambda: tube(), "character": lambda: BUNDLED}[mesh]()
    assert curvature(linegeo.load(source)).smooth == 0


@pytest.mark.parametrize("smooth", [-1, 1.5, True, "2", "automatic"])
def test_bad_smoothing_is_an_error(smooth):
    with pytest.raises(linegeo.LinegeoError, match="smooth"):
        curvature(linegeo.load(meshes.icosphere(1)), smooth=smooth)


def test_open_and_nonmanifold_vertices_are_not_reliable():
    V, F = meshes.icosphere(2)
    F = F[1:]  # a hole
    model = linegeo.load((V, F))
    c = curvature(model)
    t = model.topology
    boundary = np.unique(t.edges[t.edge_face_count == 1].reshape(-1))
    assert len(boundary) == 3 and not c.reliable[boundary].any() and c.reliable.sum() == len(V) - 3
    assert np.isfinite(c.k1).all()
