"""``inverted_hull`` on the ~1.3M-face noisy mesh against the naive hull
``vertices + t * vertex_normals`` with trimesh's normals, in one run.

    python benchmarks/bench_hull.py [--subdivisions 8] [--repeat 5]

Both start from a prepared mesh (linegeo: the Model from ``load``; trimesh:
a ``Trimesh`` with nothing cached), so the times compare the hull work.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from meshes import noisy_sphere  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)

    import trimesh

    import linegeo

    V, F = noisy_sphere(args.subdivisions)
    model = linegeo.load((V, F))
    t = 0.01

    def ours():
        return linegeo.inverted_hull(model, t)

    def naive():
        mesh = trimesh.Trimesh(V, F, process=False)
        return trimesh.Trimesh(mesh.vertices + t * mesh.vertex_normals, mesh.faces[:, ::-1], process=False)

    rows = []
    for name, fn in [("linegeo inverted_hull", ours), ("naive v + t n (trimesh normals)", naive)]:
        times = []
        for _ in range(args.repeat):
            s = time.perf_counter()
            fn()
            times.append(time.perf_counter() - s)
        rows.append((name, statistics.median(times)))
    print(f"mesh: noisy icosphere, {len(F):,} faces; thickness {t}; median of {args.repeat}\n")
    print("| method | median s | ratio to naive |")
    print("|---|---:|---:|")
    for name, med in rows:
        print(f"| {name} | {med:.3f} | {med / rows[1][1]:.2f}x |")


if __name__ == "__main__":
    main()
