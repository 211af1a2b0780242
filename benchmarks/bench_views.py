"""Per-view mesh contours on ~1.3M-face meshes: ``linegeo.silhouette_edges``
against VTK's ``vtkPolyDataSilhouette``, same mesh, same cameras, one run.

    python benchmarks/bench_views.py [--subdivisions 8] [--views 7] [--repeat 5] [--mesh noisy,rough]

Both are timed on LATER views only, after their one-time preparation:
linegeo loads the mesh once (``linegeo.load``) and is warmed with one call;
VTK gets a ``PolyData`` and one ``Update()`` (which builds its edge map), then
each timed ``Update()`` follows a move of the camera to a new eye.  The views
are interleaved (view 0..V-1, repeated), so every VTK update sees a moved
camera.  Per view we take the median over ``--repeat`` rounds.

VTK settings: feature angle off, border edges off, direction
CAMERA_ORIGIN (the default: view vector from the eye to each edge's
midpoint, which lies on both faces' planes, so the test equals linegeo's
per-face ``n . (eye - p) > 0`` up to ties).  Edge sets are compared by
mapping VTK's output points back to linegeo vertex ids through their exact
coordinates.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from meshes import noisy_sphere, rough_sphere  # noqa: E402


def fibonacci_eyes(n, radius=3.0):
    """``n`` eyes spread over a sphere of ``radius`` (none at the poles)."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = i * np.pi * (3.0 - np.sqrt(5.0))
    return radius * np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def vertex_lookup(vertices):
    """Exact coordinates -> vertex id."""
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    return {row.tobytes(): i for i, row in enumerate(V)}


def vtk_edge_keys(out, lookup, n):
    """VTK output lines as sorted linegeo vertex-id pairs, encoded ``a * n + b``."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    lines = out.GetLines()
    if lines.GetNumberOfCells() == 0:
        return np.zeros(0, np.int64)
    conn = vtk_to_numpy(lines.GetConnectivityArray()).astype(np.int64).reshape(-1, 2)
    pts = np.ascontiguousarray(vtk_to_numpy(out.GetPoints().GetData()), dtype=np.float64)
    used, inv = np.unique(conn.reshape(-1), return_inverse=True)
    ids = np.array([lookup[pts[u].tobytes()] for u in used], np.int64)
    pairs = np.sort(ids[inv].reshape(-1, 2), axis=1)
    return pairs[:, 0] * n + pairs[:, 1]


def bench_mesh(label, V, F, args):
    import pyvista as pv
    from vtkmodules.vtkFiltersHybrid import vtkPolyDataSilhouette
    from vtkmodules.vtkRenderingCore import vtkCamera

    import linegeo

    size = (1024, 768)
    eyes = fibonacci_eyes(args.views, args.radius)
    target, up = np.zeros(3), np.array([0.0, 0.0, 1.0])
    cams = [linegeo.Camera.look_at(e, target, up, args.fov, size) for e in eyes]

    # linegeo: one-time preparation, then one warm call
    t = time.perf_counter()
    model = linegeo.load((V, F))
    t_load = time.perf_counter() - t
    t = time.perf_counter()
    linegeo.silhouette_edges(model, cams[-1])
    t_warm = time.perf_counter() - t
    n = len(model.vertices)

    # VTK: the same arrays as a pyvista PolyData, first Update builds the edge map
    poly = pv.PolyData.from_regular_faces(V, F)
    cam = vtkCamera()
    cam.SetFocalPoint(*target)
    cam.SetViewUp(*up)
    cam.SetViewAngle(args.fov)
    cam.SetPosition(*eyes[-1])
    sil = vtkPolyDataSilhouette()
    sil.SetInputData(poly)
    sil.SetCamera(cam)
    sil.SetEnableFeatureAngle(0)
    sil.SetBorderEdges(0)
    t = time.perf_counter()
    sil.Update()
    t_vtk_first = time.perf_counter() - t

    ours = [[] for _ in eyes]
    theirs = [[] for _ in eyes]
    ours_out, vtk_keys = [None] * len(eyes), [None] * len(eyes)
    lookup = None
    for rep in range(args.repeat):
        for v, (e, c) in enumerate(zip(eyes, cams)):
            t = time.perf_counter()
            edges = linegeo.silhouette_edges(model, c)
            ours[v].append(time.perf_counter() - t)

            cam.SetPosition(*e)  # a new eye: VTK re-extracts
            t = time.perf_counter()
            sil.Update()
            theirs[v].append(time.perf_counter() - t)

            if rep == 0:
                mask = edges.has(linegeo.Kind.SILHOUETTE)
                p = np.sort(edges.pairs[mask], axis=1)
                ours_out[v] = p[:, 0] * n + p[:, 1]
                if lookup is None:
                    lookup = vertex_lookup(model.vertices)
                vtk_keys[v] = vtk_edge_keys(sil.GetOutput(), lookup, n)

    # The memory-bandwidth floor: reading once the arrays a view's test
    # needs (face normals, plane offsets, the faces of every edge), as sums.
    t_model = model.topology
    arrays = [t_model.face_normals, model.topology.face_offsets, t_model.edge_faces]
    read = []
    for _ in range(args.repeat * 3):
        t = time.perf_counter()
        for a in arrays:
            np.add.reduce(a, axis=None)
        read.append(time.perf_counter() - t)

    rows = []
    for v in range(len(eyes)):
        a, b = ours_out[v], vtk_keys[v]
        rows.append({
            "view": v, "eye": eyes[v],
            "ours": statistics.median(ours[v]), "vtk": statistics.median(theirs[v]),
            "n_ours": len(a), "n_vtk": len(b), "symdiff": len(np.setxor1d(a, b)),
        })
    return {"label": label, "faces": len(F), "vertices": n, "t_load": t_load, "t_warm": t_warm,
            "t_vtk_first": t_vtk_first, "rows": rows, "t_read": statistics.median(read),
            "read_mb": sum(a.nbytes for a in arrays) / 2**20,
            "ours_all": statistics.median([x for r in ours for x in r]),
            "vtk_all": statistics.median([x for r in theirs for x in r])}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--views", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--fov", type=float, default=40.0)
    ap.add_argument("--radius", type=float, default=3.0, help="distance of the eyes from the mesh centre")
    ap.add_argument("--mesh", default="noisy,rough", help="comma-separated: noisy, rough")
    args = ap.parse_args(argv)

    makers = {"noisy": noisy_sphere, "rough": rough_sphere}
    results = []
    for name in [s.strip() for s in args.mesh.split(",") if s.strip()]:
        V, F = makers[name](args.subdivisions)
        results.append(bench_mesh(name, V, F, args))
        del V, F

    print(f"views: {args.views} eyes on a sphere of radius {args.radius} around the mesh, looking at the "
          f"centre, fov {args.fov} deg; median of {args.repeat} per view; later views only")
    for r in results:
        print(f"\n### {r['label']} sphere: {r['faces']:,} faces, {r['vertices']:,} vertices")
        print(f"one-time: linegeo load {r['t_load']:.3f} s + first call {r['t_warm'] * 1e3:.1f} ms; "
              f"VTK first Update (builds edge map) {r['t_vtk_first']:.3f} s\n")
        print("| view | eye | linegeo ms | VTK ms | VTK / linegeo | linegeo edges | VTK edges | sym. diff |")
        print("|-----:|:----|-----------:|-------:|--------------:|--------------:|----------:|----------:|")
        for row in r["rows"]:
            eye = ",".join(f"{x:.2f}" for x in row["eye"])
            print(f"| {row['view']} | {eye} | {row['ours'] * 1e3:10.2f} | {row['vtk'] * 1e3:8.1f} | "
                  f"{row['vtk'] / row['ours']:12.1f}x | {row['n_ours']:13d} | {row['n_vtk']:9d} | "
                  f"{row['symdiff']:9d} |")
        print(f"| all | | {r['ours_all'] * 1e3:10.2f} | {r['vtk_all'] * 1e3:8.1f} | "
              f"{r['vtk_all'] / r['ours_all']:12.1f}x | | | |")
    print("\ngoal: linegeo >= 20x faster than VTK's later-view Update, a few ms per view, and no more than")
    print("twice the time of reading once the arrays a view needs (normals, plane offsets, edge faces: a sum each)")
    for r in results:
        ratio = r["vtk_all"] / r["ours_all"]
        bw = r["ours_all"] / r["t_read"]
        print(f"  {r['label']}: {r['ours_all'] * 1e3:.2f} ms/view, {ratio:.1f}x VTK -> "
              f"{'met' if ratio >= 20 else 'NOT met'} (ratio); reading {r['read_mb']:.0f} MB once "
              f"{r['t_read'] * 1e3:.2f} ms, linegeo {bw:.2f}x that -> {'met' if bw <= 2 else 'NOT met'}; "
              f"sym. diff total {sum(x['symdiff'] for x in r['rows'])} edges")


if __name__ == "__main__":
    main()
