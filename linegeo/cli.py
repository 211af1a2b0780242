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
import time
from pathlib import Path

import numpy as np

from ._threads import command_started
from .arguments import (OneLineParser, add_camera_options, add_line_options, add_surface_options, add_up_option,
                        camera_options, glue_negative_vectors, non_negative, number, run_command, surface_options)
from .bundled import bundled_character
from .errors import LinegeoError
from .files import savez, write_all, write_text

#: the bundled default model (data/make_character.py; in the package where installed from a wheel)
BUNDLED = bundled_character()


class CommandError(LinegeoError):
    """A bad command-line value."""


def _names(value):
    """``a,b`` -> ["a", "b"] (object names)."""
    names = [n.strip() for n in value.split(",") if n.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"expected object names like body,hat, got {value!r}")
    return names


def _role(value):
    """``NAME=ROLE`` -> (name, role); the role is checked by ``draw``."""
    name, eq, role = value.rpartition("=")
    if not eq or not name.strip() or not role.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=ROLE like floor=occlude, got {value!r}")
    return name.strip(), role.strip()


def _mesh_arg(value):
    return Path(value) if value else BUNDLED


def cmd_edges(args) -> int:
    from . import chain, feature_edges, load
    from .lines import Kind

    t0 = time.perf_counter()
    model = load(_mesh_arg(args.mesh), up=args.up_axis)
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
        write_all([(Path(args.npz), lambda p: savez(p, arrays))])
        print(f"wrote {args.npz}")
    if args.json:
        write_text(Path(args.json), json.dumps(summary, indent=2))
        print(f"wrote {args.json}")
    return 0


class _Progress:
    """Stage progress on one terminal line (``[2/5] visibility``); silent
    when stderr is not a terminal."""

    def __init__(self, total):
        self.total, self.done, self.tty = total, 0, sys.stderr.isatty()

    def step(self, name):
        self.done += 1
        if self.tty:
            bar = "#" * self.done + "." * (self.total - self.done)
            sys.stderr.write(f"\r[{bar}] {name:<24s}")
            sys.stderr.flush()

    def close(self):
        if self.tty:
            sys.stderr.write("\r" + " " * (self.total + 30) + "\r")
            sys.stderr.flush()


def cmd_draw(args) -> int:
    from . import Camera, draw, load
    from .svg import svg_document, svg_to_png

    progress = _Progress(4)
    timings = {}
    t = time.perf_counter()
    progress.step("loading mesh")
    model = load(_mesh_arg(args.mesh), up=args.up_axis)
    timings["load"] = time.perf_counter() - t
    camera = Camera.from_options(model, **camera_options(args))
    progress.step("lines and visibility")
    t = time.perf_counter()
    # Hidden lines left out: visible-or-hidden is all the SVG needs (the
    # cheapest ray count), and the hidden pieces need not be kept; drawn,
    # they keep their full QI in data-qi.
    omit = args.hidden == "omit"
    style, hatch = _style_of(args), _hatch_of(args)
    lines, bounds_only = _lines_for_fill(args, model, hatch)
    drawing = draw(model, camera, lines=lines, crease_angle=args.crease_angle, smooth=args.smooth,
                   max_qi=1 if omit else None, hidden=not omit, roles=dict(args.role or ()),
                   objects=args.objects, self_intersections=args.self_intersections, **surface_options(args))
    timings.update({f"draw_{k}": v for k, v in drawing.timings.items()})
    timings["draw"] = time.perf_counter() - t
    regions = None
    if args.fill or args.hatch is not None or args.map:
        from .planar_map import planar_map

        t = time.perf_counter()
        regions = planar_map(drawing, model)
        timings["planar_map"] = time.perf_counter() - t
    lines_summary = drawing.summary()  # (the lines made, the regions' own bounds and hidden counts included)
    if regions is not None and bounds_only:  # the bands' boundaries bound the regions, and are not stroked
        drawing = drawing.select(~np.isin(drawing.kinds, bounds_only))
    progress.step("svg")
    t = time.perf_counter()
    text, report = svg_document(drawing, style=style, hidden=args.hidden, join=args.join,
                                metadata={"crease_angle": args.crease_angle, "smooth": args.smooth},
                                fill=args.fill, palette=_palette_of(args), hatch=hatch, regions=regions,
                                model=model)
    timings["svg"] = time.perf_counter() - t
    outputs = [(Path(args.output), lambda p: Path(p).write_text(text, encoding="utf-8"))]
    if args.png:
        outputs.append((Path(args.png), lambda p: svg_to_png(text, p, camera.width, camera.height)))
    summary = {
        "mesh": str(_mesh_arg(args.mesh)),
        "model": model.summary(),
        "camera": camera.describe(),
        "lines": lines_summary,
        "svg": {"paths": report.paths, "layers": report.layers, "duplicates_removed": report.duplicates_removed,
                "joined": report.joined, "penup_px_before": report.penup_before,
                "penup_px_after": report.penup_after},
        "seconds": timings,
    }
    if regions is not None:
        summary["planar_map"] = regions.summary()
    if args.map:
        from .files import savez

        outputs.append((Path(args.map), lambda p: savez(p, regions.arrays())))
    if args.json:
        outputs.append((Path(args.json), lambda p: Path(p).write_text(json.dumps(summary, indent=2))))
    progress.step("writing files")
    write_all(outputs)
    progress.close()
    m = model.summary()
    print(f"{m['name']}: {m['faces']} faces; camera {'ortho' if not camera.perspective else 'perspective'} "
          f"{camera.width}x{camera.height}")
    for note in m["notes"]:
        print(f"  note: {note}")
    w = max([12] + [len(k) for k in summary["lines"]])
    print(f"{'kind':{w}s} {'pieces':>7s} {'visible px':>11s} {'hidden px':>10s}")
    for kind, row in summary["lines"].items():
        print(f"{kind:{w}s} {row['pieces']:7d} {row['visible_px']:11.1f} {row['hidden_px']:10.1f}")
    print(f"wrote {', '.join(str(p) for p, _ in outputs)} ({report.paths} paths; pen-up travel "
          f"{report.penup_before:.0f} -> {report.penup_after:.0f} px)")
    return 0


def _style_of(args) -> dict:
    """The style of ``--style FILE``, one width per layer with ``--plotter``."""
    from .styles import check_style

    style = check_style(args.style)
    if args.plotter:
        style["output"]["variable"] = "stroke"
    return style


def _lines_for_fill(args, model, hatch):
    """The kinds to draw, and those added only to bound the regions: a fill
    or hatching by band needs the isophotes (the bands' boundaries) in the
    planar map, but they are not stroked unless ``--lines`` asks."""
    from .drawing import check_kinds, default_kinds
    from .lines import Kind

    lit = args.light is not None or args.light_direction is not None
    # hatching with no "by" goes by band where there is a light
    by_band = args.fill == "band" or (hatch is not None and hatch.get("by", "band" if lit else "label") == "band")
    if not by_band:
        return args.lines, ()
    wanted = check_kinds(default_kinds(model, args.self_intersections) if args.lines is None else args.lines)
    if Kind.ISOPHOTE in wanted:
        return args.lines, ()
    return sorted(k.label for k in wanted | {Kind.ISOPHOTE}), (int(Kind.ISOPHOTE),)


def _palette_of(args):
    from .files import read_table

    return None if args.palette is None else read_table(args.palette, "palette")


def _hatch_of(args):
    """``--hatch``: nothing (the defaults), ``key=value,...`` or a .toml / .json file."""
    from .errors import LinegeoError
    from .files import read_table

    spec = args.hatch
    if spec is None:
        return None
    if spec.lower().endswith((".toml", ".json")):
        return read_table(spec, "hatch")
    out = {}
    for item in filter(None, (x.strip() for x in spec.split(","))):
        key, eq, value = (x.strip() for x in item.partition("="))
        if key == "cross":
            flag = {"": True, "true": True, "yes": True, "1": True, "false": False, "no": False, "0": False}
            if value.lower() not in flag:
                raise LinegeoError(f"--hatch cross takes true or false, got {value!r}")
            out["cross"] = flag[value.lower()]
        elif not eq:
            raise LinegeoError(f"--hatch takes key=value items (spacing, angle, margin, by) and cross, got {item!r}")
        else:
            out[key] = value
    return out


def cmd_hull(args) -> int:
    import warnings

    from . import inverted_hull, load

    out = Path(args.output)
    kind = out.suffix.lower().lstrip(".")
    if kind not in ("ply", "obj", "glb", "stl", "off"):
        raise CommandError(f"cannot write a hull as {out.suffix or 'a file without extension'}: "
                           "use .ply, .obj, .glb, .stl or .off")
    model = load(_mesh_arg(args.mesh), up=args.up_axis)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        hull = inverted_hull(model, args.thickness, crease_angle=args.crease_angle)
    for w in caught:
        print(f"linegeo: warning: {w.message}", file=sys.stderr)
    # Files carry small, JSON-safe metadata (glTF extras must be strict JSON);
    # the offset direction travels as the vertex normals, for shaders that
    # extrude by a constant width on screen.
    hull.metadata = {"generator": "linegeo hull", "thickness": args.thickness,
                     "screen_width_px": args.screen_width, "label_names": list(model.label_names)}
    hull.vertex_normals = hull.vertex_attributes["smooth_normal"]
    data = hull.export(file_type=kind)
    write_all([(out, lambda p: Path(p).write_bytes(data if isinstance(data, bytes) else data.encode()))])
    print(f"{model.name}: hull of {len(hull.faces)} faces, thickness {args.thickness:g}"
          f"{f', screen width {args.screen_width:g} px' if args.screen_width else ''}; wrote {out}")
    return 0


def cmd_compare(args) -> int:
    from PIL import Image

    from . import Camera, draw, load
    from .compare import compare_detector, markdown_table, overlay, rasterize, report_json
    from .screen import DETECTORS, create_context, gbuffer

    model = load(_mesh_arg(args.mesh), up=args.up_axis)
    camera = Camera.from_options(model, **camera_options(args))
    drawing = draw(model, camera, lines=args.lines, crease_angle=args.crease_angle, **surface_options(args))
    lines = rasterize(drawing)
    ctx = create_context()
    try:
        gb = gbuffer(model, camera, ctx)
    finally:
        ctx.release()
    results, panels, found = {}, [("object-space", lines > 0)], {}
    for name, detector in DETECTORS.items():
        found[name], _ = detector(gb)
        results[name] = compare_detector(found[name], lines, args.tolerance)
        panels.append((name, found[name]))
    over = overlay(found["combined"], lines, args.tolerance)
    tiles = [np.where(img[..., None], 0, 255).astype(np.uint8).repeat(3, axis=2) for _, img in panels] + [over]
    sheet = np.concatenate(tiles, axis=1)
    meta = {"mesh": str(_mesh_arg(args.mesh)), "camera": camera.describe(), "crease_angle": args.crease_angle,
            "tolerance_px": args.tolerance, "panels": [n for n, _ in panels] + ["overlay (combined)"]}
    out = Path(args.output)
    table = markdown_table(results)
    md = (f"# linegeo compare: {model.name}\n\nTolerance {args.tolerance} px. Panels, left to right: "
          f"{', '.join(meta['panels'])}; overlay: green matched, red missed object-space line, "
          f"blue screen-space pixel with no object-space line.\n\n{table}")

    def write_png(p):
        Image.fromarray(sheet).save(p, format="PNG")

    write_all([(out / "compare.png", write_png),
                (out / "metrics.json", lambda p: Path(p).write_text(report_json(results, meta))),
                (out / "metrics.md", lambda p: Path(p).write_text(md))])
    print(table, end="")
    print(f"wrote {out / 'compare.png'}, {out / 'metrics.json'}, {out / 'metrics.md'}")
    return 0


def build_parser(argv=None) -> argparse.ArgumentParser:
    """The command-line parser; ``argv`` (the arguments to parse) lets a
    command other than batch skip importing the batch module for its
    options (a fifth of a one-view draw's start-up)."""
    p = OneLineParser(prog="linegeo", description="Line drawings of triangle meshes.")
    sub = p.add_subparsers(dest="command", parser_class=OneLineParser)
    e = sub.add_parser("edges", help="feature edges (boundary, crease, material, non-manifold) of a mesh")
    e.add_argument("mesh", nargs="?", help="mesh file (default: the bundled character)")
    add_up_option(e)
    e.add_argument("--crease-angle", type=number, default=30.0, metavar="DEG",
                   help="angle between face normals that makes a crease (default 30; 0 = flat)")
    e.add_argument("--json", metavar="FILE", help="write the summary as JSON")
    e.add_argument("--npz", metavar="FILE", help="write the edges and chained lines as .npz")
    e.set_defaults(func=cmd_edges)

    d = sub.add_parser("draw", help="an SVG line drawing of a mesh (default: the bundled character)")
    d.add_argument("mesh", nargs="?", help="mesh file (default: the bundled character)")
    add_up_option(d)
    d.add_argument("-o", "--output", default="drawing.svg", help="SVG file to write (default drawing.svg)")
    d.add_argument("--png", metavar="FILE", help="also write a PNG of the drawing")
    add_camera_options(d)
    add_line_options(d, "hidden lines: leave out (default), or draw dashed or thin in layers of their own")
    add_surface_options(d)
    d.add_argument("--objects", type=_names, metavar="NAME,...",
                   help="draw only these objects' lines (the others still hide what is behind them)")
    d.add_argument("--role", type=_role, action="append", metavar="NAME=ROLE",
                   help="an object's role: lines (default), occlude (hides, no lines), exclude (neither), "
                        "intersect (only its intersection lines); repeatable")
    d.add_argument("--self-intersections", action="store_true",
                   help="intersection lines (and cuts) also where an object crosses itself")
    d.add_argument("--json", metavar="FILE", help="write a summary (sizes, lengths, timings) as JSON")
    g = d.add_argument_group("regions and styles")
    g.add_argument("--fill", choices=("object", "label", "band"),
                   help="fill the image regions under the lines with the colour of their object, material, or toon "
                        "band (vector toon shading; the light is --light, default the viewer's)")
    g.add_argument("--palette", metavar="FILE", help="name -> colour table (.toml or .json) for --fill")
    g.add_argument("--hatch", nargs="?", const="", metavar="SPEC",
                   help="hatch the regions for a plotter, a layer per band or label: optionally "
                        "spacing=PX,angle=DEG,margin=PX,by=band|label|object,cross, or a .toml/.json file")
    g.add_argument("--style", metavar="FILE", help="stroke styles (.toml or .json): widths and colours per kind, "
                                                   "hidden levels, outline, depth, taper")
    g.add_argument("--map", metavar="FILE.npz", help="write the planar map (vertices, edges, faces with what each "
                                                     "shows, their polygons) as .npz")
    g.add_argument("--plotter", action="store_true",
                   help="one stroke width per layer (no widths varying along a line), as a pen plotter draws")
    d.set_defaults(func=cmd_draw)

    h = sub.add_parser("hull", help="the inverted hull (outline shell) of a mesh")
    h.add_argument("mesh", nargs="?", help="mesh file (default: the bundled character)")
    add_up_option(h)
    h.add_argument("-o", "--output", default="hull.ply", help="hull file: .ply, .obj, .glb, .stl or .off")
    h.add_argument("--thickness", type=non_negative, required=True, metavar="T", help="offset in model units")
    h.add_argument("--crease-angle", type=number, default=30.0, metavar="DEG",
                   help="vertices on creases of at least this angle get a miter (default 30)")
    h.add_argument("--screen-width", type=non_negative, metavar="PX",
                   help="record a constant on-screen width for the viewer's shader")
    h.set_defaults(func=cmd_hull)

    c = sub.add_parser("compare", help="screen-space edge detectors measured against the object-space lines")
    c.add_argument("mesh", nargs="?", help="mesh file (default: the bundled character)")
    add_up_option(c)
    c.add_argument("-o", "--output", default="report", help="folder for compare.png, metrics.json, metrics.md")
    add_camera_options(c, default_size=(640, 480))
    c.add_argument("--crease-angle", type=number, default=30.0, metavar="DEG")
    c.add_argument("--lines", default=None, help="object-space kinds to measure against, comma-separated (default: "
                                                "draw's)")
    add_surface_options(c)
    c.add_argument("--tolerance", type=non_negative, default=1.5, metavar="PX", help="match tolerance (default 1.5)")
    c.set_defaults(func=cmd_compare)

    b = sub.add_parser("batch", help="line drawings of many meshes from many views (pool or Dask)")
    words = [a for a in (argv or []) if not a.startswith("-")]
    if argv is None or not words or words[0] == "batch" or "-h" in argv or "--help" in argv:
        from .batch import add_arguments as batch_arguments  # here: python -m linegeo.batch runs it too

        batch_arguments(b)
    return p


def main(argv=None) -> int:
    command_started()
    argv = glue_negative_vectors(list(sys.argv[1:] if argv is None else argv))
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    return run_command(args.func, args)


def script() -> None:
    """The ``linegeo`` console script: ``main``, then, after every command
    but ``batch``, an exit that skips tearing the process down object by
    object (freeing a large model's arrays and its Embree scene one at a
    time: 35-45 ms of a 0.7 s draw of a 983k-face scene).  The outputs are
    written and closed by then and stdout and stderr are flushed here;
    ``batch`` exits normally, so its worker pools are shut down as usual."""
    argv = sys.argv[1:]
    code = main(argv)
    words = [a for a in argv if not a.startswith("-")]
    if words[:1] != ["batch"]:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):  # (a closed pipe: what could be said is said)
                pass
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    script()
