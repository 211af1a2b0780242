"""``inverted_hull()``: the outline shell, checked against geometry that is
known in closed form (spheres, cubes, pyramids), against peers (manifold3d
for watertightness, volume and the exact Minkowski offset; libigl for
winding numbers, distances and angle-weighted normals; trimesh for
watertightness after merging), and by hypothesis on random convex solids.

The hull's faces are wound inwards; every peer that wants an outward solid
gets the faces flipped back (``F[:, ::-1]``).
"""

from __future__ import annotations

import json
import math
import struct
import subprocess
import sys
import warnings
from pathlib import Path

import igl
import manifold3d
import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st

import linegeo
from linegeo import LinegeoError, MeshError, inverted_hull
from linegeo.cli import BUNDLED, main
from linegeo.hull import MAX_MITER, angle_weighted_normals

import meshes

SCRIPT = Path(sys.executable).with_name("linegeo")


# ------------------------------------------------------------------ helpers


def outward(hull):
    """The hull's vertices and its faces flipped back (outward winding)."""
    V = np.ascontiguousarray(hull.vertices, dtype=np.float64)
    F = np.ascontiguousarray(np.asarray(hull.faces)[:, ::-1], dtype=np.int64)
    return V, F


def manifold32(V, F):
    """The manifold3d solid exactly as the issue builds it (float32, uint32)."""
    return manifold3d.Manifold(manifold3d.Mesh(vert_properties=np.asarray(V, np.float32),
                                               tri_verts=np.asarray(F, np.uint32)))


def manifold64(V, F):
    return manifold3d.Manifold(manifold3d.Mesh64(vert_properties=np.ascontiguousarray(V, np.float64),
                                                 tri_verts=np.ascontiguousarray(F, np.uint64)))


def winding(V, F, P):
    return igl.fast_winding_number(np.ascontiguousarray(V, np.float64), np.ascontiguousarray(F, np.int64),
                                   np.ascontiguousarray(P, np.float64))


def surface_distance(P, V, F):
    """Unsigned distance from points ``P`` to the triangles ``(V, F)`` (libigl)."""
    d2, _, _ = igl.point_mesh_squared_distance(np.ascontiguousarray(P, np.float64),
                                               np.ascontiguousarray(V, np.float64),
                                               np.ascontiguousarray(F, np.int64))
    return np.sqrt(d2)


def merged_watertight(V, F):
    """trimesh's verdict after merging the vertices by position."""
    m = trimesh.Trimesh(np.asarray(V, np.float64), np.asarray(F, np.int64), process=False)
    m.merge_vertices()
    return m.is_watertight, len(m.vertices)


def split_cube():
    """The cube [0, 1]^3 as a flat-shaded export: every face has its own 4
    vertices (24 in all), two outward triangles per face."""
    V8, Q = meshes.quad_cube()
    V = V8[Q].reshape(-1, 3).copy()
    k = 4 * np.arange(6)[:, None]
    F = np.vstack([np.hstack([k, k + 1, k + 2]), np.hstack([k, k + 2, k + 3])]).astype(np.int64)
    return V, F


def thin_pyramid(a=0.05, h=2.0):
    """A square pyramid with base [-a, a]^2 at z = 0 and apex (0, 0, h)
    (vertex 4): a spike whose side faces are only atan(a/h) off vertical."""
    V = np.array([[-a, -a, 0], [a, -a, 0], [a, a, 0], [-a, a, 0], [0, 0, h]], np.float64)
    F = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [0, 2, 1], [0, 3, 2]], np.int64)
    return V, F


def sphere(r=2.0, subdivisions=3):
    V, F = meshes.icosphere(subdivisions)
    return V * r, F


def max_dihedral_deg(V, F):
    """The largest angle between adjacent face normals (trimesh, a peer)."""
    return float(np.degrees(trimesh.Trimesh(V, F, process=False).face_adjacency_angles.max()))


@pytest.fixture(scope="module")
def character():
    return linegeo.load(BUNDLED)


# -------------------------------------------------------------- sphere


def test_sphere_with_exact_normals_is_the_sphere_of_radius_r_plus_t():
    r, t = 2.0, 0.1
    V, F = sphere(r)
    model = linegeo.load((V, F))
    assert len(model.vertices) == len(V)
    assert np.allclose(np.linalg.norm(model.vertices, axis=1), r, rtol=0, atol=1e-14)
    hull = inverted_hull(model, t, normals=model.vertices / r)
    radius = np.linalg.norm(hull.vertices, axis=1)
    assert np.abs(radius - (r + t)).max() <= 1e-13


def test_sphere_hull_volume_is_negative_and_matches_the_flipped_solid():
    r, t = 2.0, 0.1
    V, F = sphere(r)
    model = linegeo.load((V, F))
    hull = inverted_hull(model, t, normals=model.vertices / r)
    signed = meshes.signed_volume(np.asarray(hull.vertices), np.asarray(hull.faces))
    assert signed < 0
    Vo, Fo = outward(hull)
    solid = manifold64(Vo, Fo)
    assert solid.status() == manifold3d.Error.NoError
    assert abs(-signed - solid.volume()) <= 1e-12 * solid.volume()
    # the hull polyhedron is the model polyhedron scaled by (r + t) / r
    model_volume = meshes.signed_volume(model.vertices, model.faces)
    assert model_volume > 0
    assert abs(-signed - model_volume * ((r + t) / r) ** 3) <= 1e-12 * model_volume
    # and it is inscribed in the true sphere of radius r + t
    assert -signed < 4.0 / 3.0 * math.pi * (r + t) ** 3


# ---------------------------------------------------------------- cube


def _unmerged_box():
    """trimesh's unit box with every face's corners split (36 vertices)."""
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    box.unmerge_vertices()
    return meshes.arrays(box)


CUBES = {"box-8": meshes.unit_cube, "split-24": split_cube, "unmerged-36": _unmerged_box}


@pytest.mark.parametrize("name", ["box-8", "split-24", "unmerged-36"])
def test_cube_hull_is_watertight_and_is_the_cube_grown_by_t(name):
    V, F = CUBES[name]()
    t = 0.07
    model = linegeo.load((V, F))
    assert len(model.vertices) == 8  # flat-shaded copies weld
    hull = inverted_hull(model, t)
    Vo, Fo = outward(hull)
    solid = manifold32(Vo, Fo)
    assert solid.status() == manifold3d.Error.NoError
    assert trimesh.Trimesh(Vo, Fo, process=False).is_watertight
    assert trimesh.Trimesh(hull.vertices, hull.faces, process=False).is_watertight
    # the grown cube: [lo - t, hi + t]^3, side 1 + 2 t
    lo, hi = V.min(axis=0), V.max(axis=0)
    side = hi - lo + 2 * t
    assert abs(solid.volume() - np.prod(side)) <= 1e-5 * np.prod(side)  # float32 solid
    assert abs(-meshes.signed_volume(Vo, np.asarray(hull.faces)) - np.prod(side)) <= 1e-12
    for axis in range(3):
        assert set(np.round(Vo[:, axis], 12)) == {round(lo[axis] - t, 12), round(hi[axis] + t, 12)}


@pytest.mark.parametrize("name", ["box-8", "split-24"])
def test_each_cube_face_copy_lies_on_its_plane_offset_by_t(name):
    V, F = CUBES[name]()
    t = 0.07
    model = linegeo.load((V, F))
    hull = inverted_hull(model, t)
    Vo, Fo = outward(hull)
    n_model = meshes.face_normals(model.vertices, model.faces)
    n_hull = meshes.face_normals(Vo, Fo)
    assert np.allclose(n_hull, n_model, atol=1e-12)  # planes parallel, winding flipped back
    d_model = np.einsum("ij,ij->i", n_model, model.vertices[model.faces[:, 0]])
    planes = set()
    for f in range(len(Fo)):
        d = n_model[f] @ Vo[Fo[f]].T  # all three corners of the face copy
        assert np.allclose(d, d_model[f] + t, rtol=0, atol=1e-12)
        planes.add((tuple(np.round(n_model[f], 9)), round(d_model[f], 9)))
    assert len(planes) == 6


# ------------------------------------------------------- the hull contains


def _contained(model, t, **kwargs):
    hull = inverted_hull(model, t, **kwargs)
    Vo, Fo = outward(hull)
    w = winding(Vo, Fo, model.vertices)
    return hull, w


@pytest.mark.parametrize("name", ["sphere", "cube", "two spheres", "cube minus cylinder", "l prism", "character"])
def test_hull_contains_every_model_vertex(name, character):
    model = {
        "sphere": lambda: linegeo.load(sphere(1.0, 2)),
        "cube": lambda: linegeo.load(meshes.unit_cube()),
        "two spheres": lambda: linegeo.load(meshes.two_spheres(1.0, 32)),
        "cube minus cylinder": lambda: linegeo.load(meshes.holed_cube()),
        "l prism": lambda: linegeo.load(meshes.l_prism()),
        "character": lambda: character,
    }[name]()
    t = 0.005 * model.scale
    hull, w = _contained(model, t)
    assert w.min() > 0.5, (name, int(np.argmin(w)), w.min())
    # and a point just outside each hull vertex, along its direction, is outside
    if name in ("sphere", "cube", "two spheres"):
        Vo, Fo = outward(hull)
        probe = hull.vertices + hull.vertex_attributes["smooth_normal"] * t
        assert winding(Vo, Fo, probe).max() < 0.5


# ------------------------------------------------------- miter and clamp


def test_cube_corner_offset_is_t_sqrt3_along_the_diagonal():
    t = 0.1
    model = linegeo.load(meshes.unit_cube())
    hull = inverted_hull(model, t)
    thick = hull.vertex_attributes["thickness"]
    assert np.allclose(thick, t * math.sqrt(3), rtol=1e-13, atol=0)
    assert (thick <= MAX_MITER * t).all()
    offset = hull.vertices - model.vertices
    assert np.allclose(offset, t * np.sign(model.vertices), rtol=0, atol=1e-13)


@pytest.mark.parametrize("max_miter", [MAX_MITER, 10.0, 50.0])
def test_spike_tip_is_clamped_to_max_miter(max_miter):
    a, h, t = 0.05, 2.0, 0.01
    V, F = thin_pyramid(a, h)
    model = linegeo.load((V, F))
    hull = inverted_hull(model, t, max_miter=max_miter)
    tip = 4
    unclamped = math.sqrt(h * h + a * a) / a  # 1 / (n_tip . n_side), n_tip = +z
    assert unclamped > 10.0
    expected = min(unclamped, max_miter) * t
    thick = hull.vertex_attributes["thickness"]
    assert thick[tip] == pytest.approx(expected, rel=1e-12)
    offset = hull.vertices[tip] - model.vertices[tip]
    assert np.allclose(offset, [0, 0, expected], rtol=0, atol=1e-14)
    assert (thick >= t * (1 - 1e-12)).all() and (thick <= max_miter * t * (1 + 1e-12)).all()


def test_default_max_miter_is_three():
    assert MAX_MITER == 3.0
    model = linegeo.load(thin_pyramid())
    hull = inverted_hull(model, 0.01)
    assert hull.vertex_attributes["thickness"][4] == pytest.approx(0.03, rel=1e-12)


def test_smooth_vertex_gets_exactly_t():
    r, t = 1.0, 0.05
    V, F = sphere(r, 3)
    assert max_dihedral_deg(V, F) < 30.0
    model = linegeo.load((V, F))
    hull = inverted_hull(model, t, crease_angle=30.0)
    assert np.array_equal(hull.vertex_attributes["thickness"], np.full(len(V), t))
    assert np.allclose(np.linalg.norm(hull.vertices - model.vertices, axis=1), t, rtol=1e-13, atol=0)
    # below its facet angles every vertex is on a crease and gets a miter > 1
    mitered = inverted_hull(model, t, crease_angle=0.5)
    assert (mitered.vertex_attributes["thickness"] > t).all()
    assert (mitered.vertex_attributes["thickness"] < 1.01 * t).all()


# ------------------------------------------------ exact offset (Minkowski)


CONVEX = {
    "cube": lambda: meshes.unit_cube(),
    "icosphere": lambda: sphere(1.0, 2),
    "thin pyramid": lambda: thin_pyramid(0.2, 1.0),
    "random hull": lambda: meshes.arrays(trimesh.convex.convex_hull(np.random.default_rng(3).normal(size=(30, 3)))),
}


@pytest.mark.parametrize("name", list(CONVEX))
def test_convex_hull_vertices_against_the_minkowski_offset(name):
    """For a convex model K the hull vertex ``v + L n`` (n in the normal
    cone at v) is at distance exactly ``L`` from K, with t <= L <= 3 t; so
    it lies outside-or-on K + B_t, and for P the polyhedral ball of manifold3d
    (inradius r_in, B_{r_in} in P in B_t): L - t <= d(p, K + P) <= L - r_in."""
    V, F = CONVEX[name]()
    model = linegeo.load((V, F))
    t = 0.05
    hull = inverted_hull(model, t)
    L = hull.vertex_attributes["thickness"]
    P = np.asarray(hull.vertices)

    d_model = surface_distance(P, model.vertices, model.faces)
    assert (d_model >= t * (1 - 1e-9)).all() and (d_model <= MAX_MITER * t * (1 + 1e-9)).all()
    assert np.allclose(d_model, L, rtol=1e-9, atol=0)
    assert (winding(model.vertices, model.faces, P) < 0.5).all()

    ball = manifold3d.Manifold.sphere(t, 24)
    Vb, Fb = meshes.arrays(ball.to_mesh64())
    nb = meshes.face_normals(Vb, Fb)
    r_in = float(np.einsum("ij,ij->i", nb, Vb[Fb[:, 0]]).min())
    assert 0.9 * t < r_in < t
    offset = manifold64(model.vertices, model.faces).minkowski_sum(ball)
    assert offset.status() == manifold3d.Error.NoError
    Vm, Fm = meshes.arrays(offset.to_mesh64())
    d_off = surface_distance(P, Vm, Fm)
    tol = 1e-9
    assert (d_off >= L - t - tol).all(), (d_off - (L - t)).min()
    assert (d_off <= L - r_in + tol).all(), (d_off - (L - r_in)).max()
    strictly_inside = (winding(Vm, Fm, P) > 0.5) & (d_off > tol)
    assert not strictly_inside.any()


# --------------------------------------------------- per-vertex thickness


def test_per_vertex_array_per_model_vertex():
    t = 0.05
    V, F = sphere(1.0, 2)
    model = linegeo.load((V, F))
    f = np.random.default_rng(0).uniform(0.0, 2.0, len(V))
    hull = inverted_hull(model, t, per_vertex=f)
    assert np.allclose(hull.vertex_attributes["thickness"], t * f, rtol=1e-14, atol=0)
    assert np.allclose(np.linalg.norm(hull.vertices - model.vertices, axis=1), t * f, rtol=1e-12, atol=1e-15)


def test_per_vertex_array_per_input_vertex_takes_the_smallest_at_a_welded_position():
    t = 0.05
    V, F = split_cube()
    model = linegeo.load((V, F))
    f = np.random.default_rng(1).uniform(0.5, 2.0, len(V))
    smallest = {}
    for p, x in zip(map(tuple, V), f):  # group the 24 copies by position
        smallest[p] = min(x, smallest.get(p, np.inf))
    expected = np.array([smallest[tuple(p)] for p in model.vertices]) * t * math.sqrt(3)
    hull = inverted_hull(model, t, per_vertex=f)
    assert np.allclose(hull.vertex_attributes["thickness"], expected, rtol=1e-13, atol=0)


def test_per_vertex_array_per_input_vertex_on_the_character():
    """The GLB of the character has one primitive per material, so the
    vertices on material seams come in several copies that load() welds: a
    per-input-vertex array gives each welded position its smallest value."""
    t = 0.01
    glb = BUNDLED.with_suffix(".glb")
    character = linegeo.load(glb)
    n_in = character.report.input_vertices
    assert n_in > len(character.vertices)
    f = np.random.default_rng(2).uniform(0.2, 1.5, n_in)
    raw = trimesh.load(glb, force="mesh", process=False)
    assert len(raw.vertices) == n_in
    smallest = {}
    for p, x in zip(map(tuple, np.asarray(raw.vertices, np.float64)), f):
        smallest[p] = min(x, smallest.get(p, np.inf))
    g = np.array([smallest[tuple(p)] for p in character.vertices])
    base = inverted_hull(character, t).vertex_attributes["thickness"]
    hull = inverted_hull(character, t, per_vertex=f)
    assert np.allclose(hull.vertex_attributes["thickness"], base * g, rtol=1e-13, atol=0)


def test_per_vertex_from_vertex_colours():
    t = 0.05
    V, F = sphere(1.0, 2)
    rng = np.random.default_rng(4)
    colours = rng.integers(0, 256, size=(len(V), 4), dtype=np.uint8)
    mesh = trimesh.Trimesh(V, F, process=False)
    mesh.visual.vertex_colors = colours
    model = linegeo.load(mesh)
    assert model.vertex_colors is not None
    for channel, col in (("alpha", 3), ("red", 0), ("green", 1), ("blue", 2)):
        hull = inverted_hull(model, t, per_vertex=channel)
        expected = t * colours[:, col] / 255.0
        assert np.allclose(hull.vertex_attributes["thickness"], expected, rtol=1e-14, atol=0), channel
        moved = np.linalg.norm(hull.vertices - model.vertices, axis=1)
        assert np.allclose(moved, expected, rtol=1e-12, atol=1e-15), channel


def test_per_vertex_from_a_function_of_position():
    t = 0.05
    V, F = sphere(1.0, 2)
    model = linegeo.load((V, F))
    before = model.vertices.copy()
    seen = []

    def f(P):
        seen.append(P.copy())
        out = 1.0 + 0.5 * P[:, 2]
        P[:] = 0.0  # a careless function must not reach the model
        return out

    hull = inverted_hull(model, t, per_vertex=f)
    assert len(seen) == 1 and np.array_equal(seen[0], before)
    assert np.array_equal(model.vertices, before)
    assert np.allclose(hull.vertex_attributes["thickness"], t * (1 + 0.5 * before[:, 2]), rtol=1e-14, atol=0)
    assert np.allclose(hull.vertices, before + angle_weighted_normals(model) * (t * (1 + 0.5 * before[:, 2]))[:, None],
                       rtol=0, atol=1e-15)


# ---------------------------------------------------- per-label thickness


def _label_vertices(model, name):
    """Vertices of the faces labelled ``name``, and those all of whose faces are."""
    code = model.label_names.index(name)
    sel = model.labels == code
    inc = np.bincount(model.faces.ravel(), minlength=len(model.vertices))
    inc_sel = np.bincount(model.faces[sel].ravel(), minlength=len(model.vertices))
    return inc_sel > 0, (inc_sel == inc) & (inc > 0), sel


def test_no_outline_on_the_eyes(character):
    t = 0.01
    touches, _, eye_faces = _label_vertices(character, "eyes")
    assert touches.any() and eye_faces.any()
    base = inverted_hull(character, t)
    hull = inverted_hull(character, t, per_label={"eyes": 0})
    assert np.array_equal(hull.vertices[touches], character.vertices[touches])
    assert (hull.vertex_attributes["thickness"][touches] == 0).all()
    rest = ~touches
    assert np.array_equal(hull.vertex_attributes["thickness"][rest], base.vertex_attributes["thickness"][rest])
    assert (np.linalg.norm(hull.vertices[rest] - character.vertices[rest], axis=1) > 0.5 * t).all()
    # the eye faces of the hull are the model's faces, not degenerate ones
    areas = trimesh.Trimesh(hull.vertices, hull.faces, process=False).area_faces
    assert np.allclose(areas[eye_faces], character.face_areas[eye_faces], rtol=1e-12, atol=0)
    assert areas.min() > 0


def test_per_label_factor_scales_the_vertices_of_that_part_only(character):
    t = 0.01
    touches, only, _ = _label_vertices(character, "hat")
    assert only.any() and (touches & ~only).any()
    base = inverted_hull(character, t).vertex_attributes["thickness"]
    thick = inverted_hull(character, t, per_label={"hat": 2.0}).vertex_attributes["thickness"]
    assert np.allclose(thick[only], 2.0 * base[only], rtol=1e-14, atol=0)
    assert np.array_equal(thick[~only], base[~only])  # a shared vertex takes the smaller factor, 1
    thin = inverted_hull(character, t, per_label={"hat": 0.5}).vertex_attributes["thickness"]
    assert np.allclose(thin[touches], 0.5 * base[touches], rtol=1e-14, atol=0)
    assert np.array_equal(thin[~touches], base[~touches])


def test_per_label_colour(character):
    t = 0.01
    touches, _, eye_faces = _label_vertices(character, "eyes")
    _, _, hat_faces = _label_vertices(character, "hat")
    hull = inverted_hull(character, t, per_label={"eyes": {"thickness": 0.0, "color": (1.0, 0.0, 0.0)},
                                                 "hat": {"color": (0.0, 1.0, 0.0, 0.5)}})
    fc = hull.metadata["face_colors"]
    assert fc.shape == (len(character.faces), 4)
    assert np.array_equal(fc[eye_faces], np.tile([1.0, 0.0, 0.0, 1.0], (eye_faces.sum(), 1)))
    assert np.array_equal(fc[hat_faces], np.tile([0.0, 1.0, 0.0, 0.5], (hat_faces.sum(), 1)))
    assert np.isnan(fc[~eye_faces & ~hat_faces]).all()
    assert np.array_equal(hull.vertices[touches], character.vertices[touches])
    base = inverted_hull(character, t).vertex_attributes["thickness"]
    assert np.array_equal(hull.vertex_attributes["thickness"][~touches], base[~touches])  # hat keeps factor 1


def test_zero_thickness_gives_the_model_itself_with_no_degenerate_face(character):
    hull = inverted_hull(character, 0.0)
    assert np.array_equal(hull.vertices, character.vertices)
    assert np.array_equal(hull.faces, character.faces[:, ::-1])
    areas = trimesh.Trimesh(hull.vertices, hull.faces, process=False).area_faces
    assert np.allclose(areas, character.face_areas, rtol=1e-12, atol=0)
    assert areas.min() > 0
    assert (hull.vertex_attributes["thickness"] == 0).all()


# ---------------------------------------------------- hard edges do not crack


def _naive_hull(V, F, t):
    """Each split copy moves along the normal of its own face."""
    N = meshes.face_normals(V, F)
    n = np.zeros_like(V)
    n[F.ravel()] = np.repeat(N, 3, axis=0)  # every split vertex belongs to one planar face
    return V + t * n, F[:, ::-1]


@pytest.mark.parametrize("name", ["split cube", "unmerged box", "cube minus cylinder soup", "l prism soup"])
def test_flat_shaded_export_gives_a_closed_hull_where_the_naive_one_cracks(name):
    V, F = {
        "split cube": split_cube,
        "unmerged box": _unmerged_box,
        "cube minus cylinder soup": lambda: meshes.soup(*meshes.holed_cube()),
        "l prism soup": lambda: meshes.soup(*meshes.l_prism()),
    }[name]()
    t = 0.02
    watertight_input, _ = merged_watertight(V, F)
    assert watertight_input  # the input is closed once welded
    hull = inverted_hull(linegeo.load((V, F)), t)
    ok, _ = merged_watertight(hull.vertices, hull.faces)
    assert ok
    Vo, Fo = outward(hull)
    assert manifold32(Vo, Fo).status() == manifold3d.Error.NoError
    naive_V, naive_F = _naive_hull(V, F, t)
    cracked, n_naive = merged_watertight(naive_V, naive_F)
    assert not cracked
    assert n_naive > len(hull.vertices)


def merged_by_position(V, F):
    """``(V, F)`` with exactly coincident vertices merged (np.unique), for
    peers that want one vertex per position (manifold3d)."""
    U, inv = np.unique(np.asarray(V, np.float64), axis=0, return_inverse=True)
    return U, inv.reshape(-1)[np.asarray(F)]


def test_split_cube_loaded_unwelded_gives_the_welded_hull():
    """The issue: ``load(weld=False)`` keeps the 24 copies of a flat-shaded
    cube's corners, and each copy used to move along its own face's normal
    (cracks ``t sqrt 2`` wide along all 12 edges).  Copies of a position
    now share one direction and one length: the hull is the welded one."""
    V, F = split_cube()
    t = 0.07
    model = linegeo.load((V, F), weld=False)
    assert len(model.vertices) == 24 and np.array_equal(model.faces, F)
    assert (model.topology.edge_face_count == 1).sum() == 24  # split along every cube edge
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # closed by position: no "open mesh" warning
        hull = inverted_hull(model, t)
    # the model's layout is kept: 24 vertices, the faces reversed, identity map
    assert len(hull.vertices) == 24 and np.array_equal(hull.faces, F[:, ::-1])
    assert np.array_equal(hull.metadata["vertex_map"], np.arange(24))

    # same positions, directions and lengths as the hull of the welded cube
    welded = linegeo.load((V, F))
    assert len(welded.vertices) == 8
    ref = inverted_hull(welded, t)
    at = welded.vertex_map  # input vertex -> welded vertex
    assert np.abs(hull.vertices - ref.vertices[at]).max() <= 1e-12
    assert np.abs(hull.vertex_attributes["smooth_normal"] - ref.vertex_attributes["smooth_normal"][at]).max() <= 1e-12
    assert np.abs(hull.vertex_attributes["thickness"] - ref.vertex_attributes["thickness"][at]).max() <= 1e-12
    assert np.allclose(hull.vertex_attributes["thickness"], t * math.sqrt(3), rtol=1e-13, atol=0)  # the miter
    assert np.array_equal(angle_weighted_normals(model), hull.vertex_attributes["smooth_normal"])

    # watertight: the copies of a corner land on one point ...
    _, inv = np.unique(V, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    spread = np.zeros(8)
    np.maximum.at(spread, inv, np.linalg.norm(hull.vertices - ref.vertices[at], axis=1))
    assert spread.max() <= 1e-12
    ok, n_merged = merged_watertight(hull.vertices, hull.faces)
    assert ok and n_merged == 8
    # ... and manifold3d accepts it once merged by position
    Vm, Fm = merged_by_position(*outward(hull))
    assert len(Vm) == 8
    solid = manifold32(Vm, Fm)
    assert solid.status() == manifold3d.Error.NoError
    assert abs(solid.volume() - (1 + 2 * t) ** 3) <= 1e-5 * (1 + 2 * t) ** 3  # float32 solid

    # every face copy lies on its cube face's plane pushed out by exactly t:
    # the planes x, y, z = -t and = 1 + t
    Vo, Fo = outward(hull)
    n_model = meshes.face_normals(model.vertices, model.faces)
    d_model = np.einsum("ij,ij->i", n_model, model.vertices[model.faces[:, 0]])
    d_hull = np.einsum("ij,ikj->ik", n_model, Vo[Fo])  # (12, 3): every corner of every face copy
    assert np.abs(d_hull - (d_model[:, None] + t)).max() <= 1e-12
    assert np.allclose(meshes.face_normals(Vo, Fo), n_model, rtol=0, atol=1e-12)
    assert set(np.round(Vo.ravel(), 12)) == {round(-t, 12), round(1 + t, 12)}


def test_unwelded_split_cube_from_a_file_gives_the_welded_hull(tmp_path):
    """The same through a file: a flat-shaded PLY export (the hard edges as
    split vertices), read with ``weld=False``."""
    src = tmp_path / "cube.ply"
    trimesh.Trimesh(*split_cube(), process=False).export(src)
    t = 0.05
    model = linegeo.load(src, weld=False)
    welded = linegeo.load(src)
    assert len(model.vertices) == 24 and len(welded.vertices) == 8
    hull = inverted_hull(model, t)
    ref = inverted_hull(welded, t)
    assert np.abs(hull.vertices - ref.vertices[welded.vertex_map]).max() <= 1e-12
    assert merged_watertight(hull.vertices, hull.faces) == (True, 8)


def test_unwelded_copies_share_one_thickness_factor():
    """Per-copy inputs that differ (an array per vertex, vertex colours, labels
    on either side of a seam) would open a crack: the copies of a position
    take the smallest of their factors, as welding does for input vertices."""
    V, F = split_cube()
    t = 0.05
    model = linegeo.load((V, F), weld=False)
    _, inv = np.unique(V, axis=0, return_inverse=True)
    inv = inv.reshape(-1)

    def smallest_per_position(f):
        g = np.full(8, np.inf)
        np.minimum.at(g, inv, f)
        return g[inv]

    f = np.random.default_rng(5).uniform(0.5, 2.0, len(V))
    hull = inverted_hull(model, t, per_vertex=f)
    assert np.allclose(hull.vertex_attributes["thickness"], smallest_per_position(f) * t * math.sqrt(3),
                       rtol=1e-13, atol=0)
    assert merged_watertight(hull.vertices, hull.faces) == (True, 8)
    # the same through the welded model, per input vertex
    welded = linegeo.load((V, F))
    ref = inverted_hull(welded, t, per_vertex=f)
    assert np.abs(hull.vertices - ref.vertices[welded.vertex_map]).max() <= 1e-12

    # vertex colours that differ between the copies of a corner
    colours = np.random.default_rng(6).integers(0, 256, size=(len(V), 4), dtype=np.uint8)
    mesh = trimesh.Trimesh(V, F, process=False)
    mesh.visual.vertex_colors = colours
    coloured = linegeo.load(mesh, weld=False)
    assert np.array_equal(coloured.vertex_colors, colours)
    hull = inverted_hull(coloured, t, per_vertex="red")
    expected = smallest_per_position(colours[:, 0] / 255.0) * t * math.sqrt(3)
    assert np.allclose(hull.vertex_attributes["thickness"], expected, rtol=1e-13, atol=0)
    assert merged_watertight(hull.vertices, hull.faces) == (True, 8)

    # a label with factor 0 on the top face (z = 1): its corners stay put in
    # every copy, the faces at z = 0 keep the full offset
    top = meshes.face_normals(V, F)[:, 2] > 0.5
    labelled = linegeo.load((V, F), labels=np.where(top, "top", "rest"), weld=False)
    hull = inverted_hull(labelled, t, per_label={"top": 0.0})
    up = V[:, 2] == 1.0
    assert np.array_equal(hull.vertices[up], V[up])
    assert np.allclose(hull.vertex_attributes["thickness"][~up], t * math.sqrt(3), rtol=1e-13, atol=0)
    assert merged_watertight(hull.vertices, hull.faces) == (True, 8)


def test_unwelded_face_with_two_corners_at_one_position_changes_nothing():
    """A face whose corners are two copies of one position and another
    vertex has no area; welding drops it, so must the hull's grouping (it
    neither bends the normals nor shortens a miter)."""
    V, F = split_cube()
    extra = np.vstack([V, V[[0]]])  # vertex 24: a second copy of corner 0
    sliver = np.array([[0, 24, 1]])
    Fx = np.vstack([F, sliver])
    t = 0.05
    model = linegeo.load((extra, Fx), weld=False)
    assert len(model.faces) == 13 and model.topology.degenerate[12]
    welded = linegeo.load((extra, Fx))
    assert len(welded.faces) == 12  # dropped: a repeated corner once welded
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hull = inverted_hull(model, t)
    ref = inverted_hull(welded, t)
    assert np.abs(hull.vertices - ref.vertices[welded.vertex_map]).max() <= 1e-12
    assert np.allclose(hull.vertex_attributes["thickness"], t * math.sqrt(3), rtol=1e-13, atol=0)


def test_unwelded_given_split_normals_are_shared_per_position():
    """Given normals that differ between the copies of a position (a file's
    split normals: each copy its face's) are replaced by their normalised sum."""
    V, F = split_cube()
    t = 0.05
    model = linegeo.load((V, F), weld=False)
    split_normals = np.zeros_like(V)
    split_normals[F.ravel()] = np.repeat(meshes.face_normals(V, F), 3, axis=0)
    hull = inverted_hull(model, t, normals=split_normals)
    diagonal = np.sign(V - 0.5) / math.sqrt(3)
    assert np.allclose(hull.vertex_attributes["smooth_normal"], diagonal, rtol=0, atol=1e-15)
    assert np.allclose(hull.vertices, inverted_hull(model, t).vertices, rtol=0, atol=1e-12)
    assert merged_watertight(hull.vertices, hull.faces) == (True, 8)
    # given normals that agree at every position are kept exactly
    same = inverted_hull(model, t, normals=diagonal * 2.0)
    assert np.array_equal(same.vertex_attributes["smooth_normal"], diagonal)


def test_unwelded_given_normals_that_cancel_are_rejected():
    V, F = meshes.doubled(*meshes.unit_cube())  # two coincident cubes
    model = linegeo.load((V, F), weld=False)
    assert len(model.vertices) == 16
    normals = np.sign(V)
    normals[8:] *= -1.0  # the second copy of each corner points the other way
    with pytest.raises(LinegeoError, match="cancel"):
        inverted_hull(model, 0.1, normals=normals)



# ------------------------------------------------------------- attributes


@pytest.mark.parametrize("name", ["cube", "character", "l prism"])
def test_smooth_normal_attribute_is_the_angle_weighted_normal(name, character):
    model = {"cube": lambda: linegeo.load(meshes.unit_cube()), "character": lambda: character,
             "l prism": lambda: linegeo.load(meshes.l_prism())}[name]()
    hull = inverted_hull(model, 0.01)
    n = hull.vertex_attributes["smooth_normal"]
    assert n.shape == (len(model.vertices), 3)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0, rtol=0, atol=1e-14)
    assert np.array_equal(n, angle_weighted_normals(model))
    peer = igl.per_vertex_normals(model.vertices, model.faces,
                                  igl.PerVertexNormalsWeightingType.PER_VERTEX_NORMALS_WEIGHTING_TYPE_ANGLE)
    assert np.allclose(n, peer, rtol=0, atol=1e-10)
    if name == "cube":
        assert np.allclose(n, np.sign(model.vertices) / math.sqrt(3), rtol=0, atol=1e-14)


def test_thickness_attribute_and_metadata(character):
    t = 0.01
    hull = inverted_hull(character, t)
    moved = np.linalg.norm(hull.vertices - character.vertices, axis=1)
    thick = hull.vertex_attributes["thickness"]
    assert np.allclose(moved, thick, rtol=1e-12, atol=0)
    assert (thick >= t * (1 - 1e-12)).all() and (thick <= MAX_MITER * t * (1 + 1e-12)).all()
    assert (thick > t * 1.01).any() and (thick == t).any()  # creases and smooth places both
    assert np.array_equal(hull.faces, character.faces[:, ::-1])
    md = hull.metadata
    assert np.array_equal(md["labels"], character.labels)
    assert list(md["label_names"]) == list(character.label_names)
    assert set(character.label_names) == {"band", "hat", "nose", "eyes", "clothes", "skin"}
    assert np.array_equal(md["vertex_map"], np.arange(len(character.vertices)))
    assert md["face_colors"].shape == (len(character.faces), 4) and np.isnan(md["face_colors"]).all()
    assert md["thickness"] == t
    assert meshes.signed_volume(np.asarray(hull.vertices), np.asarray(hull.faces)) < 0


def test_metadata_is_a_copy_of_the_model_labels(character):
    before = character.labels.copy()
    hull = inverted_hull(character, 0.01)
    hull.metadata["labels"][:] = 0
    assert np.array_equal(character.labels, before)


def test_given_zero_length_normal_is_rejected_or_reported_truthfully():
    """A zero row among given normals has no direction: either refuse it, or
    the hull's attributes must tell the truth (unit direction, offset length
    equal to the vertex's distance moved)."""
    model = linegeo.load(meshes.unit_cube())
    normals = np.sign(model.vertices)
    normals[0] = 0.0
    try:
        hull = inverted_hull(model, 0.1, normals=normals)
    except LinegeoError:
        return
    moved = np.linalg.norm(hull.vertices - model.vertices, axis=1)
    assert np.allclose(moved, hull.vertex_attributes["thickness"], rtol=1e-12, atol=1e-15), \
        (moved[0], hull.vertex_attributes["thickness"][0])
    assert np.allclose(np.linalg.norm(hull.vertex_attributes["smooth_normal"], axis=1), 1.0)


# -------------------------------------------------------------- bad input


@pytest.fixture(scope="module")
def cube_model():
    return linegeo.load(meshes.unit_cube())


BAD = {
    "negative thickness": dict(thickness=-0.1),
    "nan thickness": dict(thickness=float("nan")),
    "inf thickness": dict(thickness=float("inf")),
    "text thickness": dict(thickness="thick"),
    "None thickness": dict(thickness=None),
    "per_vertex too short": dict(per_vertex=np.ones(7)),
    "per_vertex too long": dict(per_vertex=np.ones(9)),
    "per_vertex negative": dict(per_vertex=-np.ones(8)),
    "per_vertex nan": dict(per_vertex=np.full(8, np.nan)),
    "per_vertex function wrong length": dict(per_vertex=lambda P: np.ones(3)),
    "per_vertex unknown channel": dict(per_vertex="purple"),
    "per_vertex colours missing": dict(per_vertex="alpha"),
    "per_label negative": dict(per_label={"default": -1.0}),
    "per_label negative dict": dict(per_label={"default": {"thickness": -2.0}}),
    "per_label inf": dict(per_label={"default": float("inf")}),
    "per_label unknown name": dict(per_label={"eyes": 0.0}),
    "normals wrong shape": dict(normals=np.ones((8, 2))),
    "normals wrong count": dict(normals=np.ones((7, 3))),
    "normals nan": dict(normals=np.full((8, 3), np.nan)),
    "normals bad word": dict(normals="flat"),
    "max_miter below one": dict(max_miter=0.5),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_raises_linegeo_error(case, cube_model):
    kwargs = dict(BAD[case])
    t = kwargs.pop("thickness", 0.1)
    with pytest.raises(LinegeoError) as info:
        inverted_hull(cube_model, t, **kwargs)
    assert len(str(info.value)) > 10


def test_unknown_label_error_names_the_label(cube_model):
    with pytest.raises(LinegeoError, match="eyes"):
        inverted_hull(cube_model, 0.1, per_label={"eyes": 0.0})


@pytest.mark.parametrize("value", ["abc", None, {"thickness": "x"}, {"color": (1, 2, 3, 4, 5)}],
                         ids=["text", "None", "text thickness", "five-component colour"])
def test_per_label_values_that_are_not_numbers_raise_linegeo_error(value, cube_model):
    with pytest.raises(LinegeoError):
        inverted_hull(cube_model, 0.1, per_label={"default": value})


def test_not_a_model_raises_linegeo_error():
    with pytest.raises(LinegeoError):
        inverted_hull(meshes.unit_cube(), 0.1)


def test_open_mesh_gives_an_open_hull_with_a_warning():
    V, F = meshes.open_cylinder(1.0, 1.0, 12)
    model = linegeo.load((V, F))
    t = 0.05
    with pytest.warns(UserWarning, match="open"):
        hull = inverted_hull(model, t)
    m = trimesh.Trimesh(hull.vertices, hull.faces, process=False)
    assert not m.is_watertight
    edges = meshes.edge_face_lists(np.asarray(hull.faces))
    assert sum(len(f) == 1 for f in edges.values()) == 24  # the two rims
    assert np.isfinite(hull.vertices).all()
    assert (np.linalg.norm(hull.vertices - model.vertices, axis=1) >= t * (1 - 1e-12)).all()
    # the tube grows outwards: the rim vertices move away from the axis
    assert (np.linalg.norm(hull.vertices[:, :2], axis=1) > 1.0).all()


def test_closed_mesh_gives_no_warning(cube_model):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        inverted_hull(cube_model, 0.1)


@pytest.mark.parametrize("source", ["pair", "trimesh"])
def test_mesh_without_faces_cannot_be_loaded(source):
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float64)
    F = np.zeros((0, 3), np.int64)
    src = (V, F) if source == "pair" else trimesh.Trimesh(V, F, process=False)
    with pytest.raises(MeshError):
        linegeo.load(src)


# -------------------------------------------------------------------- CLI


def run_cli(*args):
    cmd = [str(SCRIPT)] if SCRIPT.exists() else [sys.executable, "-m", "linegeo.cli"]
    return subprocess.run(cmd + [str(a) for a in args], capture_output=True, text=True, timeout=120)


def _load_back(path):
    loaded = trimesh.load(path, process=False)
    if isinstance(loaded, trimesh.Scene):
        geoms = list(loaded.geometry.values())
        assert len(geoms) == 1
        loaded = geoms[0]
    return loaded


@pytest.mark.parametrize("ext, atol", [("obj", 1e-7), ("glb", 1e-6)])
def test_cli_hull_writes_a_file_trimesh_loads_back(tmp_path, ext, atol, capsys, character):
    out = tmp_path / f"hull.{ext}"
    assert main(["hull", "-o", str(out), "--thickness", "0.02"]) == 0
    assert "wrote" in capsys.readouterr().out
    expected = inverted_hull(character, 0.02)
    got = _load_back(out)
    assert len(got.faces) == len(expected.faces)
    assert np.allclose(got.vertices, expected.vertices, rtol=0, atol=atol)
    assert np.array_equal(got.faces, expected.faces)
    assert np.allclose(got.vertex_normals, expected.vertex_attributes["smooth_normal"], rtol=0, atol=1e-6)
    assert meshes.signed_volume(np.asarray(got.vertices, np.float64), np.asarray(got.faces)) < 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]


def test_cli_hull_console_script_writes_ply_of_a_given_mesh(tmp_path):
    src = tmp_path / "cube.ply"
    trimesh.Trimesh(*split_cube(), process=False).export(src)
    out = tmp_path / "out" / "hull.ply"
    proc = run_cli("hull", src, "-o", out, "--thickness", "0.1", "--crease-angle", "30", "--screen-width", "3")
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    got = _load_back(out)
    assert len(got.faces) == 12
    expected = inverted_hull(linegeo.load(src), 0.1)
    assert np.allclose(got.vertices, expected.vertices, rtol=0, atol=1e-6)
    assert set(np.round(np.asarray(got.vertices).ravel(), 5)) == {-0.1, 1.1}
    assert sorted(p.name for p in out.parent.iterdir()) == ["hull.ply"]


def _glb_json(path):
    data = Path(path).read_bytes()
    assert data[:4] == b"glTF"
    n = struct.unpack("<I", data[12:16])[0]
    assert data[16:20] == b"JSON"
    return data[20:20 + n].decode("utf-8")


def test_cli_glb_is_strict_json(tmp_path):
    """glTF's JSON chunk must be RFC 8259 JSON (browsers read it with
    JSON.parse): no NaN or Infinity literals."""
    out = tmp_path / "hull.glb"
    assert main(["hull", str(BUNDLED), "-o", str(out), "--thickness", "0.02", "--screen-width", "4"]) == 0
    text = _glb_json(out)

    def reject(constant):
        raise ValueError(f"non-JSON literal {constant} in the glTF JSON chunk")

    doc = json.loads(text, parse_constant=reject)
    assert doc["asset"]["version"] == "2.0"


def test_cli_glb_records_the_screen_width(tmp_path):
    out = tmp_path / "hull.glb"
    assert main(["hull", str(BUNDLED), "-o", str(out), "--thickness", "0.02", "--screen-width", "4"]) == 0
    doc = json.loads(_glb_json(out))  # lenient: NaN accepted here
    extras = doc["meshes"][0].get("extras") or doc.get("extras") or {}
    assert extras.get("screen_width_px") == 4.0


def run_main(args, capsys):
    """``linegeo.cli.main`` in this process: (status, stdout, stderr).
    argparse errors leave through SystemExit, as in the console script."""
    try:
        rc = main([str(a) for a in args])
    except SystemExit as exc:
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


HULL_FAILURES = {
    "bad extension": lambda d: ["hull", "-o", d / "hull.txt", "--thickness", "0.1"],
    "no extension": lambda d: ["hull", "-o", d / "hull", "--thickness", "0.1"],
    "negative thickness": lambda d: ["hull", "-o", d / "hull.ply", "--thickness", "-1"],
    "nan thickness": lambda d: ["hull", "-o", d / "hull.ply", "--thickness", "nan"],
    "missing thickness": lambda d: ["hull", "-o", d / "hull.ply"],
    "missing mesh": lambda d: ["hull", d.parent / "nope.obj", "-o", d / "hull.ply", "--thickness", "0.1"],
}


@pytest.mark.parametrize("case", list(HULL_FAILURES))
def test_cli_hull_failures_are_one_line_and_write_nothing(tmp_path, case, capsys):
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    rc, out, err = run_main(HULL_FAILURES[case](out_dir), capsys)
    assert rc not in (0, None)
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("linegeo: error: ") and len(lines[0]) > 20
    assert "Traceback" not in err + out
    assert list(out_dir.iterdir()) == []
    if case == "missing mesh":
        assert "nope.obj" in lines[0]
    if "thickness" in case:
        assert "thickness" in lines[0]


def test_cli_hull_of_an_open_mesh_warns_and_writes(tmp_path, capsys):
    src = tmp_path / "tube.ply"
    trimesh.Trimesh(*meshes.open_cylinder(), process=False).export(src)
    out = tmp_path / "hull.ply"
    assert main(["hull", str(src), "-o", str(out), "--thickness", "0.05"]) == 0
    err = capsys.readouterr().err
    assert err.startswith("linegeo: warning: ") and "open" in err
    assert len(_load_back(out).faces) == 24


# ------------------------------------------------------------- hypothesis


@settings(max_examples=25)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(6, 40), t=st.floats(1e-3, 0.2),
       stretch=st.floats(0.3, 3.0))
def test_random_convex_solids(seed, n, t, stretch):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n, 3)) * np.array([1.0, stretch, 1.0 / stretch])
    model = linegeo.load(meshes.arrays(trimesh.convex.convex_hull(pts)))
    hull = inverted_hull(model, t)
    Vo, Fo = outward(hull)
    w = winding(Vo, Fo, np.vstack([model.vertices, model.vertices.mean(axis=0)]))
    assert w.min() > 0.5
    d = surface_distance(hull.vertices, model.vertices, model.faces)
    assert (d >= t * (1 - 1e-9)).all(), (d / t).min()
    assert (d <= MAX_MITER * t * (1 + 1e-9)).all(), (d / t).max()
    assert np.allclose(d, hull.vertex_attributes["thickness"], rtol=1e-8, atol=0)


def split_vertices(V, F, rng, copies):
    """``(V, F)`` with the corners of each vertex spread at random over
    ``copies`` coincident copies of it (``None``: every corner its own copy,
    a soup), the copies numbered in a random order."""
    c = np.arange(F.size).reshape(F.shape) if copies is None else rng.integers(0, copies, size=F.shape)
    key = F * (F.size if copies is None else copies) + c
    used, inv = np.unique(key.ravel(), return_inverse=True)
    order = rng.permutation(len(used))
    Vs = np.empty((len(used), 3))
    Vs[order] = V[F.ravel()[np.unique(inv.reshape(-1), return_index=True)[1]]]
    return Vs, order[inv.reshape(-1)].reshape(F.shape)


CLOSED = {
    "cube": meshes.unit_cube,
    "icosphere": lambda: meshes.icosphere(1),
    "l prism": meshes.l_prism,
    "cube minus cylinder": lambda: meshes.holed_cube(segments=12),
}


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(list(CLOSED)), seed=st.integers(0, 2**32 - 1),
       copies=st.sampled_from([1, 2, 3, 5, None]), t=st.floats(1e-3, 0.2),
       crease_angle=st.sampled_from([5.0, 30.0, 60.0, 100.0]), label_factor=st.floats(0.0, 2.0),
       wave=st.booleans())
def test_random_vertex_splits_give_the_welded_hull(name, seed, copies, t, crease_angle, label_factor, wave):
    """A closed mesh whose vertices are split at random into coincident
    copies (as exporters do at seams and hard edges), loaded with
    ``weld=False``: its hull has, at every face corner, the position,
    direction and length of the hull of the welded mesh, and is closed."""
    V, F = CLOSED[name]()
    rng = np.random.default_rng(seed)
    Vs, Fs = split_vertices(V, F, rng, copies)
    assert np.array_equal(Vs[Fs], V[F])
    labels = rng.integers(0, 2, len(F))
    welded = linegeo.load((V, F), labels=labels)
    model = linegeo.load((Vs, Fs), labels=labels, weld=False)
    assert len(welded.vertices) == len(V) and len(model.vertices) == len(Vs)
    assert np.array_equal(welded.faces, F) and np.array_equal(model.faces, Fs)  # no winding fix either way
    kwargs = dict(crease_angle=crease_angle,
                  per_label={name: label_factor for name in welded.label_names if name == "1"} or None,
                  per_vertex=(lambda P: 1.0 + 0.5 * np.sin(5.0 * P[:, 0])) if wave else None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # both closed: no warning
        ref = inverted_hull(welded, t, **kwargs)
        hull = inverted_hull(model, t, **kwargs)
    assert np.abs(hull.vertices[Fs] - ref.vertices[F]).max() <= 1e-12
    for key in ("smooth_normal", "thickness"):
        assert np.abs(hull.vertex_attributes[key][Fs] - ref.vertex_attributes[key][F]).max() <= 1e-12, key
    assert np.array_equal(hull.faces, Fs[:, ::-1])
    assert merged_watertight(hull.vertices, hull.faces) == (True, len(V))


def test_zero_area_face_does_not_stretch_the_miter():
    """A collinear (zero-area) face at a cube corner has no plane, so it
    leaves the corner's miter as the cube's faces make it: t * sqrt(3)."""
    V, F = meshes.unit_cube()
    V = np.vstack([V, 0.5 * (V[0] + V[1])])  # the middle of an edge from corner 0
    F = np.vstack([F, [[0, len(V) - 1, 1]]])  # corners 0, mid, 1: collinear, zero area
    model = linegeo.load((V, F), weld=False)
    t = 0.05
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (the added face leaves the mesh open: not what is tested)
        hull = linegeo.inverted_hull(model, t)
    length = hull.vertex_attributes["thickness"]
    assert np.isclose(length[0], t * np.sqrt(3), rtol=1e-12), length[0]
