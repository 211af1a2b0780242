"""The ``linegeo`` command: a thin layer over the library functions.

Errors in the input print one line (``linegeo: error: ...``) and exit with
status 2; no output file is left behind, since every file is written under a
temporary name and renamed only when complete.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .errors import LinegeoError

#: the bundled default model (data/ beside the package, see data/make_character.py)
BUNDLED = Path(__file__).resolve().parents[1] / "data" / "character.obj"


class CommandError(LinegeoError):
    """A bad command-line value."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2, like every other error
        self.exit(2, f"linegeo: error: {message}\n")


def _atomic_write(path: Path, write):
    """Call ``write(tmp_path)`` then move the file into place."""
    path = Path(path)
    if path.parent and not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _savez(path, arrays):
    with open(path, "wb") as f:  # a file object: numpy adds no .npz suffix
        np.savez_compressed(f, **arrays)


def _mesh_arg(value):
    return Path(value) if value else BUNDLED


def cmd_edges(args) -> int:
    from . import chain, feature_edges, load
    from .lines import Kind

    t0 = time.perf_counter()
    model = load(_mesh_arg(args.mesh))
    t1 = time.perf_counter()
    edges = feature_edges(model, crease_angle=args.crease_angle)
    lines = chain(edges)
    t2 = time.perf_counter()

    rows = []
    seg_len = edges.lengths()
    for k in (Kind.BOUNDARY, Kind.CREASE, Kind.MATERIAL, Kind.NONMANIFOLD):
        sel = edges.has(k)  # by flag: an edge that is crease and material counts in both
        lsel = lines.kinds == k  # chains are by drawn kind (lines.PRIORITY)
        rows.append({
            "kind": k.label,
            "edges": int(sel.sum()),
            "polylines": int(lsel.sum()),
            "closed": int((lines.closed & lsel).sum()),
            "length": float(seg_len[sel].sum()),
        })
    summary = {
        "mesh": str(_mesh_arg(args.mesh)),
        "model": model.summary(),
        "crease_angle": args.crease_angle,
        "kinds": rows,
        "seconds": {"load": t1 - t0, "edges_and_chain": t2 - t1},
    }
    m = model.summary()
    print(f"{m['name']}: {m['vertices']} vertices, {m['faces']} faces, {m['edges']} edges, "
          f"labels {', '.join(m['labels'])}")
    for note in m["notes"]:
        print(f"  note: {note}")
    print(f"{'kind':12s} {'edges':>8s} {'polylines':>10s} {'closed':>7s} {'length':>12s}"
          "   (edges and length by kind flag; polylines by drawn kind)")
    for r in rows:
        print(f"{r['kind']:12s} {r['edges']:8d} {r['polylines']:10d} {r['closed']:7d} {r['length']:12.4f}")
    # Write every file only after all the work succeeded: no partial output.
    if args.npz:
        arrays = {f"lines_{k}": v for k, v in lines.arrays().items()}
        arrays.update(edge_pairs=edges.pairs, edge_kinds=edges.kinds, edge_flags=edges.flags,
                      edge_dihedral=edges.dihedral, edge_convex=edges.convex, vertices=model.vertices)
        _atomic_write(Path(args.npz), lambda p: _savez(p, arrays))
        print(f"wrote {args.npz}")
    if args.json:
        _atomic_write(Path(args.json), lambda p: Path(p).write_text(json.dumps(summary, indent=2)))
        print(f"wrote {args.json}")
    return 0


def _angle(value):
    try:
        return float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of degrees: {value!r}") from None


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="linegeo", description="Line drawings of triangle meshes.")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    e = sub.add_parser("edges", help="feature edges (boundary, crease, material, non-manifold) of a mesh")
    e.add_argument("mesh", nargs="?", help="mesh file (default: the bundled character)")
    e.add_argument("--crease-angle", type=_angle, default=30.0, metavar="DEG",
                   help="angle between face normals that makes a crease (default 30; 0 = flat)")
    e.add_argument("--json", metavar="FILE", help="write the summary as JSON")
    e.add_argument("--npz", metavar="FILE", help="write the edges and chained lines as .npz")
    e.set_defaults(func=cmd_edges)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return args.func(args)
    except LinegeoError as exc:
        print(f"linegeo: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"linegeo: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("linegeo: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
