"""Counting the surfaces between points and the eye, with Embree (embreex).

``occluder_count`` is the one ray query linegeo makes: for each point, how
many faces a segment from the point to the eye crosses, not counting the
faces the point lies on.  That number is the quantitative invisibility (QI)
of the point.  The Embree scene is built once per model and cached on it.
"""

from __future__ import annotations

import numpy as np

from .camera import Camera
from .model import Model

#: step past a hit before casting again, as a fraction of the model scale
STEP = 1e-6
#: points nearer the eye than this (times the model scale) count as behind
#: it: the near plane, as ``visibility.NEAR``
NEAR = 1e-3
#: a ray gives up after this many hits (QI saturates here)
MAX_HITS = 64
#: hits on faces whose normal is this close to perpendicular to the ray
#: (|cos| below it) do not count: the face is seen edge-on
GRAZE = 1e-6


class EmbreeScene:
    """Embree scene of a model, in coordinates centred and scaled to the unit
    box so float32 keeps the precision the model has."""

    def __init__(self, model: Model):
        from embreex import mesh_construction, rtcore_scene

        V = model.vertices
        self.centre = 0.5 * (V.min(axis=0) + V.max(axis=0))
        self.scale = 1.0 / model.scale
        self.scene = rtcore_scene.EmbreeScene()
        mesh_construction.TriangleMesh(
            self.scene,
            ((V - self.centre) * self.scale).astype(np.float32),
            model.faces.astype(np.int32),
        )

    def first_hits(self, origins, directions, max_dist):
        """Face ids (-1: none) and distances (model units) of first hits."""
        o = ((origins - self.centre) * self.scale).astype(np.float32)
        d = directions.astype(np.float32)
        r = self.scene.run(o, d, dists=(max_dist * self.scale).astype(np.float32), output=1)
        return r["primID"].astype(np.int64), r["tfar"].astype(np.float64) / self.scale


def scene_of(model: Model) -> EmbreeScene:
    scene = model.cache.get("embree")
    if scene is None:
        scene = model.cache["embree"] = EmbreeScene(model)
    return scene


def rays_to_eye(camera: Camera, points: np.ndarray):
    """Unit directions from points to the eye and the distance to travel
    (to the eye; for an orthographic camera, to the plane of the eye)."""
    if camera.perspective:
        d = camera.eye - points
        dist = np.linalg.norm(d, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            d = d / dist[:, None]
        return d, dist
    d = np.broadcast_to(-camera.forward, points.shape).copy()
    return d, (points - camera.eye) @ camera.forward


def occluder_count(model: Model, camera: Camera, points: np.ndarray, exclude: np.ndarray,
                   min_dist=None, limit: int = MAX_HITS) -> np.ndarray:
    """Quantitative invisibility of points.

    Parameters
    ----------
    points : (R, 3) float64
        Points on the model's lines.
    exclude : (R, k) int64
        Faces not to count for each point (the faces the point lies on, so
        that the grazing ray of a contour does not hit its own faces); -1
        pads.
    min_dist : (R,) float, optional
        Hits closer than this to the point are not counted either.  Smooth
        contours lie inside faces that may be back-facing, and a ray from
        there meets the mesh again within a face or two; mesh edges need 0.
    limit : int
        Stop counting at this many faces (1: visible or not, the cheapest).

    Returns
    -------
    (R,) int64
        Faces crossed between each point and the eye, ``limit`` at most.
        Points behind the eye (or its plane, for an orthographic camera) get
        ``limit``: they are not seen at all.
    """
    scene = scene_of(model)
    normals = model.face_normals
    points = np.asarray(points, dtype=np.float64)
    R = len(points)
    exclude = np.asarray(exclude, dtype=np.int64).reshape(R, -1)
    qi = np.zeros(R, np.int64)
    direction, remaining = rays_to_eye(camera, points)
    depth = (points - camera.eye) @ camera.forward
    behind = ~(depth > NEAR * model.scale) | ~(remaining > 0) | ~np.all(np.isfinite(direction), axis=1)
    limit = int(max(1, min(limit, MAX_HITS)))
    qi[behind] = limit
    step = STEP * model.scale
    live = np.flatnonzero(~behind)
    origin = points.copy()
    travelled = np.zeros(R)
    near = np.zeros(R) if min_dist is None else np.broadcast_to(np.asarray(min_dist, np.float64), (R,))
    last = np.full(R, -1, np.int64)
    for _ in range(MAX_HITS):
        if len(live) == 0:
            break
        face, t = scene.first_hits(origin[live], direction[live], remaining[live])
        hit = face >= 0
        live, face, t = live[hit], face[hit], t[hit]
        if len(live) == 0:
            break
        # A face counts once: a ray that meets the face it hit last (stuck
        # in float32 precision) only steps on.
        counted = (face != last[live]) & ~(exclude[live] == face[:, None]).any(axis=1)
        counted &= travelled[live] + t >= near[live]
        # A ray running in the plane of a face (an edge-on face, seen as a
        # line) is not hidden by it; float32 makes such grazes hit or miss.
        counted &= np.abs(np.einsum("ij,ij->i", normals[face], direction[live])) > GRAZE
        qi[live[counted]] += 1
        last[live] = face
        advance = t + step
        origin[live] += direction[live] * advance[:, None]
        remaining[live] -= advance
        travelled[live] += advance
        live = live[(remaining[live] > 0) & (qi[live] < limit)]
    return qi
