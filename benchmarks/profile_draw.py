"""cProfile of one ``linegeo.draw`` call on the noisy mesh, after load.

    python benchmarks/profile_draw.py [--subdivisions 8] [--top 10] [--obj PATH] [--visible-only]

Loads the mesh (from the cached OBJ of bench_draw.py when it exists, so the
model is the one ``linegeo draw`` sees; else from the generated arrays).  By
default the profiled call is the first ``draw`` after load, which is what the
CLI pays (it fills the model's lazy caches); ``--warm`` runs one unprofiled
call first and profiles the second.  ``--visible-only`` draws as ``linegeo
draw`` does when hidden lines are omitted (``max_qi=1, hidden=False``).
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--obj", default=None)
    ap.add_argument("--eye", default="2.4,-1.8,1.5")
    ap.add_argument("--fov", type=float, default=40.0)
    ap.add_argument("--warm", action="store_true", help="profile a second draw call (caches filled)")
    ap.add_argument("--visible-only", action="store_true", help="max_qi=1, hidden=False, as the command")
    args = ap.parse_args(argv)

    import linegeo

    obj = args.obj or os.path.join(os.path.dirname(__file__), ".cache", f"noisy_sphere_s{args.subdivisions}.obj")
    t = time.perf_counter()
    if os.path.exists(obj):
        model, src = linegeo.load(obj), obj
    else:
        from meshes import noisy_sphere

        model, src = linegeo.load(noisy_sphere(args.subdivisions)), "arrays"
    print(f"loaded {src}: {len(model.faces):,} faces in {time.perf_counter() - t:.2f} s")
    eye = [float(x) for x in args.eye.split(",")]
    cam = linegeo.Camera.look_at(eye, (0, 0, 0), (0, 0, 1), args.fov, (1024, 768))
    kw = {"max_qi": 1, "hidden": False} if args.visible_only else {}
    if args.warm:
        linegeo.draw(model, cam, crease_angle=30.0, **kw)
    pr = cProfile.Profile()
    t = time.perf_counter()
    pr.enable()
    d = linegeo.draw(model, cam, crease_angle=30.0, **kw)
    pr.disable()
    wall = time.perf_counter() - t
    print(f"draw ({'second' if args.warm else 'first'} call after load): {wall:.2f} s under cProfile; "
          f"stage timings {', '.join(f'{k} {v:.3f}' for k, v in d.timings.items())}; {len(d)} pieces")
    s = io.StringIO()
    pstats.Stats(pr, stream=s).sort_stats("tottime").print_stats(args.top)
    print(s.getvalue())


if __name__ == "__main__":
    main()
