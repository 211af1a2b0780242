"""The lines on the surface as line sources: isophotes and the terminator
(``isophotes``), suggestive contours, ridges, valleys and apparent ridges
(``curvature_lines``).

Their segments cross faces, so a segment lies on its face and on the
faces across the edges its two ends lie on: its rays do not count those.
All of them are drawn on front-facing faces only (the rest would be
hidden: rtsc culls them too), except ridges and valleys, which are lines of
the shape and kept whole, with the QI of every piece.
"""

from __future__ import annotations

import numpy as np

from ..curvature_lines import apparent_ridges, ridges_valleys, suggestive_contours
from ..isophotes import isophotes
from ..lines import Kind, SurfaceLines
from .base import LineSource, Segments, View


def segments_of(view: View, lines: SurfaceLines, exclude=None) -> Segments | None:
    """``Segments`` of a ``SurfaceLines`` record, of the kinds asked
    (``exclude``: its ``surface_exclude``, where made already)."""
    wanted = np.isin(lines.kinds, [int(k) for k in view.kinds])
    if not wanted.all():
        lines = lines.select(wanted)
        exclude = None if exclude is None else exclude[wanted]
    if not len(lines):
        return None
    if exclude is None:
        exclude = surface_exclude(view.model, lines)
    return Segments(lines.points, lines.pairs, lines.kinds, exclude, cut=_occluding_points(view, lines.point_edges),
                    strength=lines.strength, bands=lines.bands)


def _occluding_points(view: View, point_edges) -> np.ndarray:
    """The points on occluding contour or boundary edges: a line that
    crosses one (from a face turned to the eye to one turned away) changes
    visibility there, at its point on the edge, not at a crossing in the
    image."""
    return view.occluding[point_edges]  # (-1, a point inside a face: the last, False)


def surface_exclude(model, lines: SurfaceLines) -> np.ndarray:
    """``(S, 4)``: the faces each segment's rays do not count: its face and
    the faces across the edges its two ends lie on."""
    ef = model.topology.edge_faces[np.maximum(lines.point_edges, 0)]  # (P, 2)
    own = lines.point_edges < 0
    ends = ef[lines.pairs]  # (S, 2 ends, 2 faces)
    lone = own[lines.pairs]  # an end inside the face: only the face itself
    ends[lone] = np.column_stack([np.repeat(lines.faces, 2).reshape(-1, 2)[lone], np.full(lone.sum(), -1)])
    return ends.reshape(len(lines), 4)


class Isophotes(LineSource):
    """Isophotes do not depend on the view (the light is the scene's): they
    are made once per light and levels over every face, kept on the model,
    and each view takes those on its front faces."""

    kinds = frozenset({Kind.ISOPHOTE, Kind.TERMINATOR})

    def segments(self, view: View) -> Segments | None:
        levels = set(view.surface.levels) if Kind.ISOPHOTE in view.kinds else set()
        if Kind.TERMINATOR in view.kinds:
            levels.add(0.0)
        light, model = view.surface.light, view.model
        key = (light.key, tuple(sorted(levels)), view.crease_angle)
        found = model.cache.isophotes.get(key)
        if found is None:
            lines = isophotes(model, light, sorted(levels), crease_angle=view.crease_angle)
            found = model.cache.isophotes[key] = (lines, surface_exclude(model, lines))
        lines, exclude = found  # (of exactly the kinds asked: the levels came from them)
        front = np.flatnonzero(view.front[lines.faces])
        if not len(front):
            return None
        return Segments(lines.points, lines.pairs[front], lines.kinds[front], exclude[front],
                        cut=_occluding_points(view, lines.point_edges), strength=lines.strength[front],
                        bands=lines.bands[front])


class CurvatureLines(LineSource):
    kinds = frozenset({Kind.SUGGESTIVE, Kind.RIDGE, Kind.VALLEY, Kind.APPARENT_RIDGE})

    def segments(self, view: View) -> Segments | None:
        o, model, camera = view.surface, view.model, view.camera
        found = []
        if Kind.SUGGESTIVE in view.kinds:
            found.append(suggestive_contours(model, camera, o.thresholds["suggestive"], o.curvature_smooth,
                                             faces=view.front))
        if Kind.RIDGE in view.kinds or Kind.VALLEY in view.kinds:
            found.append(_ridges(model, o))
        if Kind.APPARENT_RIDGE in view.kinds:
            found.append(apparent_ridges(model, camera, o.thresholds["apparent-ridge"], o.curvature_smooth,
                                         faces=view.front))
        return segments_of(view, SurfaceLines.join(found))


def _ridges(model, o) -> SurfaceLines:
    """Ridges and valleys, each with its own threshold (view-independent:
    kept on the model per threshold and smoothing)."""
    key = (o.thresholds["ridge"], o.thresholds["valley"], o.curvature_smooth)
    found = model.cache.ridges.get(key)
    if found is None:
        r = ridges_valleys(model, o.thresholds["ridge"], o.curvature_smooth)
        if o.thresholds["valley"] != o.thresholds["ridge"]:
            v = ridges_valleys(model, o.thresholds["valley"], o.curvature_smooth)
            r = SurfaceLines.join([r.select(r.kinds == Kind.RIDGE), v.select(v.kinds == Kind.VALLEY)])
        found = model.cache.ridges[key] = r
    return found
