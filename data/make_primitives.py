"""Write the primitives the tests are built on as OBJ files in data/.

The test suite builds its meshes in code (tests/meshes.py); this script
writes the same meshes, so they can be looked at, drawn with
``linegeo draw data/torus.obj`` or given to another tool.  Running it
again rewrites the same geometry (two_spheres and holed_cube come from
manifold3d, whose releases may order them otherwise); each file's second
line says which versions made it.

    python data/make_primitives.py
"""

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / "tests"), str(HERE)]
import meshes  # noqa: E402  (the tests' own builders are the source of truth)
from made_with import made_with  # noqa: E402

MADE_WITH = made_with("make_primitives.py", "manifold3d", "trimesh")

PRIMITIVES = {
    "cube": meshes.unit_cube,
    "icosphere": lambda: meshes.icosphere(3),
    "open_cylinder": lambda: meshes.open_cylinder(1.0, 1.0, 24),
    "torus": meshes.torus,
    "two_spheres": meshes.two_spheres,
    "holed_cube": meshes.holed_cube,
}


def write_obj(path: Path, V, F):
    with open(path, "w") as f:
        f.write(f"# linegeo test primitive {path.stem}: {len(V)} vertices, {len(F)} faces\n# {MADE_WITH}\n")
        np.savetxt(f, np.asarray(V, np.float64), fmt="v %.9f %.9f %.9f")
        np.savetxt(f, np.asarray(F, np.int64) + 1, fmt="f %d %d %d")


if __name__ == "__main__":
    for name, build in PRIMITIVES.items():
        V, F = build()
        write_obj(HERE / f"{name}.obj", V, F)
        print(f"wrote data/{name}.obj: {len(V)} vertices, {len(F)} faces")
