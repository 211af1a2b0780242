"""Intersection lines: where the surfaces of two objects cross (and, with
``self_intersections``, where one object crosses itself), as Line Art's
intersection lines.  They do not depend on the view: the crossing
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
        return Segments(found.points, found.pairs, np.full(len(found), int(Kind.INTERSECTION), np.int8),
                        found.faces, cut=np.zeros(len(found.points), bool))
