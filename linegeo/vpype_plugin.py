"""``vpype linegeo MESH``: a vpype command that draws a mesh into the
pipeline, registered through vpype's plugin entry point
(``[project.entry-points."vpype.plugins"]`` in ``pyproject.toml``)::

    vpype linegeo bunny.obj --eye 2,-3,1.5 linemerge linesort write out.svg

It adds ``Drawing.to_vpype``'s layers (numbered as linegeo's SVG numbers
them) to the document.  The options are ``linegeo draw``'s, spelt the same.
"""

from __future__ import annotations

import click
import vpype_cli

from .errors import LinegeoError


def _parsed(parse, value):
    """``value`` parsed as ``linegeo draw`` parses it (None stays None)."""
    import argparse

    if value is None:
        return None
    try:
        return parse(value)
    except argparse.ArgumentTypeError as exc:
        raise click.ClickException(str(exc)) from None


@click.command()
@click.argument("mesh", type=click.Path(exists=True, dir_okay=False))
@click.option("--eye", metavar="X,Y,Z", help="camera position (default: frame the mesh)")
@click.option("--target", metavar="X,Y,Z", help="point looked at (default: the mesh centre)")
@click.option("--up", metavar="X,Y,Z", help="the camera's up direction (default: the mesh's up axis)")
@click.option("--up-axis", metavar="AXIS", help="the file's up axis (x, y, z, -y, ... or X,Y,Z)")
@click.option("--fov", type=float, help="vertical field of view in degrees (default 35)")
@click.option("--ortho", type=float, metavar="HEIGHT", help="orthographic, view HEIGHT world units tall")
@click.option("--size", default="800x600", metavar="WxH", help="image size in px (default 800x600)")
@click.option("--lines", metavar="KINDS", help="kinds to draw, comma-separated (default: linegeo draw's)")
@click.option("--crease-angle", type=float, default=30.0, help="angle between face normals that makes a crease")
@click.option("--smooth", is_flag=True, help="interpolated (smooth) contours instead of mesh contours")
@click.option("--hidden", type=click.Choice(["omit", "dashed", "thin"]), default="omit",
              help="hidden lines: leave out (default), or in layers of their own")
@click.option("--light", metavar="X,Y,Z", help="point light of isophote and terminator lines")
@click.option("--style", type=click.Path(exists=True, dir_okay=False), help="a linegeo style file (.toml or .json)")
@vpype_cli.global_processor
def linegeo(document, mesh, eye, target, up, up_axis, fov, ortho, size, lines, crease_angle, smooth, hidden, light,
            style):
    """Draw MESH's lines (linegeo) into the document: a layer per kind."""
    from . import Camera, draw, load
    from .arguments import size as size_of, up_axis as up_of, vector

    try:
        model = load(mesh, up=_parsed(up_of, up_axis))
        camera = Camera.from_options(model, eye=_parsed(vector, eye), target=_parsed(vector, target),
                                     up=_parsed(vector, up), fov=fov, ortho=ortho, size=_parsed(size_of, size))
        drawing = draw(model, camera, lines=lines, crease_angle=crease_angle, smooth=smooth,
                       max_qi=1 if hidden == "omit" else None, hidden=hidden != "omit",
                       light=_parsed(vector, light))
        document.extend(drawing.to_vpype(hidden=hidden, style=style))
    except LinegeoError as exc:
        raise click.ClickException(" ".join(str(exc).split())) from None
    return document
