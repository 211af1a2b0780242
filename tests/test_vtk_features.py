"""Cross-check with VTK's vtkFeatureEdges (through pyvista): on the same
meshes and feature angle, linegeo's boundary, crease and non-manifold edge
sets are identical to VTK's, one kind at a time.

VTK's output has its own point numbering, so its points are mapped back to
input vertex ids by their exact coordinates (VTK keeps float64 points).
The inputs are consistently wound and have no zero-area faces (VTK takes a
zero normal as 90 degrees from everything; linegeo never creases there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import linegeo

import meshes

pv = pytest.importorskip("pyvista")

VTK_FLAG = {"boundary": "boundary_edges", "crease": "feature_edges", "nonmanifold": "non_manifold_edges"}


def vtk_edge_ids(V, F, angle, kind):
    """VTK's edges of one kind as a set of (lo, hi) input vertex ids."""
    faces = np.column_stack([np.full(len(F), 3), F]).ravel()
    poly = pv.PolyData(np.asarray(V, np.float64), faces)
    opts = {flag: False for flag in VTK_FLAG.values()}
    opts[VTK_FLAG[kind]] = True
    out = poly.extract_feature_edges(angle, manifold_edges=False, **opts)
    if out.n_lines == 0:
        return set()
    index = {tuple(p): i for i, p in enumerate(np.asarray(V, np.float64).tolist())}
    assert len(index) == len(V), "input vertices must be distinct points"
    ids = np.array([index[tuple(p)] for p in np.asarray(out.points, np.float64).tolist()])
    cells = out.lines.reshape(-1, 3)
    assert np.all(cells[:, 0] == 2)
    return {tuple(sorted(map(int, ids[c]))) for c in cells[:, 1:]}


def linegeo_edge_ids(V, F, angle, kind):
    """linegeo's edges of one kind as (lo, hi) input vertex ids."""
    model = linegeo.load((V, F))
    # no welding happens on these inputs, so model ids are input ids
    np.testing.assert_array_equal(model.vertex_map, np.arange(len(V)))
    edges = linegeo.feature_edges(model, angle, kinds=[kind])
    return {tuple(map(int, p)) for p in edges.pairs}, model


def near_ties(model, angle, tol=1e-6):
    """Edges whose normals' cosine is within tol of cos(angle): VTK keeps
    face normals in float32, so such edges may legitimately differ."""
    c = model.topology.edge_cos
    with np.errstate(invalid="ignore"):
        tie = np.abs(c - math.cos(math.radians(angle))) < tol
    return {tuple(map(int, e)) for e in model.edges[tie]}


def two_cubes_on_an_edge():
    V, F = meshes.unit_cube()
    V2 = np.vstack([V, V + [1.0, 1.0, 0.0]])
    F2 = np.vstack([F, F + len(V)])
    # weld the two shared corners by hand so VTK sees the shared edge too
    index, remap, keep = {}, np.zeros(len(V2), int), []
    for i, p in enumerate(map(tuple, V2)):
        if p not in index:
            index[p] = len(keep)
            keep.append(i)
        remap[i] = index[p]
    return V2[keep], remap[F2]


def noisy_sphere():
    return meshes.noisy_icosphere(4, sigma=0.01, seed=11)


def noisy_sphere_with_holes():
    V, F = meshes.noisy_icosphere(4, sigma=0.01, seed=12)
    return meshes.with_holes(V, F, n_holes=8, seed=5)


MESHES = {
    "cube": meshes.unit_cube,
    "cylinder": lambda: meshes.cylinder(sections=16),
    "icosphere": lambda: meshes.icosphere(1),
    "open cylinder": lambda: meshes.open_cylinder(n=10),
    "fin": meshes.fin,
    "two cubes on an edge": two_cubes_on_an_edge,
    "l prism": meshes.l_prism,
    "noisy sphere": noisy_sphere,
    "noisy sphere with holes": noisy_sphere_with_holes,
}

# Angles away from the meshes' exact dihedrals (90 on boxes, 22.5 and 90 on
# the 16-sided cylinder, 36 on the 10-sided tube, about 20.1 on icosphere(1)).
ANGLES = {
    "cube": [40.0],
    "cylinder": [20.0, 40.0],
    "icosphere": [15.0, 25.0],
    "open cylinder": [30.0, 40.0],
    "fin": [40.0],
    "two cubes on an edge": [40.0],
    "l prism": [40.0],
    "noisy sphere": [2.0, 5.0],
    "noisy sphere with holes": [2.0, 5.0],
}

# (mesh, kind) pairs where the sets must not be empty, so the comparison
# means something.
NON_EMPTY = {
    ("cube", "crease"), ("cylinder", "crease"), ("open cylinder", "boundary"),
    ("fin", "boundary"), ("fin", "nonmanifold"), ("two cubes on an edge", "nonmanifold"),
    ("two cubes on an edge", "crease"), ("l prism", "crease"), ("noisy sphere", "crease"),
    ("noisy sphere with holes", "crease"), ("noisy sphere with holes", "boundary"),
}

CASES = [(name, angle, kind) for name in MESHES for angle in ANGLES[name] for kind in VTK_FLAG]


@pytest.mark.parametrize("name, angle, kind", CASES, ids=[f"{n}-{a:g}-{k}" for n, a, k in CASES])
def test_edges_agree_with_vtk(name, angle, kind):
    """linegeo and vtkFeatureEdges select the same edges of one kind."""
    V, F = MESHES[name]()
    V, F = np.asarray(V, np.float64), np.asarray(F, np.int64)
    ours, model = linegeo_edge_ids(V, F, angle, kind)
    theirs = vtk_edge_ids(V, F, angle, kind)
    if kind == "crease":
        ties = near_ties(model, angle)
        assert len(ties) <= 2
        ours, theirs = ours - ties, theirs - ties
    if (name, kind) in NON_EMPTY:
        assert ours, f"no {kind} edges on {name}: the comparison would be empty"
    assert ours == theirs


def test_icosphere_angles_straddle_its_dihedral():
    """The icosphere(1) cases are meaningful: at 15 degrees every edge is a
    crease, at 25 none, in both libraries."""
    V, F = meshes.icosphere(1)
    all_edges = set(meshes.edge_face_lists(F))
    assert linegeo_edge_ids(V, F, 15.0, "crease")[0] == all_edges == vtk_edge_ids(V, F, 15.0, "crease")
    assert linegeo_edge_ids(V, F, 25.0, "crease")[0] == set() == vtk_edge_ids(V, F, 25.0, "crease")


def test_noisy_sphere_crease_fraction_is_partial():
    """On the noisy sphere the compared angles cut through the dihedral
    distribution (some but not all edges are creases)."""
    V, F = noisy_sphere()
    E = len(meshes.edge_face_lists(F))
    for angle in ANGLES["noisy sphere"]:
        n = len(linegeo_edge_ids(V, F, angle, "crease")[0])
        assert 0.02 * E < n < 0.98 * E


def test_creases_of_a_randomly_flipped_mesh_agree_with_vtk_on_the_original():
    """After the winding fix, the creases of a sphere with a random third of
    its faces reversed equal VTK's creases of the consistent original (VTK
    itself would see a crease at every flipped face)."""
    V, F = noisy_sphere()
    rng = np.random.default_rng(2)
    bad = meshes.flipped(F, rng.choice(len(F), len(F) // 3, replace=False))
    model = linegeo.load((V, bad))
    ours = {tuple(map(int, p)) for p in linegeo.feature_edges(model, 5.0, kinds="crease").pairs}
    ties = near_ties(model, 5.0)
    assert ours - ties == vtk_edge_ids(V, F, 5.0, "crease") - ties
    assert len(vtk_edge_ids(V, bad, 5.0, "crease")) > len(ours)
