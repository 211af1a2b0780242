"""Intersection lines: where the surfaces of two parts cross (objects, and
the connected components of one object; with ``self_intersections`` also
where one component crosses itself), as Line Art's intersection lines.  They do not depend on the view: the crossing
segments are found once per model (``linegeo.intersections``); each lies
on two faces, which its rays do not count."""

from __future__ import annotations

import numpy as np

from ..intersections import crossings
from ..lines import Kind
from .base import LineSource, Segments, View


class IntersectionLines(LineSource):
    kinds = frozenset({Kind.INTERSECTION})

    def segments(self, view: View) -> Segments | None:
        found = crossings(view.model, view.self_intersections)
        if not len(found):
            return None
        # Where the curve crosses a contour edge of the view it passes from
        # a face turned towards the eye to one turned away: its visibility
        # may change there, with no crossing in the image to cut it.
        contour = np.zeros(len(view.model.topology.edges) + 1, bool)
        contour[view.contour] = True
        cut = contour[found.edges]  # (-1: the last, never a contour)
        if found.on_edges is not None and len(found.on_edges):
            # a point on an edge of both surfaces: either may be the contour
            on = contour[found.on_edges[:, 1]]
            cut[found.on_edges[on, 0]] = True
        return Segments(found.points, found.pairs, np.full(len(found), int(Kind.INTERSECTION), np.int8),
                        found.faces, cut=cut)
