"""Counting the surfaces in front of line points (QI rays) on the ~1.3M-face
noisy mesh: linegeo's one-traversal Embree query (``linegeo/_ext/rays.c``)
against trimesh's multi-hit ray query on embreex, same rays, one run.

    python benchmarks/bench_rays.py [--subdivisions 8] [--repeat 3]

The rays are those of a real drawing: one from the middle of the first
segment of every piece of ``linegeo.draw`` for the bench_draw camera, to the
eye, not counting the faces the piece lies on.  Printed per configuration
(Embree build quality, watertight tests): the scene build, the count with
QI capped at 1 (visible or hidden, what ``linegeo draw`` asks when hidden
lines are omitted) and uncapped, and how many rays disagree with trimesh.

trimesh's count: ``mesh.ray.intersects_id(multiple_hits=True)`` (embreex;
it re-casts from just past each hit), keeping the hits before the eye on
faces the point does not lie on.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from meshes import noisy_sphere  # noqa: E402
from timing import median_time  # noqa: E402


def rays_to_eye(camera, points):
    """Unit directions from points to the eye and the distance to travel
    (to the eye; for an orthographic camera, to the plane of the eye): the
    rays linegeo's C code casts, made for trimesh."""
    if camera.perspective:
        d = camera.eye - points
        dist = np.linalg.norm(d, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            d = d / dist[:, None]
        return d, dist
    d = np.broadcast_to(-camera.forward, points.shape).copy()
    return d, (points - camera.eye) @ camera.forward


def trimesh_counts(model, camera, X, exclude):
    import trimesh

    mesh = trimesh.Trimesh(model.vertices, model.faces, process=False)
    d, dist = rays_to_eye(camera, X)
    t = time.perf_counter()
    tri, ray, loc = mesh.ray.intersects_id(X, d, multiple_hits=True, return_locations=True)
    elapsed = time.perf_counter() - t
    along = np.einsum("ij,ij->i", loc - X[ray], d[ray])
    own = (exclude[ray] == tri[:, None]).any(axis=1)
    keep = ~own & (along > 1e-6 * model.scale) & (along < dist[ray])
    return np.bincount(ray[keep], minlength=len(X)), elapsed


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)

    import linegeo
    from linegeo.rays import EmbreeScene

    V, F = noisy_sphere(args.subdivisions)
    model = linegeo.load((V, F))
    cam = linegeo.Camera.look_at((2.4, -1.8, 1.5), (0, 0, 0), (0, 0, 1), 40.0, (1024, 768))
    d = linegeo.draw(model, cam)
    first = d.offsets[:-1][np.diff(d.offsets) >= 2]
    X = 0.5 * (d.points[first] + d.points[first + 1])
    exclude = d.exclude[first].astype(np.int64)
    print(f"{len(F):,} faces, {len(X):,} rays (one per piece of the drawing)\n")

    ref, t_trimesh = trimesh_counts(model, cam, X, exclude)
    t = time.perf_counter()
    from embreex import mesh_construction, rtcore_scene

    scene = rtcore_scene.EmbreeScene()
    mesh_construction.TriangleMesh(scene, V.astype(np.float32), F.astype(np.int32))
    scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))  # commits the BVH
    t_embreex_build = time.perf_counter() - t

    rows = []
    EmbreeScene(model)  # the first build also starts Embree's threads: not counted
    for quality, robust in [(0, False), (1, False), (1, True)]:
        tb, _, sc = median_time(lambda: EmbreeScene(model, quality, robust), args.repeat)
        t1, _, q1 = median_time(lambda: sc.count(X, exclude, None, 1, cam), args.repeat)
        tn, _, qn = median_time(lambda: sc.count(X, exclude, None, 64, cam), args.repeat)
        rows.append((f"linegeo, quality {quality}{', watertight' if robust else ''}", tb, t1, tn,
                     int((qn != ref).sum()), int(((q1 > 0) != (ref > 0)).sum())))

    print("| method | scene build s | QI <= 1 s | QI all s | rays != trimesh (all / visible-or-not) |")
    print("|---|---:|---:|---:|---:|")
    for name, tb, t1, tn, dn, d1 in rows:
        print(f"| {name} | {tb:.3f} | {t1:.3f} | {tn:.3f} | {dn} / {d1} |")
    print(f"| trimesh intersects_id(multiple_hits) on embreex | {t_embreex_build:.3f} (embreex) | - "
          f"| {t_trimesh:.3f} | - |")
    best = min(rows, key=lambda r: r[1] + r[2])
    print(f"\nratios, trimesh / {best[0]}: build {t_embreex_build / best[1]:.1f}x, "
          f"count {t_trimesh / best[3]:.1f}x")


if __name__ == "__main__":
    main()
