"""``load()`` and ``Model``: a welded, consistently wound triangle mesh with
its labels and its edge topology, computed once and shared by every view."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from . import _kernels
from .errors import MeshError
from .axes import format_up, up_vector
from .reading import _is_list_of_sources, read_source
from .topology import Topology, build_topology


@dataclass(frozen=True)
class Report:
    """What ``load`` found and changed.

    Attributes
    ----------
    input_vertices, input_faces : int
        Sizes of the input, after triangulation.
    welded_vertices : int
        Input vertices merged into another one.
    dropped_faces : int
        Faces removed because two of their corners are the same vertex
        after welding (they have no area and no edges of their own).
    zero_area_faces : int
        Faces kept whose area is zero (collinear corners); their edges are
        never creases because of them.
    flipped_faces : int
        Faces whose winding was reversed to agree with their neighbours, or
        to turn a closed component outwards.
    orientable : bool
        False where some component cannot be wound consistently (a Moebius
        strip, or faces glued through non-manifold edges); the remaining
        inconsistent edges are counted in ``inconsistent_edges``.
    inconsistent_edges : int
    components : int
        Connected components (through manifold edges).
    skipped : tuple of str
        What the reader left out, one note each (scene nodes that hold no
        triangles, nodes whose transform has zero scale).
    """

    input_vertices: int
    input_faces: int
    welded_vertices: int
    dropped_faces: int
    zero_area_faces: int
    flipped_faces: int
    orientable: bool
    inconsistent_edges: int
    components: int
    skipped: tuple = ()

    def lines(self) -> list[str]:
        """Human-readable notes, one per thing that was changed or found."""
        out = list(self.skipped)
        if self.welded_vertices:
            out.append(f"welded {self.welded_vertices} coincident vertices")
        if self.dropped_faces:
            out.append(f"dropped {self.dropped_faces} degenerate faces (repeated corners)")
        if self.zero_area_faces:
            out.append(f"{self.zero_area_faces} zero-area faces (their edges are never creases)")
        if self.flipped_faces:
            out.append(f"fixed the winding of {self.flipped_faces} faces")
        if not self.orientable:
            out.append(f"not orientable: {self.inconsistent_edges} edges stay inconsistently wound")
        return out


@dataclass(eq=False)
class ModelCache:
    """What the stages after loading build once per model and keep.

    Attributes
    ----------
    embree : rays.SceneJob or None
        The ray scene of all faces, building or built (``rays.scene_of``).
    contours_viewed : bool
        The model has had a view's contour pass.  The first view of a
        closed mesh streams the int64 ``edge_faces``; from the second on,
        the int32 ``Topology.two_face_pairs`` pays for itself
        (``contours.contour_ids``).
    hull_positions : object or None
        ``inverted_hull``'s grouping of vertex copies by position; False
        where every vertex is its own position.
    without : dict
        ``Model.without_objects``'s models, by the objects left out.
    crossings : dict
        ``intersections.crossings``, by whether self-intersections are in.
    curvature : dict
        ``curvature.curvature``, by its passes of normal smoothing.
    ridges : dict
        Ridges and valleys (view-independent), by thresholds and smoothing.
    isophotes : dict
        Isophotes over every face (view-independent), by light and levels.
    colors : dict
        The labels' material colours (``materials.model_colors``), by overrides.
    split : dict
        The vertices split at creases (``normals.split_mesh``), by crease angle.
    """

    embree: object = None
    contours_viewed: bool = False
    hull_positions: object = None
    without: dict = field(default_factory=dict)
    crossings: dict = field(default_factory=dict)
    curvature: dict = field(default_factory=dict)
    ridges: dict = field(default_factory=dict)
    isophotes: dict = field(default_factory=dict)
    colors: dict = field(default_factory=dict)
    split: dict = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Model:
    """A triangle mesh prepared for line extraction.

    Attributes
    ----------
    vertices : (n, 3) float64
    faces : (m, 3) int64
        Consistently wound (outwards on closed components where possible).
    labels : (m,) int64
        Index into ``label_names`` for every face.
    label_names : tuple of str
    vertex_map : (n_input,) int64
        The model vertex of every input vertex (welding).
    face_map : (m,) int64
        The input face (polygon, before triangulation) of every model face;
        for formats trimesh reads other than PLY, the triangle trimesh gives.
    topology : Topology
        Unique edges, edge-to-face CSR, normals, areas (see ``topology.py``).
    report : Report
    scale : float
        Length of the bounding-box diagonal (the scale of tolerances).
    vertex_colors : (n, 4) uint8 or None
        Vertex colours of the source, where it has them.
    name : str
    up : (3,) float64
        The unit up vector of the model's coordinates: the file format's
        (glTF and OBJ +Y, PLY, STL and OFF +Z; ``axes.FORMAT_UP``), +Z for
        arrays and trimesh objects, or what ``load(up=...)`` says.  The
        coordinates are the file's; the default cameras use ``up``.
    objects : (m,) int64
        Index into ``object_names`` for every face: a second partition,
        independent of the labels (see ``load``).  Welding never joins
        vertices of different objects.
    object_names : tuple of str
    source : str or None
        The file the model was read from (its material colours are read
        from there when asked: ``materials.model_colors``); None otherwise.
    cache : ModelCache
        What later stages build once and keep while the model is viewed
        (the Embree scene, ...); not part of the model's value.  What
        depends on the mesh alone is a cached property of ``topology``.
    """

    vertices: np.ndarray
    faces: np.ndarray
    labels: np.ndarray
    label_names: tuple
    vertex_map: np.ndarray
    face_map: np.ndarray
    topology: Topology
    report: Report
    scale: float
    vertex_colors: np.ndarray | None = None
    name: str = "mesh"
    up: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    objects: np.ndarray = None
    object_names: tuple = ("mesh",)
    source: str | None = None
    cache: "ModelCache" = field(default_factory=lambda: ModelCache(), repr=False)

    def __post_init__(self):
        if self.objects is None:  # one object (a model made by hand)
            object.__setattr__(self, "objects", np.zeros(len(self.faces), np.int64))

    # Short names for the arrays every stage reads.
    @property
    def edges(self) -> np.ndarray:
        return self.topology.edges

    @property
    def face_normals(self) -> np.ndarray:
        return self.topology.face_normals

    @property
    def face_areas(self) -> np.ndarray:
        return self.topology.face_areas

    @cached_property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)``: the corners of the vertices' bounding box (one C
        pass; numpy's strided min and max over rows cost ten times more)."""
        lo, hi, _ = _kernels.bounds(self.vertices)
        return lo, hi

    @cached_property
    def vertex_normals(self) -> np.ndarray:
        """Unit vertex normals with Max's (1999) weights: each corner adds
        ``(a x b) / (|a|^2 |b|^2)`` for its two sides ``a``, ``b``.  They are
        exact on meshes inscribed in a sphere, which makes interpolated
        contours converge quadratically (area weights: only linearly).
        Zero on isolated vertices (one pass in C: ``_ext/curvature.c``)."""
        return _kernels.vertex_normals(self.vertices, self.faces)

    def without_objects(self, ids) -> "Model":
        """The model less the faces of objects ``ids`` (the same vertices,
        labels and object ids; made once and kept): what an ``exclude``
        role draws, where those objects are not in the ray scene at all."""
        key = tuple(sorted({int(i) for i in ids}))
        if not key:
            return self
        if key not in self.cache.without:
            import dataclasses

            keep = ~np.isin(self.objects, key)
            if not keep.any():
                raise MeshError("every object is excluded: nothing is left to draw")
            sub = load((self.vertices, self.faces[keep]), weld=False, name=self.name, up=self.up)
            self.cache.without[key] = dataclasses.replace(
                sub, labels=self.labels[keep], label_names=self.label_names, objects=self.objects[keep],
                object_names=self.object_names, face_map=self.face_map[keep], vertex_colors=self.vertex_colors,
                vertex_map=self.vertex_map, source=self.source)
        return self.cache.without[key]

    def to_trimesh(self):
        """The mesh as a ``trimesh.Trimesh`` (no processing)."""
        import trimesh

        return trimesh.Trimesh(self.vertices, self.faces, process=False)

    def to_pyvista(self):
        """The mesh as a ``pyvista.PolyData`` with ``label`` and ``object``
        cell data (to show a ``Drawing.to_pyvista`` over)."""
        import pyvista as pv

        cells = np.column_stack([np.full(len(self.faces), 3), self.faces]).reshape(-1)
        poly = pv.PolyData(self.vertices.copy(), cells)
        poly.cell_data["label"] = self.labels
        poly.cell_data["object"] = self.objects
        return poly

    def summary(self) -> dict:
        return {
            "name": self.name,
            "vertices": int(len(self.vertices)),
            "faces": int(len(self.faces)),
            "edges": int(len(self.topology.edges)),
            "labels": list(self.label_names),
            "objects": list(self.object_names),
            "up": self.up.tolist(),
            "notes": self.report.lines(),
        }


def weld_vertices(vertices: np.ndarray, tolerance: float | None = None, bounds=None, objects=None):
    """Merge vertices closer than about ``tolerance``.

    Coordinates are snapped to a grid of cell ``tolerance`` (default
    ``1e-9`` of the bounding-box diagonal) and equal cells merged: exactly
    coincident vertices (STL soups, split-normal OBJ exports) always weld.
    With ``objects`` (an object per vertex), only vertices of the same
    object merge.

    Returns
    -------
    inverse : (n,) int64
        The new id of each vertex, ids in first-seen order.
    first : (u,) int64
        For each new id, the first vertex that has it (its position is kept).
    """
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    if len(V) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo, hi = _kernels.bounds(V)[:2] if bounds is None else bounds
    if tolerance is None:
        tolerance = 1e-9 * (float(np.linalg.norm(hi - lo)) or 1.0)
    if not (tolerance >= 0 and np.isfinite(tolerance)):
        raise MeshError(f"weld tolerance must be a finite number >= 0, got {tolerance!r}")
    if tolerance > 0 and float(np.max(hi - lo)) / tolerance > 2.0**52:
        raise MeshError(f"weld tolerance {tolerance!r} is too small for a mesh {float(np.max(hi - lo)):g} across "
                        "(more than 2^52 cells); use weld=0 for exact duplicates only")
    inverse, first = _kernels.weld(V, lo, tolerance)
    if objects is None:
        return inverse, first
    objects = np.asarray(objects, np.int64)
    if np.array_equal(objects[first][inverse], objects):  # no cell holds two objects
        return inverse, first
    key = inverse * (int(objects.max()) + 1) + objects  # (cell, object)
    _, at, cell = np.unique(key, return_index=True, return_inverse=True)
    order = np.argsort(at, kind="stable")  # first-seen order, as the kernel gives
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[cell.reshape(-1)], at[order]


#: the largest coordinate magnitude a mesh may have.  The ray scene is
#: float32 (Embree), whose products of coordinates overflow near 1e19;
#: within this bound they, and float64's products of squared lengths, stay
#: finite.  (Real meshes stay far inside it: the Earth is 1.3e7 m across.)
MAX_COORDINATE = 1e18


def check_extent(bounds):
    """Reject vertices so far out that the geometry's arithmetic (squared
    lengths, normals, the weld tolerance) would overflow to infinity."""
    lo, hi = (np.asarray(b, np.float64) for b in bounds)
    far = float(max(np.abs(lo).max(), np.abs(hi).max()))
    if not far <= MAX_COORDINATE:
        raise MeshError(f"vertex coordinates reach {far:.3g}: linegeo needs them within +-{MAX_COORDINATE:g} "
                        "(beyond, squared distances overflow)")


def load(source, labels=None, weld=True, name=None, up=None, objects=None, pose=None) -> Model:
    """Load a triangle mesh (or a scene of several) and prepare it for line
    extraction.

    Parameters
    ----------
    source : path, trimesh.Trimesh, trimesh.Scene, (vertices, faces), or a list of these
        Any format trimesh reads (OBJ, PLY, STL, OFF, GLB/glTF, ...).
        Faces of more than three corners are fan-triangulated.  A list
        gives one model with one object per entry.
    labels : array of int or str, optional
        A label per input face (per polygon before triangulation for a
        ``(vertices, faces)`` pair and for OBJ files; per triangle as trimesh
        reads other formats); overrides labels found in the file.
    weld : bool or float
        Merge coincident vertices of one object (default: within 1e-9 of
        the bounding-box diagonal).  A number is the weld tolerance in
        model units (0: exact duplicates only); False keeps every vertex.
    name : str, optional
    up : None, "x", "y", "z", "-x", "-y", "-z" or three numbers
        The up axis of the coordinates (``Model.up``); None: the format's
        (glTF and OBJ +Y; PLY, STL, OFF and arrays +Z; a list: its first
        entry's).  The coordinates are never changed.
    objects : array of int or str, optional
        For a ``(vertices, faces)`` pair: an object per input face.  Files
        name their own: glTF one object per node that holds a mesh (with
        the node's world transform), OBJ one per ``o`` (or per ``g`` where
        there is no ``o``), other formats one per file.
    pose : (animation, time), optional
        For a rigged glTF: the mesh posed at ``time`` seconds of
        ``animation`` (its index or name; None: the rest pose), skinned on
        the CPU as the viewer skins it on the GPU (``linegeo.skins``).  The
        objects are the mesh nodes, the labels the materials.

    Returns
    -------
    Model

    Raises
    ------
    MeshError, LabelError, AxisError
        Missing or unreadable file, empty mesh, non-finite coordinates,
        faces that index missing vertices, faces that cannot be
        triangulated, a scene with no triangle mesh, an up that is not an
        axis, labels or objects of the wrong length.
    """
    up = format_up(source[0] if _is_list_of_sources(source) else source) if up is None else up_vector(up)
    if pose is not None:
        return _posed(source, pose, labels, weld, name, up)
    raw = read_source(source, labels, objects)
    if name is None:
        name = Path(source).name if isinstance(source, (str, Path)) else "mesh"
    V, F, face_labels, label_names = raw.vertices, raw.faces, raw.labels, raw.label_names
    face_objects = raw.objects
    colors = raw.vertex_colors
    n_in, m_in = len(V), len(F)

    bounds = _kernels.bounds(V)[:2] if raw.bounds is None else raw.bounds
    check_extent(bounds)
    vertex_map = np.arange(n_in, dtype=np.int64)
    if isinstance(weld, (bool, np.bool_)):
        tol = None if weld else False
    else:
        try:
            tol = float(weld)
        except (TypeError, ValueError):
            raise MeshError(f"weld must be True, False or a tolerance in model units, got {weld!r}") from None
    vertex_objects = None
    if len(raw.object_names) > 1:
        V, F, colors, vertex_map, vertex_objects = _split_objects(V, F, colors, face_objects)
    if tol is not False:
        inverse, first = weld_vertices(V, tol, bounds, vertex_objects)
        if len(first) < len(V):  # else nothing merged and ids are unchanged
            vertex_map = inverse[vertex_map]
            V = V[first]
            colors = None if colors is None else colors[first]
            F = inverse[F]
    # Faces with a repeated corner have no area and no edges of their own.
    repeated = _kernels.repeated_corners(F)
    face_map = raw.polygon
    if repeated.any():
        keep = ~repeated
        face_map, F, face_labels, face_objects = face_map[keep], F[keep], face_labels[keep], face_objects[keep]
    if len(F) == 0:
        raise MeshError("mesh has no non-degenerate faces")

    scale = float(np.linalg.norm(bounds[1] - bounds[0])) or 1.0
    topo, fix = build_topology(V, F, scale)
    report = Report(
        input_vertices=n_in,
        input_faces=m_in,
        welded_vertices=n_in - len(V),
        dropped_faces=int(m_in - len(F)),
        zero_area_faces=int(np.count_nonzero(topo.degenerate)),
        flipped_faces=fix.flipped,
        orientable=fix.orientable,
        inconsistent_edges=fix.inconsistent,
        components=fix.components,
        skipped=tuple(raw.notes),
    )
    model = Model(
        vertices=V, faces=topo.faces, labels=face_labels, label_names=tuple(label_names),
        vertex_map=vertex_map, face_map=face_map, topology=topo, report=report, scale=scale,
        vertex_colors=colors, name=name, up=up, objects=face_objects, object_names=tuple(raw.object_names),
        source=str(source) if isinstance(source, (str, Path)) else None,
    )
    if len(V) == n_in:  # no vertex merged: the box is the input's (cached as the property would)
        model.__dict__["bounds"] = bounds
    return model


def _posed(source, pose, labels, weld, name, up) -> Model:
    """``load(path, pose=(animation, time))``: the rig posed, then loaded as arrays."""
    from .skins import posed_model, read_rig

    if not isinstance(source, (str, Path)):
        raise MeshError("pose= needs the path of a glTF file")
    try:
        animation, time = pose
        time = float(time)
    except (TypeError, ValueError):
        raise MeshError(f"pose must be (animation, time in seconds), got {pose!r}") from None
    if not np.isfinite(time):
        raise MeshError(f"the pose's time must be a finite number of seconds, got {time!r}")
    return posed_model(read_rig(source), animation, time, source, labels, weld, name, up)


def _split_objects(V, F, colors, face_objects):
    """Give every object vertices of its own: a vertex that faces of two
    objects use (an OBJ's shared vertex list) is copied, so that no edge,
    weld or winding joins objects.  Returns the new vertices, faces,
    colours, the (first) copy of every input vertex and the object of
    every new vertex (0 for one no face uses)."""
    n = len(V)
    owner = _object_ranges(F, face_objects, n)
    if owner is not None:  # each object its own run of vertices: nothing shared
        return V, F, colors, np.arange(n, dtype=np.int64), owner
    owner = np.full(n, -1, np.int64)
    owner[F] = face_objects[:, None]  # (one of) the objects of each vertex
    if np.array_equal(owner[F], np.broadcast_to(face_objects[:, None], F.shape)):  # no vertex shared
        return V, F, colors, np.arange(n, dtype=np.int64), np.maximum(owner, 0)
    key = face_objects[:, None] * n + F  # (object, vertex) of every corner
    uniq, inverse = np.unique(key.reshape(-1), return_inverse=True)
    src = uniq % n
    vertex_map = np.full(n, -1, np.int64)
    vertex_map[src[::-1]] = np.arange(len(src) - 1, -1, -1)  # the first copy of each
    unused = np.flatnonzero(vertex_map < 0)
    objects = uniq // n
    if len(unused):  # vertices no face uses stay, after the used ones
        vertex_map[unused] = len(src) + np.arange(len(unused))
        src = np.concatenate([src, unused])
        objects = np.concatenate([objects, np.zeros(len(unused), np.int64)])
    return (V[src], inverse.reshape(-1, 3).astype(np.int64), None if colors is None else colors[src], vertex_map,
            objects)


def _object_ranges(F, face_objects, n):
    """The object of every vertex when the objects' faces come one object
    after another and use disjoint ranges of vertex ids (what OBJ files with
    ``o`` groups and glTF scenes give), else None.  A vertex inside an
    object's range is that object's, one outside every range 0.  Reductions
    over runs, where the general test scatters and gathers every corner
    (30 ms of a 983k-face load)."""
    if not len(F):
        return None
    runs = np.concatenate([[0], np.flatnonzero(face_objects[1:] != face_objects[:-1]) + 1])
    ids = face_objects[runs]
    if len(np.unique(ids)) < len(ids):  # an object in several runs
        return None
    a, b, c = F[:, 0], F[:, 1], F[:, 2]  # (elementwise: numpy's reductions along rows of 3 are slow)
    lo = np.minimum.reduceat(np.minimum(np.minimum(a, b), c), runs)
    hi = np.maximum.reduceat(np.maximum(np.maximum(a, b), c), runs)
    order = np.argsort(lo, kind="stable")
    if (lo[order][1:] <= hi[order][:-1]).any():  # two ranges overlap
        return None
    step = np.zeros(n + 1, np.int64)  # +id at each range's start, -id after its end
    np.add.at(step, lo, ids)
    np.add.at(step, hi + 1, -ids)
    return np.cumsum(step[:n])
