"""What every line source gives (``Segments``) and what it is given (``View``).

A line source turns a model and a view into line segments before
chaining, with everything visibility needs to decide them: the faces each
segment lies on (its rays must not count them), how near a hit may be and
still not count, where occluders pass through its points, and what the
source already knows to be hidden.  ``draw`` chains each source's
segments and sends them through one visibility path
(``visibility.decide``); see docs/design.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .. import _kernels
from ..camera import Camera
from ..contours import contour_ids
from ..curvature_lines import THRESHOLDS
from ..lights import TOON_THRESHOLDS
from ..model import Model
from ..rays import SceneJob, build_scene, exit_faces

#: a contour edge is known hidden in a valley when its second face's far
#: vertex lies more than this (times the model scale) in front of the
#: first face's plane: well above rounding, so no flat edge counts
VALLEY = 1e-12


@dataclass(frozen=True, eq=False)
class Segments:
    """Line segments from one source, before chaining.

    Attributes
    ----------
    points : (N, 3) float64
        The points the segments join (a mesh-edge source gives the model's
        vertices).
    pairs : (S, 2) int64
        Point ids of each segment.
    kinds : (S,) int8
        ``Kind`` code of each segment; chains never mix codes.
    exclude : (S, k) int64
        The faces each segment lies on, -1 padded: its rays do not count
        them (``k`` is 2 for manifold mesh edges, 4 at most).
    near : (S,) float64 or None
        Hits within this distance of a ray's start do not count (a smooth
        contour runs just off the faces around it); None: zero, as on mesh
        edges.
    cut : (N,) bool or None
        Points where an occluding line passes through: visibility may
        change there, so lines are cut at them.  None: no such point.
    known_hidden : (S,) bool or None
        Segments the source knows are hidden, for visible-or-hidden
        (``max_qi=1``): no crossings are looked for and no ray is cast on
        them.
    occluders : (M, 2, 3) float64 or None
        The segments whose image crossings cut this source's lines; None:
        the view's occluding contours and boundaries (``View.occluders``).
    strength : (S,) float or None
        How strong each segment is (``lines.SurfaceLines.strength``); None: 1.
    bands : (S, 2) int8 or None
        Isophotes' toon bands on either side; None: -1.
    """

    points: np.ndarray
    pairs: np.ndarray
    kinds: np.ndarray
    exclude: np.ndarray
    near: np.ndarray | None = None
    cut: np.ndarray | None = None
    known_hidden: np.ndarray | None = None
    occluders: np.ndarray | None = None
    strength: np.ndarray | None = None
    bands: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.pairs)

    def select(self, mask) -> "Segments":
        """The segments where ``mask`` holds (the points stay)."""
        mask = np.asarray(mask, bool)
        pick = (lambda a: None if a is None else a[mask])
        return Segments(self.points, self.pairs[mask], self.kinds[mask], self.exclude[mask], pick(self.near),
                        self.cut, pick(self.known_hidden), self.occluders, pick(self.strength), pick(self.bands))


@dataclass(frozen=True, eq=False)
class SurfaceOptions:
    """What the lines on the surface need besides the view.

    Attributes
    ----------
    light : lights.Light or None
        For isophotes and the terminator; None: ``lights.default_light``.
    levels : tuple of float
        The isophotes' levels of ``n . L``.
    thresholds : dict
        Kind name -> threshold in feature-size units
        (``curvature_lines.THRESHOLDS`` for the ones not given).
    curvature_smooth : "auto" or int
        Passes of normal smoothing for the curvature.
    """

    light: object = None
    levels: tuple = TOON_THRESHOLDS
    thresholds: dict = field(default_factory=lambda: dict(THRESHOLDS))
    curvature_smooth: object = "auto"


@dataclass(eq=False)
class View:
    """The facts of one view that sources and visibility share, found once.

    Attributes
    ----------
    model, camera
    kinds : frozenset of Kind
        The kinds asked for.
    crease_angle : float
    smooth : bool
        Contours interpolated across faces instead of along mesh edges.
    max_qi : int or None
    keep_hidden : bool
    front, contour, toward
        The contour pass (``contours.contour_ids``): front-facing faces,
        contour edge ids, faces turned towards the eye.
    exits : (X,) int64 or None
        Where visible-or-hidden needs only the faces a ray can leave a
        solid through (``rays.exit_faces``), those faces; else None.
    scene
        The ray scene of those faces (a ``SceneJob`` building on another
        thread), or None for the model's own scene of all faces.
    valley : (C,) bool or None
        With ``exits``: the contour edges in a valley, known hidden (the ray
        to the eye enters, at the edge, the solid the two faces enclose).
    self_intersections : bool
        Intersection lines (and pierce cuts) also where one connected
        surface crosses itself.
    surface : SurfaceOptions
        The light, levels, thresholds and smoothing of the lines on the
        surface.
    """

    model: Model
    camera: Camera
    kinds: frozenset
    crease_angle: float
    smooth: bool
    max_qi: int | None
    keep_hidden: bool
    front: np.ndarray
    contour: np.ndarray
    toward: np.ndarray
    exits: np.ndarray | None
    scene: object
    valley: np.ndarray | None
    self_intersections: bool = False
    surface: "SurfaceOptions" = None

    @classmethod
    def of(cls, model: Model, camera: Camera, kinds, crease_angle: float, smooth: bool, max_qi, keep_hidden: bool,
           self_intersections: bool = False, surface: "SurfaceOptions" = None):
        """The view's contour pass; its ray scene starts building on
        another thread while the sources find their lines."""
        front, contour, toward = contour_ids(model, camera, toward=True)
        exits = exit_faces(model, camera, toward) if max_qi == 1 else None
        scene = None if exits is None else SceneJob(model, exits)
        if scene is None:
            build_scene(model)
        valley = None
        if exits is not None:
            valley = _kernels.edge_rows(contour, True, model.topology, valley_tol=VALLEY * model.scale)[3] < 0
        return cls(model, camera, frozenset(kinds), crease_angle, smooth, max_qi, keep_hidden, front, contour,
                   toward, exits, scene, valley, bool(self_intersections),
                   SurfaceOptions() if surface is None else surface)

    @property
    def visible_or_hidden(self) -> bool:
        """Visibility reduced to seen or not, on a closed mesh seen from
        outside: where the shortcuts that rest on ``exits`` hold."""
        return self.exits is not None

    @cached_property
    def occluder_edges(self) -> np.ndarray:
        """Ids of the occluding mesh edges: the contours and boundaries,
        whatever is drawn."""
        b = self.model.topology.boundary_edges
        return np.union1d(self.contour, b) if len(b) else self.contour

    @cached_property
    def occluders(self):
        """The occluding contours and boundaries in the image
        (``visibility.view_occluders``), made once for every source that
        uses them."""
        from ..visibility import view_occluders  # (visibility decides the sources' lines: it comes after them)

        return view_occluders(self)

    @cached_property
    def occluding(self) -> np.ndarray:
        """``(E + 1,) bool``: the occluding edges (``occluder_edges``), and a
        last False for "no edge" (index -1 of a point inside a face)."""
        out = np.zeros(len(self.model.topology.edges) + 1, bool)
        out[self.occluder_edges] = True
        return out

    @cached_property
    def on_occluder(self) -> np.ndarray:
        """``(n,) bool``: the vertices of occluding edges.  Lines are cut
        there (contour ends, T-junctions and cusps sit on such vertices)."""
        t = self.model.topology
        out = np.zeros(len(self.model.vertices), bool)
        out[np.take(t.edges, self.occluder_edges, axis=0).reshape(-1)] = True
        return out


class LineSource:
    """Where lines of some kinds come from.

    A source says which ``kinds`` it can give and, for a view, whether it is
    ``wanted`` (by default: when any of its kinds is asked for) and its
    ``segments``.  Register an instance in ``linegeo.sources.SOURCES``.
    """

    #: the Kind codes this source can give
    kinds: frozenset = frozenset()

    def wanted(self, view: View) -> bool:
        return bool(self.kinds & view.kinds)

    def segments(self, view: View) -> Segments | None:  # pragma: no cover (the protocol)
        raise NotImplementedError

