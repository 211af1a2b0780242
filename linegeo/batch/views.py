"""The views of a batch: directions spread over the sphere, or the explicit
cameras of a cameras.json file; the camera of one view for one mesh, and
the ``linegeo draw`` options that draw it again."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from ..axes import up_frame
from ..camera import Camera, clear_up
from ..errors import CameraError
from .errors import BatchError

CAMERA_KEYS = ("eye", "target", "up", "fov", "ortho", "size")


def fibonacci_directions(n: int) -> np.ndarray:
    """``n`` unit view directions spread evenly over the sphere (a Fibonacci
    lattice), from above (+Z) down, in Blender's frame (``view_camera``
    turns them into a model's up frame); none is a pole, so the up vector
    is never parallel to a view."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = i * math.pi * (3.0 - math.sqrt(5.0))
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def check_number(value, what):
    """A finite JSON number (a bool is not one), as a float."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BatchError(f"{what} must be a finite number, got {value!r}")
    return float(value)


def _triple(value, what):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise BatchError(f"{what} must be three numbers [x, y, z], got {value!r}")
    return [check_number(v, what) for v in value]


def check_size(size, what="size"):
    """``[width, height]`` in whole pixels: a batch's record of its views
    holds what it was asked, where ``Camera`` would round 800.5."""
    try:
        w, h = size
    except (TypeError, ValueError):
        raise BatchError(f"{what} must be (width, height) in pixels, got {size!r}") from None
    if any(isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating))
           or not float(v).is_integer() for v in (w, h)) or not (0 < w <= 1 << 16 and 0 < h <= 1 << 16):
        raise BatchError(f"{what} must be two positive whole numbers of pixels (at most 65536), got {size!r}")
    return [int(w), int(h)]


def _check_camera(cam: dict, name: str):
    """Judge a camera's values by the library's own checks (and messages)
    before any mesh is loaded.  One aimed at each mesh's centre, unknown
    yet, is tried from the origin towards the axis least along its up,
    which is never parallel to it."""
    eye, target, up = cam["eye"], cam["target"], cam["up"] or (0.0, 0.0, 1.0)
    if target is None:
        eye, target = [0.0, 0.0, 0.0], np.eye(3)[np.argmin(np.abs(up))]
    try:
        Camera.from_options(eye=eye, target=target, up=up, fov=cam["fov"], ortho=cam["ortho"],
                            size=cam["size"] or (1, 1))
    except CameraError as exc:
        raise BatchError(f"{name}: {exc}") from None


def read_cameras(source) -> list[dict]:
    """Explicit cameras from a cameras.json file (or the list it holds).

    The file is a JSON list (or ``{"cameras": [...]}``) of objects::

        {"eye": [x, y, z], "target": [x, y, z], "up": [0, 0, 1],
         "fov": 35, "size": [800, 600]}

    ``eye`` is required; ``target`` defaults to the centre of each mesh's
    bounding box, ``up`` to each mesh's up axis (``Model.up``), ``fov`` and
    ``size`` to the run's.
    ``"ortho": HEIGHT`` instead of ``fov`` makes an orthographic camera whose
    view is HEIGHT world units tall.

    Returns
    -------
    list of dict
        Checked cameras with every key present (None where defaulted).

    Raises
    ------
    BatchError
        An unreadable file, or a camera with a missing, unknown or bad value
        (the message names the camera by its index).
    """
    data = source
    where = "cameras"
    if isinstance(source, (str, os.PathLike)):
        where = os.fspath(source)
        try:
            data = json.loads(Path(source).read_text(encoding="utf-8"))
        except OSError as exc:
            raise BatchError(f"cannot read cameras file {where}: {exc.strerror or exc}") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise BatchError(f"cameras file {where} is not valid JSON: {exc}") from None
    if isinstance(data, dict) and set(data) == {"cameras"}:
        data = data["cameras"]
    if not isinstance(data, list) or not data:
        raise BatchError(f"{where} must hold a non-empty JSON list of cameras like "
                         '{"eye": [x, y, z], "target": [x, y, z], "fov": 35}')
    out = []
    for i, c in enumerate(data):
        name = f"{where}: camera {i}"
        if not isinstance(c, dict):
            raise BatchError(f"{name} must be an object with an \"eye\", got {c!r}")
        unknown = sorted(set(c) - set(CAMERA_KEYS))
        if unknown:
            raise BatchError(f"{name} has unknown key(s) {', '.join(map(repr, unknown))}; "
                             f"expected {', '.join(CAMERA_KEYS)}")
        if "eye" not in c:
            raise BatchError(f"{name} has no \"eye\"")
        if c.get("fov") is not None and c.get("ortho") is not None:
            raise BatchError(f"{name} has both \"fov\" and \"ortho\"; give one")
        # JSON's types here; what makes a camera, the library's checks
        cam = {
            "eye": _triple(c["eye"], f"{name} eye"),
            "target": None if c.get("target") is None else _triple(c["target"], f"{name} target"),
            "up": None if c.get("up") is None else _triple(c["up"], f"{name} up"),
            "fov": None if c.get("fov") is None else check_number(c["fov"], f"{name} fov"),
            "ortho": None if c.get("ortho") is None else check_number(c["ortho"], f"{name} ortho"),
            "size": None if c.get("size") is None else check_size(c["size"], f"{name} size"),
        }
        _check_camera(cam, name)
        out.append(cam)
    return out


def _csv(v) -> str:
    return ",".join(repr(float(x)) for x in v)


def view_camera(spec, model, settings):
    """The camera of one view, and the ``look_at`` values that rebuild it."""
    size = list(spec.get("size") or settings["size"])
    centre = (0.5 * (model.bounds[0] + model.bounds[1])).tolist()  # as Camera.frame and ``linegeo draw`` take it
    up = model.up.tolist()
    if "direction" in spec:  # "above" and "front" are the model's
        direction = up_frame(model.up) @ np.asarray(spec["direction"], np.float64)
        cam = Camera.frame(model, direction=direction, fov=settings["fov"], size=size)
        return cam, {"eye": cam.eye.tolist(), "target": centre, "up": up,
                     "fov": settings["fov"], "ortho": None, "size": size}
    target = centre if spec["target"] is None else spec["target"]
    if spec["up"] is not None:
        up = spec["up"]
    else:  # the model's, as ``Camera.from_options`` takes it
        up = clear_up(model.up, np.subtract(target, spec["eye"])).tolist()
    look = {"eye": list(spec["eye"]), "target": list(target), "up": list(up),
            "fov": None if spec["ortho"] is not None else (spec["fov"] or settings["fov"]),
            "ortho": spec["ortho"], "size": size}
    return Camera.from_options(**look), look


def draw_arguments(look: dict, settings: dict) -> list[str]:
    """The ``linegeo draw`` options that draw the same view (floats at full
    precision, so the command writes the same SVG bytes)."""
    args = [f"--eye={_csv(look['eye'])}", f"--target={_csv(look['target'])}", f"--up={_csv(look['up'])}"]
    if look["ortho"] is not None:
        args += ["--ortho", repr(float(look["ortho"]))]
    else:
        args += ["--fov", repr(float(look["fov"]))]
    args += ["--size", f"{look['size'][0]}x{look['size'][1]}"]
    if settings["lines"] is not None:
        args += ["--lines", ",".join(settings["lines"])]
    args += ["--crease-angle", repr(settings["crease_angle"]), "--hidden", settings["hidden"]]
    if settings["smooth"]:
        args.append("--smooth")
    if settings["join"] is not None:
        args += ["--join", repr(settings["join"])]
    return args
