"""Object-space lines for the viewer: ``linegeo.draw`` for a camera, cached,
and its segments as instance records for the quad shader.

The quads are built from ``Drawing.pixels`` (not re-projected), so the
lines on screen are the SVG's lines of ``linegeo draw`` for the same camera.
"""

from __future__ import annotations

import threading
from collections import OrderedDict

import numpy as np

import linegeo
from linegeo import Camera, Drawing

#: one record per drawn segment: end points in pixels (top-left origin),
#: arc length at the start (for dashes), kind code, hidden flag
SEGMENT_DTYPE = np.dtype([("a", "f4", 2), ("b", "f4", 2), ("s", "f4"), ("kind", "i4"), ("hidden", "i4")])


def camera_key(camera: Camera) -> tuple:
    """A hashable identity of a camera's view (equal views, equal keys)."""
    return (camera.eye.tobytes(), camera.rotation.tobytes(), camera.fov, camera.ortho_height,
            camera.width, camera.height)


def segment_records(drawing: Drawing, hidden: bool = False) -> np.ndarray:
    """The visible pieces' segments (and the hidden ones' if ``hidden``) of
    ``drawing`` as ``SEGMENT_DTYPE`` records; segments with an end behind
    the eye (no pixel) are left out."""
    d = drawing if hidden else drawing.select(drawing.visible)
    if len(d) == 0:
        return np.zeros(0, SEGMENT_DTYPE)
    seg, piece = d.polylines().segments()
    a, b = d.pixels[seg[:, 0]], d.pixels[seg[:, 1]]
    length = np.linalg.norm(b - a, axis=1)
    # arc length from the start of each piece: dashes run on along a piece
    cum = np.concatenate([[0.0], np.cumsum(np.nan_to_num(length))])
    first = np.searchsorted(piece, np.arange(len(d)))  # first segment of each piece (pieces are sorted)
    start = cum[:-1] - cum[first][piece]
    ok = np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1)
    rec = np.zeros(int(ok.sum()), SEGMENT_DTYPE)
    rec["a"], rec["b"] = a[ok], b[ok]
    rec["s"] = start[ok]
    rec["kind"] = d.kinds[piece[ok]]
    rec["hidden"] = ~d.visible[piece[ok]]
    return rec


class LineCache:
    """``linegeo.draw`` results by camera, the few most recent ones.

    Thread-safe: the window computes drawings on a worker thread while it
    renders, and the renderer picks up whatever is ready.
    """

    def __init__(self, model, kinds, crease_angle: float = 30.0, size: int = 8):
        self.model, self.kinds, self.crease_angle, self.size = model, tuple(kinds), float(crease_angle), size
        self._items: OrderedDict = OrderedDict()
        self._lock = threading.Lock()

    def configure(self, kinds, crease_angle, model=None) -> None:
        """New line kinds, crease angle or model (a posed one): forget the
        drawings made before."""
        kinds, crease_angle = tuple(kinds), float(crease_angle)
        model = self.model if model is None else model
        with self._lock:
            if (kinds, crease_angle) != (self.kinds, self.crease_angle) or model is not self.model:
                self.kinds, self.crease_angle, self.model = kinds, crease_angle, model
                self._items.clear()

    def get(self, camera: Camera) -> Drawing | None:
        """The drawing for ``camera`` if it was computed, else None."""
        with self._lock:
            key = (camera_key(camera), self.kinds, self.crease_angle)
            d = self._items.get(key)
            if d is not None:
                self._items.move_to_end(key)
            return d

    def compute(self, camera: Camera) -> Drawing:
        """The drawing for ``camera``, computed now if it is not cached."""
        d = self.get(camera)
        if d is not None:
            return d
        kinds, angle, model = self.kinds, self.crease_angle, self.model
        d = linegeo.draw(model, camera, lines=kinds, crease_angle=angle)
        with self._lock:
            if (kinds, angle) == (self.kinds, self.crease_angle) and model is self.model:
                self._items[(camera_key(camera), kinds, angle)] = d
                while len(self._items) > self.size:
                    self._items.popitem(last=False)
        return d


#: one record per live segment: 3D end points (world), kind code
LIVE_DTYPE = np.dtype([("a", "f4", 3), ("b", "f4", 3), ("kind", "i4")])

class LiveLines:
    """Object-space lines made every frame, for while the camera (or the
    light) moves: the static lines of the model once, and per frame the
    mesh contours of the view (``linegeo.silhouette_edges``, a few ms on a
    large mesh), the view's suggestive contours and apparent ridges when
    asked, and the isophotes and the terminator of the frame's light at the
    toon thresholds.  Visibility is left to the GPU: a depth test against
    the model's depth buffer, with a small offset (``lines3d.vert.glsl``).
    The exact ``linegeo.draw`` result replaces them once the camera rests.
    """

    def __init__(self, model, kinds, crease_angle: float = 30.0):
        self.model = model
        self.configure(kinds, crease_angle)

    def configure(self, kinds, crease_angle) -> None:
        kinds, crease_angle = tuple(kinds), float(crease_angle)
        if getattr(self, "_key", None) == (kinds, crease_angle):
            return
        self._key = (kinds, crease_angle)
        self.kinds, self.crease_angle = kinds, crease_angle
        self._static = None  # (made on the first frame that draws them)

    def _static_records(self) -> np.ndarray:
        from linegeo.intersections import crossings
        from linegeo.lines import Kind, kind_code

        m, parts = self.model, []
        wanted = {kind_code(k) for k in self.kinds}
        edges = linegeo.feature_edges(m, self.crease_angle)
        mine = np.isin(edges.kinds, [int(k) for k in wanted if k in (Kind.BOUNDARY, Kind.CREASE, Kind.MATERIAL,
                                                                       Kind.NONMANIFOLD)])
        parts.append(_records(m.vertices, edges.pairs[mine], edges.kinds[mine]))
        if Kind.INTERSECTION in wanted:
            c = crossings(m)
            parts.append(_records(c.points, c.pairs, int(Kind.INTERSECTION)))
        if Kind.RIDGE in wanted or Kind.VALLEY in wanted:
            r = linegeo.ridges_valleys(m)
            r = r.select(np.isin(r.kinds, [int(k) for k in wanted]))
            parts.append(_records(r.points, r.pairs, r.kinds))
        return np.concatenate(parts)

    def records(self, camera: Camera, light=None) -> np.ndarray:
        """The frame's segments: the static ones and the view's (and the
        light's, when isophotes or the terminator are asked)."""
        from linegeo.lights import TOON_THRESHOLDS

        if self._static is None:
            self._static = self._static_records()
        m, parts = self.model, [self._static]
        if "silhouette" in self.kinds:
            sil = linegeo.silhouette_edges(m, camera, boundary=False)
            parts.append(_records(m.vertices, sil.pairs, sil.kinds))
        if "suggestive" in self.kinds:
            s = linegeo.suggestive_contours(m, camera)
            parts.append(_records(s.points, s.pairs, s.kinds))
        if "apparent-ridge" in self.kinds:
            s = linegeo.apparent_ridges(m, camera)
            parts.append(_records(s.points, s.pairs, s.kinds))
        levels = (TOON_THRESHOLDS if "isophote" in self.kinds else ()) + ((0.0,) if "terminator" in self.kinds
                                                                          else ())
        if levels and light is not None:
            iso = linegeo.isophotes(m, linegeo.Light.point(light), sorted(levels), crease_angle=self.crease_angle)
            parts.append(_records(iso.points, iso.pairs, iso.kinds))
        return np.concatenate(parts)


def _records(points, pairs, kinds) -> np.ndarray:
    """``LIVE_DTYPE`` records of the segments ``pairs`` of ``points``."""
    rec = np.zeros(len(pairs), LIVE_DTYPE)
    rec["a"], rec["b"], rec["kind"] = points[pairs[:, 0]], points[pairs[:, 1]], kinds
    return rec
