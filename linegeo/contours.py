"""View-dependent lines: mesh contours (``silhouette_edges``) and
interpolated contours (``smooth_contours``), a few array passes per view."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _kernels
from .camera import Camera
from .errors import MeshError
from .features import edges_record
from .isolines import isolines
from .lines import Edges, Kind
from .model import Model

#: faces with |cos| between normal and view below this are seen edge-on
EDGE_ON = 1e-12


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
    return (value - model.topology.face_offsets if persp else -value), tol


def contour_ids(model: Model, camera: Camera, toward: bool = False):
    """Front-facing faces and the ids (ascending) of the contour edges of a
    view, in one C pass plus the model's few non-manifold edges; see
    ``front_facing`` for the rules (an interior edge with a front- and a back-facing face;
    non-manifold edges: among all of their faces).  With ``toward``,
    also the faces turned towards the eye or seen edge-on (facing value
    above minus the tolerance: ``rays.exit_faces``), from the same pass."""
    t = model.topology
    view, persp, tol = _facing_test(model, camera)
    pairs, pair_ids = _two_face_pairs(model)
    front, ids, *tw = _kernels.contour_edges(t.face_normals, model.topology.face_offsets, view, persp, tol, pairs,
                                             pair_ids, toward)
    if len(t.nonmanifold_edges):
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
    """Whether every edge has exactly two faces (``Topology.two_faces_everywhere``)."""
    return model.topology.two_faces_everywhere


def _two_face_pairs(model: Model):
    """The two faces of every two-face edge and their edge ids (None: all
    edges, in order), for the per-view pass: ``Topology.two_face_pairs``,
    except on the first view of a mesh whose every edge has two faces,
    which streams ``edge_faces`` itself, as building the int32 table costs
    more than it saves once (a one-view ``linegeo draw``)."""
    t = model.topology
    if len(model.faces) >= 2**31:
        raise MeshError(f"{len(model.faces)} faces: more than the 2**31 the contour pass indexes")
    first_view = not model.cache.contours_viewed
    model.cache.contours_viewed = True
    if first_view and t.two_faces_everywhere and t.made("two_face_pairs") is None:
        return t.edge_faces, None
    return t.two_face_pairs


def _nonmanifold_contours(model: Model, front: np.ndarray) -> np.ndarray:
    """Non-manifold edges with both front- and back-facing faces."""
    t = model.topology
    mask = np.zeros(len(t.edges), bool)
    many = t.nonmanifold_edges
    rows, faces = t.faces_of_edges(many)
    nfront = np.bincount(rows, weights=front[faces], minlength=len(many))
    mask[many] = (nfront > 0) & (nfront < t.edge_face_count[many])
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
    if model.topology.made("two_face_pairs") is not None:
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
    """Ids of the boundary edges (one face): ``Topology.boundary_edges``."""
    return model.topology.boundary_edges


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
    face from its values at the vertices (``isolines.isolines``): on every
    edge where ``g`` changes sign the crossing is found by linear
    interpolation, and the two crossings of a face are joined by a segment.
    A vertex with ``g == 0`` counts as positive, so every crossed face has
    exactly two crossings.
    """
    iso = isolines(model, contour_function(model, camera))
    return ContourSegments(points=iso.points, point_edges=iso.point_edges, pairs=iso.pairs, faces=iso.faces)
