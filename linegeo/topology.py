"""Edge topology of a triangle mesh, and the winding fix: computed once per
model, vectorized, with the half-edge grouping in C (``linegeo._core``)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import _kernels

#: a face is of zero area when twice its area is below this times scale^2
ZERO_AREA = 1e-14


@dataclass(frozen=True, eq=False)
class Topology:
    """Unique edges and their faces.

    Attributes
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    edges : (E, 2) int64
        ``lo < hi``, sorted.
    face_edges : (m, 3) int64
        Edge of the side ``faces[f, i] -> faces[f, (i + 1) % 3]``.
    edge_face_offsets : (E + 1,) int64
    edge_halfedges : (3m,) int64
        Half-edges ``3 f + i`` of each edge in CSR by ``edge_face_offsets``;
        ``edge_halfedges // 3`` are the incident faces, in face order.
    edge_face_count : (E,) int64
        1 on a boundary, 2 on a manifold edge, more on a non-manifold one.
    edge_faces : (E, 2) int64
        The first two incident faces, -1 where there is none.
    face_normals : (m, 3) float64
        Unit normals; zero on zero-area faces.
    face_areas : (m,) float64
    degenerate : (m,) bool
        Zero-area faces.
    components : (m,) int64 or None
        The connected component (through manifold edges) of every face.
    """

    vertices: np.ndarray
    faces: np.ndarray
    edges: np.ndarray
    edge_face_offsets: np.ndarray
    edge_halfedges: np.ndarray
    edge_face_count: np.ndarray
    edge_faces: np.ndarray
    face_normals: np.ndarray
    face_areas: np.ndarray
    degenerate: np.ndarray
    components: np.ndarray | None = None

    @cached_property
    def face_edges(self) -> np.ndarray:
        """``(m, 3)`` edge of each side ``faces[f, i] -> faces[f, (i + 1) % 3]``
        (made on first use: feature edges never need it)."""
        return face_edges_of(self.edge_halfedges, self.edge_face_offsets, len(self.faces))

    @cached_property
    def vertex_neighbours(self) -> tuple:
        """``(start (n + 1,), nbr)``: the neighbours of vertex ``v`` along
        the edges are ``nbr[start[v]:start[v + 1]]`` (made on first use:
        the normal smoothing of the curvature lines needs it)."""
        return _kernels.vertex_neighbours(self.edges, len(self.vertices))

    def made(self, name: str):
        """The cached property ``name`` (``"edge_cos"``, ``"dihedral"``, ...)
        if something has made it, else None: a pass that can make the few
        values it needs skips a table for every edge."""
        return self.__dict__.get(name)

    @cached_property
    def edge_cos(self) -> np.ndarray:
        """Cosine of the angle between the two face normals of each edge; NaN
        on boundary and non-manifold edges and next to a zero-area face."""
        return _kernels.edge_cos(self.face_normals, self.edge_faces, self.edge_face_count, self.degenerate)

    @cached_property
    def dihedral(self) -> np.ndarray:
        """Angle between the two face normals in degrees (0 = flat), NaN where
        undefined (see ``edge_cos``)."""
        return np.degrees(np.arccos(np.clip(self.edge_cos, -1.0, 1.0)))

    @cached_property
    def edge_face_ids(self) -> np.ndarray:
        """Incident faces of all edges, CSR by ``edge_face_offsets``."""
        return self.edge_halfedges // 3

    def faces_of_edges(self, edge_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All incident faces of edges ``edge_ids``: ``(rows, faces)``, the
        row of ``edge_ids`` each face belongs to (ascending) and the face, in
        face order per edge (non-manifold edges have more than two)."""
        off = self.edge_face_offsets
        starts = off[edge_ids]
        sizes = off[edge_ids + 1] - starts
        rows = np.repeat(np.arange(len(edge_ids)), sizes)
        cols = np.arange(sizes.sum()) + np.repeat(starts - (np.cumsum(sizes) - sizes), sizes)
        return rows, self.edge_halfedges[cols] // 3

    @cached_property
    def boundary_edges(self) -> np.ndarray:
        """Ids of the boundary edges (one face)."""
        return np.flatnonzero(self.edge_face_count == 1)

    @cached_property
    def nonmanifold_edges(self) -> np.ndarray:
        """Ids of the non-manifold edges (three faces or more)."""
        return np.flatnonzero(self.edge_face_count >= 3)

    @cached_property
    def two_faces_everywhere(self) -> bool:
        """Every edge has exactly two faces (a closed two-manifold, up to winding)."""
        count = self.edge_face_count
        return bool(len(count)) and bool((count == 2).all())

    @cached_property
    def face_offsets(self) -> np.ndarray:
        """``n_f . v0_f`` per face: the plane offsets of the facing test."""
        return _kernels.plane_offsets(self.vertices, self.faces, self.face_normals)

    @cached_property
    def face_size(self) -> np.ndarray:
        """Longest edge of every face."""
        V, F = self.vertices, self.faces
        return np.max([np.linalg.norm(V[F[:, i]] - V[F[:, (i + 1) % 3]], axis=1) for i in range(3)], axis=0)

    @cached_property
    def two_face_pairs(self) -> tuple[np.ndarray, np.ndarray | None]:
        """The two faces of every two-face edge as an int32 table, and their
        edge ids (None: every edge, in order).  The per-view contour pass
        streams half the bytes of the int64 ``edge_faces`` through it."""
        if self.two_faces_everywhere:
            return self.edge_faces.astype(np.int32), None
        ids = np.flatnonzero(self.edge_face_count == 2)
        return np.take(self.edge_faces, ids, axis=0).astype(np.int32), ids


@dataclass(frozen=True)
class WindingFix:
    flipped: int
    orientable: bool
    inconsistent: int
    components: int


def face_edges_of(halfedges: np.ndarray, offsets: np.ndarray, m: int) -> np.ndarray:
    """``(m, 3)`` edge id of every half-edge, from the CSR grouping (one C
    scatter)."""
    return _kernels.face_edges(halfedges, offsets, m)


def build_topology(V: np.ndarray, F: np.ndarray, scale: float) -> tuple[Topology, WindingFix]:
    """Edge topology of ``(V, F)``, after fixing the winding.

    Inconsistent winding is fixed where the surface is orientable (libigl's
    ``bfs_orient``), then every closed component is turned so that its
    signed volume is positive (normals point out).  Where a component is not
    orientable the remaining inconsistent edges are counted, not hidden.
    ``scale`` (the bounding-box diagonal) sets the zero-area tolerance.
    """
    F = np.ascontiguousarray(F, dtype=np.int64)
    n, m = len(V), len(F)
    edges, _, off, halfedges, edge_faces, bad, count, (ones, manys, flips) = _kernels.edge_topology(
        F, n, face_edges=False)
    flipped = np.zeros(m, bool)
    if flips:
        import igl

        F2 = np.ascontiguousarray(igl.bfs_orient(F)[0], dtype=np.int64)
        flipped = (F2 != F).any(axis=1)
        F = F2
        edges, _, off, halfedges, edge_faces, bad, count, (ones, manys, flips) = _kernels.edge_topology(
            F, n, face_edges=False)

    # Components through manifold edges; turn closed ones outwards.  (Where
    # every edge has two faces, no mask: the tally says so without a pass.)
    labels, ncomp = _kernels.components(edge_faces, m, count == 2 if ones or manys else None)
    normals, areas, degenerate, volume = _kernels.face_geometry(V, F, ZERO_AREA * scale * scale, labels, ncomp)
    # A component is open if one of its faces is on a boundary edge or a
    # badly wound one, or if on a non-manifold edge it does not have exactly
    # two of the faces (a cube with a fin glued to an edge is still closed).
    open_comp = np.zeros(ncomp, bool)
    if ones or flips:  # a closed, well-wound mesh skips the (m, 3) gather
        opening = (count == 1) | bad
        open_comp[labels[opening[face_edges_of(halfedges, off, m)].any(axis=1)]] = True
    many = np.flatnonzero(count >= 3) if manys else np.zeros(0, np.int64)
    if len(many):
        sizes = off[many + 1] - off[many]
        rows = np.repeat(many, sizes)
        cols = np.arange(sizes.sum()) + np.repeat(off[many] - (np.cumsum(sizes) - sizes), sizes)
        comp = labels[halfedges[cols] // 3]  # (Topology.faces_of_edges, before there is a Topology)
        key, per = np.unique(comp * len(edges) + rows, return_counts=True)
        open_comp[(key // len(edges))[per != 2]] = True
    turn = (~open_comp) & (volume < 0)
    if turn.any():
        # Reversing (a, b, c) to (c, b, a) swaps sides 0 and 1 and keeps side
        # 2, so the grouping is remapped rather than recomputed.
        tf = turn[labels]
        F = F.copy()
        F[tf] = F[tf][:, ::-1]
        normals[tf] *= -1.0
        flipped ^= tf
        side = np.array([1, 0, 2])

        def remap(h):
            h = h.copy()
            sel = (h >= 0) & tf[np.maximum(h, 0) // 3]
            h[sel] = h[sel] - h[sel] % 3 + side[h[sel] % 3]
            return h

        halfedges = remap(halfedges)

    topo = Topology(
        vertices=V,
        faces=F,
        edges=edges,
        edge_face_offsets=off,
        edge_halfedges=halfedges,
        edge_face_count=count,
        edge_faces=edge_faces,
        face_normals=normals,
        face_areas=areas,
        degenerate=degenerate,
        components=labels,
    )
    return topo, WindingFix(int(flipped.sum()), flips == 0, int(flips), int(ncomp))
