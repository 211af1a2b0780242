"""``linegeo batch``: line drawings of many meshes, from many views each.

The work unit is one mesh: it is loaded once (``linegeo.load``: welding,
topology) and drawn from every view, so the model and the Embree scene
cached on it serve all of its views.  Units run in a local pool of
processes (the default), in this process (``workers=0``), or on a Dask
cluster (``scheduler="local"`` or ``"tcp://HOST:PORT"``).

Output, per mesh and view, under ``OUTDIR/<name>/``::

    view_<k>.svg    the drawing (the same bytes ``linegeo draw`` writes for the view)
    view_<k>.png    optional raster of the SVG
    view_<k>.npz    the ``Drawing`` arrays (``Drawing.arrays()``)
    view_<k>.json   summary: model, camera, the ``linegeo draw`` arguments
                    that redraw the view, line lengths, SVG report, timings
    .batch-state.json   what each finished view was drawn with (for restarts)

and ``OUTDIR/index.jsonl``: one line per mesh (path, status, error, views,
outputs, seconds), merged with earlier runs and rewritten whole at the end of
every run.  ``<name>`` is the file's stem, with a short hash of its path
added where two inputs share a stem.

Every file is written under a temporary name in its own folder and renamed
only when all the files of its view are complete, so a run that is
interrupted (Ctrl-C) or killed leaves no partial file.  A second run skips
the views that are complete (same mesh file, camera and settings, all asked
formats present) and redoes the rest.
"""

from __future__ import annotations

import argparse
import contextlib
import glob
import hashlib
import json
import logging
import math
import os
import signal
import sys
import threading
import time
from collections import Counter, deque
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from .arguments import OneLineParser, add_line_options, count, number, run_command
from .arguments import size as size_arg
from .drawing import DRAW_KINDS
from .errors import LinegeoError
from .files import savez, sweep_temps, write_all, write_text

#: file extensions read from folders (any file named explicitly is tried)
MESH_EXTENSIONS = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")
#: output formats, per view
FORMATS = ("svg", "png", "npz", "json")
#: the manifest, one JSON line per mesh
MANIFEST = "index.jsonl"
#: per-mesh record of the views that are done and what they were drawn with
STATE = ".batch-state.json"
#: held (flock) while a run writes to the output folder
LOCK = ".linegeo-batch.lock"

CAMERA_KEYS = ("eye", "target", "up", "fov", "ortho", "size")


class BatchError(LinegeoError):
    """A bad batch argument: inputs, cameras, formats, workers, scheduler."""


# -- inputs -------------------------------------------------------------------
def _is_pattern(text: str) -> bool:
    return any(c in text for c in "*?[")


def _mesh_files(folder: Path, skip: Path | None) -> list[Path]:
    """Mesh files under ``folder`` (recursively), sorted; hidden files and
    folders, and anything under ``skip``, are left out."""
    found = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        rootp = Path(root)
        if skip is not None and (rootp == skip or skip in rootp.parents):
            dirs[:] = []
            continue
        for f in sorted(files):
            if not f.startswith(".") and Path(f).suffix.lower() in MESH_EXTENSIONS:
                found.append(rootp / f)
    return found


def find_meshes(inputs, exclude=None) -> list[Path]:
    """The mesh files named by ``inputs``.

    Parameters
    ----------
    inputs : str, Path or iterable of them
        Files (taken as they are, whatever their extension), folders
        (searched recursively for ``MESH_EXTENSIONS``, hidden entries left
        out) and glob patterns (``**`` matches folders recursively).
    exclude : Path, optional
        A folder whose files are never inputs (the output folder).

    Returns
    -------
    list of Path
        Absolute (symbolic links are kept, so a link's name names its
        output), each once, in the order the inputs name them.

    Raises
    ------
    BatchError
        An input that does not exist, a pattern that matches nothing, or no
        mesh at all.
    """
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    inputs = [os.fspath(i) for i in inputs]
    if not inputs:
        raise BatchError("no inputs: give mesh files, folders or glob patterns")
    skip = Path(os.path.abspath(exclude)) if exclude is not None else None
    out, seen = [], set()

    def add(p: Path):
        p = Path(os.path.abspath(p))
        if p not in seen and not (skip is not None and skip in p.parents):
            seen.add(p)
            out.append(p)

    for item in inputs:
        p = Path(os.path.abspath(item))
        if p.is_dir():
            for f in _mesh_files(p, skip):
                add(f)
        elif p.exists():
            add(p)
        elif _is_pattern(item):
            matches = sorted(glob.glob(item, recursive=True))
            if not matches:
                raise BatchError(f"no files match {item!r}")
            for m in map(Path, matches):
                if m.is_dir():
                    for f in _mesh_files(m, skip):
                        add(f)
                elif m.suffix.lower() in MESH_EXTENSIONS:
                    add(m)
        else:
            raise BatchError(f"no such file or folder: {item}")
    if not out:
        raise BatchError(f"no mesh files ({', '.join(MESH_EXTENSIONS)}) found in {', '.join(inputs)}")
    return out


def output_names(paths) -> list[str]:
    """The output folder name of each mesh: its stem, or where stems
    collide (ignoring case) the stem and 8 hex digits of the SHA-1 of its
    absolute path.  Deterministic for a given set of paths."""
    paths = [Path(p) for p in paths]
    stems = [p.stem for p in paths]
    counts = Counter(s.casefold() for s in stems)
    reserved = {MANIFEST.casefold(), LOCK.casefold()}
    names = []
    for p, s in zip(paths, stems):
        if counts[s.casefold()] > 1 or s.casefold() in reserved or s.startswith(".") or not s:
            s = f"{s.lstrip('.') or 'mesh'}-{hashlib.sha1(str(p).encode()).hexdigest()[:8]}"
        names.append(s)
    if len({n.casefold() for n in names}) < len(names):  # a stem that looks like a hashed name
        names = [f"{p.stem.lstrip('.') or 'mesh'}-{hashlib.sha1(str(p).encode()).hexdigest()[:16]}" for p in paths]
    return names


# -- views --------------------------------------------------------------------
def fibonacci_directions(n: int) -> np.ndarray:
    """``n`` unit view directions spread evenly over the sphere (a Fibonacci
    lattice); none is a pole, so the up vector (0, 0, 1) is never parallel
    to a view."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = i * math.pi * (3.0 - math.sqrt(5.0))
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _number(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BatchError(f"{what} must be a finite number, got {value!r}")
    return float(value)


def _triple(value, what):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise BatchError(f"{what} must be three numbers [x, y, z], got {value!r}")
    return [_number(v, what) for v in value]


def _check_size(size, what="size"):
    try:
        w, h = size
    except (TypeError, ValueError):
        raise BatchError(f"{what} must be (width, height) in pixels, got {size!r}") from None
    if any(isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating))
           or not float(v).is_integer() for v in (w, h)) or not (0 < w <= 1 << 16 and 0 < h <= 1 << 16):
        raise BatchError(f"{what} must be two positive whole numbers of pixels (at most 65536), got {size!r}")
    return [int(w), int(h)]


def _check_fov(fov, what="fov"):
    f = _number(fov, what)
    if not 0.0 < f < 180.0:
        raise BatchError(f"{what} must be between 0 and 180 degrees (exclusive), got {fov!r}")
    return f


def read_cameras(source) -> list[dict]:
    """Explicit cameras from a cameras.json file (or the list it holds).

    The file is a JSON list (or ``{"cameras": [...]}``) of objects::

        {"eye": [x, y, z], "target": [x, y, z], "up": [0, 0, 1],
         "fov": 35, "size": [800, 600]}

    ``eye`` is required; ``target`` defaults to the centre of each mesh's
    bounding box, ``up`` to (0, 0, 1), ``fov`` and ``size`` to the run's.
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
        cam = {
            "eye": _triple(c["eye"], f"{name} eye"),
            "target": None if c.get("target") is None else _triple(c["target"], f"{name} target"),
            "up": [0.0, 0.0, 1.0] if c.get("up") is None else _triple(c["up"], f"{name} up"),
            "fov": None if c.get("fov") is None else _check_fov(c["fov"], f"{name} fov"),
            "ortho": None,
            "size": None if c.get("size") is None else _check_size(c["size"], f"{name} size"),
        }
        if c.get("ortho") is not None:
            h = _number(c["ortho"], f"{name} ortho")
            if h <= 0:
                raise BatchError(f"{name} ortho (the view height) must be positive, got {c['ortho']!r}")
            cam["ortho"] = h
        if cam["target"] is not None and cam["eye"] == cam["target"]:
            raise BatchError(f"{name}: eye and target are the same point")
        if not any(cam["up"]):
            raise BatchError(f"{name}: up must not be the zero vector")
        out.append(cam)
    return out


def _csv(v) -> str:
    return ",".join(repr(float(x)) for x in v)


def _view_camera(spec, model, settings):
    """The camera of one view, and the ``look_at`` values that rebuild it."""
    from .camera import Camera

    V = model.vertices
    size = tuple(spec.get("size") or settings["size"])
    centre = 0.5 * (model.bounds[0] + model.bounds[1])  # as Camera.frame and ``linegeo draw`` take it
    if "direction" in spec:
        cam = Camera.frame(V, direction=spec["direction"], fov=settings["fov"], size=size)
        return cam, {"eye": cam.eye.tolist(), "target": centre.tolist(), "up": [0.0, 0.0, 1.0],
                     "fov": settings["fov"], "ortho": None, "size": list(size)}
    target = spec["target"] if spec["target"] is not None else centre.tolist()
    if spec["ortho"] is not None:
        cam = Camera.ortho(spec["eye"], target, spec["up"], spec["ortho"], size)
    else:
        cam = Camera.look_at(spec["eye"], target, spec["up"], spec["fov"] or settings["fov"], size)
    return cam, {"eye": list(spec["eye"]), "target": list(target), "up": list(spec["up"]),
                 "fov": None if spec["ortho"] is not None else (spec["fov"] or settings["fov"]),
                 "ortho": spec["ortho"], "size": list(size)}


def draw_arguments(look: dict, settings: dict) -> list[str]:
    """The ``linegeo draw`` options that draw the same view (floats at full
    precision, so the command writes the same SVG bytes)."""
    args = [f"--eye={_csv(look['eye'])}", f"--target={_csv(look['target'])}", f"--up={_csv(look['up'])}"]
    if look["ortho"] is not None:
        args += ["--ortho", repr(float(look["ortho"]))]
    else:
        args += ["--fov", repr(float(look["fov"]))]
    args += ["--size", f"{look['size'][0]}x{look['size'][1]}", "--lines", ",".join(settings["lines"]),
             "--crease-angle", repr(settings["crease_angle"]), "--hidden", settings["hidden"]]
    if settings["smooth"]:
        args.append("--smooth")
    if settings["join"] is not None:
        args += ["--join", repr(settings["join"])]
    return args


# -- files --------------------------------------------------------------------
def _read_json(path: Path, default):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return default


def read_manifest(outdir) -> dict:
    """The entries of ``OUTDIR/index.jsonl`` by mesh path (unreadable lines
    are left out)."""
    out = {}
    try:
        text = (Path(outdir) / MANIFEST).read_text(encoding="utf-8")
    except OSError:
        return out
    for line in text.splitlines():
        try:
            entry = json.loads(line)
        except ValueError:
            continue
        if isinstance(entry, dict) and isinstance(entry.get("path"), str):
            out[entry["path"]] = entry
    return out


def _write_manifest(outdir: Path, entries: dict):
    text = "".join(json.dumps(entries[k]) + "\n" for k in sorted(entries))
    write_text(outdir / MANIFEST, text)


class _Lock:
    """An exclusive ``flock`` on OUTDIR while a run writes there (released
    by the system if the run is killed); no-op where flock is missing."""

    def __init__(self, outdir: Path):
        self.path, self.fd = outdir / LOCK, None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:
            return self
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(self.fd)
            self.fd = None
            raise BatchError(f"another linegeo batch is writing to {self.path.parent} "
                             "(wait for it to finish, or use another output folder)") from None
        return self

    def __exit__(self, *exc):
        if self.fd is not None:
            os.close(self.fd)  # closing releases the lock


# -- the work unit: one mesh, all its views -----------------------------------
def _message(exc: BaseException) -> str:
    if isinstance(exc, LinegeoError):
        return str(exc)
    if isinstance(exc, OSError) and exc.strerror:
        return f"{exc.strerror}: {exc.filename}" if exc.filename else exc.strerror
    return f"{type(exc).__name__}: {exc}"


def _view_key(unit, k) -> str:
    """What view ``k`` of a unit depends on: the mesh file (path, size,
    mtime), the camera and the drawing settings."""
    s = unit["settings"]
    key = {"mesh": unit["path"], "stat": unit["stat"], "camera": unit["views"][k],
           "lines": sorted(s["lines"]), "crease_angle": s["crease_angle"], "smooth": s["smooth"],
           "hidden": s["hidden"], "join": s["join"], "size": s["size"], "fov": s["fov"],
           "version": unit["version"]}
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()


def _view_files(folder: Path, k: int, formats) -> list[Path]:
    return [folder / f"view_{k}.{ext}" for ext in formats]


def _draw_view(model, k, unit, folder, load_seconds):
    """Draw view ``k`` and write its files (all or none)."""
    from . import draw
    from .svg import svg_document, svg_to_png

    s = unit["settings"]
    camera, look = _view_camera(unit["views"][k], model, s)
    timings = {"load": load_seconds}
    drawing = draw(model, camera, lines=s["lines"], crease_angle=s["crease_angle"], smooth=s["smooth"])
    timings.update({f"draw_{name}": v for name, v in drawing.timings.items()})
    t = time.perf_counter()
    # the arguments ``linegeo draw`` passes, so the bytes are the same
    text, report = svg_document(drawing, hidden=s["hidden"], join=s["join"],
                                metadata={"crease_angle": s["crease_angle"], "smooth": s["smooth"]})
    timings["svg"] = time.perf_counter() - t

    def timed(name, write):
        def run(p):
            t0 = time.perf_counter()
            write(p)
            timings[name] = time.perf_counter() - t0
        return run

    def summary_json(p):
        summary = {
            "mesh": unit["path"], "name": unit["name"], "view": k,
            "model": model.summary(), "camera": camera.describe(), "look_at": look,
            "draw_args": draw_arguments(look, s), "lines": drawing.summary(),
            "svg": {"paths": report.paths, "layers": report.layers, "duplicates_removed": report.duplicates_removed,
                    "joined": report.joined, "penup_px_before": report.penup_before,
                    "penup_px_after": report.penup_after},
            "settings": {key: s[key] for key in ("lines", "crease_angle", "smooth", "hidden", "join")},
            "seconds": timings,
        }
        Path(p).write_text(json.dumps(summary, indent=2), encoding="utf-8")

    writers = {
        "svg": lambda p: Path(p).write_text(text, encoding="utf-8"),
        "png": timed("png", lambda p: svg_to_png(text, p)),
        "npz": timed("npz", lambda p: savez(p, drawing.arrays())),
        "json": summary_json,
    }
    # json last: it reports the time the others took
    order = sorted(s["formats"], key=lambda f: f == "json")
    write_all([(folder / f"view_{k}.{f}", writers[f]) for f in order])
    return sum(v for name, v in timings.items() if name != "load")


def _plan(unit):
    """The unit's state record, the key of each view, and which views are
    complete (key recorded and every asked file present)."""
    folder = Path(unit["outdir"]) / unit["name"]
    n = len(unit["views"])
    state = _read_json(folder / STATE, {})
    if not isinstance(state, dict) or not isinstance(state.get("views"), dict) or state.get("mesh") != unit["path"]:
        state = {"mesh": unit["path"], "views": {}}
    keys = [_view_key(unit, k) for k in range(n)]
    done = [state["views"].get(str(k)) == keys[k]
            and all(p.is_file() for p in _view_files(folder, k, unit["settings"]["formats"])) for k in range(n)]
    return state, keys, done


def draw_mesh(unit: dict) -> dict:
    """Run one work unit: load the mesh once, draw the views that are not
    complete yet, and return its manifest entry.  Never raises for a bad
    mesh or view: the entry says ``"failed"`` and why."""
    from . import load

    t0 = time.perf_counter()
    folder = Path(unit["outdir"]) / unit["name"]
    formats = unit["settings"]["formats"]
    n = len(unit["views"])
    entry = {"path": unit["path"], "name": unit["name"], "status": "ok", "error": None, "views": n,
             "views_done": 0, "views_drawn": 0, "views_skipped": 0, "faces": None, "outputs": [],
             "seconds": {"load": 0.0, "views": 0.0, "total": 0.0}}
    sweep_temps(folder)
    state, keys, done = _plan(unit)
    entry["views_skipped"] = sum(done)
    entry["faces"] = state.get("faces")
    errors = []
    if not all(done):
        t = time.perf_counter()
        try:
            model = load(unit["path"])
        except Exception as exc:
            model = None
            errors.append(_message(exc))
        entry["seconds"]["load"] = time.perf_counter() - t
        if model is not None:
            entry["faces"] = state["faces"] = int(len(model.faces))
            for k in range(n):
                if done[k]:
                    continue
                try:
                    entry["seconds"]["views"] += _draw_view(model, k, unit, folder, entry["seconds"]["load"])
                except Exception as exc:
                    errors.append(f"view {k}: {_message(exc)}")
                    continue
                done[k] = True
                entry["views_drawn"] += 1
                state["views"][str(k)] = keys[k]
                write_text(folder / STATE, json.dumps(state, indent=1))
    entry["views_done"] = sum(done)
    entry["outputs"] = [f"{unit['name']}/{p.name}" for k in range(n) if done[k]
                        for p in _view_files(folder, k, formats)]
    if errors:
        entry["status"] = "failed"
        entry["error"] = "; ".join(errors[:3]) + (f"; and {len(errors) - 3} more" if len(errors) > 3 else "")
    entry["seconds"]["total"] = time.perf_counter() - t0
    entry["finished"] = datetime.now(timezone.utc).isoformat(timespec="seconds")
    return entry


def _failed(unit, message) -> dict:
    return {"path": unit["path"], "name": unit["name"], "status": "failed", "error": message,
            "views": len(unit["views"]), "views_done": 0, "views_drawn": 0, "views_skipped": 0, "faces": None,
            "outputs": [], "seconds": {"load": 0.0, "views": 0.0, "total": 0.0},
            "finished": datetime.now(timezone.utc).isoformat(timespec="seconds")}


# -- pool workers: interrupts clean up, workers die with their parent ----------
_UNIT = {"active": False, "interrupted": False}


def _worker_init(parent: int):
    signal.signal(signal.SIGINT, _on_signal)
    signal.signal(signal.SIGTERM, _on_signal)
    import trimesh.exchange.load  # noqa: F401  (imports paid once per worker, not in the first mesh's load time)

    from . import draw, load, svg  # noqa: F401
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
        if os.getppid() != parent:  # the parent died before prctl
            os._exit(1)


def _on_signal(signum, frame):
    # Raise once inside a unit, so its ``finally`` blocks remove temporary
    # files; idle workers ignore Ctrl-C (the parent shuts them down) and exit
    # on SIGTERM.
    if not _UNIT["active"]:
        if signum == signal.SIGTERM:
            os._exit(128 + signum)
        return
    if not _UNIT["interrupted"]:
        _UNIT["interrupted"] = True
        raise KeyboardInterrupt if signum == signal.SIGINT else SystemExit(128 + signum)


def _pool_unit(unit: dict) -> dict:
    _UNIT.update(active=True, interrupted=False)
    try:
        return draw_mesh(unit)
    except SystemExit:  # SIGTERM (or the parent died): temporaries are gone, leave
        os._exit(143)
    finally:
        _UNIT["active"] = False


@contextlib.contextmanager
def _children_ignore_sigint():
    """Ignore SIGINT while child processes start: they inherit that and keep
    it (pool workers until ``_worker_init``, Dask workers for good), so Ctrl-C
    reaches the run alone, which stops the workers, and no worker prints a
    traceback."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


# -- executors: each yields manifest entries as units finish -------------------
def _run_serial(units):
    for u in units:
        yield draw_mesh(u)


def _run_pool(units, workers, target=None):
    """A pool of ``workers`` spawned processes, at most ``workers`` units in
    flight.  When a worker dies (crash, out of memory), the units it may have
    held are run again one at a time; one that kills its worker alone is
    recorded as failed.  ``target`` (default: a unit's drawing) is what each
    worker runs on a unit."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    target = target or _pool_unit
    ctx = multiprocessing.get_context("spawn")  # never fork a process that may hold Embree threads
    width = max(1, min(workers, len(units)))

    def make():
        return ProcessPoolExecutor(max_workers=width, mp_context=ctx, initializer=_worker_init,
                                   initargs=(os.getpid(),))

    def submit(u):
        with _children_ignore_sigint():  # workers start inside submit
            running[ex.submit(target, u)] = u

    pending, alone = deque(units), deque()
    running, isolated = {}, False
    ex = make()
    try:
        while pending or alone or running:
            if alone:
                if not running:
                    u = alone.popleft()
                    submit(u)
                    isolated = True
            else:
                isolated = False
                while pending and len(running) < width:
                    u = pending.popleft()
                    submit(u)
            finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
            broken = []
            for f in finished:
                u = running.pop(f)
                try:
                    yield f.result()
                except BrokenProcessPool:
                    broken.append(u)
                except Exception as exc:
                    yield _failed(u, _message(exc))
            if broken:
                wait(list(running))  # a broken pool fails every unit in flight
                broken += list(running.values())
                running.clear()
                ex.shutdown(wait=True)
                ex = make()
                if isolated:
                    for u in broken:
                        yield _failed(u, "the worker process died while drawing this mesh "
                                         "(it crashed or was killed, e.g. for lack of memory)")
                else:
                    alone.extend(broken)
    except BaseException:
        for p in list(getattr(ex, "_processes", {}).values()):  # Ctrl-C: workers stop their unit
            try:
                os.kill(p.pid, signal.SIGINT)
            except (OSError, AttributeError):
                pass
        raise
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


def _import_dask():
    try:
        from dask import distributed
    except ImportError as exc:
        raise BatchError(f"scheduler= needs Dask: pip install 'linegeo[dask]' (or 'dask[distributed]'); {exc}") \
            from None
    return distributed


def _dask_client(scheduler, workers):
    """A ``dask.distributed.Client``: of a new ``LocalCluster`` for
    ``"local"``, else of the running scheduler at that address; and the
    function that closes it (and the cluster)."""
    distributed = _import_dask()
    if scheduler == "local":
        with _children_ignore_sigint():
            cluster = distributed.LocalCluster(n_workers=max(1, workers or 1), threads_per_worker=1,
                                               processes=True, dashboard_address=None,
                                               silence_logs=logging.ERROR)  # not each cancelled task
        client = distributed.Client(cluster)

        def close():
            try:
                client.close()
            finally:
                cluster.close()
        return client, close
    try:
        client = distributed.Client(scheduler, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise BatchError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    return client, client.close


def _run_dask(units, client):
    """The units as tasks of a Dask cluster, biggest first."""
    distributed = _import_dask()
    futures = {}
    try:
        for i, u in enumerate(units):
            f = client.submit(draw_mesh, u, pure=False, priority=len(units) - i,
                              key=f"linegeo-batch-{u['name']}-{os.urandom(4).hex()}")
            futures[f] = u
        for f in distributed.as_completed(list(futures)):
            try:
                yield f.result()
            except Exception as exc:  # the worker died (KilledWorker), or linegeo is missing there
                yield _failed(futures[f], _message(exc))
    finally:
        client.cancel(list(futures))


# -- progress -----------------------------------------------------------------
class _Progress:
    """One terminal line: meshes done, views done, failures, views per
    second; silent unless enabled."""

    def __init__(self, meshes, views, enabled, stream=None):
        self.meshes, self.views, self.enabled = meshes, views, enabled
        self.stream = stream or sys.stderr
        self.done = self.views_done = self.drawn = self.failed = 0
        self.t0 = time.perf_counter()
        self._draw()

    def update(self, entry):
        self.done += 1
        self.views_done += entry["views_done"]
        self.drawn += entry["views_drawn"]
        self.failed += entry["status"] != "ok"
        self._draw()

    def _draw(self):
        if not self.enabled:
            return
        rate = self.drawn / max(time.perf_counter() - self.t0, 1e-9)
        filled = int(20 * self.done / max(self.meshes, 1))
        line = (f"[{'#' * filled}{'.' * (20 - filled)}] {self.done}/{self.meshes} meshes, "
                f"{self.views_done}/{self.views} views, {self.failed} failed, {rate:.1f} views/s")
        self.stream.write(f"\r{line:<79s}")
        self.stream.flush()

    def close(self):
        if self.enabled:
            self.stream.write("\r" + " " * 79 + "\r")
            self.stream.flush()


# -- the batch ----------------------------------------------------------------
def _cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:
        return os.cpu_count() or 1


def _settings(lines, crease_angle, smooth, hidden, size, fov, formats, join):
    from .features import check_crease_angle
    from .lines import kind_code
    from .svg import HIDDEN_MODES

    if isinstance(lines, str):
        lines = [s.strip() for s in lines.split(",") if s.strip()]
    lines = [str(k).strip().lower() for k in lines]
    for k in lines:
        kind_code(k)
    if not lines:
        raise BatchError("no line kinds selected: ask for at least one of silhouette, boundary, crease, material")
    check_crease_angle(crease_angle)
    if hidden not in HIDDEN_MODES:
        raise BatchError(f"hidden must be one of {', '.join(HIDDEN_MODES)}, got {hidden!r}")
    if isinstance(formats, str):
        formats = [f.strip() for f in formats.split(",") if f.strip()]
    formats = list(dict.fromkeys(str(f).lower().lstrip(".") for f in formats))
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise BatchError(f"unknown output format(s) {', '.join(map(repr, bad))}; choose from {', '.join(FORMATS)}"
                         if bad else f"no output formats: choose from {', '.join(FORMATS)}")
    if "png" in formats:
        try:
            import cairosvg  # noqa: F401
        except (ImportError, OSError) as exc:
            raise BatchError(f"PNG output needs cairosvg and the cairo library: {exc}") from None
    if join is not None:
        join = _number(join, "join")
        if join < 0:
            raise BatchError(f"join must be a distance in pixels >= 0, got {join!r}")
    return {"lines": lines, "crease_angle": float(crease_angle), "smooth": bool(smooth), "hidden": hidden,
            "size": _check_size(size), "fov": _check_fov(fov), "formats": formats, "join": join}


def _units(paths, outdir: Path, specs, settings) -> list[dict]:
    """The work units (plain values, sent to the workers as they are)."""
    from . import __version__

    units = []
    for p, name in zip(paths, output_names(paths)):
        try:
            st = p.stat()
            stat = [st.st_size, st.st_mtime_ns]
        except OSError:
            stat = None
        units.append({"path": str(p), "name": name, "outdir": str(outdir), "views": specs,
                      "settings": settings, "stat": stat, "version": __version__})
    return units


def run(inputs, outdir, views=3, cameras=None, lines=DRAW_KINDS,
        crease_angle=30.0, smooth=False, hidden="omit", size=(800, 600), fov=35.0, formats=("svg", "json"),
        workers=None, scheduler=None, progress=None, join=None) -> dict:
    """Draw every mesh of ``inputs`` from several views into ``outdir``.

    Parameters
    ----------
    inputs : str, Path or iterable of them
        Mesh files, folders (searched recursively) and glob patterns; see
        ``find_meshes``.
    outdir : str or Path
        Output folder (created); see the module docstring for its layout.
    views : int
        Cameras spread evenly on a sphere around each mesh
        (``fibonacci_directions``), each framing it as ``Camera.frame``
        does.  Ignored when ``cameras`` is given.
    cameras : path or list of dict, optional
        Explicit cameras, the same for every mesh (see ``read_cameras``).
    lines, crease_angle, smooth, hidden, join
        As for ``linegeo.draw`` and ``svg_document`` (and ``linegeo draw``).
    size : (int, int)
        Image size in pixels (unless a camera gives its own).
    fov : float
        Vertical field of view in degrees (unless a camera gives its own).
    formats : iterable of str or comma-separated str
        Per view, any of ``"svg"``, ``"png"``, ``"npz"``, ``"json"``.
    workers : int, optional
        Processes of the local pool, or Dask workers of
        ``scheduler="local"`` (default: the number of cores); ``0`` runs
        everything in this process.
    scheduler : str, optional
        ``"local"`` starts a ``dask.distributed.LocalCluster``;
        ``"tcp://HOST:PORT"`` uses a running Dask scheduler (its workers must
        see the same paths).  Default: the local process pool.
    progress : bool or callable, optional
        A one-line progress bar on stderr (default: when stderr is a
        terminal); a callable gets each manifest entry as its mesh finishes.

    Returns
    -------
    dict
        ``meshes``, ``ok``, ``failed``, ``views`` (done), ``views_drawn``,
        ``views_skipped``, ``seconds``, ``views_per_second``,
        ``manifest`` (its path), ``executor`` and ``entries`` (this run's
        manifest entries, in input order).

    Raises
    ------
    BatchError
        Bad arguments, missing inputs, Dask asked for but not installed,
        an unreachable scheduler, or another run writing to ``outdir``.
        A mesh that cannot be drawn does not raise: its entry is failed.
    """
    t0 = time.perf_counter()
    settings = _settings(lines, crease_angle, smooth, hidden, size, fov, formats, join)
    if cameras is not None:
        specs = read_cameras(cameras)
    else:
        if isinstance(views, bool) or not isinstance(views, (int, np.integer)) or not 1 <= views <= 100_000:
            raise BatchError(f"views must be a whole number from 1 to 100000, got {views!r}")
        specs = [{"direction": d} for d in fibonacci_directions(int(views)).tolist()]
    if workers is None:
        workers = _cores()
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 0:
        raise BatchError(f"workers must be a whole number >= 0, got {workers!r}")
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
        raise BatchError(f"scheduler must be 'local' or a Dask scheduler address like tcp://HOST:8786, "
                         f"got {scheduler!r}")
    if scheduler is not None:
        _import_dask()  # fail now, not after finding the inputs
    outdir = Path(outdir).absolute()
    if outdir.exists() and not outdir.is_dir():
        raise BatchError(f"output folder {outdir} is a file")
    units = _units(find_meshes(inputs, exclude=outdir), outdir, specs, settings)
    # Meshes whose views are all done get their entry here (nothing is
    # loaded); the others go to the workers, biggest first.
    ready, todo = [], []
    for u in sorted(units, key=lambda u: -(u["stat"] or [0])[0]):
        (ready if all(_plan(u)[2]) else todo).append(u)

    closing = []
    try:
        if scheduler is not None:
            executor = f"dask {scheduler}" + (f" ({workers} workers)" if scheduler == "local" else "")
            if todo:  # connect before writing anything: an unreachable scheduler leaves no trace
                client, close = _dask_client(scheduler, workers)
                closing.append(close)
            work = lambda: _run_dask(todo, client)  # noqa: E731
        elif workers == 0:
            executor, work = "this process", lambda: _run_serial(todo)
        else:
            width = max(1, min(workers, len(todo)))
            executor = f"pool of {width} process{'es' if width > 1 else ''}"
            work = lambda: _run_pool(todo, workers)  # noqa: E731

        def all_jobs():
            yield from _run_serial(ready)
            if todo:
                yield from work()

        outdir.mkdir(parents=True, exist_ok=True)
        with _Lock(outdir):
            jobs = all_jobs()
            bar = _Progress(len(units), len(units) * len(specs),
                            enabled=sys.stderr.isatty() if progress is None else progress is True)
            previous = read_manifest(outdir)
            entries = {}
            try:
                for entry in jobs:
                    entries[entry["path"]] = entry
                    bar.update(entry)
                    if callable(progress):
                        progress(entry)
            except BaseException:
                jobs.close()  # stop the workers first, then clear what they left
                for close in closing:
                    close()
                closing.clear()
                if scheduler is None or scheduler == "local":
                    for u in todo:
                        sweep_temps(outdir / u["name"])
                raise
            finally:
                bar.close()
                _write_manifest(outdir, {**previous, **entries})
    finally:
        for close in closing:
            close()

    mine = [entries[u["path"]] for u in units]
    seconds = time.perf_counter() - t0
    drawn = sum(e["views_drawn"] for e in mine)
    return {
        "outdir": str(outdir), "manifest": str(outdir / MANIFEST), "executor": executor,
        "meshes": len(mine), "ok": sum(e["status"] == "ok" for e in mine),
        "failed": sum(e["status"] != "ok" for e in mine),
        "views": sum(e["views_done"] for e in mine), "views_drawn": drawn,
        "views_skipped": sum(e["views_skipped"] for e in mine),
        "seconds": seconds, "views_per_second": drawn / seconds if seconds > 0 else 0.0,
        "entries": mine,
    }


# -- command line -------------------------------------------------------------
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
    add_line_options(parser)
    parser.add_argument("--size", type=size_arg, default=(800, 600), metavar="WxH",
                        help="image size (default 800x600)")
    parser.add_argument("--fov", type=number, default=35.0, metavar="DEG",
                        help="vertical field of view (default 35)")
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
    restore = None
    if threading.current_thread() is threading.main_thread():
        def on_term(signum, frame):  # a job scheduler's SIGTERM stops the run as Ctrl-C does
            raise KeyboardInterrupt
        restore = signal.signal(signal.SIGTERM, on_term)
    try:
        result = run(args.inputs, args.outdir, views=args.views or 3, cameras=args.cameras, lines=args.lines,
                     crease_angle=args.crease_angle, smooth=args.smooth, hidden=args.hidden, size=args.size,
                     fov=args.fov, formats=args.formats, workers=args.workers, scheduler=args.scheduler,
                     progress=False if args.quiet else None, join=args.join)
    finally:
        if restore is not None:
            signal.signal(signal.SIGTERM, restore)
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


if __name__ == "__main__":
    from linegeo.batch import main as _main  # the module's own functions, picklable by name

    sys.exit(_main())
