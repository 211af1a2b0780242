"""View-dependent lines: mesh contours (``silhouette_edges``) and
interpolated contours (``smooth_contours``), a few array passes per view."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _kernels
from .camera import Camera
from .errors import MeshError
from .features import edges_record
from .lines import Edges, Kind
from .model import Model

#: faces with |cos| between normal and view below this are seen edge-on
EDGE_ON = 1e-12


def face_offsets(model: Model) -> np.ndarray:
    """``n_f . v0_f`` per face (the plane offsets), cached on the model."""
    d = model.cache.get("face_offsets")
    if d is None:
        d = _kernels.plane_offsets(model.vertices, model.faces, model.topology.face_normals)
        model.cache["face_offsets"] = d
    return d


def _facing_test(model: Model, camera: Camera):
    """The plane test's view vector, perspective flag and tolerance."""
    if camera.perspective:
        tol = EDGE_ON * (float(np.linalg.norm(camera.eye - model.vertices[0])) + model.scale)
        return camera.eye, True, tol
    return camera.forward, False, EDGE_ON


def facing_values(model: Model, camera: Camera):
    """Per face the value ``front_facing`` compares with its tolerance
    (``n . eye - n . v0``, or ``-n . forward`` for an orthographic camera),
    and the tolerance."""
    view, persp, tol = _facing_test(model, camera)
    value = model.topology.face_normals @ np.asarray(view, np.float64)
    return (value - face_offsets(model) if persp else -value), tol


def contour_ids(model: Model, camera: Camera, toward: bool = False):
    """Front-facing faces and the ids (ascending) of the contour edges of a
    view, in one C pass plus the model's few non-manifold edges; see
    ``front_facing`` and ``contour_mask`` for the rules.  With ``toward``,
    also the faces turned towards the eye or seen edge-on (facing value
    above minus the tolerance: ``rays.exit_faces``), from the same pass."""
    t = model.topology
    view, persp, tol = _facing_test(model, camera)
    pairs, pair_ids = _two_face_pairs(model)
    front, ids, *tw = _kernels.contour_edges(t.face_normals, face_offsets(model), view, persp, tol, pairs,
                                             pair_ids, toward)
    if len(_edges_with_many_faces(model)):
        ids = np.union1d(ids, np.flatnonzero(_nonmanifold_contours(model, front)))
    return (front, ids, tw[0]) if toward else (front, ids)


def front_facing(model: Model, camera: Camera) -> np.ndarray:
    """Boolean per face: True where the face's front side faces the eye.

    Tie-break: a face seen edge-on (``n . (eye - p) == 0``, up to rounding:
    within ``EDGE_ON`` of the distance to the eye) and a zero-area face
    count as back-facing.  Every rule is applied to whole faces, so the
    contour (the border of the front-facing region) is made of closed loops
    on a closed mesh, and no contour edge has an edge-on face as its front.
    """
    value, tol = facing_values(model, camera)
    return value > tol


def two_faces_everywhere(model: Model) -> bool:
    """Whether every edge has exactly two faces (cached)."""
    got = model.cache.get("two_faces_everywhere")
    if got is None:
        count = model.topology.edge_face_count
        got = model.cache["two_faces_everywhere"] = bool(len(count)) and bool((count == 2).all())
    return got


def _two_face_pairs(model: Model):
    """The two faces of every two-face edge and their edge ids (None: all
    edges, in order), for the per-view pass.  From a model's second view
    on, an int32 table (cached): the pass streams half the bytes of the
    int64 ``edge_faces``.  The first view of a mesh whose every edge has two
    faces streams ``edge_faces`` itself, as building the table costs more
    than it saves once (a one-view ``linegeo draw``)."""
    got = model.cache.get("two_face_pairs")
    if got is not None:
        return got
    t = model.topology
    if len(model.faces) >= 2**31:
        raise MeshError(f"{len(model.faces)} faces: more than the 2**31 the contour pass indexes")
    closed = two_faces_everywhere(model)
    if closed and not model.cache.get("contour_viewed"):
        model.cache["contour_viewed"] = True
        return t.edge_faces, None
    if closed:
        got = (t.edge_faces.astype(np.int32), None)
    else:
        ids = np.flatnonzero(t.edge_face_count == 2)
        got = (np.take(t.edge_faces, ids, axis=0).astype(np.int32), ids)
    model.cache["two_face_pairs"] = got
    return got


def _edges_with_many_faces(model: Model) -> np.ndarray:
    """Ids of the non-manifold edges (three faces or more), cached."""
    many = model.cache.get("nonmanifold_edges")
    if many is None:
        many = model.cache["nonmanifold_edges"] = np.flatnonzero(model.topology.edge_face_count >= 3)
    return many


def _nonmanifold_contours(model: Model, front: np.ndarray) -> np.ndarray:
    """Non-manifold edges with both front- and back-facing faces."""
    t = model.topology
    mask = np.zeros(len(t.edges), bool)
    many = _edges_with_many_faces(model)
    off = t.edge_face_offsets
    sizes = off[many + 1] - off[many]
    rows = np.repeat(np.arange(len(many)), sizes)
    cols = np.arange(sizes.sum()) + np.repeat(off[many] - (np.cumsum(sizes) - sizes), sizes)
    nfront = np.bincount(rows, weights=front[t.edge_face_ids[cols]], minlength=len(many))
    mask[many] = (nfront > 0) & (nfront < sizes)
    return mask


def contour_mask(model: Model, front: np.ndarray) -> np.ndarray:
    """Boolean per model edge: an interior edge with a front-facing and a
    back-facing face (non-manifold edges: among all of their faces)."""
    t = model.topology
    count = t.edge_face_count
    f0, f1 = t.edge_faces[:, 0], t.edge_faces[:, 1]
    mask = (count == 2) & (front[f0] != front[np.maximum(f1, 0)])
    if len(_edges_with_many_faces(model)):
        mask |= _nonmanifold_contours(model, front)
    return mask


def silhouette_edges(model: Model, camera: Camera, boundary: bool = True) -> Edges:
    """Mesh contour edges for a view.

    An edge is a contour (``Kind.SILHOUETTE``) when one incident face is
    front-facing and another back-facing with respect to the eye: the
    per-face view vector for a perspective camera, the view direction for
    an orthographic one (see ``front_facing`` for the tie-break).  Boundary
    edges, the occluding boundaries, are reported apart as
    ``Kind.BOUNDARY`` when ``boundary`` is True.

    Returns
    -------
    Edges
    """
    _, ids = contour_ids(model, camera)
    if "two_face_pairs" in model.cache:
        # a model seen again: its dihedral angles, once for all edges, cost
        # less than an arccos per contour edge every view
        model.topology.dihedral
    flags = np.full(len(ids), Kind.SILHOUETTE.flag, np.uint8)
    b = boundary_edges(model) if boundary else ids[:0]
    if len(b):
        ids = np.concatenate([ids, b])
        flags = np.concatenate([flags, np.full(len(b), Kind.BOUNDARY.flag, np.uint8)])
        order = np.argsort(ids, kind="stable")
        ids, flags = ids[order], flags[order]
        return edges_record(model, ids, flags)
    return edges_record(model, ids, flags, Kind.SILHOUETTE)


def boundary_edges(model: Model) -> np.ndarray:
    """Ids of the boundary edges (one face), cached on the model."""
    b = model.cache.get("boundary_edges")
    if b is None:
        b = model.cache["boundary_edges"] = np.flatnonzero(model.topology.edge_face_count == 1)
    return b


@dataclass(frozen=True, eq=False)
class ContourSegments:
    """Interpolated contour: straight segments across faces.

    Attributes
    ----------
    points : (P, 3) float64
        Zero crossings of g on mesh edges, one per crossed edge.
    point_edges : (P,) int64
        The model edge each point lies on.
    pairs : (S, 2) int64
        Point ids of each segment.
    faces : (S,) int64
        The face each segment crosses.
    """

    points: np.ndarray
    point_edges: np.ndarray
    pairs: np.ndarray
    faces: np.ndarray

    def __len__(self) -> int:
        return len(self.pairs)

    def lengths(self) -> np.ndarray:
        p = self.points[self.pairs]
        return np.linalg.norm(p[:, 1] - p[:, 0], axis=1)


def contour_function(model: Model, camera: Camera) -> np.ndarray:
    """``g(v) = n_v . (eye - v)`` at every vertex (``-n_v . forward`` for an
    orthographic camera), with the vertex normals of ``Model.vertex_normals``."""
    n = model.vertex_normals
    if camera.perspective:
        return np.einsum("ij,ij->i", n, camera.eye - model.vertices)
    return -(n @ camera.forward)


def smooth_contours(model: Model, camera: Camera) -> ContourSegments:
    """The interpolated contour (Hertzmann and Zorin 2000).

    The zero set of ``g(p) = n(p) . (eye - p)``, with ``g`` linear over each
    face from its values at the vertices: on every edge where ``g`` changes
    sign the crossing is found by linear interpolation, and the two
    crossings of a face are joined by a segment.  A vertex with ``g == 0``
    counts as positive, so every crossed face has exactly two crossings.
    """
    g = contour_function(model, camera)
    t = model.topology
    pos = g >= 0
    E = t.edges
    crossed = pos[E[:, 0]] != pos[E[:, 1]]
    eid = np.flatnonzero(crossed)
    ga, gb = g[E[eid, 0]], g[E[eid, 1]]
    w = ga / (ga - gb)
    V = model.vertices
    points = V[E[eid, 0]] + w[:, None] * (V[E[eid, 1]] - V[E[eid, 0]])
    point_of_edge = np.full(len(E), -1, np.int64)
    point_of_edge[eid] = np.arange(len(eid))
    fe = point_of_edge[t.face_edges]  # (m, 3): crossing on each side, or -1
    hit = fe >= 0
    faces = np.flatnonzero(hit.sum(axis=1) == 2)
    sides = fe[faces]
    order = np.argsort(~hit[faces], axis=1, kind="stable")[:, :2]
    pairs = np.take_along_axis(sides, order, axis=1)
    return ContourSegments(points=points, point_edges=eid, pairs=pairs, faces=faces)
