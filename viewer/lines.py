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

    def configure(self, kinds, crease_angle) -> None:
        """New line kinds or crease angle: forget the drawings made before."""
        kinds, crease_angle = tuple(kinds), float(crease_angle)
        with self._lock:
            if (kinds, crease_angle) != (self.kinds, self.crease_angle):
                self.kinds, self.crease_angle = kinds, crease_angle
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
        kinds, angle = self.kinds, self.crease_angle
        d = linegeo.draw(self.model, camera, lines=kinds, crease_angle=angle)
        with self._lock:
            if (kinds, angle) == (self.kinds, self.crease_angle):
                self._items[(camera_key(camera), kinds, angle)] = d
                while len(self._items) > self.size:
                    self._items.popitem(last=False)
        return d
