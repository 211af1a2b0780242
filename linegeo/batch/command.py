"""The ``linegeo batch`` command (also ``python -m linegeo.batch``)."""

from __future__ import annotations

import argparse
import sys

from ..arguments import OneLineParser, add_camera_options, add_line_options, add_up_option, count, run_command
from .errors import BatchError
from .runner import run
from .signals import sigterm_interrupts


def add_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the ``linegeo batch`` options to ``parser`` (and set its
    ``func`` to ``cmd_batch``)."""
    parser.add_argument("inputs", nargs="+", metavar="INPUT",
                        help="mesh files, folders (searched recursively) or glob patterns")
    parser.add_argument("-o", "--output", dest="outdir", required=True, metavar="OUTDIR",
                        help="output folder: OUTDIR/<mesh>/view_<k>.* and OUTDIR/index.jsonl")
    v = parser.add_mutually_exclusive_group()
    v.add_argument("--views", type=count, metavar="N",
                   help="N cameras spread evenly around each mesh, each framing it (default 3)")
    v.add_argument("--cameras", metavar="FILE",
                   help='cameras.json: a list of {"eye", "target", "up", "fov" or "ortho", "size"}')
    add_up_option(parser)
    add_line_options(parser)
    add_camera_options(parser, default_fov=35.0, pose=False)  # the views place the cameras
    parser.add_argument("--formats", default="svg,json", metavar="LIST",
                        help="per-view files, from svg,png,npz,json (default svg,json)")
    parser.add_argument("--workers", type=count, metavar="N",
                        help="worker processes (default: the number of cores; 0: in this process)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run on Dask: 'local' (a LocalCluster) or a scheduler address tcp://HOST:PORT")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=cmd_batch)
    return parser


def cmd_batch(args) -> int:
    """``linegeo batch``: run the batch, print a one-line summary (and a line
    per failed mesh on stderr); 0 if every mesh succeeded, else 1."""
    if args.views == 0:
        raise BatchError("--views must be at least 1")
    with sigterm_interrupts():
        result = run(args.inputs, args.outdir, views=args.views or 3, cameras=args.cameras, lines=args.lines,
                     crease_angle=args.crease_angle, smooth=args.smooth, hidden=args.hidden, size=args.size,
                     fov=args.fov, formats=args.formats, workers=args.workers, scheduler=args.scheduler,
                     progress=False if args.quiet else None, join=args.join, up=args.up_axis)
    for e in result["entries"]:
        if e["status"] != "ok":
            print(f"linegeo: batch: failed: {e['path']}: {e['error']}", file=sys.stderr)
    print(f"{result['meshes']} meshes ({result['ok']} ok, {result['failed']} failed), "
          f"{result['views_drawn']} views drawn, {result['views_skipped']} already done, "
          f"in {result['seconds']:.1f} s ({result['views_per_second']:.1f} views/s, {result['executor']}); "
          f"manifest {result['manifest']}")
    return 0 if result["failed"] == 0 else 1


def main(argv=None) -> int:
    """``python -m linegeo.batch``: ``linegeo batch`` with the errors of ``linegeo``."""
    parser = add_arguments(OneLineParser(prog="linegeo batch",
                                         description="Line drawings of many meshes from many views."))
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    return run_command(cmd_batch, args)
