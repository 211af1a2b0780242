"""Cross-check with VTK's vtkPolyDataSilhouette: the same contour edges.

What VTK does (Filters/Hybrid/vtkPolyDataSilhouette.cxx): for every edge
with two faces (it keeps one "left" and one "right" face normal per edge,
by the direction the edge runs in each face), it computes d1 = n_left . w
and d2 = n_right . w and outputs the edge when d1 d2 < 0.  With a camera
and ``SetDirectionToCameraOrigin``, w is the vector from the *edge's
midpoint* to the camera position; with ``SetDirectionToCameraVector`` (or a
specified vector) it is the view direction.  The feature-angle and border
options add crease and boundary edges, so both are switched off here.

linegeo's test is per face: n_f . (eye - p_f) > tol with p_f on the face's
plane (perspective), -n_f . forward > tol (orthographic).  The edge's
midpoint lies on the planes of both of its faces, so for a perspective
camera n_f . (eye - midpoint) = n_f . (eye - p_f) exactly: the two tests
are the same predicate, and differ only in rounding and ties.  On ties
they differ by design: VTK drops an edge with d1 d2 = 0, linegeo counts an
edge-on face as back-facing (so a front face next to an edge-on face gives
a contour edge).  Cameras here are generic, so no face is within rounding
of edge-on, except in the face-on cube test, which shows the difference.

VTK's output keeps the input points (float64), so its point ids are
mapped back to vertex ids by exact coordinates.
"""

from __future__ import annotations

import numpy as np
import pytest

import linegeo
from linegeo import Camera

import meshes

pv = pytest.importorskip("pyvista")
vtk_hybrid = pytest.importorskip("vtkmodules.vtkFiltersHybrid")
vtk_rendering = pytest.importorskip("vtkmodules.vtkRenderingCore")

SIZE = (320, 240)


def vtk_contour_ids(model, camera):
    """vtkPolyDataSilhouette's edges for ``camera`` as (lo, hi) vertex ids."""
    V, F = model.vertices, model.faces
    poly = pv.PolyData(V.copy(), np.column_stack([np.full(len(F), 3), F]).ravel())
    sil = vtk_hybrid.vtkPolyDataSilhouette()
    sil.SetInputData(poly)
    sil.SetEnableFeatureAngle(0)
    sil.SetBorderEdges(0)
    sil.SetPieceInvariant(0)
    cam = vtk_rendering.vtkCamera()
    cam.SetPosition(*camera.eye)
    cam.SetFocalPoint(*(camera.eye + camera.forward))
    cam.SetViewUp(*camera.rotation[1])
    if camera.perspective:
        cam.SetViewAngle(camera.fov)
        sil.SetDirectionToCameraOrigin()
    else:
        cam.ParallelProjectionOn()
        cam.SetParallelScale(camera.ortho_height / 2)
        sil.SetDirectionToCameraVector()
    sil.SetCamera(cam)
    sil.Update()
    out = pv.wrap(sil.GetOutput())
    if out.n_lines == 0:
        return set()
    index = {tuple(p): i for i, p in enumerate(V.tolist())}
    assert len(index) == len(V)
    ids = np.array([index[tuple(p)] for p in np.asarray(out.points, np.float64).tolist()])
    cells = out.lines.reshape(-1, 3)
    assert np.all(cells[:, 0] == 2)
    return {tuple(sorted(map(int, ids[c]))) for c in cells[:, 1:]}


def linegeo_contour_ids(model, camera):
    edges = linegeo.silhouette_edges(model, camera, boundary=False)
    return {tuple(map(int, p)) for p in edges.pairs}


def facing_margin(model, camera):
    """Smallest |n_f . w| / |w| over faces (w: eye - face point, or the view
    direction): how far the view is from any tie."""
    n = model.face_normals
    if camera.perspective:
        w = camera.eye - model.vertices[model.faces].mean(axis=1)
        return float(np.min(np.abs(np.einsum("ij,ij->i", n, w)) / np.linalg.norm(w, axis=1)))
    return float(np.min(np.abs(n @ camera.forward)))


MESHES = {
    "icosphere": lambda: meshes.icosphere(3),
    "noisy icosphere": lambda: meshes.noisy_icosphere(4, sigma=0.02, seed=0),
    "torus": lambda: meshes.torus(),
    "cube": meshes.unit_cube,
    "capped cylinder": lambda: meshes.capped_cylinder(sections=24, stacks=3),
    "two spheres": lambda: meshes.two_spheres(segments=32),
    "holed cube": lambda: meshes.holed_cube(),
}

EYES = [(3.1, -2.2, 1.7), (-1.3, 2.9, -2.4), (0.37, 0.21, -3.6)]
CASES = [(name, eye, ortho) for name in MESHES for eye in EYES for ortho in (False, True)]


@pytest.mark.parametrize("name, eye, ortho", CASES,
                         ids=[f"{n}-eye{EYES.index(e)}-{'ortho' if o else 'persp'}" for n, e, o in CASES])
def test_contour_edges_agree_with_vtk(name, eye, ortho):
    model = linegeo.load(MESHES[name]())
    target = (0.05, 0.02, -0.03)
    cam = (Camera.ortho(eye, target, height=3.0, size=SIZE) if ortho
           else Camera.look_at(eye, target, fov=40.0, size=SIZE))
    assert facing_margin(model, cam) > 1e-9  # no ties: both rules must agree exactly
    ours = linegeo_contour_ids(model, cam)
    theirs = vtk_contour_ids(model, cam)
    assert len(ours) >= 4  # a cube seen from below its bottom face: a square
    assert ours == theirs, (sorted(ours - theirs)[:10], sorted(theirs - ours)[:10])


def test_face_on_cube_differs_from_vtk_exactly_by_the_edge_on_tie_break():
    """Orthographic, face on: the four side faces are exactly edge-on
    (n . forward = 0).  VTK's d1 d2 < 0 is then false for every edge, so
    it finds no contour; linegeo counts edge-on faces as back-facing and
    finds the front face's four edges.  Nudging the view by a hair, both
    find the same square of edges (the side faces now face away)."""
    model = linegeo.load(meshes.unit_cube())
    cam = Camera.ortho((0, 0, 5), (0, 0, 0), (0, 1, 0), height=3.0, size=SIZE)
    ours = linegeo_contour_ids(model, cam)
    assert vtk_contour_ids(model, cam) == set()
    P = model.vertices[model.edges]
    on_front = np.all(P[:, :, 2] == 0.5, axis=1) & (np.linalg.norm(P[:, 1] - P[:, 0], axis=1) == 1.0)
    front = {tuple(map(int, e)) for e in model.edges[on_front]}  # not the face's diagonal
    assert len(front) == 4 and ours == front
    # the same square, from VTK too, once the view leaves the tie: from a
    # hair off the axis, 1 or 2 side faces turn to the front, so compare
    # against VTK on the same nudged camera
    nudged = Camera.ortho((1e-3, 2e-3, 5), (0, 0, 0), (0, 1, 0), height=3.0, size=SIZE)
    assert linegeo_contour_ids(model, nudged) == vtk_contour_ids(model, nudged)
    # and in perspective from the same place the side faces face away: no tie
    persp = Camera.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0), size=SIZE)
    assert linegeo_contour_ids(model, persp) == vtk_contour_ids(model, persp) == front
