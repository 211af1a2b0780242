"""The line data model: kind codes, ``Edges`` and ``Polylines``.

Everything that linegeo extracts flows through these two records of plain
numpy arrays.  ``Edges`` are mesh edges as ``(K, 2)`` vertex ids with a kind
code each; ``Polylines`` are chains in CSR form: points ``(P, 3)`` and
offsets ``(L + 1,)`` so that line ``i`` is ``points[offsets[i]:offsets[i+1]]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from .errors import LinegeoError


class Kind(IntEnum):
    """Line kind codes.  Where an edge is several kinds at once, its single
    ``kind`` is the first of ``PRIORITY``; ``Edges.flags`` keeps all of them."""

    SILHOUETTE = 1
    BOUNDARY = 2
    CREASE = 3
    MATERIAL = 4
    NONMANIFOLD = 5
    INTERSECTION = 6  # where surfaces of two objects (or one object and itself) cross
    # lines inside the silhouette, on the surface (``curvature_lines``, ``isophotes``)
    SUGGESTIVE = 7  # suggestive contours (DeCarlo et al. 2003)
    RIDGE = 8  # ridges and valleys: extremes of the larger principal curvature (Ohtake et al. 2004)
    VALLEY = 9
    APPARENT_RIDGE = 10  # view-dependent curvature extremes (Judd et al. 2007)
    ISOPHOTE = 11  # boundaries of the toon bands: n . L at the band thresholds
    TERMINATOR = 12  # n . L = 0: where the light's side ends (Line Art's "light contour")

    @property
    def flag(self) -> int:
        return 1 << int(self)

    @property
    def label(self) -> str:
        return self.name.lower().replace("_", "-")


#: the kind an edge is drawn as when it is several kinds at once: a seam
#: between two materials is drawn as material even where it is also a crease
PRIORITY = (Kind.SILHOUETTE, Kind.BOUNDARY, Kind.NONMANIFOLD, Kind.MATERIAL, Kind.CREASE)


def kind_code(name) -> Kind:
    """``Kind`` from a code, a ``Kind`` or a name such as ``"crease"``."""
    if isinstance(name, str):
        try:
            return Kind[name.strip().upper().replace("-", "_")]
        except KeyError:
            valid = ", ".join(k.label for k in Kind)
            raise LinegeoError(f"unknown line kind {name!r}; expected one of {valid}") from None
    try:
        return Kind(int(name))
    except (TypeError, ValueError):
        raise LinegeoError(f"unknown line kind {name!r}") from None


def segment_counts(offsets, closed) -> np.ndarray:
    """Segments of each CSR line: its points less one, plus the closing
    segment of a closed line (never negative)."""
    return np.maximum(np.diff(offsets) - 1 + np.asarray(closed, np.int64), 0)


def segment_rows(offsets, closed) -> tuple[np.ndarray, np.ndarray]:
    """Every segment of CSR lines as point-index pairs ``(S, 2)``, line by
    line (a closed line's last segment joins its last point to its first),
    and the line of each ``(S,)``."""
    offsets = np.asarray(offsets)
    counts = np.diff(offsets)
    nseg = segment_counts(offsets, closed)
    line = np.repeat(np.arange(len(counts)), nseg)
    local = np.arange(nseg.sum()) - np.repeat(np.cumsum(nseg) - nseg, nseg)
    a = offsets[line] + local
    b = np.where(local + 1 < counts[line], a + 1, offsets[line])
    return np.column_stack([a, b]), line


def _lines_cells(offsets, closed):
    """VTK line cells ``[n, i0, i1, ...]`` for CSR polylines (closed repeat i0)."""
    counts = np.diff(offsets)
    ncell = counts + closed.astype(np.int64)
    starts = np.repeat(offsets[:-1], ncell)
    local = np.arange(ncell.sum()) - np.repeat(np.cumsum(ncell) - ncell, ncell)
    ids = starts + np.where(local < np.repeat(counts, ncell), local, 0)
    head = np.cumsum(ncell + 1) - ncell - 1
    cells = np.empty(ncell.sum() + len(ncell), np.int64)
    mask = np.ones(len(cells), bool)
    mask[head] = False
    cells[head] = ncell
    cells[mask] = ids
    return cells


@dataclass(frozen=True, eq=False)
class SurfaceLines:
    """Lines that run across faces, on the surface: the isophotes and the
    curvature lines (``isophotes``, ``curvature_lines``).

    Attributes
    ----------
    points : (P, 3) float64
    point_edges : (P,) int64
        The model edge each point lies on; -1 for a point inside a face (a
        ridge's centre, where a line was clipped).
    pairs : (S, 2) int64
        Point ids of each segment.
    faces : (S,) int64
        The face each segment crosses.
    kinds : (S,) int8
        ``Kind`` codes.
    strength : (S,) float64
        How strong the line is there, in the units of its kind's threshold
        (a suggestive contour's ``tan(theta) D_w kappa_r`` times the
        feature size squared, a ridge's ``|k1|`` times the feature size, an
        apparent ridge's view-dependent curvature squared times the feature
        size squared; 1 on isophotes): for fading, and for a higher
        threshold after the fact.
    bands : (S, 2) int8
        Isophotes: the toon band (``lights.TOON_THRESHOLDS``) on the darker
        and on the lighter side; -1 on other kinds.
    """

    points: np.ndarray
    point_edges: np.ndarray
    pairs: np.ndarray
    faces: np.ndarray
    kinds: np.ndarray
    strength: np.ndarray
    bands: np.ndarray

    def __len__(self) -> int:
        return len(self.pairs)

    def lengths(self) -> np.ndarray:
        p = self.points[self.pairs]
        return np.linalg.norm(p[:, 1] - p[:, 0], axis=1)

    def select(self, mask) -> "SurfaceLines":
        """The segments where ``mask`` holds (the points stay)."""
        mask = np.asarray(mask, bool)
        return SurfaceLines(self.points, self.point_edges, self.pairs[mask], self.faces[mask], self.kinds[mask],
                            self.strength[mask], self.bands[mask])

    @classmethod
    def empty(cls) -> "SurfaceLines":
        return cls(np.zeros((0, 3)), np.zeros(0, np.int64), np.zeros((0, 2), np.int64), np.zeros(0, np.int64),
                   np.zeros(0, np.int8), np.zeros(0), np.zeros((0, 2), np.int8))

    @classmethod
    def join(cls, parts) -> "SurfaceLines":
        """One record of several (their point ids renumbered)."""
        parts = [p for p in parts if p is not None]
        if not parts:
            return cls.empty()
        base = np.cumsum([0] + [len(p.points) for p in parts])[:-1]
        return cls(np.concatenate([p.points for p in parts]), np.concatenate([p.point_edges for p in parts]),
                   np.concatenate([p.pairs + b for p, b in zip(parts, base)]),
                   np.concatenate([p.faces for p in parts]), np.concatenate([p.kinds for p in parts]),
                   np.concatenate([p.strength for p in parts]), np.concatenate([p.bands for p in parts]))


@dataclass(frozen=True, eq=False)
class Edges:
    """Mesh edges selected as lines.

    Attributes
    ----------
    vertices : (n, 3) float64
        The points that ``pairs`` index (the model's vertices).
    pairs : (K, 2) int64
        Vertex ids, ``pairs[:, 0] < pairs[:, 1]``.
    kinds : (K,) int8
        One ``Kind`` code per edge (see ``PRIORITY``).
    flags : (K,) uint8
        Bit ``1 << kind`` set for every kind the edge is.
    edge_ids : (K,) int64
        Index into ``Model.edges``.
    faces : (K, 2) int64
        The first two incident faces, -1 where there is none.
    dihedral : (K,) float64
        Angle between the two face normals in degrees (0 = flat); NaN where
        it is undefined (boundary, non-manifold, next to a zero-area face).
    convex : (K,) bool
        For creases, True for a ridge and False for a valley; False for
        every edge that is not a crease.
    """

    vertices: np.ndarray
    pairs: np.ndarray
    kinds: np.ndarray
    flags: np.ndarray
    edge_ids: np.ndarray
    faces: np.ndarray
    dihedral: np.ndarray
    convex: np.ndarray

    def __len__(self) -> int:
        return len(self.pairs)

    def has(self, kind) -> np.ndarray:
        """Boolean mask of the edges that are ``kind`` (by flag, not priority)."""
        flag = kind_code(kind).flag
        if flag > 0xFF:  # a kind no mesh edge is (the lines on the surface)
            return np.zeros(len(self), bool)
        return (self.flags & flag) != 0

    def select(self, mask) -> "Edges":
        """The edges where ``mask`` (boolean or indices) holds."""
        return Edges(
            self.vertices, self.pairs[mask], self.kinds[mask], self.flags[mask],
            self.edge_ids[mask], self.faces[mask], self.dihedral[mask], self.convex[mask],
        )

    def of_kind(self, kind) -> "Edges":
        """The edges whose drawn kind is ``kind``."""
        return self.select(self.kinds == kind_code(kind))

    def lengths(self) -> np.ndarray:
        p = self.vertices[self.pairs]
        return np.linalg.norm(p[:, 1] - p[:, 0], axis=1)

    def to_pyvista(self):
        """A ``pyvista.PolyData`` of two-point lines with ``kind`` cell data."""
        import pyvista as pv

        cells = np.column_stack([np.full(len(self), 2), self.pairs]).ravel()
        poly = pv.PolyData(self.vertices.copy(), lines=cells)
        poly.cell_data["kind"] = self.kinds
        return poly

    def to_path3d(self):
        """A ``trimesh.path.Path3D`` with one ``Line`` entity per edge."""
        from trimesh.path import Path3D
        from trimesh.path.entities import Line

        entities = [Line(p) for p in self.pairs]
        return Path3D(entities=entities, vertices=self.vertices.copy(), process=False)


@dataclass(frozen=True, eq=False)
class Polylines:
    """Chained lines in CSR form.

    Attributes
    ----------
    points : (P, 3) float64
    offsets : (L + 1,) int64
        Line ``i`` is ``points[offsets[i]:offsets[i + 1]]``.
    kinds : (L,) int8
    closed : (L,) bool
        A closed line joins its last point back to its first, which is not
        repeated.
    point_ids : (P,) int64
        Where each point came from: a model vertex id for mesh edges, or the
        id of the mesh edge a smooth-contour point lies on; -1 if none.
    edge_index : (S,) int64
        For every segment, in ``segments()`` order, the row of the edge or
        segment array it was chained from; -1 if none.
    """

    points: np.ndarray
    offsets: np.ndarray
    kinds: np.ndarray
    closed: np.ndarray
    point_ids: np.ndarray = field(default=None)
    edge_index: np.ndarray = field(default=None)

    def __post_init__(self):
        if self.point_ids is None:
            object.__setattr__(self, "point_ids", np.full(len(self.points), -1, np.int64))
        if self.edge_index is None:
            nseg = segment_counts(self.offsets, self.closed).sum()
            object.__setattr__(self, "edge_index", np.full(nseg, -1, np.int64))

    def __len__(self) -> int:
        return len(self.offsets) - 1

    def __getitem__(self, i) -> np.ndarray:
        return self.points[self.offsets[i]: self.offsets[i + 1]]

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def counts(self) -> np.ndarray:
        """Points per line."""
        return np.diff(self.offsets)

    def segment_offsets(self) -> np.ndarray:
        """CSR offsets ``(L + 1,)`` of every line's segments (in
        ``segments()`` order)."""
        return np.concatenate([[0], np.cumsum(segment_counts(self.offsets, self.closed))]).astype(np.int64)

    def rows(self, start: int, stop: int, segment_offsets=None) -> "Polylines":
        """Lines ``start`` to ``stop - 1`` as their own ``Polylines``
        (``segment_offsets``: this one's, when the caller has them)."""
        a, b = self.offsets[start], self.offsets[stop]
        so = self.segment_offsets() if segment_offsets is None else segment_offsets
        return Polylines(self.points[a:b], self.offsets[start:stop + 1] - a, self.kinds[start:stop],
                         self.closed[start:stop], self.point_ids[a:b], self.edge_index[so[start]:so[stop]])

    def segments(self) -> tuple[np.ndarray, np.ndarray]:
        """All segments as point-index pairs ``(S, 2)`` and their line ids."""
        return segment_rows(self.offsets, self.closed)

    def lengths(self) -> np.ndarray:
        """Length of every line (closing segment included)."""
        seg, line = self.segments()
        d = np.linalg.norm(np.take(self.points, seg[:, 1], axis=0) - np.take(self.points, seg[:, 0], axis=0), axis=1)
        return np.bincount(line, weights=d, minlength=len(self))

    def to_pyvista(self):
        """A ``pyvista.PolyData`` with one polyline cell per line."""
        import pyvista as pv

        poly = pv.PolyData(self.points.copy(), lines=_lines_cells(self.offsets, self.closed))
        poly.cell_data["kind"] = self.kinds
        return poly

    def to_path3d(self):
        """A ``trimesh.path.Path3D`` with one ``Line`` entity per polyline."""
        from trimesh.path import Path3D
        from trimesh.path.entities import Line

        entities = []
        for i in range(len(self)):
            ids = np.arange(self.offsets[i], self.offsets[i + 1])
            if self.closed[i]:
                ids = np.append(ids, ids[0])
            entities.append(Line(ids))
        return Path3D(entities=entities, vertices=self.points.copy(), process=False)

    def arrays(self) -> dict:
        """The arrays, named, for ``np.savez``."""
        return {
            "points": self.points, "offsets": self.offsets, "kinds": self.kinds,
            "closed": self.closed, "point_ids": self.point_ids, "edge_index": self.edge_index,
        }


@dataclass(frozen=True, eq=False)
class HiddenSummary:
    """The hidden pieces a drawing of what is seen leaves out
    (``draw(..., hidden=False)``), as the figures ``Drawing.summary``
    counts, one entry per piece.

    Attributes
    ----------
    kinds : (H,) int8
    chain : (H,) int64
    segments : (H,) int64
    length_px : (H,) float64
        Length in the image.
    """

    kinds: np.ndarray
    chain: np.ndarray
    segments: np.ndarray
    length_px: np.ndarray

    FIELDS = ("kinds", "chain", "segments", "length_px")

    @classmethod
    def empty(cls) -> "HiddenSummary":
        return cls(np.zeros(0, np.int8), np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0))

    @classmethod
    def concat(cls, parts) -> "HiddenSummary":
        parts = list(parts)
        if not parts:
            return cls.empty()
        return cls(*(np.concatenate([getattr(p, f) for p in parts]) for f in cls.FIELDS))

    def take(self, mask) -> "HiddenSummary":
        return HiddenSummary(*(getattr(self, f)[mask] for f in self.FIELDS))

    def with_chain_base(self, base: int) -> "HiddenSummary":
        """The same pieces with their chain ids counted from ``base``."""
        return HiddenSummary(self.kinds, self.chain + base, self.segments, self.length_px)

    def __len__(self) -> int:
        return len(self.kinds)

    def __getitem__(self, name: str) -> np.ndarray:
        """``omitted["kinds"]``: the mapping it was before it was a record."""
        if name not in self.FIELDS:
            raise KeyError(name)
        return getattr(self, name)


@dataclass(frozen=True, eq=False)
class PieceArrays:
    """Lines cut into pieces of one visibility each, in CSR form: what
    ``visibility.Pieces`` (a batch being decided) and ``Drawing`` (the whole
    view) share.

    Attributes
    ----------
    points : (P, 3) float64
    pixels : (P, 2) float64
        Pixel position of every point (Blender's convention, see ``Camera``).
    depth : (P,) float64
        Camera z of every point.
    offsets : (L + 1,) int64
        Piece ``i`` is points ``offsets[i]:offsets[i + 1]``.
    kinds : (L,) int8
        ``Kind`` code of each piece.
    qi : (L,) int64
        Quantitative invisibility: 0 visible, n behind n surfaces.
    closed : (L,) bool
        A whole closed loop of one visibility (first point not repeated).
    chain : (L,) int64
        The chain each piece comes from; the pieces of a chain follow one
        another along it.
    """

    points: np.ndarray
    pixels: np.ndarray
    depth: np.ndarray
    offsets: np.ndarray
    kinds: np.ndarray
    qi: np.ndarray
    closed: np.ndarray
    chain: np.ndarray

    def __len__(self) -> int:
        return len(self.offsets) - 1

    @property
    def visible(self) -> np.ndarray:
        """Boolean per piece: QI is 0."""
        return self.qi == 0

    def counts(self) -> np.ndarray:
        """Points per piece."""
        return np.diff(self.offsets)

    def segment_counts(self) -> np.ndarray:
        """Segments per piece (a closed piece's closing one included)."""
        return segment_counts(self.offsets, self.closed)

    def polylines(self, pixels: bool = False) -> Polylines:
        """The pieces as ``Polylines`` (3D points, or pixels with z = depth)."""
        pts = np.column_stack([self.pixels, self.depth]) if pixels else self.points
        return Polylines(pts, self.offsets, self.kinds, self.closed)

    def lengths(self, pixels: bool = True) -> np.ndarray:
        """Length of each piece, in pixels (default) or model units.  Parts
        behind the eye have no pixels and add nothing."""
        return piece_lengths(self.pixels if pixels else self.points, self.offsets, self.closed)


def piece_lengths(points, offsets, closed) -> np.ndarray:
    """Length of each CSR piece (a closed one with its closing segment);
    non-finite segments (behind the eye) count 0."""
    seg, line = segment_rows(offsets, closed)
    d = np.linalg.norm(np.take(points, seg[:, 1], axis=0) - np.take(points, seg[:, 0], axis=0), axis=1)
    return np.bincount(line, weights=np.nan_to_num(d, nan=0.0, posinf=0.0), minlength=len(offsets) - 1)


def piece_rows(offsets, mask) -> tuple[np.ndarray, np.ndarray]:
    """For the CSR pieces where ``mask`` holds: their point rows and their
    new offsets (what taking those pieces takes)."""
    mask = np.asarray(mask, bool)
    counts = np.diff(offsets)
    kept = np.concatenate([[0], np.cumsum(counts[mask])]).astype(np.int64)
    return np.flatnonzero(np.repeat(mask, counts)), kept


@dataclass(frozen=True, eq=False)
class Pieces(PieceArrays):
    """A batch of lines cut into pieces of constant visibility
    (``visibility.classify``), before it joins a ``Drawing``.

    Attributes
    ----------
    segment : (P,) int64
        For every point, the chain segment (``Polylines.segments()`` row)
        that runs from it to the next point of its piece.
    omitted : HiddenSummary or None
        Where the hidden pieces were left out (``classify(...,
        keep_hidden=False)``), their summary figures; ``chain`` counts the
        batch's chains.
    """

    segment: np.ndarray = None
    omitted: HiddenSummary | None = None
