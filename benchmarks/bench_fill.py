"""The planar map and filled SVG against ``draw`` itself, in one run.

    python benchmarks/bench_fill.py [--mesh character,noisy] [--rounds 5]

For each mesh (the bundled character, 7,550 faces; the 1.3M-face noisy
sphere written once to ``benchmarks/.cache/`` as OBJ), in rounds (one run
of each per round, so a slow spell falls on both):

- the whole command, each a fresh process: ``linegeo draw MESH`` and
  ``linegeo draw MESH --fill label``;
- in one process, after a first untimed view: ``draw`` alone, and
  ``planar_map`` plus the filled SVG text on that drawing.

The goal (issue 18): the whole ``linegeo draw --fill label`` at most 2x
``linegeo draw`` (the regions cost at most as much again as the drawing);
the in-process ratio is for the record.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

CHILD = r"""
import json, sys, time
import linegeo
from linegeo.svg import svg_document
path, up = sys.argv[1], sys.argv[2]
m = linegeo.load(path, up=up)
cam = linegeo.Camera.from_options(m)
linegeo.svg.svg_document(linegeo.draw(m, cam, max_qi=1, hidden=False), fill="label", model=m)  # (warm)
out = {"draw": [], "map_fill": []}
for _ in range(int(sys.argv[3])):
    t = time.perf_counter()
    d = linegeo.draw(m, cam, max_qi=1, hidden=False)
    out["draw"].append(time.perf_counter() - t)
    t = time.perf_counter()
    pm = linegeo.planar_map(d, m)
    svg_document(d, fill="label", regions=pm, model=m)
    out["map_fill"].append(time.perf_counter() - t)
out["faces"] = len(pm.faces)
print(json.dumps(out))
"""


def mesh_path(name: str, cache: Path) -> tuple[str, str]:
    """The mesh file and its up axis."""
    if name == "character":
        return str(ROOT / "data" / "character.obj"), "y"
    path = cache / "noisy_sphere_s8.obj"
    if not path.exists():
        import trimesh

        import meshes

        V, F = meshes.noisy_sphere()
        cache.mkdir(parents=True, exist_ok=True)
        trimesh.Trimesh(V, F, process=False).export(str(path))
    return str(path), "z"


def command(path, up, extra) -> float:
    script = Path(sys.executable).with_name("linegeo")
    cmd = [str(script)] if script.exists() else [sys.executable, "-m", "linegeo.cli"]
    out = HERE / ".cache" / "bench_fill.svg"
    t = time.perf_counter()
    subprocess.run(cmd + ["draw", path, "--up-axis", up, "-o", str(out), *extra], check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="character,noisy")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--cache", default=str(HERE / ".cache"))
    a = ap.parse_args(argv)
    rows = []
    for name in a.mesh.split(","):
        path, up = mesh_path(name, Path(a.cache))
        plain, filled = [], []
        for _ in range(a.rounds):
            plain.append(command(path, up, []))
            filled.append(command(path, up, ["--fill", "label"]))
        inproc = json.loads(subprocess.run([sys.executable, "-c", CHILD, path, up, str(a.rounds)], check=True,
                                           capture_output=True, text=True).stdout)
        med = {k: statistics.median(v) for k, v in
               {"plain": plain, "filled": filled, "draw": inproc["draw"], "map_fill": inproc["map_fill"]}.items()}
        rows.append((name, inproc["faces"], med))
    print("| mesh | map faces | `linegeo draw` | `draw --fill label` | ratio (goal <= 2) | `draw()` | "
          "`planar_map` + filled SVG | ratio |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for name, faces, m in rows:
        print(f"| {name} | {faces} | {m['plain']:.3f} s | {m['filled']:.3f} s | {m['filled'] / m['plain']:.2f}x | "
              f"{m['draw']:.3f} s | {m['map_fill']:.3f} s | {m['map_fill'] / m['draw']:.2f}x |")
    print(f"(medians of {a.rounds} rounds; each command a fresh process)")


if __name__ == "__main__":
    main()
