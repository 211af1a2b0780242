"""Generated test meshes with known geometry (nothing is read from disk).

Every builder returns ``(vertices, faces)`` as float64 / int64 arrays, wound
counter-clockwise seen from outside where the surface has an outside, unless
its docstring says otherwise.
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np
import trimesh


def arrays(mesh):
    """``(vertices, faces)`` of a trimesh or a ``to_mesh()`` of manifold3d."""
    if isinstance(mesh, trimesh.Trimesh):
        return np.array(mesh.vertices, np.float64), np.array(mesh.faces, np.int64)
    V = np.asarray(mesh.vert_properties, np.float64)[:, :3]
    return np.ascontiguousarray(V), np.asarray(mesh.tri_verts, np.int64)


def unit_cube():
    """The unit cube centred at the origin, 8 vertices and 12 triangles."""
    return arrays(trimesh.creation.box(extents=(1.0, 1.0, 1.0)))


def quad_cube():
    """The unit cube [0, 1]^3 as 6 outward quads (for fan triangulation)."""
    V = np.array(list(itertools.product([0, 1], [0, 1], [0, 1])), np.float64)
    Q = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]])
    return V, Q


def cylinder(radius=1.0, height=2.0, sections=16):
    """trimesh's closed cylinder: fan caps, side facets ``360 / sections`` apart."""
    return arrays(trimesh.creation.cylinder(radius=radius, height=height, sections=sections))


@lru_cache(maxsize=None)
def _icosphere(subdivisions):
    s = trimesh.creation.icosphere(subdivisions=subdivisions)
    V, F = arrays(s)
    V.setflags(write=False)
    F.setflags(write=False)
    return V, F


def icosphere(subdivisions=2):
    V, F = _icosphere(subdivisions)
    return V.copy(), F.copy()


def open_cylinder(radius=1.0, height=1.0, n=12):
    """A tube without caps: two rings of ``n`` vertices at z = 0 and z = height,
    joined by ``2 n`` triangles (wound outwards)."""
    t = 2 * np.pi * np.arange(n) / n
    ring = np.column_stack([radius * np.cos(t), radius * np.sin(t)])
    V = np.vstack([np.column_stack([ring, np.zeros(n)]), np.column_stack([ring, np.full(n, height)])])
    i = np.arange(n)
    j = (i + 1) % n
    F = np.vstack([np.column_stack([i, j, j + n]), np.column_stack([i, j + n, i + n])])
    return V, F.astype(np.int64)


def uv_sphere(radius=1.0, n_lon=16, n_lat=8):
    """A latitude-longitude sphere with ``n_lat`` (even) bands, so that one
    ring of ``n_lon`` vertices lies exactly on the equator z = 0."""
    assert n_lat % 2 == 0
    theta = np.pi * np.arange(1, n_lat) / n_lat  # polar angle of the rings
    phi = 2 * np.pi * np.arange(n_lon) / n_lon
    z = np.cos(theta)
    z[n_lat // 2 - 1] = 0.0  # the equator ring, exactly
    s = np.sin(theta)
    rings = np.stack([np.outer(s, np.cos(phi)), np.outer(s, np.sin(phi)), np.repeat(z[:, None], n_lon, 1)], -1)
    V = np.vstack([[[0, 0, 1]], rings.reshape(-1, 3), [[0, 0, -1]]]) * radius
    north, south = 0, len(V) - 1
    ring = lambda k: 1 + k * n_lon + np.arange(n_lon)  # noqa: E731
    F = []
    a = ring(0)
    F.append(np.column_stack([np.full(n_lon, north), a, np.roll(a, -1)]))
    for k in range(n_lat - 2):
        a, b = ring(k), ring(k + 1)
        a1, b1 = np.roll(a, -1), np.roll(b, -1)
        F.append(np.column_stack([a, b, b1]))
        F.append(np.column_stack([a, b1, a1]))
    a = ring(n_lat - 2)
    F.append(np.column_stack([a, np.full(n_lon, south), np.roll(a, -1)]))
    return V.astype(np.float64), np.vstack(F).astype(np.int64)


def signed_volume(V, F):
    """Signed volume enclosed by a closed triangle mesh (positive: outward)."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def face_normals(V, F):
    """Unit normals by the right-hand rule (zero for zero-area faces)."""
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, norm, out=np.zeros_like(n), where=norm > 0)


def two_spheres(d=1.0, segments=48):
    """Union of two unit spheres with centres (0,0,0) and (d,0,0), by
    manifold3d.  They meet on the circle x = d/2, radius sqrt(1 - d^2/4)."""
    from manifold3d import Manifold

    u = Manifold.sphere(1.0, segments) + Manifold.sphere(1.0, segments).translate((d, 0.0, 0.0))
    return arrays(u.to_mesh())


def l_prism():
    """The cube [0, 2]^3 minus the quarter x > 1, y > 1 (manifold3d
    difference): an L-shaped prism whose only reflex edge is the vertical
    segment x = y = 1, 0 <= z <= 2."""
    from manifold3d import Manifold

    solid = Manifold.cube((2.0, 2.0, 2.0)) - Manifold.cube((2.0, 2.0, 4.0)).translate((1.0, 1.0, -1.0))
    return arrays(solid.to_mesh())


def inside_l_prism(p):
    """Whether points ``p`` are strictly inside the solid of ``l_prism``."""
    p = np.asarray(p)
    inside_cube = np.all((p > 0) & (p < 2), axis=-1)
    return inside_cube & ~((p[..., 0] >= 1) & (p[..., 1] >= 1))


def fin():
    """Three triangles sharing the edge (0, 1): two make a flat square, the
    third stands up from the edge.  Exactly one non-manifold edge."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1]], np.float64)
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]], np.int64)
    return V, F


def moebius(n=24, radius=2.0, width=0.5):
    """A Moebius strip of ``n`` quads (2 n triangles) around a circle: the
    width vector turns half a revolution, the last column joins the first
    one upside down.  Not orientable; its boundary is one loop of 2 n edges."""
    u = 2 * np.pi * np.arange(n) / n
    centre = np.column_stack([radius * np.cos(u), radius * np.sin(u), np.zeros(n)])
    radial = np.column_stack([np.cos(u), np.sin(u), np.zeros(n)])
    w = width * (np.cos(u / 2)[:, None] * radial + np.sin(u / 2)[:, None] * np.array([0, 0, 1.0]))
    top, bot = np.arange(n), n + np.arange(n)
    V = np.vstack([centre + w, centre - w])
    F = []
    for i in range(n):
        if i + 1 < n:
            t1, b1 = top[i + 1], bot[i + 1]
        else:  # half twist: the top of column n is the bottom of column 0
            t1, b1 = bot[0], top[0]
        F.append([top[i], bot[i], b1])
        F.append([top[i], b1, t1])
    return V, np.array(F, np.int64)


def noisy_icosphere(subdivisions=4, sigma=0.02, seed=0):
    """A unit icosphere with random radial noise of ``sigma``."""
    V, F = icosphere(subdivisions)
    rng = np.random.default_rng(seed)
    return V * (1.0 + sigma * rng.standard_normal(len(V)))[:, None], F


def with_holes(V, F, n_holes=5, seed=0):
    """``(V, F)`` with each of ``n_holes`` random faces removed together
    with the faces that share a vertex with it (so the holes have boundaries)."""
    rng = np.random.default_rng(seed)
    seeds = rng.choice(len(F), size=n_holes, replace=False)
    gone = np.isin(F, F[seeds].ravel()).any(axis=1)
    return V, F[~gone]


def flipped(F, idx):
    """``F`` with the winding of faces ``idx`` reversed."""
    F = F.copy()
    F[idx] = F[idx][:, ::-1]
    return F


def soup(V, F):
    """Triangle soup: every face gets its own three vertex copies."""
    return V[F].reshape(-1, 3).copy(), np.arange(3 * len(F), dtype=np.int64).reshape(-1, 3)


def sliver_strip():
    """A flat 2 x 1 rectangle in z = 0 folded down at y = 0 by 90 degrees,
    with a zero-area triangle (A, M, B), M the midpoint of AB, glued in along
    the fold: the fold edge A-B borders the sliver and the lower flap, the
    halves A-M and M-B border the sliver and the upper triangles.

    Returns ``(V, F, sliver)``: the sliver's face index.
    """
    A, M, B = [0, 0, 0], [1, 0, 0], [2, 0, 0]
    C, D = [2, 1, 0], [0, 1, 0]  # upper flap, z = 0
    E = [1, 0, -1]  # lower flap, plane y = 0
    V = np.array([A, M, B, C, D, E], np.float64)
    a, m, b, c, d, e = range(6)
    F = np.array([[a, m, d], [m, c, d], [m, b, c],  # upper: normals +z
                  [m, a, b],  # the sliver, wound to agree with both sides
                  [b, a, e]], np.int64)  # lower flap, plane y = 0: normal -y
    return V, F, 3


def point_key(p, decimals=None):
    """A hashable key for a point (exact coordinates, or rounded)."""
    p = np.asarray(p, np.float64)
    if decimals is not None:
        p = np.round(p, decimals) + 0.0
    return tuple(float(x) for x in p)


def position_pairs(vertices, pairs, decimals=None):
    """Edges as a set of unordered pairs of vertex positions."""
    out = set()
    for a, b in np.asarray(pairs):
        out.add(frozenset((point_key(vertices[a], decimals), point_key(vertices[b], decimals))))
    return out


def random_patch(seed, subdivisions=1, keep=0.7, sigma=0.05):
    """Part of a noisy icosphere: radial noise ``sigma``, each face kept
    with probability ``keep`` (at least one).  Consistently wound, no
    coincident vertices; may have boundaries and unused vertices."""
    V, F = noisy_icosphere(subdivisions, sigma, seed)
    rng = np.random.default_rng(seed + 1)
    mask = rng.random(len(F)) < keep
    mask[rng.integers(len(F))] = True
    return V, F[mask]


def edge_face_lists(F):
    """Independent edge table: ``{(lo, hi): [faces...]}`` in face order."""
    edges = {}
    for f, tri in enumerate(np.asarray(F)):
        for i in range(3):
            a, b = int(tri[i]), int(tri[(i + 1) % 3])
            edges.setdefault((min(a, b), max(a, b)), []).append(f)
    return edges


def torus(R=1.0, r=0.35, n_major=48, n_minor=24):
    """A torus around the z axis: tube centre circle of radius ``R`` in z = 0,
    tube radius ``r``.  Vertex ``(i, j)`` sits at major angle ``2 pi i /
    n_major`` and minor angle ``2 pi j / n_minor`` (j = 0 on the outer
    equator, at distance ``R + r`` from the axis; with ``n_minor`` even,
    ``j = n_minor / 2`` on the inner equator, at ``R - r``).  Wound
    outwards, ``2 n_major n_minor`` triangles."""
    u = 2 * np.pi * np.arange(n_major) / n_major
    v = 2 * np.pi * np.arange(n_minor) / n_minor
    cu, su = np.cos(u)[:, None], np.sin(u)[:, None]
    cv, sv = np.cos(v)[None, :], np.sin(v)[None, :]
    rad = R + r * cv
    if n_minor % 2 == 0:  # the equators exactly at z = 0
        sv = sv.copy()
        sv[0, [0, n_minor // 2]] = 0.0
    shape = (n_major, n_minor)
    V = np.stack([rad * cu, rad * su, np.broadcast_to(r * sv, shape)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    a = i * n_minor + j
    b = ((i + 1) % n_major) * n_minor + j
    c = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor
    d = i * n_minor + (j + 1) % n_minor
    F = np.vstack([np.column_stack([a.ravel(), b.ravel(), c.ravel()]),
                   np.column_stack([a.ravel(), c.ravel(), d.ravel()])])
    return V.astype(np.float64), F.astype(np.int64)


def holed_cube(size=2.0, radius=0.5, segments=32):
    """The cube [-s/2, s/2]^3 (s = ``size``) with a cylindrical hole of
    ``radius`` along the z axis, by manifold3d (a genus-one solid with
    sharp rims)."""
    from manifold3d import Manifold

    cube = Manifold.cube((size, size, size), center=True)
    hole = Manifold.cylinder(2 * size, radius, radius, segments, center=True)
    return arrays((cube - hole).to_mesh())


def capped_cylinder(radius=1.0, height=2.0, sections=32, stacks=8):
    """A closed cylinder around the z axis from z = -height/2 to height/2:
    ``stacks`` bands of ``sections`` quads (two triangles each, so every
    side facet is planar and the vertical edges are whole straight lines
    of ``stacks`` edges), fan caps around a centre vertex.  Wound outwards."""
    t = 2 * np.pi * np.arange(sections) / sections
    z = np.linspace(-height / 2, height / 2, stacks + 1)
    ring = np.column_stack([radius * np.cos(t), radius * np.sin(t)])
    V = np.vstack([np.column_stack([ring, np.full(sections, zk)]) for zk in z]
                  + [[[0.0, 0.0, -height / 2], [0.0, 0.0, height / 2]]])
    i = np.arange(sections)
    j = (i + 1) % sections
    F = []
    for k in range(stacks):
        a, b = k * sections, (k + 1) * sections
        F.append(np.column_stack([a + i, a + j, b + j]))
        F.append(np.column_stack([a + i, b + j, b + i]))
    bottom, top = len(V) - 2, len(V) - 1
    F.append(np.column_stack([np.full(sections, bottom), j, i]))
    F.append(np.column_stack([np.full(sections, top), stacks * sections + i, stacks * sections + j]))
    return V.astype(np.float64), np.vstack(F).astype(np.int64)


def doubled(V, F):
    """Two coincident copies of ``(V, F)`` in one mesh: the second copy's
    vertices are new ids at the same positions, so (loaded with
    ``weld=False``) every line of the mesh is there twice, on top of itself."""
    V = np.asarray(V, np.float64)
    F = np.asarray(F, np.int64)
    return np.vstack([V, V]), np.vstack([F, F + len(V)])


def floor_grid(half=5.0, n=10):
    """A flat square ``[-half, half]^2`` in z = 0 cut into ``n x n`` quads
    (2 n^2 triangles, normals +z): an open mesh whose boundary is one loop
    of ``4 n`` edges."""
    xs = np.linspace(-half, half, n + 1)
    X, Y = np.meshgrid(xs, xs, indexing="ij")  # vertex (i, j) is i * (n + 1) + j
    V = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (i * (n + 1) + j).ravel()
    b, c, d = a + (n + 1), a + (n + 2), a + 1
    F = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return V, F.astype(np.int64)


def box(centre=(0.0, 0.0, 0.0), extents=(1.0, 1.0, 1.0)):
    """An axis-aligned box of ``extents`` centred at ``centre``: 8 vertices,
    12 triangles (trimesh's box, wound outwards)."""
    V, F = arrays(trimesh.creation.box(extents=extents))
    return V + np.asarray(centre, np.float64), F


def two_boxes(front=((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)), back=((0.3, 3.0, 0.2), (2.0, 2.0, 2.0))):
    """Two disjoint boxes ``(centre, extents)`` in one mesh.  Returns
    ``(V, F, which)``: ``which`` is 0 for the faces of the first box, 1 for
    the second."""
    Va, Fa = box(*front)
    Vb, Fb = box(*back)
    which = np.repeat(np.array([0, 1], np.int64), [len(Fa), len(Fb)])
    return np.vstack([Va, Vb]), np.vstack([Fa, Fb + len(Va)]), which


def hemisphere_labels(V, F):
    """Label per face: 0 where the face centroid has z >= 0, 1 below."""
    return (np.asarray(V)[np.asarray(F)].mean(axis=1)[:, 2] < 0).astype(np.int64)


def figure_eight_tube(r=0.1, k=24, n=400):
    """A closed tube of radius ``r`` along a figure eight whose two passes
    cross 0.06 apart in z at the origin: one connected surface that
    crosses itself in one loop."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    path = np.c_[np.sin(t), np.sin(t) * np.cos(t), 0.3 * r * np.cos(t)]
    tan = np.gradient(path, axis=0)
    tan /= np.linalg.norm(tan, axis=1)[:, None]
    nrm = np.cross(tan, [0, 0, 1.0])
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    bn = np.cross(tan, nrm)
    ang = np.linspace(0, 2 * np.pi, k, endpoint=False)
    V = (path[:, None] + r * (np.cos(ang)[None, :, None] * nrm[:, None] + np.sin(ang)[None, :, None] * bn[:, None]))
    V = V.reshape(-1, 3)
    i, j = np.arange(n)[:, None], np.arange(k)[None, :]
    v00, v01, v10, v11 = i * k + j, i * k + (j + 1) % k, (i + 1) % n * k + j, (i + 1) % n * k + (j + 1) % k
    F = np.r_[np.c_[v00.ravel(), v10.ravel(), v11.ravel()], np.c_[v00.ravel(), v11.ravel(), v01.ravel()]]
    return V, F


def box_ball_rod():
    """A trimesh scene of axis-aligned parts whose edges meet exactly: a
    unit box, a ball whose vertices lie in the box's faces, and a rod whose
    vertical edge meets the box's diagonal where the box/rod curve passes
    (the crossings' degenerate cases)."""
    import trimesh

    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(), node_name="box")
    scene.add_geometry(trimesh.creation.icosphere(3, radius=0.6).apply_translation((0.5, 0.3, 0.3)), node_name="ball")
    scene.add_geometry(trimesh.creation.cylinder(0.3, 2.0).apply_translation((-0.3, 0, 0)), node_name="rod")
    return scene
