"""Headless frame time of the toon viewer per outline method, against plain
shading of the same mesh, at 1024 x 1024:

    python benchmarks/bench_viewer.py [--size 1024x1024] [--frames 15] [--big-frames 5]
                                      [--subdivisions 8] [--skip-big]

Meshes: the bundled character, an 81,920-face noisy sphere
(``meshes.noisy_sphere(6)``) and the ~1.3M-face one (``meshes.noisy_sphere(8)``).
"live lines" are the object-space lines made every frame (while the camera
moves: mesh contours per view plus the static lines, depth-tested); the
goal (issue 19): toon shading with the hull and live lines within 1.5x of
toon shading alone.  A frame is every pass of the method, timed
to ``ctx.finish()`` (no read back); the median of the frames after one
warm-up frame, the methods taking turns.  One-off work is reported
apart: the inverted hull (``linegeo.inverted_hull``) and the object-space
drawing (``linegeo.draw``, recomputed only when the camera stops), and the
first frame (vertex buffers and shading normals, targets).  On llvmpipe
(software GL) compare the ratios, not the milliseconds.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time


sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from meshes import noisy_sphere  # noqa: E402

#: (name, outlines, how the object-space lines are made: "sync" is the exact
#: drawing, made once; "live" the lines made every frame, as while the camera moves)
METHODS = (("plain", frozenset(), "sync"), ("hull", frozenset({"hull"}), "sync"),
           ("lines", frozenset({"lines"}), "sync"), ("live lines", frozenset({"lines"}), "live"),
           ("hull + live lines", frozenset({"hull", "lines"}), "live"),
           ("screen", frozenset({"screen"}), "sync"), ("all three", frozenset({"hull", "lines", "screen"}), "sync"))


def bench_mesh(name, scene, size, rounds, ctx):
    """Rows ``(mesh, faces, method, seconds per frame, ratio to plain,
    one-off seconds)``.  The methods take turns, one frame each per round,
    so a change in machine load hits them alike."""
    from linegeo import Camera

    from viewer import Headless, Settings

    cam = Camera.frame(scene.model, size=size)
    base = Settings(mode="toon", show_light=False, light_paused=True).validate()
    settings = {m: base.replace(outlines=o) for m, o, _ in METHODS}
    mode = {m: how for m, _, how in METHODS}
    times = {m: [] for m, _, _ in METHODS}
    setup = {}
    with Headless(scene, base, ctx) as h:
        for method, _, _ in METHODS:  # the one-off work of each method, then its first frame
            t0 = time.perf_counter()
            if method == "hull":
                scene.hull(base.hull_labels, base.crease_angle)  # linegeo.inverted_hull
            elif method == "lines":
                h.renderer.lines.compute(cam)  # linegeo.draw, redone only when the camera stops
            one_off = time.perf_counter() - t0
            h.draw(cam, settings[method], lines=mode[method])
            h.finish()
            setup[method] = (one_off, time.perf_counter() - t0 - one_off)
        for _ in range(rounds):  # one frame of every method per round
            for method, _, _ in METHODS:
                t = time.perf_counter()
                h.draw(cam, settings[method], lines=mode[method])
                h.finish()
                times[method].append(time.perf_counter() - t)
    med = {m: statistics.median(v) for m, v in times.items()}
    return [(name, len(scene.model.faces), m, med[m], med[m] / med["plain"], *setup[m]) for m, _, _ in METHODS]


def bench_skinned(size, rounds, ctx, cache):
    """Rows for a rigged cylinder of ~72,000 faces (the tests' two-bone rig,
    finer): toon shading of the bind pose against the same, skinned in the
    vertex shader while its animation plays."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"))
    import rigs
    from linegeo import Camera

    from viewer import Headless, Scene, Settings

    os.makedirs(cache, exist_ok=True)
    path = rigs.write_rig(os.path.join(cache, "rig_72k.glb"), rings=601, sides=60)
    scene = Scene.from_path(path)
    cam = Camera.frame(scene.model, size=size)
    base = Settings(mode="toon", show_light=False, light_paused=True, outlines=frozenset()).validate()
    cases = {"plain": base.replace(animation=None), "skinned": base.replace(animation_time=0.6),
             "skinned + hull": base.replace(animation_time=0.6, outlines=frozenset({"hull"}))}
    times = {k: [] for k in cases}
    with Headless(scene, base, ctx) as h:
        for s in cases.values():
            h.draw(cam, s)
            h.finish()
        for _ in range(rounds):
            for k, s in cases.items():
                t = time.perf_counter()
                h.draw(cam, s)
                h.finish()
                times[k].append(time.perf_counter() - t)
    med = {k: statistics.median(v) for k, v in times.items()}
    return [("rigged cylinder", len(scene.model.faces), k, med[k], med[k] / med["plain"], 0.0, 0.0) for k in cases]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1024x1024")
    ap.add_argument("--frames", type=int, default=15, help="timed frames per method, bundled character")
    ap.add_argument("--big-frames", type=int, default=5, help="timed frames per method, the big mesh")
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--mid-subdivisions", type=int, default=6, help="a mid-size mesh too (6: 81,920 faces; 0: none)")
    ap.add_argument("--skip-big", action="store_true")
    args = ap.parse_args(argv)
    size = tuple(int(x) for x in args.size.lower().split("x"))

    import linegeo
    from linegeo.screen import create_context

    from viewer import Scene

    ctx = create_context()
    rows = []
    rows += bench_mesh("character", Scene.from_path(None), size, args.frames, ctx)
    if args.mid_subdivisions:
        V, F = noisy_sphere(args.mid_subdivisions)
        rows += bench_mesh("noisy_sphere_mid", Scene.from_model(linegeo.load((V, F), name="mid")), size,
                           args.frames, ctx)
    rows += bench_skinned(size, args.frames, ctx, os.path.join(os.path.dirname(__file__), ".cache"))
    if not args.skip_big:
        t = time.perf_counter()
        V, F = noisy_sphere(args.subdivisions)
        scene = Scene.from_model(linegeo.load((V, F), name="noisy_sphere"))
        print(f"(noisy sphere: generated and loaded in {time.perf_counter() - t:.1f} s)", file=sys.stderr)
        rows += bench_mesh("noisy_sphere", scene, size, args.big_frames, ctx)
    print(f"renderer: {ctx.info['GL_RENDERER']}; {size[0]}x{size[1]}; median of {args.frames} (character) / "
          f"{args.big_frames} (noisy sphere) frames per method, methods interleaved\n")
    print("| mesh | faces | outline | ms / frame | overhead vs plain | one-off s | first frame s |")
    print("|---|---:|---|---:|---:|---:|---:|")
    for name, faces, method, t, ratio, one_off, first in rows:
        print(f"| {name} | {faces:,} | {method} | {1000 * t:.1f} | {ratio:.2f}x | {one_off:.2f} | {first:.2f} |")
    print("\none-off: hull = linegeo.inverted_hull, lines = linegeo.draw (per camera rest); first frame: "
          "buffers, shading normals (plain), targets")
    ctx.release()


if __name__ == "__main__":
    main()
