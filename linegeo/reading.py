"""Read any mesh source into checked arrays: vertices, triangles, labels.

trimesh does the file formats; this module turns what it returns (a mesh or
a scene of several) into one triangle list with a label per face, and
rejects what cannot be used with an error that names the problem.
"""

from __future__ import annotations

import mmap
from collections import deque
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _kernels
from .errors import LabelError, LinegeoError, MeshError

#: PLY face properties read as labels, first match wins
PLY_LABEL_PROPERTIES = ("label", "labels", "material", "material_index", "part", "segment", "group")


@dataclass
class RawMesh:
    vertices: np.ndarray  # (n, 3) float64, finite
    faces: np.ndarray  # (m, 3) int64, in range
    labels: np.ndarray  # (m,) int64 into label_names
    label_names: list
    vertex_colors: np.ndarray | None = None  # (n, 4) uint8, when the source has them
    polygon: np.ndarray | None = None  # (m,) int64: the input face of each triangle
    bounds: tuple | None = None  # (lo, hi) of the vertices, where the reader found them
    objects: np.ndarray | None = None  # (m,) int64 into object_names; None: one object
    object_names: list | None = None
    notes: list = field(default_factory=list)  # what was skipped, one line each


def read_source(source, labels=None, objects=None) -> RawMesh:
    """Vertices, triangles, face labels and objects of ``source`` (see
    ``load``)."""
    if _is_list_of_sources(source):
        raw = _read_many(source)
    else:
        raw = _read_one(source)
    if objects is not None:
        if not _is_pair(source):
            raise LabelError("objects= is for a (vertices, faces) pair; files and scenes name their own objects")
        raw.objects, raw.object_names = _labels_from_array(objects, len(source[1]), raw.polygon, "objects")
    if raw.object_names is None:
        raw.object_names = [_source_name(source)]
    if raw.objects is None:
        raw.objects = np.zeros(len(raw.faces), np.int64)
    if labels is not None:
        n_input = len(source[1]) if _is_pair(source) else int(raw.polygon.max()) + 1
        raw.labels, raw.label_names = _labels_from_array(labels, n_input, raw.polygon)
    return raw


def _source_name(source) -> str:
    """An object's name for a whole source: the file's name without its
    suffix, a trimesh mesh's own name, else "mesh"."""
    if isinstance(source, (str, Path)):
        return Path(source).stem
    meta = getattr(source, "metadata", None) or {}
    return str(meta.get("name") or "mesh")


def _is_pair(source) -> bool:
    return isinstance(source, (tuple, list)) and len(source) == 2 and not _is_list_of_sources(source)


def _is_list_of_sources(source) -> bool:
    """A list (or tuple) of files or trimesh objects, or a list of
    ``(vertices, faces)`` pairs: ``load`` makes one object of each."""
    if not isinstance(source, (tuple, list)) or not source:
        return False
    pairs = isinstance(source, list)  # (a tuple of two tuples is a pair of vertex and face lists)
    return all(isinstance(s, (str, Path)) or _is_trimesh(s, "Trimesh") or _is_trimesh(s, "Scene")
               or (pairs and isinstance(s, tuple) and len(s) == 2) for s in source)


def _read_one(source) -> RawMesh:
    polygon = bounds = None
    objects = object_names = None
    notes = []
    if isinstance(source, (str, Path)):
        V, F, lab, names, colors, polygon, bounds, objects, object_names, notes = _read_path(Path(source))
    elif _is_trimesh(source, "Scene"):
        V, F, lab, names, colors, objects, object_names, notes = _from_scene(source)
    elif _is_trimesh(source, "Trimesh"):
        V, F, lab, names, colors = _from_trimesh(source)
    elif _is_pair(source):
        V, F = _check_vertices(source[0]), source[1]
        F, polygon = _triangulate(F, len(V))
        lab, names, colors = np.zeros(len(F), np.int64), ["default"], None
    else:
        raise MeshError(
            f"cannot read a mesh from {type(source).__name__}; give a path, a trimesh.Trimesh, "
            "a trimesh.Scene, a (vertices, faces) pair or a list of them"
        )
    polygon = np.arange(len(F)) if polygon is None else polygon
    return RawMesh(V, F, lab, names, colors, polygon, bounds, objects, object_names, notes)


def _read_many(sources) -> RawMesh:
    """One mesh of several sources, one object each, named after the file
    (or the mesh's name; a number is added where names repeat)."""
    parts = [_read_one(s) for s in sources]
    names = _unique([_source_name(s) for s in sources])
    return _concatenate(parts, names)


def _unique(names) -> list:
    """Names made distinct by a suffix (``"a"``, ``"a.1"``) where they repeat."""
    seen, out = {}, []
    for n in names:  # one per object, not per face
        k = seen.get(n, 0)
        seen[n] = k + 1
        out.append(n if k == 0 else f"{n}.{k}")
    return out


def _concatenate(parts, object_names) -> RawMesh:
    """Several meshes as one, each one object, labels merged by name."""
    codes, Vs, Fs, labs, polys, notes = {}, [], [], [], [], []
    base = poly_base = 0
    for raw in parts:  # one iteration per part
        remap = np.array([codes.setdefault(n, len(codes)) for n in raw.label_names], np.int64)
        Vs.append(raw.vertices)
        Fs.append(raw.faces + base)
        labs.append(remap[raw.labels])
        polys.append(raw.polygon + poly_base)
        notes += raw.notes
        base += len(raw.vertices)
        poly_base += int(raw.polygon.max()) + 1 if len(raw.polygon) else 0
    objects = np.repeat(np.arange(len(parts), dtype=np.int64), [len(r.faces) for r in parts])
    colors = [r.vertex_colors for r in parts]
    colors = np.concatenate(colors) if all(c is not None for c in colors) else None
    return RawMesh(np.concatenate(Vs), np.concatenate(Fs), np.concatenate(labs), list(codes), colors,
                   np.concatenate(polys), None, objects, list(object_names), notes)


def _is_trimesh(obj, cls: str) -> bool:
    """``isinstance(obj, trimesh.<cls>)`` without importing trimesh (half a
    second) when nothing has: then obj cannot be one."""
    tm = sys.modules.get("trimesh")
    return tm is not None and isinstance(obj, getattr(tm, cls))


def _stack_colors(colors, n):
    """The meshes' vertex colours as one ``(n, 4)`` uint8 array, else None
    (when any mesh has none)."""
    cols = []
    for c in colors:
        if c is None:
            return None
        cols.append(np.asarray(c, dtype=np.uint8).reshape(-1, 4))
    if not cols:
        return None
    c = np.concatenate(cols)
    return c if len(c) == n else None


def _read_path(path: Path):
    if not path.exists():
        raise MeshError(f"no such file: {path}")
    if path.is_dir():
        raise MeshError(f"{path} is a folder, not a mesh file")
    if path.suffix.lower() == ".obj":
        return _read_obj(path)
    import trimesh

    _quiet_trimesh_log()
    polygon = objects = object_names = None
    notes = []
    # trimesh reads lazily: a broken file may fail in load or only when its
    # scene is flattened or its face data is read, with any exception type
    # and numpy warnings on the way, which say nothing the error does not.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            gltf = _from_gltf(path) if path.suffix.lower() in (".glb", ".gltf") else None
            loaded = None if gltf is not None else trimesh.load(str(path), process=False)
            if gltf is not None:
                V, F, lab, names, colors, objects, object_names, notes = gltf
            elif isinstance(loaded, trimesh.Scene):
                V, F, lab, names, colors, objects, object_names, notes = _from_scene(loaded)
            elif isinstance(loaded, trimesh.Trimesh):
                V, F, lab, names, colors = _from_trimesh(loaded)
                ply = _ply_faces_labels(loaded)
                if ply is not None:
                    F, lab, names, polygon = ply
            else:
                raise MeshError(f"{path} holds no triangle mesh (trimesh read a {type(loaded).__name__})")
        except LinegeoError as exc:
            if str(path) in str(exc):
                raise
            raise type(exc)(f"cannot read {path}: {exc}") from None
        except Exception as exc:  # trimesh raises many types for bad files
            raise MeshError(f"cannot read {path}: {_one_line(exc)}") from None
    if len(F) == 0:
        raise MeshError(f"{path} holds no faces")
    return V, F, lab, names, colors, polygon, None, objects, object_names, notes


def _quiet_trimesh_log():
    """trimesh logs tracebacks of the files it fails to read; without a
    handler of the application's own, Python prints them to stderr (its
    last-resort handler), where the command promises one line.  A library's
    null handler stops that and leaves any logging the user set up alone."""
    import logging

    log = logging.getLogger("trimesh")
    if not any(isinstance(h, logging.NullHandler) for h in log.handlers):
        log.addHandler(logging.NullHandler())


def _one_line(exc) -> str:
    """An exception's message on one line, at most 300 characters."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


def _read_obj(path: Path):
    """OBJ geometry and ``usemtl`` materials with linegeo's own reader (a
    tenth of trimesh's time on large files; faces stay in file order)."""
    # Mapped, not read: the parser reads the page cache in place (a copy
    # of a 57 MB file cost 40 ms, fresh pages included), never past its
    # end.  What cannot be mapped (an empty file, a pipe, some file
    # systems) is read.
    try:
        with open(path, "rb") as fh:
            try:
                data = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
            except (ValueError, OSError):
                data = fh.read()
    except OSError as exc:
        raise MeshError(f"cannot read {path}: {exc.strerror or exc}") from None
    try:
        V, F, lab, polygon, names, objects, object_names, error, (lo, hi, bad) = _kernels.read_obj(data)
    finally:
        if isinstance(data, mmap.mmap):
            data.close()
    if error:
        raise MeshError(f"cannot read {path}: {error}")
    if len(F) == 0:
        raise MeshError(f"{path} holds no faces")
    V = _check_vertices(V, bad)
    if polygon is None:  # every face a triangle
        polygon = np.arange(len(F))
    lab, names = _codes(lab, names, "default", len(F))
    # objects: the o (or g) names; faces before the first, or in a file of none, are the file's
    objects, object_names = _codes(objects, [n or path.stem for n in object_names], path.stem, len(F))
    return V, F, lab, names, None, polygon, (lo, hi), objects, _unique(object_names), []


def _codes(ids, names, default, n):
    """Codes and names of what a reader found per triangle (one int when
    all share it; -1: none, given the name ``default``), keeping only the
    names faces use."""
    if isinstance(ids, int):  # one for every face, or none: no array to read
        return np.zeros(n, np.int64), [names[ids] if ids >= 0 else default]
    if (ids < 0).any() or not names:
        names = list(names) + [default]
        ids = np.where(ids < 0, len(names) - 1, ids)
    used = np.flatnonzero(np.bincount(ids, minlength=len(names)))
    remap = np.zeros(len(names), np.int64)
    remap[used] = np.arange(len(used))
    return remap[ids], [names[i] for i in used]


def _from_trimesh(mesh):
    V = _check_vertices(mesh.vertices)
    F, _ = _triangulate(mesh.faces, len(V))
    name = _material_name(mesh.visual) or "default"
    colors = mesh.visual.vertex_colors if getattr(mesh.visual, "kind", None) == "vertex" else None
    return V, F, np.zeros(len(F), np.int64), [name], _stack_colors([colors], len(V))


def _from_scene(scene):
    """The meshes of a trimesh scene in world coordinates, one object per
    node that holds a mesh (see ``_from_nodes``)."""
    import trimesh

    forest = getattr(scene.graph, "transforms", None)
    edges, parents = getattr(forest, "edge_data", None), getattr(forest, "parents", None)
    if isinstance(edges, dict) and isinstance(parents, dict):
        world = _world_transforms(edges, parents, scene.graph.base_frame)
    else:  # not the forest of edges this reads: trimesh's own lookup
        world, parents = (lambda node: scene.graph[node]), {}
    records = {}

    def record(name):
        if name not in records:
            g = scene.geometry.get(name)
            if isinstance(g, trimesh.Trimesh) and len(g.faces):
                colors = g.visual.vertex_colors if getattr(g.visual, "kind", None) == "vertex" else None
                records[name] = _MeshRecord(g.vertices, g.faces, _material_name(g.visual) or g.metadata.get("name"),
                                            colors, bool(g.metadata.get("from_gltf_primitive")))
            else:
                records[name] = type(g).__name__
        return records[name]

    nodes = []
    for node in scene.graph.nodes_geometry:  # one iteration per node, not per face
        T, name = world(node)
        nodes.append((node, parents.get(node), T, record(name)))
    return _from_nodes(nodes, scene.graph.base_frame)


def _from_gltf(path: Path):
    """A glTF or GLB file's meshes in world coordinates, from trimesh's
    glTF reader without the ``trimesh.Scene`` it would build: making a
    ``Trimesh`` and a graph entry per node is most of ``trimesh.load``'s
    time on a scene of thousands of nodes, and none of it is needed here."""
    import trimesh
    from trimesh.exchange import gltf

    reader = gltf.load_glb if path.suffix.lower() == ".glb" else gltf.load_gltf
    with open(path, "rb") as f:
        kw = reader(f, resolver=trimesh.resolvers.FilePathResolver(str(path)))
    graph, base = kw.get("graph"), kw.get("base_frame", "world")
    if not isinstance(graph, (list, deque)) or not isinstance(kw.get("geometry"), dict):
        return None  # not the reader's usual answer: trimesh's own scene
    graph = [e for e in graph if isinstance(e, dict) and "frame_to" in e]
    edges = {(e["frame_from"], e["frame_to"]): e for e in graph}
    parents = {child: parent for parent, child in edges}
    world = _world_transforms(edges, parents, base)
    records = {}

    def record(name):
        if name not in records:
            g = kw["geometry"].get(name) or {}
            V, F = g.get("vertices"), g.get("faces")
            if V is None or F is None or len(F) == 0:
                records[name] = "a mesh of lines or points" if V is not None else "no mesh"
            else:
                colors = g.get("vertex_colors")
                meta = g.get("metadata") or {}
                records[name] = _MeshRecord(V, F, _material_name(g.get("visual")) or meta.get("name"),
                                            None if colors is None else trimesh.visual.color.to_rgba(colors),
                                            bool(meta.get("from_gltf_primitive")))
        return records[name]

    nodes = [(e["frame_to"], e["frame_from"], world(e["frame_to"])[0], record(e["geometry"]))
             for e in graph if e.get("geometry") is not None]
    return _from_nodes(nodes, base)


@dataclass
class _MeshRecord:
    """One mesh of a scene, before its instances are placed."""

    vertices: object
    faces: object
    name: str | None  # its material's name, else its own
    colors: object  # (n, 4) uint8 vertex colours, or None
    primitive: bool  # a glTF primitive: its object is its parent node


def _from_nodes(nodes, base):
    """The meshes of a scene in world coordinates, one object per node
    that holds a mesh (glTF: a mesh of several primitives is one object, its
    node's; a mesh instanced by several nodes is an object per node).

    ``nodes``: ``(node, parent, world matrix, _MeshRecord or why not)`` per
    node that holds geometry.  The meshes are gathered once each and every
    instance is moved in one product over all of them: a scene of thousands
    of nodes costs little more than the reading of it."""
    owners, notes, inst_T, inst_g, inst_o, geoms = {}, [], [], [], [], {}
    for node, parent, T, g in nodes:  # one iteration per node, not per face
        owner = str(parent if isinstance(g, _MeshRecord) and g.primitive and parent not in (None, base) else node)
        if not isinstance(g, _MeshRecord):
            notes.append(f"skipped object {owner!r}: it holds no triangles ({g})")
            continue
        inst_T.append(T)
        inst_g.append(geoms.setdefault(id(g), (len(geoms), g))[0])
        inst_o.append(owners.setdefault(owner, len(owners)))
    if not inst_T:
        raise MeshError("the scene holds no triangle mesh" + (f" ({notes[0]})" if notes else ""))
    T = np.asarray(inst_T, np.float64).reshape(-1, 4, 4)
    A = np.nan_to_num(T[:, :3, :3])
    with np.errstate(all="ignore"):
        det = np.linalg.det(A)
    ok = np.isfinite(T).all(axis=(1, 2)) & (np.abs(det) > 1e-12 * np.maximum(1.0, np.abs(A).max(axis=(1, 2))) ** 3)
    names = list(owners)
    for i in np.flatnonzero(~ok):  # (a note for each of the few bad nodes)
        notes.append(f"skipped object {names[inst_o[i]]!r}: its node's transform has zero scale (or is not finite)")
    if not ok.any():
        raise MeshError(f"the scene holds no triangle mesh ({notes[0]})")
    # every mesh once: its vertices, triangles and label
    meshes = [g for _, g in geoms.values()]
    V0, F0, codes, label = [], [], {}, []
    for g in meshes:  # one iteration per mesh
        V0.append(np.asarray(g.vertices, np.float64).reshape(-1, 3))
        f = g.faces
        if not (isinstance(f, np.ndarray) and f.ndim == 2 and f.shape[1] == 3 and f.dtype.kind in "iu"):
            f, _ = _triangulate(f, len(V0[-1]))
        F0.append(f)
        label.append(codes.setdefault(g.name or f"part{len(codes)}", len(codes)))
    nv = np.array([len(v) for v in V0], np.int64)
    nf = np.array([len(f) for f in F0], np.int64)
    keep = np.flatnonzero(ok)
    gi = np.asarray(inst_g, np.int64)[keep]
    kf = nf[gi]
    V, F, bad = _kernels.place_instances(np.concatenate(V0), np.concatenate(F0), nv, nf, gi, T[keep], det[keep] < 0)
    if bad >= 0:
        raise MeshError("faces index missing vertices")
    V = _check_vertices(V)  # (a finite mesh may overflow where a node scales it)
    inst_f = np.repeat(np.arange(len(keep)), kf)  # the instance of each triangle
    labels = np.asarray(label, np.int64)[gi][inst_f]
    used, objects = np.unique(np.asarray(inst_o, np.int64)[keep], return_inverse=True)  # in node order
    colors = _stack_colors([meshes[g].colors for g in gi.tolist()], len(V))
    return (V, F, labels, list(codes), colors, objects[inst_f],
            [names[i] for i in used], notes)


def _world_transforms(edges, parents, base):
    """``node -> (world matrix, geometry name)`` from a scene graph's edges
    ``{(parent, child): {"matrix": ..., "geometry": ...}}``, each parent's
    matrix made once (finding the path from the root for every node is
    most of the time of a scene of thousands of nodes)."""
    made = {base: None}  # (the identity: the root's children keep their own matrices)

    def matrix(node):
        chain = []
        while node not in made:  # up to a node whose matrix is made (its depth, once)
            parent = parents.get(node)
            if parent is None:
                raise MeshError(f"scene node {node!r} is not under the scene's root")
            if len(chain) > len(parents):
                raise MeshError(f"scene node {node!r} is its own ancestor (the scene graph has a cycle)")
            chain.append((parent, node))
            node = parent
        for parent, child in reversed(chain):
            M, P = edges[(parent, child)].get("matrix"), made[parent]
            M = None if M is None else np.asarray(M, np.float64)
            made[child] = M if P is None else P if M is None else P @ M
        M = made[chain[0][1]] if chain else made[node]
        return np.eye(4) if M is None else M

    def world(node):
        parent = parents.get(node)
        return matrix(node), (edges.get((parent, node)) or {}).get("geometry")

    return world


def _material_name(visual):
    """The name of a trimesh visual's material, or None."""
    mat = getattr(visual, "material", None)
    name = getattr(mat, "name", None)
    return str(name) if name else None


def _ply_faces_labels(mesh):
    """Triangles and labels from a PLY's own face list, or None.

    trimesh triangulates PLY polygons in its own order, so the per-face
    label property is matched to the polygons as the file lists them and
    the polygons are triangulated here.
    """
    raw = mesh.metadata.get("_ply_raw")
    if not raw or "face" not in raw:
        return None
    data = raw["face"].get("data")
    if isinstance(data, dict):
        fields = tuple(data)
    else:
        fields = getattr(getattr(data, "dtype", None), "names", None) or ()
    prop = next((p for p in PLY_LABEL_PROPERTIES if p in fields), None)
    if prop is None:
        return None
    index_field = next((f for f in ("vertex_indices", "vertex_index") if f in fields), None)
    if index_field is None:
        raise LabelError(f"PLY face property {prop!r} found but no vertex_indices to match it to")
    polys = data[index_field]
    if getattr(getattr(polys, "dtype", None), "names", None):  # binary: (count, indices) records
        polys = polys[polys.dtype.names[-1]]
    if isinstance(polys, np.ndarray) and polys.dtype != object and polys.ndim == 2:
        F, per_input = _triangulate(polys, len(mesh.vertices))
    else:
        F, per_input = _triangulate(list(polys), len(mesh.vertices))
    values = np.asarray(data[prop]).reshape(-1)
    lab, names = _labels_from_array(values, len(values), per_input)
    return F, lab, names, per_input


def _check_vertices(vertices, nonfinite=None) -> np.ndarray:
    """``vertices`` as a checked (n, 3) float64 array; ``nonfinite``, where
    the reader counted them, saves a pass."""
    try:
        V = np.asarray(vertices, dtype=np.float64)
    except (TypeError, ValueError):
        raise MeshError("vertices are not numeric") from None
    if V.ndim != 2 or V.shape[1] != 3:
        raise MeshError(f"vertices must have shape (n, 3), got {V.shape}")
    if len(V) == 0:
        raise MeshError("mesh has no vertices")
    V = np.ascontiguousarray(V)
    if _kernels.bounds(V)[2] if nonfinite is None else nonfinite:
        bad = ~np.isfinite(V).all(axis=1)
        raise MeshError(
            f"{int(bad.sum())} vertices have NaN or infinite coordinates (first: vertex {int(np.flatnonzero(bad)[0])})"
        )
    return np.ascontiguousarray(V)


def _triangulate(faces, n_vertices):
    """Fan-triangulate faces; return ``(triangles, input face of each)``."""
    if isinstance(faces, np.ndarray) and faces.dtype != object and faces.ndim == 2:
        groups = [faces]
        order = [np.arange(len(faces))]
    else:
        try:
            polys = [np.asarray(f).reshape(-1) for f in faces]
        except TypeError:
            raise MeshError("faces must be an (m, k) array or a list of vertex-index lists") from None
        sizes = np.array([len(p) for p in polys], dtype=np.int64)
        groups, order = [], []
        for k in np.unique(sizes):  # one group per polygon size
            idx = np.flatnonzero(sizes == k)
            groups.append(np.array([polys[i] for i in idx]).reshape(len(idx), k))
            order.append(idx)
    tris, src = [], []
    for G, idx in zip(groups, order):
        if G.size and not np.issubdtype(np.asarray(G).dtype, np.integer):
            Gf = np.asarray(G, dtype=np.float64)
            if not np.all(np.isfinite(Gf)) or np.any(Gf != np.round(Gf)):
                raise MeshError("face indices must be integers")
            G = Gf.astype(np.int64)
        G = np.asarray(G, dtype=np.int64)
        k = G.shape[1] if G.ndim == 2 else 0
        if len(G) == 0:
            continue
        if k < 3:
            raise MeshError(f"{len(G)} faces have fewer than 3 corners and cannot be triangulated")
        if k == 3:
            tris.append(G)
            src.append(idx)
            continue
        fan = np.arange(1, k - 1)
        T = np.stack([np.repeat(G[:, :1], k - 2, axis=1), G[:, fan], G[:, fan + 1]], axis=2)
        tris.append(T.reshape(-1, 3))
        src.append(np.repeat(idx, k - 2))
    if not tris:
        raise MeshError("mesh has no faces")
    F = tris[0] if len(tris) == 1 else np.concatenate(tris)
    per_input = src[0] if len(src) == 1 else np.concatenate(src)
    if len(tris) > 1:  # polygons were grouped by size: back to input order
        order = np.argsort(per_input, kind="stable")
        F, per_input = F[order], per_input[order]
    if F.size and (F.min() < 0 or F.max() >= n_vertices):
        bad = (F < 0) | (F >= n_vertices)
        f = int(np.flatnonzero(bad.any(axis=1))[0])
        raise MeshError(
            f"{int(bad.any(axis=1).sum())} faces index missing vertices "
            f"(face {int(per_input[f])} uses vertex {int(F[f][bad[f]][0])}; there are {n_vertices})"
        )
    return np.ascontiguousarray(F), per_input


def _labels_from_array(labels, n_input, per_input, what="labels"):
    """Label codes per triangle from one label per input face (or object
    codes from one object per input face)."""
    arr = np.asarray(labels)
    if arr.ndim != 1 or len(arr) != n_input:
        raise LabelError(f"{what} must have one entry per face: got {arr.shape}, expected ({n_input},)")
    if arr.dtype.kind in "fc" and not np.all(np.isfinite(arr)):
        raise LabelError(f"{what} contain NaN or infinite values")
    uniq, codes = np.unique(arr, return_inverse=True)
    names = [str(u) for u in uniq]
    return codes.astype(np.int64)[per_input], names
