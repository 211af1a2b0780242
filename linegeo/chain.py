"""``chain()``: join edges or segments end to end into ``Polylines``."""

from __future__ import annotations

import numpy as np

from . import _kernels
from .errors import LinegeoError
from .lines import Edges, Polylines


def chain(edges, points=None, kinds=None, first=None) -> Polylines:
    """Chain edges into maximal polylines.

    A chain passes through a point only where exactly two edges meet and
    they have the same kind; it breaks at every other point (ends,
    junctions, kind changes).  A cycle of pass-through points is one closed
    polyline, listed once, its first point not repeated.

    Parameters
    ----------
    edges : Edges or (K, 2) int array
        An ``Edges`` record, or point-id pairs into ``points``.
    points : (P, 3) float array, optional
        Required when ``edges`` is an array.
    kinds : (K,) int array, optional
        Kind code per pair (default all 0) when ``edges`` is an array.
    first : int, optional
        A kind code whose chains come first (the same chains; by default
        they follow the points).

    Returns
    -------
    Polylines
        ``point_ids`` are the ids of the chained points (vertex ids for
        ``Edges``), ``edge_index`` the row of ``edges`` of each segment.
    """
    if isinstance(edges, Edges):
        pairs, points, kinds = edges.pairs, edges.vertices, edges.kinds
    else:
        if points is None:
            raise LinegeoError("chain(pairs) needs the points the pairs index")
        pairs = np.asarray(edges)
        if pairs.size == 0:
            pairs = pairs.reshape(0, 2)
        if pairs.ndim != 2 or pairs.shape[1] != 2:
            raise LinegeoError(f"pairs must have shape (K, 2), got {pairs.shape}")
        kinds = np.zeros(len(pairs), np.int8) if kinds is None else np.asarray(kinds)
        if len(kinds) != len(pairs):
            raise LinegeoError("kinds must have one entry per pair")
    points = np.asarray(points, dtype=np.float64)
    pairs = np.asarray(pairs)
    if len(pairs):
        if not np.issubdtype(pairs.dtype, np.integer):
            raise LinegeoError("pairs must be integer point ids")
        if pairs.min() < 0 or pairs.max() >= len(points):
            raise LinegeoError(f"pairs index points out of range (there are {len(points)} points)")
        loops = pairs[:, 0] == pairs[:, 1]
        if loops.any():
            raise LinegeoError(f"{int(loops.sum())} segments join a point to itself (first: row {int(np.flatnonzero(loops)[0])})")
    pts, po, segs, so, closed = _kernels.chain_segments(pairs, kinds, len(points),
                                                        -1 if first is None else int(first))
    line_kinds = np.asarray(kinds)[segs[so[:-1]]] if len(so) > 1 else np.zeros(0, np.int8)
    return Polylines(
        points=np.take(points, pts, axis=0),  # (take: a third of the time of points[pts])
        offsets=po,
        kinds=line_kinds.astype(np.int8),
        closed=closed,
        point_ids=pts,
        edge_index=segs,
    )
