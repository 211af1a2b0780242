"""Intersection lines and pierce points: linegeo's exact kernels against VTK
and Embree, in one run.

    python benchmarks/bench_intersections.py [--repeat 7] [--peer-repeat 3] [--subdivisions 7]

The scene of record is three noisy icospheres that cross
(``meshes.three_spheres``: subdivision 7, 983,040 faces, three objects).
Blender's Line Art adds 0.54 s for its intersection lines on it (the
figure the goal is set by: at least 5x faster, under ~0.10 s on this
2-core machine).

Intersection lines: ``_kernels.triangle_intersections`` cold, building its
own search structure, each call the first of a fresh process (imports done
and the arrays read first, untimed), as bench_features.py times; VTK's
``vtkIntersectionPolyDataFilter`` (pyvista's ``PolyData.intersection``) on
the three pairs of spheres, the three calls of a fresh process summed.  The
two curves are compared by the Hausdorff distance of their points.

Pierce points: ``face_tree`` built cold (fresh process), then
``segment_pierces`` for random samples of the mesh's edges (lines lying on
the mesh, their two faces as ``own``: what a drawing asks of its feature
lines and silhouettes), on the scene and on the 1.3M-face noisy sphere
(``meshes.noisy_sphere``).  The alternative, a pierce query on the Embree
scene linegeo builds per model (rays.c), is costed by that scene's build
(``rays.EmbreeScene``) and by embreex's first-hit query of the same 1e6
segments: a lower bound for a query that must collect every hit, then
confirm each exactly (and look at the neighbours of every hit, since a
float32 test can miss the face the exact test owns).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from meshes import noisy_sphere, three_spheres  # noqa: E402

LINE_ART = 0.54  #: Blender Line Art's intersection time on the scene, s
COUNTS = (10**4, 10**5, 10**6)  #: segments per pierce query


def edge_samples(F, rng):
    """Random mesh edges (interior: two faces) with their two faces, as many as the largest count."""
    import trimesh

    mesh = trimesh.Trimesh(np.zeros((int(F.max()) + 1, 3)), F, process=False)
    E, EF = mesh.face_adjacency_edges, mesh.face_adjacency
    sel = rng.choice(len(E), max(COUNTS), replace=False)
    return E[sel], EF[sel]


def run_one(method, arrays):
    """In a fresh process: time one method on the arrays; print JSON."""
    data = np.load(arrays)
    V, F, O = data["V"], data["F"], data["O"]
    from linegeo import _kernels

    if method == "linegeo":
        t = time.perf_counter()
        P = _kernels.triangle_intersections(V, F, O)[0]
        out = {"seconds": time.perf_counter() - t, "segments": len(P)}
        np.save(arrays + ".ours.npy", P.reshape(-1, 3))
    elif method == "linegeo_tree":
        t = time.perf_counter()
        tree = _kernels.face_tree(V, F)
        build = time.perf_counter() - t
        times = []
        for _ in range(5):
            t = time.perf_counter()
            P = _kernels.triangle_intersections(V, F, O, tree=tree)[0]
            times.append(time.perf_counter() - t)
        out = {"build": build, "seconds": statistics.median(times), "segments": len(P)}
    elif method == "vtk":
        import pyvista as pv

        polys = [pv.PolyData.from_regular_faces(V, F[O == i]).clean() for i in range(int(O.max()) + 1)]
        total, points, cells = 0.0, [], 0
        for i in range(len(polys)):
            for j in range(i + 1, len(polys)):
                t = time.perf_counter()
                lines = polys[i].intersection(polys[j], split_first=False, split_second=False)[0]
                total += time.perf_counter() - t
                points.append(np.asarray(lines.points, np.float64))
                cells += lines.n_cells
        np.save(arrays + ".vtk.npy", np.concatenate(points))
        out = {"seconds": total, "segments": cells}
    elif method == "pierce":
        E, EF = data["E"], data["EF"]
        t = time.perf_counter()
        tree = _kernels.face_tree(V, F)
        out = {"build": time.perf_counter() - t}
        for k in COUNTS:
            a, b, own = V[E[:k, 0]], V[E[:k, 1]], EF[:k]
            times = []
            for _ in range(3):
                t = time.perf_counter()
                seg = _kernels.segment_pierces(V, F, a, b, own, tree=tree)[0]
                times.append(time.perf_counter() - t)
            out[str(k)] = statistics.median(times)
            out["hits" + str(k)] = len(seg)
    elif method == "embree":
        import linegeo
        from embreex import mesh_construction, rtcore_scene
        from linegeo.rays import EmbreeScene

        E = data["E"]
        model = linegeo.load((V, F), weld=False)
        EmbreeScene(model)  # (the first build also starts Embree's threads: not counted)
        t = time.perf_counter()
        EmbreeScene(model)
        build = time.perf_counter() - t
        scene = rtcore_scene.EmbreeScene()
        mesh_construction.TriangleMesh(scene, V.astype(np.float32), F.astype(np.int32))
        o = V[E[:, 0]].astype(np.float32)
        d = (V[E[:, 1]] - V[E[:, 0]]).astype(np.float32)
        scene.run(o[:1], d[:1], query="OCCLUDED")  # (commits the BVH)
        times = []
        for _ in range(3):
            t = time.perf_counter()
            scene.run(o, d, dists=np.ones(len(o), np.float32), query="OCCLUDED")
            times.append(time.perf_counter() - t)
        out = {"build": build, "query": statistics.median(times)}
    else:
        raise SystemExit(f"unknown method {method}")
    print(json.dumps(out))


def fresh(method, arrays):
    out = subprocess.run([sys.executable, __file__, "--one", method, "--arrays", arrays], capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def hausdorff(a, b):
    from scipy.spatial import cKDTree

    return max(cKDTree(b).query(a)[0].max(), cKDTree(a).query(b)[0].max())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subdivisions", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=7, help="cold runs of linegeo (median)")
    ap.add_argument("--peer-repeat", type=int, default=3, help="cold runs of VTK, and of the pierce timings")
    ap.add_argument("--no-vtk", action="store_true")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--arrays", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        return run_one(args.one, args.arrays)

    V, F, O = three_spheres(args.subdivisions)
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as tmp:
        scene = os.path.join(tmp, "scene.npz")
        E, EF = edge_samples(F, rng)
        np.savez(scene, V=V, F=F, O=O, E=E, EF=EF)
        print(f"scene: three noisy icospheres (subdivision {args.subdivisions}), {len(F):,} faces, 3 objects; "
              f"each cold call the first of a fresh process; {os.cpu_count()} cores\n")

        ours = [fresh("linegeo", scene) for _ in range(args.repeat)]
        with_tree = [fresh("linegeo_tree", scene) for _ in range(args.peer_repeat)]
        vtk = [] if args.no_vtk else [fresh("vtk", scene) for _ in range(args.peer_repeat)]
        t_ours = statistics.median(r["seconds"] for r in ours)
        rows = [("linegeo triangle_intersections, cold (its own tree)", [r["seconds"] for r in ours]),
                ("linegeo with a face_tree made before (warm)", [r["seconds"] for r in with_tree]),
                ("  (that face_tree, built cold)", [r["build"] for r in with_tree])]
        if vtk:
            rows.append(("VTK vtkIntersectionPolyDataFilter, 3 pairs", [r["seconds"] for r in vtk]))
        print(f"| intersection lines | runs | median s | best s | ratio to linegeo cold |")
        print("|---|---:|---:|---:|---:|")
        for name, ts in rows:
            med = statistics.median(ts)
            print(f"| {name} | {len(ts)} | {med:.4f} | {min(ts):.4f} | {med / t_ours:.2f}x |")
        print(f"| Blender Line Art (its reported figure) | - | {LINE_ART:.2f} | - | {LINE_ART / t_ours:.1f}x |")
        print(f"\nsegments: linegeo {ours[0]['segments']}" + (f", VTK {vtk[0]['segments']} lines" if vtk else ""))
        if vtk:
            d = hausdorff(np.load(scene + ".ours.npy"), np.load(scene + ".vtk.npy"))
            print(f"Hausdorff distance between the two curves' points: {d:.2e} (VTK's points are float32)")
        ratio = LINE_ART / t_ours
        print(f"goal: >= 5x faster than Line Art's {LINE_ART} s, under ~0.10 s: {t_ours:.4f} s, {ratio:.1f}x -> "
              f"{'met' if ratio >= 5 and t_ours <= 0.10 else 'NOT met'}\n")

        meshes = [("three spheres", scene, len(F))]
        Vn, Fn = noisy_sphere(8)
        noisy = os.path.join(tmp, "noisy.npz")
        En, EFn = edge_samples(Fn, rng)
        np.savez(noisy, V=Vn, F=Fn, O=np.zeros(len(Fn), np.int64), E=En, EF=EFn)
        meshes.append(("noisy sphere", noisy, len(Fn)))
        print(f"| pierce points | faces | face_tree build s | " + " | ".join(f"{k:.0e} edges s" for k in COUNTS)
              + " | Embree scene build s | embreex first hit, 1e6 edges s |")
        print("|---|---:|---:|" + "---:|" * len(COUNTS) + "---:|---:|")
        for name, path, m in meshes:
            runs = [fresh("pierce", path) for _ in range(args.peer_repeat)]
            emb = [fresh("embree", path) for _ in range(args.peer_repeat)]
            med = {key: statistics.median(r[key] for r in runs) for key in runs[0]}
            eb = statistics.median(r["build"] for r in emb)
            eq = statistics.median(r["query"] for r in emb)
            print(f"| {name} | {m:,} | {med['build']:.4f} | " + " | ".join(f"{med[str(k)]:.4f}" for k in COUNTS)
                  + f" | {eb:.4f} | {eq:.4f} |")
        print(f"\n(medians of {args.peer_repeat} fresh processes; a query is the median of 3 in its process; "
              "segments in random order: one after another in a chain, they run faster)")


if __name__ == "__main__":
    main()
