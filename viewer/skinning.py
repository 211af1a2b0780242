"""Skinned animation in the viewer: per model vertex, its bind position,
four joints of one palette and their weights; per frame, the palette's
matrices (``linegeo.skins``).  The vertex shaders blend them (linear blend
skinning, as ``linegeo.skins.posed`` does on the CPU).

The palette holds every skin's joints (each joint's world matrix times its
inverse bind matrix), then one entry per node of a mesh that is not
skinned: the node's move from its rest pose, so a prop carried by an
animated node moves with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the shaders' joint palette (a uniform array of mat4)
MAX_JOINTS = 128


@dataclass(eq=False)
class Skinning:
    """The rig of a scene, matched to its model's vertices.

    Attributes
    ----------
    rig : linegeo.skins.Rig
    bind : (n, 3) float32
        Each model vertex's position before skinning.
    joints : (n, 4) int32
        Palette entries.
    weights : (n, 4) float32
    rest : (N, 4, 4) float64
        The nodes' rest world matrices.
    """

    rig: object
    bind: np.ndarray
    joints: np.ndarray
    weights: np.ndarray
    rest: np.ndarray

    @classmethod
    def of(cls, rig, model) -> "Skinning | None":
        """``model`` loaded from ``rig`` at its rest pose (``load(path,
        pose=(None, 0))``: the primitives' vertices in order, then welded)."""
        from linegeo.skins import world_matrices

        if not rig.skins or not rig.animations:
            return None
        rest = world_matrices(rig)
        offsets = np.cumsum([0] + [len(j) for j, _ in rig.skins])
        statics = sorted({p.node for p in rig.primitives if p.skin < 0})
        if offsets[-1] + len(statics) > MAX_JOINTS:
            return None  # (more joints than the shader holds: the bind pose only)
        B, J, W = [], [], []
        for p in rig.primitives:  # (primitives: a few)
            n = len(p.positions)
            if p.skin >= 0:
                B.append(p.positions)
                J.append(p.joints + offsets[p.skin])
                W.append(p.weights)
            else:
                M = rest[p.node]
                B.append(p.positions @ M[:3, :3].T + M[:3, 3])
                J.append(np.full((n, 4), offsets[-1] + statics.index(p.node)))
                W.append(np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)))
        B, J, W = np.concatenate(B), np.concatenate(J), np.concatenate(W)
        # each model vertex: its first input vertex (welding merged equal positions)
        first = np.full(len(model.vertices), -1, np.int64)
        first[model.vertex_map[::-1]] = np.arange(len(model.vertex_map))[::-1]
        return cls(rig, B[first].astype(np.float32), J[first].astype(np.int32), W[first].astype(np.float32), rest)

    def palette(self, animation, time) -> np.ndarray:
        """``(MAX_JOINTS, 4, 4)`` float32 matrices at ``time`` of ``animation``."""
        from linegeo.skins import joint_matrices, world_matrices

        world = world_matrices(self.rig, animation, time)
        out = np.tile(np.eye(4), (MAX_JOINTS, 1, 1))
        k = 0
        for s in range(len(self.rig.skins)):  # (skins: one or two)
            M = joint_matrices(self.rig, s, world)
            out[k:k + len(M)] = M
            k += len(M)
        for node in sorted({p.node for p in self.rig.primitives if p.skin < 0}):
            out[k] = world[node] @ np.linalg.inv(self.rest[node])
            k += 1
        return out.astype(np.float32)

    def names(self) -> list:
        return [a[0] for a in self.rig.animations]

    def duration(self, animation: int) -> float:
        return float(self.rig.animations[animation][2])
