"""glTF skins and animations: a rigged character posed on the CPU.

trimesh reads a glTF's meshes in their bind pose and leaves skins and
animations aside, so they are read here with pygltflib:

- ``read_rig(path)`` -> ``Rig``: the node tree (rest translation, rotation,
  scale), every mesh primitive of every node (positions, triangles,
  ``JOINTS_0`` / ``WEIGHTS_0``, material), the skins (joint nodes, inverse
  bind matrices) and the animations (translation, rotation and scale
  channels; linear, step and cubic-spline samplers);
- ``world_matrices(rig, animation, time)``: every node's world matrix at a
  time of an animation (the rest pose without one);
- ``posed(rig, animation, time)``: every primitive's vertices in world
  coordinates, skinned by linear blend skinning (glTF's: a skinned mesh
  takes its joints' matrices and ignores its own node's), as arrays.

``linegeo.load(path, pose=(animation, time))`` loads that posed mesh
(``posed_model``); the viewer skins the same way in its vertex shader, with
the matrices of ``joint_matrices``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import LinegeoError, MeshError

#: glTF's component types: numpy dtype and the divisor of a normalized integer
_COMPONENTS = {5120: (np.int8, 127.0), 5121: (np.uint8, 255.0), 5122: (np.int16, 32767.0),
               5123: (np.uint16, 65535.0), 5125: (np.uint32, None), 5126: (np.float32, None)}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


@dataclass(eq=False)
class Primitive:
    """One mesh primitive of one node."""

    node: int
    positions: np.ndarray  # (n, 3) float64, the mesh's own coordinates
    faces: np.ndarray  # (m, 3) int64
    joints: np.ndarray | None  # (n, 4) int64, into the skin's joints
    weights: np.ndarray | None  # (n, 4) float64, summing to 1
    skin: int  # -1: not skinned
    material: str


@dataclass(eq=False)
class Channel:
    node: int
    path: str  # "translation", "rotation" or "scale"
    times: np.ndarray  # (k,)
    values: np.ndarray  # (k, c), or (3k, c) for a cubic spline: in-tangent, value, out-tangent
    interpolation: str  # "LINEAR", "STEP" or "CUBICSPLINE"


@dataclass(eq=False)
class Rig:
    """A glTF's node tree, mesh primitives, skins and animations."""

    parents: np.ndarray  # (N,) int64, -1 for a root
    order: np.ndarray  # nodes, parents before children
    translation: np.ndarray  # (N, 3) rest
    rotation: np.ndarray  # (N, 4) rest, quaternions (x, y, z, w)
    scale: np.ndarray  # (N, 3) rest
    matrix: np.ndarray  # (N, 4, 4): a node given as a matrix (NaN where given as TRS)
    names: list
    primitives: list = field(default_factory=list)
    skins: list = field(default_factory=list)  # (joint node ids (J,), inverse bind matrices (J, 4, 4))
    animations: list = field(default_factory=list)  # (name, [Channel], duration)

    def animation_index(self, animation) -> int:
        """An animation by index or name, checked."""
        names = [a[0] for a in self.animations]
        if not names:
            raise LinegeoError("the file has no animation to pose")
        if isinstance(animation, str):
            if animation not in names:
                raise LinegeoError(f"no animation {animation!r}; the file has {', '.join(names)}")
            return names.index(animation)
        if isinstance(animation, bool) or not isinstance(animation, (int, np.integer)) or \
                not 0 <= animation < len(names):
            raise LinegeoError(f"animation must be a name or an index 0..{len(names) - 1}, got {animation!r}")
        return int(animation)


def read_rig(path) -> Rig:
    """The rig of a ``.glb`` or ``.gltf`` file (see the module)."""
    try:
        import pygltflib
    except ImportError:
        raise LinegeoError("posing a glTF needs pygltflib (pip install pygltflib)") from None
    path = Path(path)
    if path.suffix.lower() not in (".glb", ".gltf"):
        raise MeshError(f"only glTF files (.glb, .gltf) have skins and animations, not {path.name}")
    try:
        g = pygltflib.GLTF2().load(str(path))
    except Exception as exc:  # (the library's own errors: one line)
        raise MeshError(f"cannot read {path.name} as glTF: {' '.join(str(exc).split())}") from None
    try:
        return _rig(g, path)
    except (IndexError, KeyError, TypeError, ValueError, AttributeError, OSError) as exc:
        # (an index past its array, a missing buffer file, a value of the wrong shape)
        raise MeshError(f"{path.name}: a malformed glTF ({type(exc).__name__}: {' '.join(str(exc).split())})") \
            from None


def _rig(g, path) -> Rig:
    blobs = _buffers(g, path)
    N = len(g.nodes)
    parents = np.full(N, -1, np.int64)
    for i, n in enumerate(g.nodes):  # (nodes, not faces: a scene has tens to thousands)
        for c in n.children or ():
            if not 0 <= c < N or parents[c] != -1 or c == i:
                raise MeshError(f"{path.name}: node {i}'s children are not a tree")
            parents[c] = i
    order = _topological(parents)
    T = np.array([n.translation or (0.0, 0.0, 0.0) for n in g.nodes], np.float64).reshape(N, 3)
    R = np.array([n.rotation or (0.0, 0.0, 0.0, 1.0) for n in g.nodes], np.float64).reshape(N, 4)
    S = np.array([n.scale or (1.0, 1.0, 1.0) for n in g.nodes], np.float64).reshape(N, 3)
    M = np.full((N, 4, 4), np.nan)
    for i, n in enumerate(g.nodes):
        if n.matrix:
            M[i] = np.asarray(n.matrix, np.float64).reshape(4, 4).T  # glTF is column-major
    rig = Rig(parents, order, T, R, S, M, [n.name or f"node{i}" for i, n in enumerate(g.nodes)])
    for sk in g.skins:
        joints = np.asarray(sk.joints, np.int64)
        if sk.inverseBindMatrices is not None:
            ibm = _accessor(g, sk.inverseBindMatrices, blobs).reshape(-1, 4, 4).transpose(0, 2, 1)
        else:
            ibm = np.tile(np.eye(4), (len(joints), 1, 1))
        if len(joints) == 0 or joints.min() < 0 or joints.max() >= N or len(ibm) != len(joints):
            raise MeshError(f"{path.name}: a skin's joints are not nodes of the file, or its inverse bind "
                            f"matrices are not one per joint")
        rig.skins.append((joints, ibm.astype(np.float64)))
    for i, n in enumerate(g.nodes):
        if n.mesh is None:
            continue
        for p in g.meshes[n.mesh].primitives:
            if p.mode not in (None, 4):  # triangles only
                continue
            a = p.attributes
            V = _accessor(g, a.POSITION, blobs).astype(np.float64)
            F = (_accessor(g, p.indices, blobs).astype(np.int64) if p.indices is not None
                 else np.arange(len(V), dtype=np.int64)).reshape(-1, 3)
            joints = weights = None
            skin = -1 if n.skin is None else int(n.skin)
            if skin >= 0 and a.JOINTS_0 is not None and a.WEIGHTS_0 is not None:
                joints = _accessor(g, a.JOINTS_0, blobs).astype(np.int64)
                weights = _accessor(g, a.WEIGHTS_0, blobs).astype(np.float64)
                if joints.shape != (len(V), 4) or weights.shape != (len(V), 4) or not np.isfinite(weights).all():
                    raise MeshError(f"{path.name}: JOINTS_0 and WEIGHTS_0 must give 4 finite values per vertex")
                if not 0 <= skin < len(rig.skins):
                    raise MeshError(f"{path.name}: node {i} names skin {skin}, which the file lacks")
                total = weights.sum(axis=1, keepdims=True)
                weights = np.divide(weights, total, out=np.zeros_like(weights), where=total > 0)
            else:
                skin = -1
            mat = g.materials[p.material].name if p.material is not None and g.materials[p.material].name else \
                f"material{p.material}" if p.material is not None else "default"
            rig.primitives.append(Primitive(i, V, F, joints, weights, skin, mat))
    for k, an in enumerate(g.animations):
        channels = []
        for ch in an.channels:
            if ch.target.path not in ("translation", "rotation", "scale") or ch.target.node is None:
                continue  # (morph-target weights are not posed here)
            s = an.samplers[ch.sampler]
            times = _accessor(g, s.input, blobs).astype(np.float64).reshape(-1)
            values = _accessor(g, s.output, blobs).astype(np.float64)
            width = {"translation": 3, "rotation": 4, "scale": 3}[ch.target.path]
            keys = (3 if (s.interpolation or "").upper() == "CUBICSPLINE" else 1) * len(times)
            if not 0 <= ch.target.node < N or not len(times) or values.size != keys * width \
                    or not np.isfinite(times).all() or not np.isfinite(values).all() or (np.diff(times) < 0).any():
                raise MeshError(f"{path.name}: animation {an.name or k!r} has a channel whose node, key times "
                                f"or values are not right")
            channels.append(Channel(int(ch.target.node), ch.target.path, times, values.reshape(keys, width),
                                    (s.interpolation or "LINEAR").upper()))
        duration = max((float(c.times.max()) for c in channels if len(c.times)), default=0.0)
        rig.animations.append((an.name or f"animation{k}", channels, duration))
    return rig


def _buffers(g, path):
    out = []
    for i, b in enumerate(g.buffers):
        if b.uri is None:
            out.append(g.binary_blob() or b"")
        elif b.uri.startswith("data:"):
            import base64

            out.append(base64.b64decode(b.uri.split(",", 1)[1]))
        else:
            out.append((path.parent / b.uri).read_bytes())
    return out


def _accessor(g, index, blobs) -> np.ndarray:
    a = g.accessors[index]
    dtype, norm = _COMPONENTS[a.componentType]
    width = _WIDTH[a.type]
    if a.bufferView is None:
        return np.zeros((a.count, width))
    v = g.bufferViews[a.bufferView]
    data = blobs[v.buffer]
    item = np.dtype(dtype).itemsize * width
    stride = v.byteStride or item
    start = (v.byteOffset or 0) + (a.byteOffset or 0)
    if a.count and start + stride * (a.count - 1) + item > len(data):
        raise MeshError(f"accessor {index} reaches past the end of its buffer")
    raw = np.lib.stride_tricks.as_strided(np.frombuffer(data, np.uint8, offset=start), (a.count, item),
                                          (stride, 1)) if a.count else np.zeros((0, item), np.uint8)
    out = np.ascontiguousarray(raw).view(dtype).reshape(a.count, width)
    if a.normalized and norm is not None:
        out = np.maximum(out.astype(np.float64) / norm, -1.0)
    return out if width > 1 else out.reshape(-1)


def _topological(parents) -> np.ndarray:
    depth = np.zeros(len(parents), np.int64)
    for _ in range(len(parents)):  # (tree depth passes, vectorized over the nodes)
        up = np.where(parents >= 0, depth[np.maximum(parents, 0)] + 1, 0)
        if np.array_equal(up, depth):
            break
        depth = up
    return np.argsort(depth, kind="stable")


def sample(channel: Channel, time: float) -> np.ndarray:
    """A channel's value at ``time`` (clamped to its keys)."""
    t, v = channel.times, channel.values
    cubic = channel.interpolation == "CUBICSPLINE"
    vals = v.reshape(len(t), 3, -1)[:, 1] if cubic else v.reshape(len(t), -1)
    if len(t) == 1 or time <= t[0]:
        return vals[0]
    if time >= t[-1]:
        return vals[-1]
    k = int(np.searchsorted(t, time, "right")) - 1
    dt = t[k + 1] - t[k]
    u = (time - t[k]) / dt if dt > 0 else 0.0
    if channel.interpolation == "STEP":
        return vals[k]
    if cubic:
        vv = v.reshape(len(t), 3, -1)
        p0, m0, p1, m1 = vv[k, 1], vv[k, 2] * dt, vv[k + 1, 1], vv[k + 1, 0] * dt
        u2, u3 = u * u, u * u * u
        out = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1
        return out / np.linalg.norm(out) if channel.path == "rotation" else out
    if channel.path == "rotation":
        return _slerp(vals[k], vals[k + 1], u)
    return vals[k] + u * (vals[k + 1] - vals[k])


def _slerp(a, b, u):
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    d = float(np.dot(a, b))
    if d < 0:
        b, d = -b, -d
    if d > 0.9995:
        q = a + u * (b - a)
        return q / np.linalg.norm(q)
    th = math.acos(d)
    return (math.sin((1 - u) * th) * a + math.sin(u * th) * b) / math.sin(th)


def _trs(T, R, S) -> np.ndarray:
    """``(N, 4, 4)`` matrices T R S of translations, quaternions (x, y, z, w), scales."""
    x, y, z, w = (R[:, i] for i in range(4))
    rot = np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                    np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                    np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], 1)
    M = np.zeros((len(T), 4, 4))
    M[:, :3, :3] = rot * S[:, None, :]
    M[:, :3, 3] = T
    M[:, 3, 3] = 1.0
    return M


def world_matrices(rig: Rig, animation=None, time: float = 0.0) -> np.ndarray:
    """``(N, 4, 4)`` world matrix of every node, at ``time`` (seconds) of
    ``animation`` (index or name; None: the rest pose)."""
    T, R, S = rig.translation.copy(), rig.rotation.copy(), rig.scale.copy()
    if animation is not None:
        for c in rig.animations[rig.animation_index(animation)][1]:  # (channels: a few per joint)
            {"translation": T, "rotation": R, "scale": S}[c.path][c.node] = sample(c, float(time))
    local = _trs(T, R, S)
    given = ~np.isnan(rig.matrix).any(axis=(1, 2))
    local[given] = rig.matrix[given]
    world = local.copy()
    for i in rig.order.tolist():  # (parents first: one product per node)
        p = rig.parents[i]
        if p >= 0:
            world[i] = world[p] @ local[i]
    return world


def joint_matrices(rig: Rig, skin: int, world: np.ndarray) -> np.ndarray:
    """``(J, 4, 4)``: each joint's world matrix times its inverse bind matrix."""
    joints, ibm = rig.skins[skin]
    return world[joints] @ ibm


def skin_vertices(positions, joints, weights, matrices) -> np.ndarray:
    """Linear blend skinning: ``sum_i w_i M[j_i] v`` per vertex."""
    P = np.column_stack([positions, np.ones(len(positions))])
    out = np.zeros((len(positions), 3))
    for i in range(joints.shape[1]):  # (four influences)
        M = matrices[np.clip(joints[:, i], 0, len(matrices) - 1)]
        out += weights[:, i, None] * np.einsum("nij,nj->ni", M, P)[:, :3]
    return out


def posed(rig: Rig, animation=None, time: float = 0.0):
    """The file's mesh posed: ``(vertices (n, 3), faces (m, 3), labels
    (m,) material names, objects (m,) node names)`` in world coordinates."""
    world = world_matrices(rig, animation, time)
    Vs, Fs, base = [], [], 0
    for p in rig.primitives:  # (primitives: a few)
        if p.skin >= 0:
            V = skin_vertices(p.positions, p.joints, p.weights, joint_matrices(rig, p.skin, world))
        else:
            M = world[p.node]
            V = p.positions @ M[:3, :3].T + M[:3, 3]
        Vs.append(V)
        Fs.append(p.faces + base)
        base += len(V)
    if not Vs:
        raise MeshError("the glTF holds no triangle mesh to pose")
    counts = [len(p.faces) for p in rig.primitives]
    labels = np.repeat(np.array([p.material for p in rig.primitives]), counts)
    objects = np.repeat(np.array([rig.names[p.node] for p in rig.primitives]), counts)
    return np.concatenate(Vs), np.concatenate(Fs), labels, objects


def posed_model(rig: Rig, animation, time: float, source, labels=None, weld=True, name=None, up=None):
    """``rig`` (read from ``source``) posed at ``time`` of ``animation`` and
    loaded as a ``Model``: objects the mesh nodes, labels the materials (or
    ``labels``), ``up`` the format's (+Y) unless given.  What
    ``load(path, pose=...)`` does once the file is read; the viewer, which
    keeps the rig, calls it itself."""
    import dataclasses

    from .axes import format_up, up_vector
    from .model import load

    if animation is not None:
        rig.animation_index(animation)  # (checked: a clear error for a name the file lacks)
    V, F, face_labels, face_objects = posed(rig, animation, time)
    model = load((V, F), labels=face_labels if labels is None else labels, weld=weld,
                 name=Path(source).name if name is None else name,
                 up=format_up(source) if up is None else up_vector(up), objects=face_objects)
    return dataclasses.replace(model, source=str(source))
