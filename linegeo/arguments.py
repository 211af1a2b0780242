"""Command-line values and errors shared by ``linegeo``, ``linegeo batch``
and ``linegeo-view``: one parser per value type, one-line errors."""

from __future__ import annotations

import argparse
import sys

from .drawing import DRAW_KINDS


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line and exit with 2."""

    def error(self, message):
        self.exit(2, f"{self.prog.split()[0]}: error: {message}\n")


def vector(value):
    """``X,Y,Z`` -> three floats."""
    try:
        v = [float(x) for x in value.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers like 1,-2,0.5, got {value!r}") from None
    if len(v) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers like 1,-2,0.5, got {value!r}")
    return v


def size(value):
    """``WxH`` -> two ints (checked further by ``Camera``)."""
    try:
        w, h = (int(x) for x in value.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT like 800x600, got {value!r}") from None
    return w, h


def number(value):
    """A float (degrees, pixels, model units)."""
    try:
        return float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r}") from None


def non_negative(value):
    """A finite float >= 0."""
    v = number(value)
    if not (v >= 0 and v < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {value!r}")
    return v


def count(value, least=0):
    """A whole number >= ``least``."""
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {value!r}") from None
    if n < least:
        raise argparse.ArgumentTypeError(f"must be at least {least}, got {value!r}")
    return n


def up_axis(value):
    """``y``, ``-z``, ... or ``X,Y,Z`` -> a unit vector (``axes.up_vector``)."""
    from .axes import AxisError, up_vector

    try:
        return up_vector(vector(value) if "," in value else value)
    except (AxisError, argparse.ArgumentTypeError) as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_up_option(parser):
    """--up-axis: the model's up, overriding the file format's."""
    parser.add_argument("--up-axis", type=up_axis, metavar="AXIS",
                        help="the mesh's up axis: x, y, z, -x, -y, -z or X,Y,Z (default: the format's: "
                             "+Y for glTF and OBJ, +Z for PLY, STL and OFF)")


def add_line_options(parser, hidden_help="hidden lines: leave out (default), or draw dashed or thin"):
    """The options that say which lines a drawing has and how they are
    written: --lines, --crease-angle, --smooth, --hidden, --join."""
    parser.add_argument("--lines", default=None,
                        help=f"kinds to draw, comma-separated (default {','.join(DRAW_KINDS)}, and intersection "
                             "where the mesh has several objects)")
    parser.add_argument("--crease-angle", type=number, default=30.0, metavar="DEG",
                        help="angle between face normals that makes a crease (default 30)")
    parser.add_argument("--smooth", action="store_true", help="interpolated (smooth) contours instead of mesh contours")
    parser.add_argument("--hidden", choices=("omit", "dashed", "thin"), default="omit", help=hidden_help)
    parser.add_argument("--join", type=float, metavar="PX", help="join paths that meet end to end within PX pixels")


def _threshold(value):
    """``KIND=NUMBER`` -> (kind, number); both are checked by ``draw``."""
    kind, eq, num = value.partition("=")
    if not eq or not kind.strip():
        raise argparse.ArgumentTypeError(f"expected KIND=NUMBER like suggestive=0.02, got {value!r}")
    return kind.strip(), number(num)


def _passes(value):
    """``auto`` or a whole number >= 0."""
    return "auto" if value.strip().lower() == "auto" else count(value)


def add_surface_options(parser):
    """The options of the lines on the surface (``--lines suggestive,ridge,
    valley,apparent-ridge,isophote,terminator``): --light,
    --light-direction, --levels, --threshold, --curvature-smooth."""
    g = parser.add_argument_group("lines on the surface")
    light = g.add_mutually_exclusive_group()
    light.add_argument("--light", type=vector, metavar="X,Y,Z",
                       help="point light's position for isophote and terminator lines (default: the toon "
                            "viewer's starting light)")
    light.add_argument("--light-direction", type=vector, metavar="X,Y,Z",
                       help="a directional light instead: the direction towards it")
    g.add_argument("--levels", metavar="T1,T2,...", help="isophote levels of L.N (default the toon bands' 0.2,0.4,0.5)")
    g.add_argument("--threshold", type=_threshold, action="append", metavar="KIND=T",
                   help="threshold of suggestive, ridge, valley or apparent-ridge in feature-size units "
                        "(rtsc's defaults 0.01, 0.1, 0.1, 0.1); repeat for several")
    g.add_argument("--curvature-smooth", type=_passes, default="auto", metavar="N",
                   help="passes of normal smoothing before curvature, or auto (default: as many as take out the "
                        "mesh's noise, 0 on a clean mesh)")


def surface_options(args) -> dict:
    """``draw``'s keyword arguments from ``add_surface_options``' options."""
    from .lights import Light

    light = Light.directional(args.light_direction) if args.light_direction is not None else args.light
    return {"light": light, "levels": args.levels, "thresholds": dict(args.threshold or ()),
            "curvature_smooth": args.curvature_smooth}


#: the options ``add_camera_options`` adds, by the names ``Camera.from_options`` takes
CAMERA_OPTIONS = ("eye", "target", "up", "fov", "ortho", "size")


def add_camera_options(parser, default_size=(800, 600), default_fov=None, pose=True, size_type=size):
    """The options of the view: --eye, --target, --up, --fov, --ortho and
    --size, for ``Camera.from_options(points, **camera_options(args))``.

    Parameters
    ----------
    parser : argparse.ArgumentParser or argument group
    default_size : (int, int)
        The default of --size.
    default_fov : float, optional
        The default of --fov (None: 35 degrees, unless --ortho is given).
    pose : bool
        Also --eye, --target, --up and --ortho (``linegeo batch`` places its
        own cameras and takes only --size and --fov).
    size_type : callable
        The parser of --size values (the viewer bounds them by its textures).
    """
    if pose:
        parser.add_argument("--eye", type=vector, metavar="X,Y,Z", help="camera position (default: frame the mesh)")
        parser.add_argument("--target", type=vector, metavar="X,Y,Z",
                            help="point looked at (default: the mesh centre)")
        parser.add_argument("--up", type=vector, metavar="X,Y,Z",
                            help="the camera's up direction (default: the mesh's up axis)")
    parser.add_argument("--fov", type=number, default=default_fov, metavar="DEG",
                        help=f"vertical field of view (default {35.0 if default_fov is None else default_fov:g})")
    if pose:
        parser.add_argument("--ortho", type=number, metavar="HEIGHT", help="orthographic, view HEIGHT world units tall")
    w, h = default_size
    parser.add_argument("--size", type=size_type, default=default_size, metavar="WxH",
                        help=f"image size (default {w}x{h})")


def camera_options(args) -> dict:
    """The camera options of parsed ``args`` as ``Camera.from_options``
    keywords (those the parser has)."""
    return {k: getattr(args, k) for k in CAMERA_OPTIONS if hasattr(args, k)}


def glue_negative_vectors(argv, options=("--eye", "--target", "--up", "--up-axis", "--light", "--light-direction")):
    """``--eye -2,3,1`` reads as an unknown option to argparse; glue such
    values to their option (``--eye=-2,3,1``) before parsing."""
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a in options and i + 1 < len(argv) and argv[i + 1].startswith("-") and (
                "," in argv[i + 1] or argv[i + 1].lower() in ("-x", "-y", "-z")):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def run_command(func, args, prog="linegeo") -> int:
    """Run ``func(args)``; bad input (``LinegeoError``) and OS errors print
    one line on stderr and give 2, Ctrl-C gives 130."""
    from .errors import LinegeoError

    try:
        return func(args)
    except LinegeoError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"{prog}: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
