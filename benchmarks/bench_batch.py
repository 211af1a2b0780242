"""``linegeo.batch`` throughput: views per second for the local process
pool (1 and 2 workers, and more with ``--workers``), a Dask
``LocalCluster``, and in this process; and what one mesh's preparation
(``linegeo.load``) costs against one view (``draw`` + SVG), which is why a
work unit is a whole mesh.

    python benchmarks/bench_batch.py [--meshes 8] [--views 6] [--workers 1,2] [--repeat 1]
                                     [--no-cluster] [--json FILE]

The meshes are noisy icospheres (``meshes.noisy_sphere``, subdivision 6,
81,920 faces, a different seed each) and, for every second one, two of them
side by side (163,840 faces), written once as binary PLY to
``benchmarks/.cache/batch/``.  Every run draws every view from scratch into
a fresh folder (SVG + JSON, the defaults); its wall time includes starting
the workers, which the table shows apart as the time of a run of one tiny
mesh.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))
from meshes import noisy_sphere  # noqa: E402

CACHE = HERE / ".cache" / "batch"


def make_meshes(n):
    import trimesh

    CACHE.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(n):
        path = CACHE / f"noisy6_{i}{'_pair' if i % 2 else ''}.ply"
        if not path.exists():
            V, F = noisy_sphere(6, sigma=0.001, bumps=0.05 + 0.01 * i, seed=i)
            if i % 2:  # two spheres side by side: one hides part of the other
                V, F = np.concatenate([V, V * 0.8 + [1.5, 0.3, 0.2]]), np.concatenate([F, F + len(V)])
            data = trimesh.Trimesh(V, F, process=False).export(file_type="ply")
            tmp = path.with_suffix(".tmp")
            tmp.write_bytes(data)
            os.replace(tmp, path)
        paths.append(path)
    return paths


def prep_vs_view(paths, views, size):
    """In this process: load, first view (which also builds the Embree
    scene, cached on the model) and later views, per mesh."""
    import linegeo
    from linegeo.axes import up_frame
    from linegeo.batch import fibonacci_directions
    from linegeo.svg import svg_document

    linegeo.load(paths[0])  # warm the imports
    rows = []
    for p in paths:
        t = time.perf_counter()
        model = linegeo.load(p)
        load = time.perf_counter() - t
        per_view = []
        for d in fibonacci_directions(views):
            t = time.perf_counter()
            cam = linegeo.Camera.frame(model, direction=up_frame(model.up) @ d, size=size)  # as the batch turns them
            drawing = linegeo.draw(model, cam)
            svg_document(drawing, metadata={"crease_angle": 30.0, "smooth": False})
            per_view.append(time.perf_counter() - t)
        t = time.perf_counter()
        from linegeo.rays import EmbreeScene

        EmbreeScene(model)
        embree = time.perf_counter() - t
        rows.append({"mesh": p.name, "faces": len(model.faces), "load": load, "embree": embree,
                     "first_view": per_view[0], "later_view": statistics.median(per_view[1:] or per_view)})
    return rows


def timed_run(paths, views, workers, scheduler, tmp):
    from linegeo import batch

    out = Path(tempfile.mkdtemp(dir=tmp))
    t = time.perf_counter()
    r = batch.run(paths, out, views=views, workers=workers, scheduler=scheduler, progress=False)
    wall = time.perf_counter() - t
    assert r["failed"] == 0 and r["views_drawn"] == views * len(paths), r
    shutil.rmtree(out)
    return wall


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--meshes", type=int, default=8)
    ap.add_argument("--views", type=int, default=6)
    ap.add_argument("--workers", default="1,2", help="pool sizes to time, comma-separated")
    ap.add_argument("--repeat", type=int, default=1, help="runs per configuration (the best is kept)")
    ap.add_argument("--no-cluster", action="store_true", help="skip the Dask LocalCluster")
    ap.add_argument("--json", help="write the numbers as JSON")
    args = ap.parse_args(argv)
    pool_sizes = [int(w) for w in args.workers.split(",") if w]
    size = (800, 600)

    t = time.perf_counter()
    paths = make_meshes(args.meshes)
    print(f"{len(paths)} meshes in {CACHE} ({time.perf_counter() - t:.1f} s to make or find); "
          f"{args.views} views each; {os.cpu_count()} cores")

    rows = prep_vs_view(paths, args.views, size)
    print(f"\n{'mesh':22s} {'faces':>8s} {'load s':>8s} {'embree s':>9s} {'view 1 s':>9s} {'view k s':>9s}")
    for r in rows:
        print(f"{r['mesh']:22s} {r['faces']:8d} {r['load']:8.3f} {r['embree']:9.3f} {r['first_view']:9.3f} "
              f"{r['later_view']:9.3f}")
    load = sum(r["load"] for r in rows)
    first = sum(r["first_view"] for r in rows)
    later = sum(r["later_view"] for r in rows)
    V = args.views
    reuse = load + first + (V - 1) * later
    reload_each = V * (load + first)
    print(f"per mesh (mean): load {load / len(rows):.3f} s, first view {first / len(rows):.3f} s "
          f"(with the Embree scene), later views {later / len(rows):.3f} s")
    print(f"{V} views of every mesh, one process: load once {reuse:.2f} s ({len(rows) * V / reuse:.2f} views/s) "
          f"vs load per view {reload_each:.2f} s ({len(rows) * V / reload_each:.2f} views/s): "
          f"reuse is {reload_each / reuse:.2f}x faster")

    tmp = Path(tempfile.mkdtemp(prefix="bench_batch_"))
    try:
        configs = [("this process (workers=0)", 0, None)]
        configs += [(f"pool, {w} worker{'s' if w > 1 else ''}", w, None) for w in pool_sizes]
        if not args.no_cluster:
            try:
                import dask.distributed  # noqa: F401

                configs.append((f"LocalCluster, {max(pool_sizes)} workers", max(pool_sizes), "local"))
            except ImportError:
                print("(dask.distributed is not installed: no LocalCluster row)")
        tiny = tmp / "tiny.obj"  # a run of one tiny mesh: the start-up cost
        if not tiny.exists():
            tiny.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n")
        results = []
        for label, w, sched in configs:
            start = min(timed_run([tiny], 1, w, sched, tmp) for _ in range(args.repeat))
            wall = min(timed_run(paths, V, w, sched, tmp) for _ in range(args.repeat))
            results.append({"config": label, "workers": w, "scheduler": sched, "wall_s": wall,
                            "startup_s": start, "views": V * len(paths), "views_per_s": V * len(paths) / wall})
        base = next((r for r in results if r["workers"] == 1 and r["scheduler"] is None), results[0])
        print(f"\n{'executor':28s} {'wall s':>8s} {'views/s':>8s} {'vs 1 worker':>12s} {'start-up s':>11s}")
        for r in results:
            r["scaling"] = r["views_per_s"] / base["views_per_s"]
            print(f"{r['config']:28s} {r['wall_s']:8.2f} {r['views_per_s']:8.2f} {r['scaling']:11.2f}x "
                  f"{r['startup_s']:11.2f}")
        if args.json:
            Path(args.json).write_text(json.dumps({"meshes": rows, "runs": results}, indent=2))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
