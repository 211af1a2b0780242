"""Curvature and the lines on the surface on the 1.31M-face noisy sphere,
in one run.

    python benchmarks/bench_curvature.py [--subdivisions 8] [--repeat 5] [--views 5]

1. Curvature, cold: ``linegeo.curvature`` (vertex normals, the default
   smoothing's search for the noise, principal curvatures and directions,
   and the derivative of curvature) against
   ``igl.principal_curvature`` (principal curvatures and directions only)
   on the same arrays.  Each timed call is the first of a fresh process
   (imports done and the model loaded first, untimed), in rounds.
2. Per view, with the curvature made: suggestive contours and the
   isophotes (the three toon levels and the terminator) against the mesh
   contour pass of the same view (``contours.contour_ids``, the C pass
   ``draw`` starts every view with, and ``silhouette_edges``, the pass
   that gives the contour edges as lines), medians over ``--views``
   cameras around the mesh, each timed ``--repeat`` times.  Isophotes do
   not depend on the view: ``draw``'s source makes them once per light and
   each view takes those on its front faces (the last row: that taking,
   with the source's segments for visibility).
3. How many lines the defaults give on the noisy mesh (the noise check).

Goals (issue 17): curvature at least 5x faster than igl; suggestive
contours and isophotes each at most 2x the contour pass.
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

CHILD = r"""
import json, sys, time
import numpy as np
data = np.load(sys.argv[1])
V, F = data["V"], data["F"]
what = sys.argv[2]
if what == "linegeo":
    import linegeo
    model = linegeo.load((V, F))
    t = time.perf_counter()
    linegeo.curvature(model)
else:
    import igl
    t = time.perf_counter()
    igl.principal_curvature(V, F)
print(json.dumps(time.perf_counter() - t))
"""


def cameras(n):
    import linegeo

    out = []
    for k in range(n):
        a = 2 * np.pi * k / n
        eye = (3.0 * np.cos(a), 3.0 * np.sin(a), 1.2 + 0.3 * k)
        out.append(linegeo.Camera.look_at(eye, (0, 0, 0), (0, 0, 1), 40.0, (1024, 768)))
    return out


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--views", type=int, default=5)
    ap.add_argument("--no-igl", action="store_true", help="skip the igl rows (12 s a call at 1.3M faces)")
    a = ap.parse_args(argv)
    V, F = noisy_sphere(a.subdivisions)
    print(f"noisy sphere: {len(F):,} faces, {len(V):,} vertices\n")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "mesh.npz")
        np.savez(path, V=V, F=F)
        methods = ["linegeo"] + ([] if a.no_igl else ["igl"])
        times = {m: [] for m in methods}
        for _ in range(a.repeat if a.no_igl else max(3, a.repeat // 2)):
            for m in methods:
                out = subprocess.run([sys.executable, "-c", CHILD, path, m], capture_output=True, text=True,
                                     check=True)
                times[m].append(json.loads(out.stdout.strip().splitlines()[-1]))
    med = {m: statistics.median(v) for m, v in times.items()}
    print("1. curvature, cold (fresh process each; medians)\n")
    print("| method | what it gives | median s | igl / it |")
    print("|---|---|---:|---:|")
    what = {"linegeo": "k1, k2, d1, d2, dcurv, normals, smoothing chosen", "igl": "k1, k2, d1, d2"}
    for m in methods:
        ratio = f"{med['igl'] / med[m]:.1f}x" if "igl" in med else "-"
        print(f"| {m} | {what[m]} | {med[m]:.3f} | {ratio} |")
    if "igl" in med:
        r = med["igl"] / med["linegeo"]
        print(f"\ngoal: curvature >= 5x faster than igl: {r:.1f}x -> {'met' if r >= 5 else 'NOT met'}\n")

    import linegeo
    from linegeo.contours import contour_ids, silhouette_edges
    from linegeo.curvature_lines import suggestive_contours
    from linegeo.isophotes import isophotes
    from linegeo.lights import Light

    model = linegeo.load((V, F))
    linegeo.curvature(model)
    light = Light.directional((0.4, -0.5, 0.8))
    rows = {"contour_ids (C contour pass)": [], "silhouette_edges": [], "suggestive_contours": [],
            "isophotes (3 levels + terminator)": [], "isophotes as draw takes them (made once per light)": [],
            "apparent_ridges": []}
    from linegeo.sources import SOURCES, View
    from linegeo.sources.base import SurfaceOptions

    source = next(s for s in SOURCES if type(s).__name__ == "Isophotes")
    counts = {"suggestive": [], "isophote": []}
    for cam in cameras(a.views):
        contour_ids(model, cam)  # (its first call converts a table for every later one)
        rows["contour_ids (C contour pass)"].append(median_time(lambda: contour_ids(model, cam), a.repeat))
        rows["silhouette_edges"].append(median_time(lambda: silhouette_edges(model, cam), a.repeat))
        rows["suggestive_contours"].append(median_time(lambda: suggestive_contours(model, cam), a.repeat))
        front = linegeo.contours.front_facing(model, cam)
        rows["isophotes (3 levels + terminator)"].append(
            median_time(lambda: isophotes(model, light, (0.0, 0.2, 0.4, 0.5), faces=front), a.repeat))
        view = View.of(model, cam, {linegeo.Kind.ISOPHOTE, linegeo.Kind.TERMINATOR}, 30.0, False, 1, False,
                       surface=SurfaceOptions(light=light, levels=(0.2, 0.4, 0.5)))
        source.segments(view)  # (the first view makes them)
        rows["isophotes as draw takes them (made once per light)"].append(
            median_time(lambda: source.segments(view), a.repeat))
        from linegeo.curvature_lines import apparent_ridges as _ar

        rows["apparent_ridges"].append(median_time(lambda: _ar(model, cam), a.repeat))
        counts["suggestive"].append(len(suggestive_contours(model, cam)))
        counts["isophote"].append(len(isophotes(model, light, (0.0, 0.2, 0.4, 0.5), faces=front)))
    base = statistics.median(rows["contour_ids (C contour pass)"])
    sil = statistics.median(rows["silhouette_edges"])
    print(f"2. per view, curvature made (medians over {a.views} views x {a.repeat})\n")
    print("| pass | median ms | / contour_ids | / silhouette_edges |")
    print("|---|---:|---:|---:|")
    for k, v in rows.items():
        m = statistics.median(v)
        print(f"| {k} | {1e3 * m:.1f} | {m / base:.2f}x | {m / sil:.2f}x |")
    for k in ("suggestive_contours", "isophotes (3 levels + terminator)",
              "isophotes as draw takes them (made once per light)"):
        m = statistics.median(rows[k])
        print(f"goal: {k} <= 2x the contour pass: {m / base:.2f}x of contour_ids, {m / sil:.2f}x of "
              f"silhouette_edges")

    from linegeo.curvature_lines import apparent_ridges, ridges_valleys

    cam = cameras(1)[0]
    t = time.perf_counter()
    rv = ridges_valleys(model)
    print(f"\nridges and valleys (once per model, then kept): {1e3 * (time.perf_counter() - t):.0f} ms")
    auto = linegeo.curvature(model).smooth
    print(f"\n3. lines with the default thresholds on the noisy mesh (segments; first view); the default "
          f"smoothing (\"auto\") chose {auto} passes\n")
    print(f"| kind | default ({auto} passes) | no smoothing |")
    print("|---|---:|---:|")
    none = {"suggestive": len(suggestive_contours(model, cam, smooth=0)),
            "ridge": int((ridges_valleys(model, smooth=0).kinds == linegeo.Kind.RIDGE).sum()),
            "valley": int((ridges_valleys(model, smooth=0).kinds == linegeo.Kind.VALLEY).sum()),
            "apparent-ridge": len(apparent_ridges(model, cam, smooth=0))}
    default = {"suggestive": counts["suggestive"][0], "ridge": int((rv.kinds == linegeo.Kind.RIDGE).sum()),
               "valley": int((rv.kinds == linegeo.Kind.VALLEY).sum()),
               "apparent-ridge": len(apparent_ridges(model, cam))}
    for k in default:
        print(f"| {k} | {default[k]:,} | {none[k]:,} |")
    print(f"\n(for scale: the mesh has {len(model.topology.edges):,} edges; the view's contour has "
          f"{len(contour_ids(model, cam)[1]):,})")


if __name__ == "__main__":
    main()
