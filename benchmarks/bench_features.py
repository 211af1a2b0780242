"""Static feature edges on a ~1.3M-face noisy mesh: linegeo against VTK,
libigl and trimesh on the same arrays, in one run.

    python benchmarks/bench_features.py [--subdivisions 8] [--repeat 7]

Every timed call is cold: it is the first call of its method in a fresh
process (imports done and the arrays read first, untimed), so no method
finds memory another one faulted in and freed.  On this shared VM that
recycled memory changed linegeo's time by 2x from one position in a round
to the next.  The rounds run every method in turn; the table gives the
medians.

linegeo: ``load`` from arrays (welding, topology, winding check, normals)
plus ``feature_edges``.  VTK gets a ``PolyData`` built from the
arrays, as a user of pyvista would; igl and trimesh get the arrays.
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
from meshes import noisy_sphere  # noqa: E402

METHODS = {
    "linegeo": "linegeo load+feature_edges",
    "linegeo_noweld": "linegeo (weld=False)",
    "vtk": "VTK extract_feature_edges",
    "igl": "igl.sharp_edges",
    "trimesh": "trimesh face_adjacency_angles",
}


def run_one(method, arrays, angle):
    """In a fresh process: time one call of ``method``; print JSON."""
    data = np.load(arrays)
    V, F = data["V"], data["F"]
    if method.startswith("linegeo"):
        import linegeo

        def fn():
            m = linegeo.load((V, F), weld=method != "linegeo_noweld")
            return len(linegeo.feature_edges(m, angle))
    elif method == "vtk":
        import pyvista as pv

        def fn():
            poly = pv.PolyData.from_regular_faces(V, F)
            return poly.extract_feature_edges(angle, boundary_edges=True, non_manifold_edges=True,
                                              feature_edges=True, manifold_edges=False).n_cells
    elif method == "igl":
        import igl

        def fn():
            return len(igl.sharp_edges(V, F, np.radians(angle))[0])
    else:
        import trimesh

        def fn():
            mesh = trimesh.Trimesh(V, F, process=False)
            return int((mesh.face_adjacency_angles >= np.radians(angle)).sum())
    t = time.perf_counter()
    n = fn()
    print(json.dumps({"seconds": time.perf_counter() - t, "edges": n}))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--angle", type=float, default=30.0)
    ap.add_argument("--one", choices=list(METHODS), help=argparse.SUPPRESS)
    ap.add_argument("--arrays", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        return run_one(args.one, args.arrays, args.angle)

    V, F = noisy_sphere(args.subdivisions)
    print(f"mesh: noisy icosphere, {len(F):,} faces, {len(V):,} vertices; crease angle {args.angle} deg; "
          f"median of {args.repeat} cold calls, each in a fresh process")
    times = {m: [] for m in METHODS}
    edges = {}
    with tempfile.TemporaryDirectory() as tmp:
        arrays = os.path.join(tmp, "mesh.npz")
        np.savez(arrays, V=V, F=F)
        for _ in range(args.repeat):
            for m in METHODS:
                out = subprocess.run([sys.executable, __file__, "--one", m, "--arrays", arrays,
                                      "--angle", str(args.angle)], capture_output=True, text=True, check=True)
                r = json.loads(out.stdout.strip().splitlines()[-1])
                times[m].append(r["seconds"])
                edges[m] = r["edges"]

    med = {m: statistics.median(t) for m, t in times.items()}
    ours = med["linegeo"]
    print(f"\n| {'method':32s} | median s | best s | ratio to linegeo |")
    print(f"|{'-' * 34}|---------:|-------:|-----------------:|")
    for m, label in METHODS.items():
        print(f"| {label:32s} | {med[m]:8.3f} | {min(times[m]):6.3f} | {med[m] / ours:15.2f}x |")
    print(f"\nlinegeo edges: {edges['linegeo']}  VTK edges: {edges['vtk']}  igl sharp: {edges['igl']}")
    ratio = med["vtk"] / ours
    print(f"goal: linegeo load + feature_edges >= 2x faster than VTK, cold: {ratio:.2f}x -> "
          f"{'met' if ratio >= 2 else 'NOT met'}")


if __name__ == "__main__":
    main()
