"""A rigged test asset written with pygltflib: a cylinder along +Y from
y = 0 to 2, two joints (the root at the origin, a child at y = 1), each
ring weighted to the joint below it, blended linearly over 0.6 < y < 1.4,
and one animation, "bend": the child turns about +Z from 0 to 60 degrees
over one second (linear), the root moves along +X by 0.5 (step, at 0.5 s).
"""

from __future__ import annotations

import numpy as np

BEND = 60.0
PIVOT = np.array([0.0, 1.0, 0.0])


def cylinder(radius=0.25, rings=21, sides=24):
    y = np.linspace(0.0, 2.0, rings)
    a = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    V = np.array([[radius * np.cos(t), yy, radius * np.sin(t)] for yy in y for t in a])
    F = []
    for r in range(rings - 1):
        for s in range(sides):
            i, j = r * sides + s, r * sides + (s + 1) % sides
            F += [[i, j + sides, j], [i, i + sides, j + sides]]
    # caps: a centre vertex each
    bottom, top = len(V), len(V) + 1
    V = np.vstack([V, [[0, 0, 0], [0, 2, 0]]])
    for s in range(sides):
        F += [[bottom, s, (s + 1) % sides], [top, (rings - 1) * sides + (s + 1) % sides, (rings - 1) * sides + s]]
    return V, np.array(F)


def weights_of(V):
    w1 = np.clip((V[:, 1] - 0.6) / 0.8, 0.0, 1.0)
    W = np.zeros((len(V), 4))
    W[:, 0], W[:, 1] = 1.0 - w1, w1
    J = np.zeros((len(V), 4), np.uint16)
    J[:, 1] = 1
    return J, W


def write_rig(path, rings=21, sides=24):
    import pygltflib as g

    V, F = cylinder(rings=rings, sides=sides)
    J, W = weights_of(V)
    ibm = np.stack([np.eye(4), np.eye(4)])
    ibm[1, :3, 3] = -PIVOT  # the child's bind: at y = 1
    times = np.array([0.0, 1.0], np.float32)
    half = np.radians(BEND) / 2
    rot = np.array([[0, 0, 0, 1], [0, 0, np.sin(half), np.cos(half)]], np.float32)
    step_t = np.array([0.0, 0.5], np.float32)
    step_v = np.array([[0, 0, 0], [0.5, 0, 0]], np.float32)
    chunks = [V.astype(np.float32), F.astype(np.uint32).reshape(-1), J, W.astype(np.float32),
              ibm.transpose(0, 2, 1).astype(np.float32), times, rot, step_t, step_v]
    blob, views, offset = b"", [], 0
    for c in chunks:
        data = np.ascontiguousarray(c).tobytes()
        views.append(g.BufferView(buffer=0, byteOffset=offset, byteLength=len(data)))
        blob += data + b"\0" * (-len(data) % 4)
        offset = len(blob)
    A = lambda view, comp, count, kind, **kw: g.Accessor(bufferView=view, componentType=comp, count=count,  # noqa
                                                        type=kind, **kw)
    accessors = [A(0, g.FLOAT, len(V), g.VEC3, min=V.min(0).tolist(), max=V.max(0).tolist()),
                 A(1, g.UNSIGNED_INT, F.size, g.SCALAR), A(2, g.UNSIGNED_SHORT, len(V), g.VEC4),
                 A(3, g.FLOAT, len(V), g.VEC4), A(4, g.FLOAT, 2, g.MAT4), A(5, g.FLOAT, 2, g.SCALAR, min=[0.0],
                                                                          max=[1.0]),
                 A(6, g.FLOAT, 2, g.VEC4), A(7, g.FLOAT, 2, g.SCALAR, min=[0.0], max=[0.5]),
                 A(8, g.FLOAT, 2, g.VEC3)]
    prim = g.Primitive(attributes=g.Attributes(POSITION=0, JOINTS_0=2, WEIGHTS_0=3), indices=1, material=0)
    gltf = g.GLTF2(
        scene=0, scenes=[g.Scene(nodes=[0, 1])],
        nodes=[g.Node(name="arm", mesh=0, skin=0), g.Node(name="root", children=[2]),
               g.Node(name="elbow", translation=PIVOT.tolist())],
        meshes=[g.Mesh(primitives=[prim])], skins=[g.Skin(joints=[1, 2], inverseBindMatrices=4)],
        materials=[g.Material(name="skin", pbrMetallicRoughness=g.PbrMetallicRoughness(
            baseColorFactor=[0.9, 0.6, 0.4, 1.0]))],
        animations=[g.Animation(name="bend", samplers=[g.AnimationSampler(input=5, output=6, interpolation="LINEAR"),
                                                       g.AnimationSampler(input=7, output=8, interpolation="STEP")],
                                channels=[g.AnimationChannel(sampler=0, target=g.AnimationChannelTarget(
                                    node=2, path="rotation")), g.AnimationChannel(
                                    sampler=1, target=g.AnimationChannelTarget(node=1, path="translation"))])],
        accessors=accessors, bufferViews=views, buffers=[g.Buffer(byteLength=len(blob))])
    gltf.set_binary_blob(blob)
    gltf.save_binary(str(path))
    return path


def expected(V, t):
    """The analytic pose at time ``t``: each vertex's blend of the root's
    move and the child's turn about the pivot."""
    J, W = weights_of(V)
    a = np.radians(BEND) * np.clip(t, 0, 1)
    Rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    shift = np.array([0.5, 0, 0]) if t >= 0.5 else np.zeros(3)
    turned = (V - PIVOT) @ Rz.T + PIVOT
    return W[:, :1] * V + W[:, 1:2] * turned + shift
