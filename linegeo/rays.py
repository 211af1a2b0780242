"""Counting the surfaces between points and the eye, with Embree.

``occluder_count`` is the one ray query linegeo makes: for each point, how
many faces a segment from the point to the eye crosses, not counting the
faces the point lies on.  That number is the quantitative invisibility (QI)
of the point.  The Embree scene is built once per model and cached on it;
the counting happens inside one Embree traversal per ray (``_ext/rays.c``,
on the Embree 4 library that embreex ships).
"""

from __future__ import annotations

import fnmatch
import functools
import glob
import threading
from pathlib import Path

import numpy as np

from . import _rays
from .camera import Camera
from .contours import facing_values, two_faces_everywhere
from .errors import LinegeoError
from .model import Model

#: hits closer together than this along a ray (a fraction of the model
#: scale) are one surface: a ray through an edge meets both of its faces
STEP = 1e-6
#: faces whose plane passes this close to a point (a fraction of the model
#: scale, about float32's resolution) go through it and do not hide it: a
#: coincident copy of the line's own faces, hit anywhere along a grazing ray
TOUCH = 1e-7
#: the near plane, as a fraction of the model scale: points nearer the eye
#: count as behind it, lines are cut where they pass it (``visibility``), and
#: the G-buffer's near plane is no nearer (``screen``).  The one definition.
NEAR_PLANE = 1e-3
#: a ray gives up after this many hits (QI saturates here)
MAX_HITS = 64
#: hits on faces whose normal is this close to perpendicular to the ray
#: (|cos| below it) do not count: the face is seen edge-on
GRAZE = 1e-6
#: Embree BVH build quality (0 low, 1 medium; 2, high, makes spatial splits,
#: which can report a face twice) and watertight ray tests, as chosen by
#: benchmarks/bench_rays.py on the noisy mesh: a low-quality build takes two
#: thirds of the time of a medium one (0.19 s against 0.28 s) while its
#: rays are 10-20 % slower, too few of them to win that back; watertight
#: tests cost a fifth more and changed 4 counts of 273k
QUALITY = 0
ROBUST = False


#: the Embree 4 library's file name in embreex's wheels, as each platform's
#: repair tool lays it out: auditwheel (Linux) as
#: embreex.libs/libembree4-<hash>.so.4, delocate (macOS) as
#: embreex/.dylibs/libembree4.4.dylib, delvewheel (Windows) as
#: embreex.libs/embree4.dll (or embree4-<hash>.dll, mangled)
_EMBREE_NAMES = ("libembree4*.so*", "libembree4*.dylib", "embree4*.dll")
#: the folders those tools put it in, beside or inside the package
_EMBREE_DIRS = ("embreex.libs", "embreex/.dylibs", "embreex")


def _embreex_version() -> str:
    from importlib import metadata

    try:
        return metadata.version("embreex")
    except metadata.PackageNotFoundError:
        return "?"


def _is_embree4(name: str) -> bool:
    return any(fnmatch.fnmatch(name, pattern) for pattern in _EMBREE_NAMES)


@functools.lru_cache(maxsize=None)
def _library() -> str:
    """Path of the Embree 4 library that the installed embreex ships.

    Found from the package's own record of its files (importlib.metadata),
    else in the folders beside the package where the wheel repair tools put
    it, else as a system library (``ctypes.util.find_library``: a
    conda or Homebrew Embree 4).  embreex is not imported (nothing of its
    own is needed, and on Windows rays.c searches the DLL's folder for its
    dependencies)."""
    from importlib import metadata, util

    try:
        spec = util.find_spec("embreex")
    except (ImportError, ValueError):
        spec = None
    version = _embreex_version()
    if spec is None or not spec.submodule_search_locations:
        hint = "pip install 'embreex>=4.4'"
    else:
        hint = "pip install --force-reinstall 'embreex>=4.4'"
    looked = []
    try:
        files = metadata.files("embreex") or []
    except metadata.PackageNotFoundError:
        files = []
    found = sorted(p for p in (str(f.locate()) for f in files if _is_embree4(f.name)) if Path(p).is_file())
    if files:
        looked.append("its installed files")
    if not found and spec is not None and spec.submodule_search_locations:
        site = Path(next(iter(spec.submodule_search_locations))).resolve().parent
        for folder in _EMBREE_DIRS:
            looked.append(str(site / folder))
            for pattern in _EMBREE_NAMES:
                found += sorted(p for p in glob.glob(str(site / folder / pattern)) if Path(p).is_file())
    if found:
        return found[0]
    import ctypes.util  # (slow to import: only on this fallback)

    name = ctypes.util.find_library("embree4")
    if name is not None:
        return name
    looked.append("the system libraries")
    if spec is None:
        raise LinegeoError(f"Embree 4 not found: embreex is not installed ({hint})")
    raise LinegeoError(f"Embree 4 library not found in embreex {version} (looked in {', '.join(looked)}): "
                       f"linegeo needs embreex>=4.4, whose wheels ship it ({hint})")


def _load() -> None:
    """Open the Embree library (once per process) or say which one failed."""
    path = _library()
    try:
        _rays.load(path)
    except OSError as exc:
        raise LinegeoError(f"cannot open Embree 4 from embreex {_embreex_version()} ({path}): {exc}") from None


class EmbreeScene:
    """Embree scene of a model (or of some of its faces, ``faces``), in
    coordinates centred and scaled to the unit box so float32 keeps the
    precision the model has.  Hits report model face ids either way."""

    def __init__(self, model: Model, quality: int = None, robust: bool = None, faces=None):
        _load()
        quality = QUALITY if quality is None else int(quality)
        robust = ROBUST if robust is None else bool(robust)
        V = model.vertices
        self.centre = 0.5 * (model.bounds[0] + model.bounds[1])
        self.scale = 1.0 / model.scale
        F = model.faces
        if faces is not None:
            faces = np.ascontiguousarray(faces, np.int64)
            F = np.take(F, faces, axis=0)
        self.handle = _rays.scene(np.ascontiguousarray(V, np.float64), np.ascontiguousarray(F, np.int64), faces,
                                  *map(float, self.centre), float(self.scale), quality, int(robust))

    def count(self, points, exclude, near, limit: int, camera, near_depth: float = 0.0) -> np.ndarray:
        """Faces crossed by the ray from each point to ``camera``'s eye (the
        rays to the eye, made in C); points not deeper than
        ``near_depth`` get ``limit`` (model units in, QI out; see
        ``occluder_count``)."""
        R = len(points)
        qi = np.zeros(R, np.int64)
        if R:
            cam = np.concatenate([camera.eye, camera.forward, [near_depth]]).astype(np.float64)
            _rays.occluders(self.handle, np.ascontiguousarray(points, np.float64),
                            np.ascontiguousarray(exclude, np.int64), exclude.shape[1],
                            None if near is None else np.ascontiguousarray(near, np.float64), cam,
                            bool(camera.perspective), *map(float, self.centre), float(self.scale), int(limit), STEP,
                            TOUCH, GRAZE, qi)
        return qi


class SceneJob:
    """An ``EmbreeScene`` built on a background thread.

    The build releases the GIL (``_rays.scene``), so ``draw`` starts it
    first and finds the lines and their image crossings meanwhile;
    ``result()`` waits for it (and raises what the build raised).
    """

    def __init__(self, model: Model, faces=None):
        self._box = {}

        def run():
            try:
                self._box["scene"] = EmbreeScene(model, faces=faces)
            except BaseException as exc:  # handed to the caller of result()
                self._box["error"] = exc

        self._thread = threading.Thread(target=run, name="linegeo-embree", daemon=True)
        self._thread.start()

    def result(self) -> EmbreeScene:
        self._thread.join()
        if "error" in self._box:
            raise self._box["error"]
        return self._box["scene"]


def build_scene(model: Model) -> None:
    """Start building the model's Embree scene (``SceneJob``), cached on the
    model; nothing when it exists or is being built."""
    if model.cache.embree is None:
        model.cache.embree = SceneJob(model)


def scene_of(model: Model) -> EmbreeScene:
    """The model's Embree scene of all its faces, built once and cached."""
    build_scene(model)
    try:
        return model.cache.embree.result()
    except BaseException:
        model.cache.embree = None
        raise


def exit_faces(model: Model, camera: Camera, toward=None):
    """The faces a ray towards the eye can leave a solid through, when those
    are all that visible-or-hidden needs; else None.

    On a closed mesh wound outwards (every edge has two faces and the
    winding is consistent: ``load`` then turns each component outwards), a
    ray from the surface to an eye outside the model's box that meets any
    face also leaves a solid through a face turned towards the eye: the
    winding number it carries changes by one at each face and must end at
    0.  So a point is hidden exactly when such a face is in the way, and a
    scene of those faces (a third to a half of them) builds in half the
    time.  Faces within the edge-on tolerance count as turned towards the
    eye; ``toward``, the ``(m,) bool`` of those faces from the view's
    contour pass (``contours.contour_ids``), saves computing them again.
    """
    if not (model.report.orientable and two_faces_everywhere(model)):
        return None
    lo, hi = model.bounds
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    margin = NEAR_PLANE * model.scale
    if camera.perspective:
        if np.all(camera.eye > lo - margin) and np.all(camera.eye < hi + margin):
            return None  # the eye may be inside a solid
    elif not np.all((corners - camera.eye) @ camera.forward > margin):
        return None  # the eye plane may cut a solid
    if toward is None:
        value, tol = facing_values(model, camera)
        toward = value > -tol
    return np.flatnonzero(toward)


def occluder_count(model: Model, camera: Camera, points: np.ndarray, exclude: np.ndarray,
                   min_dist=None, limit: int = MAX_HITS, scene=None) -> np.ndarray:
    """Quantitative invisibility of points.

    Parameters
    ----------
    points : (R, 3) float64
        Points on the model's lines.
    exclude : (R, k) int64
        Faces not to count for each point (the faces the point lies on, so
        that the grazing ray of a contour does not hit its own faces); -1
        pads.
    min_dist : (R,) float, optional
        Hits closer than this to the point are not counted either.  Smooth
        contours lie inside faces that may be back-facing, and a ray from
        there meets the mesh again within a face or two; mesh edges need 0.
    limit : int
        Stop counting at this many faces (1: visible or not, the cheapest).
    scene : EmbreeScene or SceneJob, optional
        The faces to count; default the model's scene of all of them.  A
        scene of ``exit_faces`` answers ``limit=1`` only.

    Returns
    -------
    (R,) int64
        Faces crossed between each point and the eye, ``limit`` at most.
        Points behind the eye (or its plane, for an orthographic camera) get
        ``limit``: they are not seen at all.
    """
    points = np.asarray(points, dtype=np.float64)
    R = len(points)
    if R == 0:
        return np.zeros(0, np.int64)
    exclude = np.asarray(exclude, dtype=np.int64).reshape(R, -1)
    limit = int(max(1, min(limit, MAX_HITS)))
    near = None if min_dist is None else np.broadcast_to(np.asarray(min_dist, np.float64), (R,))
    scene = scene_of(model) if scene is None else scene
    if isinstance(scene, SceneJob):
        scene = scene.result()
    # The rays to the eye and the behind-the-eye test are made per ray in C.
    return scene.count(points, exclude, near, limit, camera, NEAR_PLANE * model.scale)
