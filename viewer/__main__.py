"""The ``linegeo-view`` command (also ``python -m viewer``).

    linegeo-view [MESH]                                  # a window
    linegeo-view MESH --headless --out frame.png [...]   # one image, no window (EGL on Linux)

Settings come from the defaults, then ``--config FILE`` (JSON or TOML),
then the options given.  Errors print one line (``linegeo-view: error:
...``) and exit with status 2; no output file is left half written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from linegeo import DRAW_KINDS, Camera
from linegeo.arguments import (OneLineParser, add_camera_options, add_up_option, camera_options, count,
                               glue_negative_vectors, run_command, size, vector)
from linegeo.files import write_all

from .controls import key_help
from .settings import (DETECTORS, HIDDEN, HULL_UNITS, MODES, OPERATORS, SPECULAR_MODELS, ViewerError,
                       load_settings)

PROG = "linegeo-view"
VECTOR_OPTIONS = ("--eye", "--target", "--up", "--up-axis", "--light")


def _size(value):
    w, h = size(value)
    if not (0 < w <= 16384 and 0 < h <= 16384):
        raise argparse.ArgumentTypeError(f"image size must be 1..16384 pixels each way, got {value!r}")
    return w, h


def _positive_int(value):
    return count(value, least=1)


def _label_color(value):
    name, sep, colour = value.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected LABEL=COLOUR like eyes=#101018, got {value!r}")
    return name.strip(), colour.strip()


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(
        prog=PROG,
        description="Toon viewer of linegeo: diffuse, toon and specular shading with three kinds of outline "
                    "(inverted hull, object-space lines, screen-space edges).",
        epilog=key_help() + "\n\nSettings: defaults < --config FILE (.json or .toml, keys as the options with "
               "underscores) < options.\nSee docs/viewer.md.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("mesh", nargs="?", help="mesh file (default: the bundled character)")
    p.add_argument("--config", metavar="FILE", help="settings file, JSON or TOML")

    g = p.add_argument_group("headless")
    g.add_argument("--headless", action="store_true", help="render without a window (EGL on Linux) and exit")
    g.add_argument("--out", metavar="FILE", help="image to write (PNG); '{frame}' in the name writes every frame")
    g.add_argument("--frames", type=_positive_int, default=1, metavar="N",
                   help="frames to render, the light moving between them (default 1)")
    g.add_argument("--fps", type=float, default=30.0, help="frames per second of light motion (default 30)")
    g.add_argument("--show-keys", action="store_true", help="draw the status and key list on the image")

    add_camera_options(p.add_argument_group("camera"), size_type=_size)
    add_up_option(p)

    g = p.add_argument_group("shading")
    g.add_argument("--mode", choices=MODES, help="shading mode (default toon)")
    g.add_argument("--bands", metavar="T1,T2,...", help="toon thresholds of U = L.N (default 0.2,0.4,0.5)")
    g.add_argument("--levels", metavar="L0,L1,...", help="toon band levels, one more than thresholds "
                                                         "(default 0,0.2,0.4,1)")
    g.add_argument("--ambient", type=float, help="ambient term, added after quantisation (default 0.2)")
    g.add_argument("--color", type=_label_color, action="append", metavar="LABEL=COLOUR",
                   help="colour of a label (material), e.g. skin=#e0a070; repeatable")
    g.add_argument("--background", metavar="COLOUR", help="background colour (default white)")

    g = p.add_argument_group("light")
    g.add_argument("--light", type=vector, metavar="X,Y,Z", help="start position of the light (world units)")
    g.add_argument("--light-angle", type=float, metavar="DEG", help="orbit angle, 0 = +x (default -30)")
    g.add_argument("--light-radius", type=float, metavar="R", help="orbit radius in bounding radii (default 1.6)")
    g.add_argument("--light-height", type=float, metavar="R", help="height above the centre in bounding radii")
    g.add_argument("--light-speed", type=float, metavar="DEG/S", help="orbit speed (default 30)")
    g.add_argument("--pause", action="store_true", help="start with the light paused")
    g.add_argument("--no-light-cube", action="store_true", help="do not draw the light's cube")

    g = p.add_argument_group("animation (a rigged glTF)")
    g.add_argument("--animation", type=int, metavar="N", help="which animation plays (default 0)")
    g.add_argument("--animation-time", type=float, metavar="S", help="start this many seconds in (default 0)")
    g.add_argument("--pause-animation", action="store_true", help="start with the animation paused")

    g = p.add_argument_group("specular")
    g.add_argument("--specular-model", choices=SPECULAR_MODELS, help="phong or blinn (default blinn)")
    g.add_argument("--shininess", type=float, help="specular exponent (default 40)")
    g.add_argument("--no-specular", action="store_true", help="switch the specular term off")
    g.add_argument("--specular-labels", metavar="LABELS", help="only these labels reflect, e.g. eyes")
    g.add_argument("--flat-threshold", type=float, help="flat specular: highlight where the term reaches this")
    g.add_argument("--flat-color", metavar="COLOUR", help="flat specular colour (default white)")

    g = p.add_argument_group("outlines")
    g.add_argument("--outline", metavar="METHODS", help="hull,lines,screen (any of them) or none (default hull)")
    g.add_argument("--split", action="store_true", help="the outline methods side by side (2 x 2 panels)")
    g.add_argument("--msaa", type=int, metavar="N", help="samples per pixel: 0 (off), 2, 4 (default) or 8")
    g.add_argument("--outline-color", metavar="COLOUR", help="outline colour (default black)")
    g.add_argument("--hull-width", type=float, metavar="W", help="hull width (default 2 px, or 0.4%% of the "
                                                                   "diagonal in world units)")
    g.add_argument("--hull-units", choices=HULL_UNITS, help="hull width in px (constant on screen) or world units")
    g.add_argument("--hull-push", type=float, metavar="PX",
                   help="px hull pushed back this many pixels' worth of depth, so it does not poke through where "
                        "parts meet (default: one hull width; 0: as before)")
    g.add_argument("--lines", metavar="KINDS", help=f"object-space kinds (default {','.join(DRAW_KINDS)})")
    g.add_argument("--line-width", type=float, metavar="PX", help="object-space line width (default 2)")
    g.add_argument("--live-lines", action="store_true",
                   help="headless: the live lines (made each frame, visibility by the depth test: what the window "
                        "shows while the camera moves) instead of linegeo.draw's")
    g.add_argument("--hidden", choices=HIDDEN, help="hidden object-space lines: omit (default) or dashed")
    g.add_argument("--kind-colors", action="store_true", help="object-space lines coloured by kind")
    g.add_argument("--screen-detectors", metavar="LIST", help=f"{','.join(DETECTORS)} (default all)")
    g.add_argument("--screen-operator", choices=OPERATORS, help="depth gradient operator (default sobel)")
    g.add_argument("--depth-threshold", type=float, help="relative depth jump (default 0.05)")
    g.add_argument("--normal-angle", type=float, metavar="DEG", help="normal detector angle (default 30)")
    g.add_argument("--screen-width", type=float, metavar="PX", help="screen-space line width (default 2)")
    g.add_argument("--crease-angle", type=float, metavar="DEG", help="crease angle for lines, normals, hull "
                                                                     "(default 30)")
    return p


#: option -> setting, where the names differ or the value needs no change
_DIRECT = {
    "mode": "mode", "bands": "thresholds", "levels": "levels", "ambient": "ambient", "background": "background",
    "light": "light_position", "light_angle": "light_angle", "light_radius": "light_radius",
    "light_height": "light_height", "light_speed": "light_speed", "specular_model": "specular_model",
    "shininess": "shininess", "specular_labels": "specular_labels", "flat_threshold": "flat_threshold",
    "flat_color": "flat_color", "outline": "outlines", "outline_color": "outline_color",
    "hull_width": "hull_width", "hull_units": "hull_units", "hull_push": "hull_push", "msaa": "msaa",
    "lines": "line_kinds", "line_width": "line_width",
    "hidden": "hidden", "screen_detectors": "screen_detectors", "screen_operator": "screen_operator",
    "depth_threshold": "depth_threshold", "normal_angle": "normal_angle", "screen_width": "screen_width",
    "crease_angle": "crease_angle", "animation": "animation", "animation_time": "animation_time",
}
_FLAGS = {"pause": ("light_paused", True), "no_light_cube": ("show_light", False), "no_specular": ("specular", False),
          "kind_colors": ("color_lines_by_kind", True), "split": ("split", True),
          "pause_animation": ("animation_paused", True)}


def settings_from_args(args):
    """``Settings`` from the parsed options (over ``--config``)."""
    overrides = {}
    for opt, key in _DIRECT.items():
        v = getattr(args, opt)
        if v is not None:
            overrides[key] = v
    for opt, (key, value) in _FLAGS.items():
        if getattr(args, opt):
            overrides[key] = value
    s = load_settings(args.config)
    if args.color:
        overrides["colors"] = {**s.colors, **dict(args.color)}  # --color adds to the file's map
    return s.update(overrides, source="command line") if overrides else s


def make_camera(args, model) -> Camera:
    """The view of the options, as ``linegeo draw`` makes it (so the
    viewer's lines are that command's SVG)."""
    return Camera.from_options(model, **camera_options(args))


def check_labels(scene, settings) -> None:
    """Label names in the settings that the mesh does not have are errors."""
    scene.label_index(list(settings.colors))
    scene.label_index(list(settings.hull_labels))
    if settings.specular_labels is not None:
        scene.label_index(settings.specular_labels)


def _write_image(image, path: Path) -> None:
    """Write under a temporary name and rename, so no half file is left."""
    from PIL import Image

    fmt = (path.suffix.lstrip(".") or "png").upper().replace("JPG", "JPEG")
    write_all([(path, lambda p: Image.fromarray(image).save(p, format=fmt))])


def run_headless(args, scene, settings, camera) -> int:
    from .headless import Headless, advance, out_path

    if not args.out:
        raise ViewerError("--headless needs --out FILE")
    from PIL import Image

    suffix = Path(args.out).suffix.lower()
    if suffix not in Image.registered_extensions():
        raise ViewerError(f"cannot write {suffix or 'an image without a suffix'}: name the --out file .png "
                          "(or another image type Pillow writes)")
    out_path(args.out, 0, args.frames)  # a bad {frame} pattern fails before any rendering
    settings = scene.resolve_light(settings)
    written, times = [], []
    import time

    with Headless(scene, settings) as h:
        s = settings
        image = None
        for i in range(args.frames):  # one iteration per frame
            t0 = time.perf_counter()
            if args.show_keys:
                from .controls import Controller

                c = Controller(scene, s, camera)
                image = h.frame(camera, s, text=c.text(), lines="live" if args.live_lines else "sync")
            else:
                image = h.frame(camera, s, lines="live" if args.live_lines else "sync")
            times.append(time.perf_counter() - t0)
            path = out_path(args.out, i, args.frames)
            if "{frame" in str(args.out):
                _write_image(image, path)
                written.append(path)
            s = advance(s, 1.0 / args.fps)
        if "{frame" not in str(args.out):
            path = Path(args.out)
            _write_image(image, path)
            written.append(path)
    m = scene.model
    outl = ", ".join(sorted(settings.outlines)) or "no outline"
    ms = 1000.0 * sorted(times)[len(times) // 2]
    shown = str(written[0]) if len(written) == 1 else f"{written[0]} .. {written[-1]}"
    print(f"{m.name}: {len(m.faces)} faces; {settings.mode}, {outl}{' (split)' if settings.split else ''}; "
          f"{camera.width}x{camera.height}, {args.frames} frame{'s' * (args.frames > 1)} ({ms:.1f} ms/frame); "
          f"wrote {shown}")
    return 0


def run_window(args, scene, settings, camera) -> int:
    try:
        from . import app
    except ImportError as exc:
        raise ViewerError(f"the window needs moderngl-window ({exc}); or use --headless --out FILE") from None
    try:
        window = app.create(scene, settings, camera, args.target, args.up)
    except Exception as exc:  # the toolkits raise their own types when there is no display
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise ViewerError(f"cannot open a window ({type(exc).__name__}: {msg}); without a display use "
                          "--headless --out FILE") from None
    import moderngl_window as mglw

    mglw.run_window_config_instance(window)
    return 0


def check_animation(args, scene) -> None:
    """An animation asked for by number must be one the file has."""
    if getattr(args, "animation", None) is None:
        return
    names = scene.skinning.names() if scene.skinning is not None else []
    if not names:
        raise ViewerError(f"--animation {args.animation}: {scene.source} has no skinned animation")
    if not 0 <= args.animation < len(names):
        raise ViewerError(f"--animation {args.animation}: the file has {len(names)} "
                          f"({', '.join(f'{i} {n}' for i, n in enumerate(names))})")


def _run(args) -> int:
    from .scene import Scene

    settings = settings_from_args(args)
    scene = Scene.from_path(args.mesh, settings, up=args.up_axis)
    check_labels(scene, settings)
    check_animation(args, scene)
    camera = make_camera(args, scene.model)
    try:
        if args.headless:
            return run_headless(args, scene, settings, camera)
        return run_window(args, scene, settings, camera)
    except Exception as exc:  # GL failures (no context, shader errors): still one line
        import moderngl

        if isinstance(exc, moderngl.Error):
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "OpenGL error"
            raise ViewerError(f"OpenGL: {first}") from None
        raise


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(glue_negative_vectors(list(sys.argv[1:] if argv is None else argv), VECTOR_OPTIONS))
    return run_command(_run, args, PROG)


if __name__ == "__main__":
    sys.exit(main())
