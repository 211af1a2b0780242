"""``draw()``: the per-view pipeline, and the ``Drawing`` it returns.

Named stages: the view (``sources.View``: the contour pass, the ray scene
building) -> the line sources (``sources.SOURCES``: ``Segments`` each) ->
visibility (``visibility.decide``: chained, cut where visibility can change,
one ray per piece) -> the assembly of the batches into a ``Drawing``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .camera import Camera
from .curvature import check_smooth
from .curvature_lines import THRESHOLDS, check_threshold
from .errors import LinegeoError
from .features import check_crease_angle
from .lines import HiddenSummary, Kind, PieceArrays, kind_code, piece_rows
from .intersections import crossings, cut_at_pierces
from .lights import TOON_THRESHOLDS, check_levels, light_of
from .model import Model
from .roles import drawn_objects, excluded_objects, object_roles
from .sources import SOURCES, SurfaceOptions, View
from .sources.base import VALLEY  # noqa: F401  (where the tests look for it)
from .rays import occluder_count
from .visibility import decide

DRAW_KINDS = ("silhouette", "boundary", "crease", "material")

@dataclass(frozen=True, eq=False)
class Drawing(PieceArrays):
    """A line drawing of a model for one camera: ``PieceArrays`` (pieces of
    one kind and one quantitative invisibility each: points, pixels, depth,
    offsets, kinds, qi, closed, chain), what recomputes their visibility,
    the camera and the stages' timings.

    Attributes
    ----------
    exclude : (P, 4) int32
        For the segment from each point to the next: the faces a ray from
        it does not count (the faces the line lies on), -1 padded...
    min_dist : (P,) float32
        ...and the distance within which hits do not count (smooth
        contours).  ``rays.occluder_count`` with these recomputes the QI of
        any point of a piece, which is how the tests check ``draw``.
    camera : Camera
    model_name : str
    timings : dict
        Seconds spent in each stage.
    omitted : HiddenSummary or None
        With ``draw(..., hidden=False)``, the hidden pieces left out, as
        their summary figures per piece (``kinds``, ``chain``, ``segments``,
        ``length_px``), so that ``summary()`` still counts them; None
        otherwise.
    outline : (L,) bool
        Visible silhouette pieces with nothing of the model behind them:
        the outline of the whole figure (Freestyle's external contour),
        which illustrators draw heavier.
    objects : (L,) int64
        The object of each piece (``Model.objects`` of the face it lies
        on; an intersection line's first face), into ``object_names``.
    object_names : tuple of str
    strength : (P,) float32 or None
        For the segment from each point to the next: how strong the line
        is there (``lines.SurfaceLines.strength``: the lines on the surface;
        1 on the others), for fading and later thresholds.  None where no
        line of the drawing has a strength (every one is 1; a drawing of
        millions of points does not carry a column of ones).
    bands : (P, 2) int8 or None
        For the same segments: on isophotes, the toon band on the darker
        and on the lighter side; -1 elsewhere.  None where there are no
        isophotes.
    """

    exclude: np.ndarray = None
    min_dist: np.ndarray = None
    camera: Camera = None
    model_name: str = "mesh"
    timings: dict = field(default_factory=dict)
    omitted: HiddenSummary | None = None
    objects: np.ndarray = None
    object_names: tuple = ("mesh",)
    outline: np.ndarray = None
    strength: np.ndarray = None
    bands: np.ndarray = None
    light: object = None
    crease_angle: float = 30.0

    def __post_init__(self):
        if self.objects is None:
            object.__setattr__(self, "objects", np.zeros(len(self), np.int64))
        if self.outline is None:
            object.__setattr__(self, "outline", np.zeros(len(self), bool))

    @property
    def near(self) -> np.ndarray:
        """``min_dist`` by the name the rest of linegeo gives the near-hit
        distance (``Segments.near``, ``visibility.Batch.near``)."""
        return self.min_dist

    def select(self, mask) -> "Drawing":
        """The pieces where ``mask`` (boolean per piece) holds (and nothing
        of ``omitted``)."""
        mask = np.asarray(mask, bool)
        rows, offsets = piece_rows(self.offsets, mask)
        return Drawing(np.take(self.points, rows, axis=0), np.take(self.pixels, rows, axis=0), self.depth[rows],
                       offsets, self.kinds[mask], self.qi[mask], self.closed[mask], self.chain[mask],
                       np.take(self.exclude, rows, axis=0), self.min_dist[rows], self.camera, self.model_name,
                       dict(self.timings), None, self.objects[mask], self.object_names, self.outline[mask],
                       None if self.strength is None else self.strength[rows],
                       None if self.bands is None else np.take(self.bands, rows, axis=0), self.light,
                       self.crease_angle)

    def to_vpype(self, hidden: str = "omit", style=None, mm_per_px: float = 0.25):
        """The drawing as a ``vpype.Document``: a layer per SVG layer, in
        vpype's units at the SVG's page scale (``plotter.to_vpype``)."""
        from .plotter import to_vpype

        return to_vpype(self, hidden, style, mm_per_px)

    def to_pyvista(self):
        """The pieces as 3D polylines (``pyvista.PolyData``) with ``kind``,
        ``qi``, ``object`` and ``outline`` as cell data, to look at over
        the mesh (``Model.to_pyvista``) in a notebook."""
        poly = self.polylines().to_pyvista()
        poly.cell_data["qi"] = self.qi
        poly.cell_data["object"] = self.objects
        poly.cell_data["outline"] = self.outline
        return poly

    def _repr_svg_(self) -> str:
        """The SVG (``write_svg``'s defaults): a drawing shows itself in Jupyter."""
        from .svg import svg_document

        return svg_document(self)[0]

    def summary(self) -> dict:
        """Per kind: pieces, chains, segments, visible and hidden length in
        pixels (hidden pieces left out by ``draw`` included)."""
        lengths = self.lengths()
        segments = self.segment_counts()
        o = self.omitted or HiddenSummary.empty()
        out = {}
        chains = max(int(self.chain.max(initial=-1)), int(o.chain.max(initial=-1))) + 1
        for k in Kind:
            sel, osel = self.kinds == k, o.kinds == k
            if not sel.any() and not osel.any():
                continue
            seen = np.zeros(chains, bool)  # (chain ids are small: a mask, not np.unique's hash)
            seen[self.chain[sel]] = True
            seen[o.chain[osel]] = True
            out[k.label] = {
                "pieces": int(sel.sum() + osel.sum()),
                "chains": int(np.count_nonzero(seen)),
                "segments": int(segments[sel].sum() + o.segments[osel].sum()),
                "visible_px": float(lengths[sel & self.visible].sum()),
                "hidden_px": float(lengths[sel & ~self.visible].sum() + o.length_px[osel].sum()),
            }
        return out

    def arrays(self) -> dict:
        """The arrays, named, for ``np.savez``."""
        return {"points": self.points, "pixels": self.pixels, "depth": self.depth, "offsets": self.offsets,
                "kinds": self.kinds, "qi": self.qi, "closed": self.closed, "chain": self.chain,
                "objects": self.objects, "object_names": np.asarray(self.object_names, dtype=str),
                "outline": self.outline,
                **({} if self.strength is None else {"strength": self.strength}),
                **({} if self.bands is None else {"bands": self.bands})}


def default_kinds(model: Model, self_intersections: bool = False) -> tuple:
    """The kinds ``draw`` draws by default: ``DRAW_KINDS``, and
    intersection lines where the model has more than one object or
    connected component (parts that may cross), or where self-intersections
    are asked for."""
    many = len(model.object_names) > 1 or model.report.components > 1 or self_intersections
    return DRAW_KINDS + ("intersection",) if many else DRAW_KINDS


def check_kinds(lines) -> set:
    """The ``Kind`` codes of kind names (a list, or one comma-separated
    string), checked: known kinds, at least one."""
    if isinstance(lines, str):
        lines = [s for s in lines.split(",") if s.strip()]
    wanted = {kind_code(k) for k in lines}
    if not wanted:
        raise LinegeoError(f"no line kinds selected: ask for at least one of {', '.join(k.label for k in Kind)}")
    return wanted


def _columns(pieces, chains: int, batch, segments, left_out: list, face_objects) -> dict:
    """A batch's ``Pieces`` (of ``chains`` chains) as the arrays of a
    ``Drawing``, taken as soon as the batch is decided; where its hidden
    pieces were left out (``classify(..., keep_hidden=False)``), their
    summary figures go to ``left_out``."""
    c = {"points": pieces.points, "pixels": pieces.pixels, "depth": pieces.depth, "offsets": pieces.offsets,
         "kinds": pieces.kinds, "qi": pieces.qi, "closed": pieces.closed, "chain": pieces.chain, "chains": chains}
    if pieces.omitted is not None:
        left_out.append(pieces.omitted)
    seg = pieces.segment
    exclude, near = batch.exclude, batch.near
    ex = np.full((len(seg), 4), -1, np.int32)
    ex[:, : exclude.shape[1]] = np.take(exclude, seg, axis=0)
    c["exclude"] = ex
    c["near"] = np.zeros(len(seg), np.float32) if near is None else near[seg].astype(np.float32)
    src = batch.source[seg] if len(seg) else np.zeros(0, np.int64)
    c["strength"] = None if segments.strength is None else segments.strength[src].astype(np.float32)
    c["bands"] = None if segments.bands is None else np.take(segments.bands, src, axis=0).astype(np.int8)
    c["objects"] = face_objects[np.maximum(ex[pieces.offsets[:-1], 0], 0)] if len(seg) else np.zeros(0, np.int64)
    return c


def _concat(cols, left_out, hidden, camera, model, timings) -> Drawing:
    """One ``Drawing`` from the ``_columns`` of each batch.

    The batches are emptied into the result one array at a time, each
    batch's copy dropped as soon as it is joined, so a huge drawing is held
    little more than once (the rough benchmark mesh keeps 10M points).
    """
    p0 = chain_base = 0
    sizes = [len(c["points"]) for c in cols]
    for i, c in enumerate(cols):  # batch-local point and chain ids to global ones
        c["offsets"] = c["offsets"][1:] + p0
        p0 += len(c["points"])
        c["chain"] = c["chain"] + chain_base
        if left_out:  # one entry per batch
            left_out[i] = left_out[i].with_chain_base(chain_base)
        chain_base += c.pop("chains")

    def join(key, empty):
        arrays = [c.pop(key) for c in cols]
        return np.concatenate(arrays) if arrays else empty

    points, pixels = join("points", np.zeros((0, 3))), join("pixels", np.zeros((0, 2)))
    depth = join("depth", np.zeros(0))
    exclude, near = join("exclude", np.zeros((0, 4), np.int32)), join("near", np.zeros(0, np.float32))
    offsets = np.concatenate([[0], join("offsets", np.zeros(0, np.int64))]).astype(np.int64)
    kinds, qi = join("kinds", np.zeros(0, np.int8)), join("qi", np.zeros(0, np.int64))
    closed, chains = join("closed", np.zeros(0, bool)), join("chain", np.zeros(0, np.int64))
    objects = join("objects", np.zeros(0, np.int64))
    def join_optional(key, fill, shape, dtype):  # None where no batch has it; else each batch's own, or its fill
        arrays = [c.pop(key) for c in cols]
        if all(a is None for a in arrays):
            return None
        return np.concatenate([np.full((k, *shape), fill, dtype) if a is None else a for a, k in zip(arrays, sizes)])

    strength = join_optional("strength", 1, (), np.float32)
    bands = join_optional("bands", -1, (2,), np.int8)
    omitted = None if hidden else HiddenSummary.concat(left_out)
    return Drawing(points, pixels, depth, offsets, kinds, qi, closed, chains, exclude, near, camera, model.name,
                   timings, omitted, objects, model.object_names, None, strength, bands)


def draw(model: Model, camera: Camera, lines=None, crease_angle: float = 30.0,
         smooth: bool = False, max_qi=None, hidden: bool = True, roles=None, objects=None,
         self_intersections: bool = False, light=None, levels=None, thresholds=None,
         curvature_smooth="auto") -> Drawing:
    """The line drawing of ``model`` seen by ``camera``.

    Parameters
    ----------
    model : Model
    camera : Camera
    lines : iterable of str, optional
        Kinds to draw: ``"silhouette"``, ``"boundary"``, ``"crease"``,
        ``"material"``, ``"intersection"`` (and ``"nonmanifold"``); the
        lines on the surface ``"suggestive"``, ``"ridge"``, ``"valley"``,
        ``"apparent-ridge"``, ``"isophote"`` and ``"terminator"``.
        Default: ``DRAW_KINDS``, and ``"intersection"`` where the model
        has more than one object or connected component, or
        ``self_intersections`` is asked (``default_kinds``).
    crease_angle : float
        Degrees between face normals that make a crease (0 = flat).
    smooth : bool
        Draw interpolated contours (``smooth_contours``) instead of mesh
        contour edges.  Visibility is still decided against the mesh.
    max_qi : int, optional
        Count hiding surfaces only up to this many: a piece with ``qi ==
        max_qi`` is behind at least that many.  ``1`` gives visible (0) or
        hidden (1) at the least cost; None (default) counts them all (up to
        ``rays.MAX_HITS``).
    hidden : bool
        Keep the hidden pieces (default).  False leaves them out as each
        batch of lines is decided, for a drawing of what is seen: on a noisy
        mesh most pieces are hidden, and this holds a fraction of the
        memory.  ``Drawing.summary()`` still counts them.
    roles : dict, optional
        Object name -> ``"lines"`` (the default: draws its lines and hides
        what is behind it), ``"occlude"`` (hides, draws no lines),
        ``"exclude"`` (neither: not in the ray scene) or ``"intersect"``
        (only its intersection lines, and hides); see ``linegeo.roles``.
    objects : iterable of str, optional
        Draw only these objects' lines; the others still hide what they
        would hide (their role is ``occlude`` unless ``roles`` says).
    self_intersections : bool
        Also where one connected surface crosses itself (faces sharing no
        vertex): intersection lines there, and lines cut where they pierce
        it.  Between objects, and between the connected components of one
        object (an eye set into a head), lines are always cut where they
        pierce a surface, and intersection lines drawn.
    light : lights.Light, three numbers or None
        The light of ``"isophote"`` and ``"terminator"`` lines: a
        ``Light``, or a point light's position; None: the toon viewer's
        starting light (``lights.default_light``).
    levels : sequence of float, optional
        The isophotes' levels of ``n . L`` (default: the toon bands'
        thresholds, ``lights.TOON_THRESHOLDS``).
    thresholds : dict, optional
        ``"suggestive"``, ``"ridge"``, ``"valley"``, ``"apparent-ridge"`` ->
        threshold in units of the feature size (default
        ``curvature_lines.THRESHOLDS``, rtsc's).
    curvature_smooth : "auto" or int
        Passes of normal smoothing for the curvature lines (noisy scans);
        ``"auto"``: as many as take out the mesh's noise (0 on a clean one).

    Returns
    -------
    Drawing
        Chained pieces with their kind and quantitative invisibility; pieces
        break where visibility changes (at image crossings with occluding
        contours and boundaries, and at their vertices).

    The stages: the view (its contour pass; the ray scene starts building),
    the line sources (``linegeo.sources``: each wanted one gives its
    ``Segments``), visibility (``visibility.decide``: chained, cut, one ray
    per piece), and the assembly of the batches into one ``Drawing``.
    """
    if not isinstance(model, Model):
        raise LinegeoError(f"draw needs a linegeo.Model (from linegeo.load), got {type(model).__name__}")
    if not isinstance(camera, Camera):
        raise LinegeoError(f"draw needs a linegeo.Camera, got {type(camera).__name__}")
    wanted = check_kinds(default_kinds(model, self_intersections) if lines is None else lines)
    angle = check_crease_angle(crease_angle)
    if max_qi is not None and (isinstance(max_qi, bool) or not isinstance(max_qi, (int, np.integer)) or max_qi < 1):
        raise LinegeoError(f"max_qi must be a whole number >= 1 or None, got {max_qi!r}")
    role = object_roles(model, roles, objects)
    surface = surface_options(model, wanted, light, levels, thresholds, curvature_smooth)
    model = model.without_objects(excluded_objects(role))
    timings = {}
    t0 = time.perf_counter()
    view = View.of(model, camera, wanted, angle, bool(smooth), max_qi, bool(hidden), bool(self_intersections),
                   surface)
    found = [source.segments(view) for source in SOURCES if source.wanted(view)]
    crossed = crossings(model, view.self_intersections)
    found = [cut_at_pierces(s, model, crossed) for s in found]
    if not drawn_objects(role, False).all():
        found = [_drawn(s, model.objects, role) for s in found]
    timings["lines"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    cols, left_out = [], []
    for segments in found:
        if segments is not None and len(segments):
            for pieces, chains, batch in decide(view, segments):
                cols.append(_columns(pieces, chains, batch, segments, left_out, model.objects))
    timings["visibility"] = time.perf_counter() - t1
    drawing = _concat(cols, left_out, view.keep_hidden, camera, model, timings)
    t2 = time.perf_counter()
    object.__setattr__(drawing, "outline", outline(view, drawing))
    object.__setattr__(drawing, "light", surface.light if surface.light is not None
                       else None if light is None else light_of(model, light))
    object.__setattr__(drawing, "crease_angle", angle)
    timings["outline"] = time.perf_counter() - t2
    return drawing


def surface_options(model: Model, wanted, light, levels, thresholds, curvature_smooth) -> SurfaceOptions:
    """``draw``'s options of the lines on the surface, checked (a light only
    where isophotes or the terminator are drawn)."""
    given = {} if thresholds is None else thresholds
    if not isinstance(given, dict):
        raise LinegeoError(f"thresholds must be a dict of kind name -> number, got {type(given).__name__}")
    chosen = dict(THRESHOLDS)
    for name, value in given.items():
        key = kind_code(name).label if isinstance(name, (str, Kind)) else name
        if key not in THRESHOLDS:
            raise LinegeoError(f"no threshold for {name!r}; thresholds are for {', '.join(THRESHOLDS)}")
        chosen[key] = check_threshold(key, value)
    try:
        smooth = check_smooth(curvature_smooth)
    except LinegeoError:
        raise LinegeoError(f"curvature_smooth must be \"auto\" or a whole number of passes >= 0, "
                           f"got {curvature_smooth!r}") from None
    lit = {Kind.ISOPHOTE, Kind.TERMINATOR} & set(wanted)
    return SurfaceOptions(light_of(model, light) if lit else None,
                          TOON_THRESHOLDS if levels is None else check_levels(levels), chosen, smooth)


def outline(view: View, drawing: Drawing) -> np.ndarray:
    """The visible silhouette pieces with nothing of the model behind them.

    One ray per piece, from beyond the model towards the eye through the
    middle of the piece's middle segment, not counting the faces the piece
    lies on: a piece on the figure's outline has only the background
    behind it.  Any solid behind is entered through a face turned away
    from the eye, so the view's scene of exit faces (visible-or-hidden)
    answers as well as the whole model's.
    """
    sil = np.flatnonzero((drawing.kinds == Kind.SILHOUETTE) & drawing.visible)
    out = np.zeros(len(drawing), bool)
    if not len(sil):
        return out
    start, n = drawing.offsets[sil], np.diff(drawing.offsets)[sil]
    a = start + np.maximum(n - 2, 0) // 2
    b = np.minimum(a + 1, start + n - 1)
    closing = drawing.closed[sil] & (n == 1)
    b = np.where(closing, a, b)
    mid = 0.5 * (drawing.points[a] + drawing.points[b])
    cam, model = drawing.camera, view.model
    d = mid - cam.eye if cam.perspective else np.broadcast_to(cam.forward, mid.shape)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    centre = 0.5 * (model.bounds[0] + model.bounds[1])
    reach = np.linalg.norm(mid - centre, axis=1) + model.scale
    far = mid + d * reach[:, None]
    behind = occluder_count(model, cam, far, drawing.exclude[a], None, 1, view.scene)
    out[sil] = behind == 0
    return out


def _drawn(segments, face_objects, role):
    """The segments of objects whose role draws them: an intersection
    line where either of its two objects is drawn, another line where the
    object of the face it lies on is."""
    if segments is None or not len(segments):
        return segments
    ex = segments.exclude
    first = drawn_objects(role, False)[face_objects[np.maximum(ex[:, 0], 0)]]
    crossing = segments.kinds == Kind.INTERSECTION
    if crossing.any():
        both = drawn_objects(role, True)
        first = np.where(crossing, both[face_objects[np.maximum(ex[:, 0], 0)]]
                         | both[face_objects[np.maximum(ex[:, 1], 0)]], first)
    return segments.select(first)
