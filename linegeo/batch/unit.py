"""The work unit of a batch: one mesh, loaded once and drawn from all of its
views, and the manifest entry that says how that went."""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from pathlib import Path

from ..errors import LinegeoError
from ..files import savez, sweep_temps, write_all
from .manifest import read_state, write_state
from .views import draw_arguments, view_camera


@dataclass(frozen=True)
class Unit:
    """One mesh of a batch and everything its views are drawn with: plain
    values, so a worker gets it pickled as it is.

    Attributes
    ----------
    path : str
        The mesh file (absolute).
    name : str
        Its output folder's name (``output_names``).
    outdir : str
        The batch's output folder.
    views : list of dict
        The view of each camera: ``{"direction": [x, y, z]}`` (framing the
        mesh) or a camera of ``read_cameras``.
    settings : dict
        The checked drawing settings and formats of the run.
    stat : [int, int] or None
        The file's size and modification time (ns) when the run started.
    version : str
        The linegeo that draws it (a view drawn by another is redrawn).
    """

    path: str
    name: str
    outdir: str
    views: list
    settings: dict
    stat: list | None
    version: str

    @classmethod
    def of(cls, path, name, outdir, views, settings) -> "Unit":
        """The unit of the mesh file ``path``, as it is now."""
        from .. import __version__

        try:
            st = Path(path).stat()
            stat = [st.st_size, st.st_mtime_ns]
        except OSError:
            stat = None
        return cls(str(path), name, str(outdir), views, settings, stat, __version__)

    @property
    def folder(self) -> Path:
        return Path(self.outdir) / self.name


@dataclass(kw_only=True)
class Entry:
    """The manifest entry of a unit (a line of ``index.jsonl``, as
    ``as_dict`` gives it); the fields are in the order of the line."""

    path: str
    name: str
    status: str = "ok"
    error: str | None = None
    views: int
    views_done: int = 0
    views_drawn: int = 0
    views_skipped: int = 0
    faces: int | None = None
    outputs: list = field(default_factory=list)
    seconds: dict = field(default_factory=lambda: {"load": 0.0, "views": 0.0, "total": 0.0})
    finished: str | None = None

    @classmethod
    def of(cls, unit: Unit) -> "Entry":
        """The entry of a unit that has done nothing yet."""
        return cls(path=unit.path, name=unit.name, views=len(unit.views))

    def finish(self, errors=(), started=None) -> "Entry":
        """Close the entry: failed if there are ``errors`` (the first three
        said), the total time since ``started`` (``perf_counter``), and the
        time it finished."""
        if errors:
            self.status = "failed"
            self.error = "; ".join(errors[:3]) + (f"; and {len(errors) - 3} more" if len(errors) > 3 else "")
        if started is not None:
            self.seconds["total"] = time.perf_counter() - started
        self.finished = datetime.now(timezone.utc).isoformat(timespec="seconds")
        return self

    def as_dict(self) -> dict:
        return asdict(self)


def error_message(exc: BaseException) -> str:
    """An exception as the manifest says it: a linegeo error's own message,
    an OS error's reason and file, else the type and the text."""
    if isinstance(exc, LinegeoError):
        return str(exc)
    if isinstance(exc, OSError) and exc.strerror:
        return f"{exc.strerror}: {exc.filename}" if exc.filename else exc.strerror
    return f"{type(exc).__name__}: {exc}"


def _view_key(unit, k) -> str:
    """What view ``k`` of a unit depends on: the mesh file (path, size,
    mtime), the camera and the drawing settings."""
    s = unit.settings
    key = {"mesh": unit.path, "stat": unit.stat, "camera": unit.views[k],
           "lines": None if s["lines"] is None else sorted(s["lines"]), "crease_angle": s["crease_angle"],
           "smooth": s["smooth"], "hidden": s["hidden"], "join": s["join"], "size": s["size"], "fov": s["fov"],
           "up": s.get("up"), "version": unit.version}
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()


def _view_files(folder: Path, k: int, formats) -> list[Path]:
    return [folder / f"view_{k}.{ext}" for ext in formats]


def _draw_view(model, k, unit: Unit, load_seconds):
    """Draw view ``k`` and write its files (all or none)."""
    from .. import draw
    from ..svg import svg_document, svg_to_png

    s = unit.settings
    camera, look = view_camera(unit.views[k], model, s)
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
            "mesh": unit.path, "name": unit.name, "view": k,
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
    write_all([(unit.folder / f"view_{k}.{f}", writers[f]) for f in order])
    return sum(v for name, v in timings.items() if name != "load")


def plan(unit: Unit):
    """The unit's state record, the key of each view, and which views are
    complete (key recorded and every asked file present)."""
    n = len(unit.views)
    state = read_state(unit.folder, unit.path)
    keys = [_view_key(unit, k) for k in range(n)]
    done = [state["views"].get(str(k)) == keys[k]
            and all(p.is_file() for p in _view_files(unit.folder, k, unit.settings["formats"])) for k in range(n)]
    return state, keys, done


def draw_mesh(unit: Unit) -> Entry:
    """Run one work unit: load the mesh once, draw the views that are not
    complete yet, and return its manifest entry.  Never raises for a bad
    mesh or view: the entry says ``"failed"`` and why."""
    from .. import load

    t0 = time.perf_counter()
    folder, n = unit.folder, len(unit.views)
    entry = Entry.of(unit)
    sweep_temps(folder)
    state, keys, done = plan(unit)
    entry.views_skipped = sum(done)
    entry.faces = state.get("faces")
    errors = []
    if not all(done):
        t = time.perf_counter()
        try:
            model = load(unit.path, up=unit.settings.get("up"))
        except Exception as exc:
            model = None
            errors.append(error_message(exc))
        entry.seconds["load"] = time.perf_counter() - t
        if model is not None:
            entry.faces = state["faces"] = int(len(model.faces))
            for k in range(n):
                if done[k]:
                    continue
                try:
                    entry.seconds["views"] += _draw_view(model, k, unit, entry.seconds["load"])
                except Exception as exc:
                    errors.append(f"view {k}: {error_message(exc)}")
                    continue
                done[k] = True
                entry.views_drawn += 1
                state["views"][str(k)] = keys[k]
                write_state(folder, state)
    entry.views_done = sum(done)
    entry.outputs = [f"{unit.name}/{p.name}" for k in range(n) if done[k]
                     for p in _view_files(folder, k, unit.settings["formats"])]
    return entry.finish(errors, started=t0)


def failed(unit: Unit, message: str) -> Entry:
    """The manifest entry of a unit that did not run to its end."""
    return Entry.of(unit).finish([message])
