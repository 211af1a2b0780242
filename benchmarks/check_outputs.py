"""The reference drawings, byte for byte: a refactoring must not change them.

    python benchmarks/check_outputs.py            # draw each scene, compare with benchmarks/outputs.json
    python benchmarks/check_outputs.py --record   # write the digests of what is drawn now

Scenes: the default character, its dashed and thin hidden lines, ``--join``,
the holed cube, smooth contours on the torus, and the 1.3M-face noisy
sphere of ``bench_draw.py`` (its OBJ made once into ``benchmarks/.cache``).
Each is drawn by the ``linegeo draw`` command, as a user would, and its
SVG's SHA-256 compared.  Exits 1 when one differs.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DIGESTS = HERE / "outputs.json"
sys.path.insert(0, str(HERE))

#: the primitives and the noisy sphere are made z up (data/make_primitives.py, bench_draw.py) and written
#: as OBJ, whose convention is +Y up: they are drawn with their own up axis
NOISY = ["--eye=2.4,-1.8,1.5", "--target=0,0,0", "--fov", "40", "--size", "1024x768", "--crease-angle", "30",
         "--up-axis", "z"]


def scenes(cache: Path) -> dict:
    """Scene name -> ``linegeo draw`` arguments (before ``-o``)."""
    from bench_draw import mesh_obj

    return {
        "character": [],
        "character_dashed": ["--hidden", "dashed"],
        "character_thin": ["--hidden", "thin"],
        "character_join": ["--join", "3"],
        "holed_cube": [str(ROOT / "data" / "holed_cube.obj"), "--up-axis", "z"],
        "torus_smooth": [str(ROOT / "data" / "torus.obj"), "--smooth", "--up-axis", "z"],
        "noisy_sphere": [str(mesh_obj("noisy", 8, cache))] + NOISY,
    }


def digest(args, folder: Path) -> str:
    exe = Path(sys.executable).with_name("linegeo")
    out = folder / "drawing.svg"
    cmd = [str(exe) if exe.exists() else sys.executable] + ([] if exe.exists() else ["-m", "linegeo.cli"])
    subprocess.run(cmd + ["draw", *args, "-o", str(out)], check=True, capture_output=True, cwd=ROOT)
    return hashlib.sha256(out.read_bytes()).hexdigest()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record", action="store_true", help="write the digests of the drawings made now")
    ap.add_argument("--cache", default=str(HERE / ".cache"))
    ap.add_argument("--only", default="", help="comma-separated scene names")
    args = ap.parse_args(argv)
    wanted = scenes(Path(args.cache))
    if args.only:
        wanted = {k: v for k, v in wanted.items() if k in args.only.split(",")}
    known = json.loads(DIGESTS.read_text()) if DIGESTS.exists() else {}
    now, changed = {}, []
    with tempfile.TemporaryDirectory() as d:
        for name, scene in wanted.items():
            now[name] = digest(scene, Path(d))
            same = known.get(name) == now[name]
            changed += [] if same or args.record else [name]
            print(f"{name:18s} {now[name][:16]}  {'recorded' if args.record else 'same' if same else 'CHANGED'}")
    if args.record:
        DIGESTS.write_text(json.dumps({**known, **now}, indent=1, sort_keys=True) + "\n")
        return 0
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
