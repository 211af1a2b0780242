"""Static feature edges on a ~1.3M-face noisy mesh: linegeo against VTK,
libigl and trimesh on the same arrays, in one run.

    python benchmarks/bench_features.py [--subdivisions 8] [--repeat 5]

linegeo is timed cold: ``load`` from arrays (welding, topology, winding
check, normals) plus ``feature_edges``; once as numpy comes, and once with
numpy's huge-page requests off, as the linegeo commands run.  VTK gets a ``PolyData`` built from
the arrays, as a user of pyvista would; igl and trimesh get the arrays.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from meshes import noisy_sphere  # noqa: E402
from timing import median_time  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--angle", type=float, default=30.0)
    args = ap.parse_args(argv)

    import igl
    import pyvista as pv
    import trimesh

    import linegeo

    V, F = noisy_sphere(args.subdivisions)
    print(f"mesh: noisy icosphere, {len(F):,} faces, {len(V):,} vertices; crease angle {args.angle} deg; "
          f"median of {args.repeat}")

    def ours():
        m = linegeo.load((V, F))
        return linegeo.feature_edges(m, args.angle)

    def ours_noweld():
        m = linegeo.load((V, F), weld=False)
        return linegeo.feature_edges(m, args.angle)

    def vtk():
        poly = pv.PolyData.from_regular_faces(V, F)
        return poly.extract_feature_edges(args.angle, boundary_edges=True, non_manifold_edges=True,
                                          feature_edges=True, manifold_edges=False)

    def igl_sharp():
        return igl.sharp_edges(V, F, np.radians(args.angle))

    def tm():
        mesh = trimesh.Trimesh(V, F, process=False)
        return mesh.face_adjacency_edges[mesh.face_adjacency_angles >= np.radians(args.angle)]

    def without_huge_pages(fn):
        # as the linegeo commands run (arguments.tune_process): numpy asks
        # for no transparent huge pages, whose requests stall on this VM
        def run():
            setter = np._core.multiarray._set_madvise_hugepage
            before = setter(False)
            try:
                return fn()
            finally:
                setter(before)
        return run

    methods = [("linegeo load+feature_edges", ours), ("linegeo (weld=False)", ours_noweld),
               ("linegeo, numpy huge pages off", without_huge_pages(ours)),
               ("VTK extract_feature_edges", vtk), ("igl.sharp_edges", igl_sharp),
               ("trimesh face_adjacency_angles", tm)]
    # Rounds of every method in turn, so that a slow spell of this shared
    # machine falls on all of them alike.
    times = {name: [] for name, _ in methods}
    outs = {}
    for _ in range(args.repeat):
        for name, fn in methods:
            t, _, outs[name] = median_time(fn, 1)
            times[name].append(t)
    rows = [(name, statistics.median(times[name]), min(times[name]), outs[name]) for name, _ in methods]

    ours_med = rows[0][1]
    print(f"\n| {'method':32s} | median s | best s | ratio to linegeo |")
    print(f"|{'-' * 34}|---------:|-------:|-----------------:|")
    for name, med, best, _ in rows:
        print(f"| {name:32s} | {med:8.3f} | {best:6.3f} | {med / ours_med:15.2f}x |")

    e = rows[0][3]
    vt = rows[3][3]
    print(f"\nlinegeo edges: {len(e)}  VTK edges: {vt.n_cells}  igl sharp: {len(rows[4][3][0])}")
    ratio = rows[3][1] / ours_med
    print(f"goal: linegeo load + feature_edges >= 2x faster than VTK, cold: {ratio:.2f}x -> "
          f"{'met' if ratio >= 2 else 'NOT met'} (numpy huge pages off: {rows[3][1] / rows[2][1]:.2f}x)")


if __name__ == "__main__":
    main()
