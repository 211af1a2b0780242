"""Loading a glTF scene of many nodes: ``linegeo.load`` against trimesh's own
load plus linegeo's topology of the arrays, in one run.

    python benchmarks/bench_scene_load.py [--nodes 2000] [--repeat 5]

The scene: ``--nodes`` nodes, each with its own transform (translation,
rotation, non-uniform scale), half of them instancing one of 20 meshes
(icospheres and boxes), written as one GLB with trimesh into
``benchmarks/.cache/``.  Each timed call is the first of a fresh process
(imports done first, untimed).

- trimesh: ``trimesh.load(path)`` (what linegeo's reader starts with);
- topology: ``linegeo.load((V, F), objects=...)`` of the scene's arrays in
  world coordinates (weld, topology, winding), made beforehand;
- linegeo: ``linegeo.load(path)``: both, and the scene's objects.

The goal (issue 16): linegeo's load costs no more than trimesh's load plus
the topology.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

CHILD = r"""
import json, sys, time
import numpy as np
import trimesh, linegeo
path, what = sys.argv[1], sys.argv[2]
if what == "topology":
    data = np.load(path.replace(".glb", ".npz"))
    V, F, O = data["V"], data["F"], data["O"]
t = time.perf_counter()
if what == "trimesh":
    trimesh.load(path, process=False)
elif what == "topology":
    linegeo.load((V, F), objects=O)
else:
    m = linegeo.load(path)
    assert len(m.object_names) > 1
print(json.dumps(time.perf_counter() - t))
"""


def make_scene(nodes: int, cache: Path) -> Path:
    import trimesh
    import trimesh.transformations as tf

    path = cache / f"scene_{nodes}_nodes.glb"
    if path.exists():
        return path
    rng = np.random.default_rng(0)
    meshes = [trimesh.creation.icosphere(2, 0.3) if i % 2 else trimesh.creation.box((0.4, 0.3, 0.2))
              for i in range(20)]
    s = trimesh.Scene()
    for i in range(nodes):  # one per node
        T = tf.translation_matrix(rng.uniform(-10, 10, 3)) @ tf.random_rotation_matrix(rng.random(3)) \
            @ np.diag([*rng.uniform(0.5, 2.0, 3), 1.0])
        if i < 20 or i % 2:  # a mesh of its own
            s.add_geometry(meshes[i % 20].copy(), node_name=f"n{i}", geom_name=f"g{i}", transform=T)
        else:  # an instance of one of the first 20
            s.graph.update(frame_to=f"n{i}", frame_from=s.graph.base_frame, matrix=T, geometry=f"g{i % 20}")
    cache.mkdir(parents=True, exist_ok=True)
    path.write_bytes(s.export(file_type="glb"))
    import linegeo

    m = linegeo.load(path)  # the arrays the topology row loads
    np.savez(path.with_suffix(".npz"), V=m.vertices, F=m.faces, O=m.objects)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cache", default=str(HERE / ".cache"))
    a = ap.parse_args(argv)
    path = make_scene(a.nodes, Path(a.cache))
    times = {k: [] for k in ("trimesh", "topology", "linegeo")}
    for _ in range(a.repeat):  # rounds: every method in turn
        for k in times:
            out = subprocess.run([sys.executable, "-c", CHILD, str(path), k], capture_output=True, text=True,
                                 check=True, cwd=ROOT)
            times[k].append(json.loads(out.stdout.strip().splitlines()[-1]))
    med = {k: statistics.median(v) for k, v in times.items()}
    budget = med["trimesh"] + med["topology"]
    print(f"scene: {a.nodes} nodes ({path.stat().st_size / 1e6:.1f} MB GLB); medians of {a.repeat} fresh processes\n")
    print("| step | median s | ratio to trimesh + topology |")
    print("|---|---:|---:|")
    for k, label in (("trimesh", "trimesh.load"), ("topology", "linegeo topology of the arrays"),
                     ("linegeo", "linegeo.load (both, and the objects)")):
        print(f"| {label} | {med[k]:.3f} | {med[k] / budget:.2f}x |")
    print(f"\ngoal: linegeo.load <= trimesh.load + topology: {med['linegeo']:.3f} vs {budget:.3f} s -> "
          f"{'met' if med['linegeo'] <= budget else 'NOT met'}")


if __name__ == "__main__":
    main()
