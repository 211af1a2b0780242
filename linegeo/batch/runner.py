"""``run``: a whole batch, from its arguments to its manifest."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

from ..camera import Camera
from ..files import sweep_temps
from .errors import BatchError
from .executors import dask_client, import_dask, run_dask, run_pool, run_serial
from .inputs import find_meshes, output_names
from .lock import OutputLock
from .manifest import MANIFEST, read_manifest, write_manifest
from .unit import Unit, plan
from .views import check_number, check_size, fibonacci_directions, read_cameras

#: output formats, per view
FORMATS = ("svg", "png", "npz", "json")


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
        self.views_done += entry.views_done
        self.drawn += entry.views_drawn
        self.failed += entry.status != "ok"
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


def _cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:
        return os.cpu_count() or 1


def _settings(lines, crease_angle, smooth, hidden, size, fov, formats, join, up=None):
    """The run's drawing settings and formats, checked (by the library's
    own checks where it has them) and normalised."""
    from ..drawing import check_kinds as check_lines  # draw()'s own check: known kinds, at least one
    from ..features import check_crease_angle
    from ..svg import HIDDEN_MODES

    if isinstance(lines, str):
        lines = [s.strip() for s in lines.split(",") if s.strip()]
    if lines is not None:  # None: each mesh's default (``drawing.default_kinds``)
        lines = [str(k).strip().lower() for k in lines]
        check_lines(lines)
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
        join = check_number(join, "join")
        if join < 0:
            raise BatchError(f"join must be a distance in pixels >= 0, got {join!r}")
    size = check_size(size)  # whole pixels: the library would round
    lens = Camera.from_options(eye=(0, 0, 0), target=(0, 1, 0), fov=fov, size=size)  # the library's fov check
    if up is not None:
        from ..axes import up_vector

        up = up_vector(up).tolist()  # (JSON: the settings travel to the workers and into the manifest)
    return {"lines": lines, "crease_angle": float(crease_angle), "smooth": bool(smooth), "hidden": hidden,
            "size": size, "fov": lens.fov, "formats": formats, "join": join, "up": up}


def run(inputs, outdir, views=3, cameras=None, lines=None,
        crease_angle=30.0, smooth=False, hidden="omit", size=(800, 600), fov=35.0, formats=("svg", "json"),
        workers=None, scheduler=None, progress=None, join=None, up=None) -> dict:
    """Draw every mesh of ``inputs`` from several views into ``outdir``.

    Parameters
    ----------
    inputs : str, Path or iterable of them
        Mesh files, folders (searched recursively) and glob patterns; see
        ``find_meshes``.
    outdir : str or Path
        Output folder (created); see the ``linegeo.batch`` docstring for its
        layout.
    views : int
        Cameras spread evenly on a sphere around each mesh
        (``fibonacci_directions``), each framing it as ``Camera.frame``
        does.  Ignored when ``cameras`` is given.
    cameras : path or list of dict, optional
        Explicit cameras, the same for every mesh (see ``read_cameras``).
    lines, crease_angle, smooth, hidden, join
        As for ``linegeo.draw`` and ``svg_document`` (and ``linegeo draw``);
        ``lines=None`` draws each mesh's default kinds.
    up : axis name or three numbers, optional
        Every mesh's up axis (default: each file format's; ``load``).  The
        views' "above" and "front" are the up axis's.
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
    LinegeoError
        Bad arguments (a ``BatchError``, or the error the library raises
        for the value: ``CameraError`` for ``fov``...), missing inputs, Dask
        asked for but not installed, an unreachable scheduler, or another
        run writing to ``outdir``.  A mesh that cannot be drawn does not
        raise: its entry is failed.
    """
    t0 = time.perf_counter()
    settings = _settings(lines, crease_angle, smooth, hidden, size, fov, formats, join, up)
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
        import_dask()  # fail now, not after finding the inputs
    outdir = Path(outdir).absolute()
    if outdir.exists() and not outdir.is_dir():
        raise BatchError(f"output folder {outdir} is a file")
    paths = find_meshes(inputs, exclude=outdir)
    units = [Unit.of(p, name, outdir, specs, settings) for p, name in zip(paths, output_names(paths))]
    # Meshes whose views are all done get their entry here (nothing is
    # loaded); the others go to the workers, biggest first.
    ready, todo = [], []
    for u in sorted(units, key=lambda u: -(u.stat or [0])[0]):
        (ready if all(plan(u)[2]) else todo).append(u)

    closing = []
    try:
        if scheduler is not None:
            executor = f"dask {scheduler}" + (f" ({workers} workers)" if scheduler == "local" else "")
            if todo:  # connect before writing anything: an unreachable scheduler leaves no trace
                client, close = dask_client(scheduler, workers)
                closing.append(close)
            work = lambda: run_dask(todo, client)  # noqa: E731
        elif workers == 0:
            executor, work = "this process", lambda: run_serial(todo)
        else:
            width = max(1, min(workers, len(todo)))
            executor = f"pool of {width} process{'es' if width > 1 else ''}"
            work = lambda: run_pool(todo, workers)  # noqa: E731

        def all_jobs():
            yield from run_serial(ready)
            if todo:
                yield from work()

        outdir.mkdir(parents=True, exist_ok=True)
        with OutputLock(outdir):
            jobs = all_jobs()
            bar = _Progress(len(units), len(units) * len(specs),
                            enabled=sys.stderr.isatty() if progress is None else progress is True)
            previous = read_manifest(outdir)
            entries = {}
            try:
                for entry in jobs:
                    bar.update(entry)
                    entries[entry.path] = entry.as_dict()
                    if callable(progress):
                        progress(entries[entry.path])
            except BaseException:
                jobs.close()  # stop the workers first, then clear what they left
                for close in closing:
                    close()
                closing.clear()
                if scheduler is None or scheduler == "local":
                    for u in todo:
                        sweep_temps(u.folder)
                raise
            finally:
                bar.close()
                write_manifest(outdir, {**previous, **entries})
    finally:
        for close in closing:
            close()

    mine = [entries[u.path] for u in units]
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
