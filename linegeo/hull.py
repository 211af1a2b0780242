"""``inverted_hull()``: the outline shell of the games' "inverted hull"
technique, as a mesh that does not crack.

A copy of the mesh is pushed outwards along its normals and its faces are
turned inside out; drawn behind the model with front faces culled, only a
rim shows: the outline.  Hard edges crack a naive hull (each copy of a
split vertex moves along its own face normal), so the offset direction here
is one per position, and so is the offset length: the model is welded at
load, and the direction is the angle-weighted normal of all faces around
the position.  A model loaded with ``weld=False`` keeps its copies (uv
seams, hard edges): they are grouped here by exact position, and every
input of the offset (direction, miter, thickness factors) is taken per
position, so the copies still land on one point.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from . import _kernels
from .errors import LinegeoError
from .features import check_crease_angle
from .model import Model

#: the longest offset at a crease, in thicknesses (the miter clamp)
MAX_MITER = 3.0


@dataclass(frozen=True, eq=False)
class _Positions:
    """The model's vertices grouped by exact position (a model loaded with
    ``weld=False`` keeps a copy per face at hard edges and seams), and the
    edges of the mesh those positions make."""

    of: np.ndarray  # (n,) position of each vertex (first-seen order)
    first: np.ndarray  # (u,) the first vertex at each position
    faces: np.ndarray  # (m, 3) the model's faces by position
    real: np.ndarray  # (m,) faces whose corners are three positions (welding keeps only those)
    edges: np.ndarray  # (E, 2) position pairs
    edge_cos: np.ndarray  # (E,) as Topology.edge_cos, NaN where undefined
    edge_face_count: np.ndarray  # (E,)


def _positions(model: Model) -> _Positions | None:
    """The copies of each position, or None where every vertex has a position
    of its own (a welded model).  Exact duplicates only (-0.0 is 0.0): the
    grouping of ``load(weld=0)``, computed once per model."""
    got = model.cache.hull_positions
    if got is None:
        V, F = model.vertices, model.faces
        of, first = _kernels.weld(V, model.bounds[0], 0.0)
        got = False
        if len(first) < len(V):
            Fp = of[F]
            real = ~_kernels.repeated_corners(Fp)
            if real.any():
                edges, _, _, _, edge_faces, _, count, _ = _kernels.edge_topology(Fp[real], len(first),
                                                                                  face_edges=False)
                cos = _kernels.edge_cos(model.face_normals[real], edge_faces, count, model.topology.degenerate[real])
            else:
                edges, cos, count = np.zeros((0, 2), np.int64), np.zeros(0), np.zeros(0, np.int64)
            got = _Positions(of, first, Fp, real, edges, cos, count)
        model.cache.hull_positions = got
    return got if got is not False else None


def _per_position_min(values: np.ndarray, pos: _Positions | None) -> np.ndarray:
    """Per-vertex ``values`` replaced by the smallest over each position's copies."""
    if pos is None:
        return values
    g = np.full(len(pos.first), np.inf)
    np.minimum.at(g, pos.of, values)
    return g[pos.of]


def angle_weighted_normals(model: Model) -> np.ndarray:
    """Unit vertex normals weighted by the corner angles of the faces.

    Angle weights make the normal of a cube corner point along the diagonal
    however the cube's faces are triangulated (area weights would not).
    The sum runs over all faces around a position: copies of one position
    (a model loaded with ``weld=False``) share one normal, the welded one.
    """
    return _angle_weighted_normals(model, _positions(model))


def _angle_weighted_normals(model: Model, pos: _Positions | None) -> np.ndarray:
    V, F = model.vertices, model.faces
    N = model.face_normals
    e = [V[F[:, (i + 1) % 3]] - V[F[:, i]] for i in range(3)]  # side i: corner i -> i+1
    corner_angle = []
    for i in range(3):
        a, b = e[i], -e[(i + 2) % 3]  # the two sides leaving corner i
        na, nb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
        c = np.einsum("ij,ij->i", a, b) / np.maximum(na * nb, 1e-300)
        corner_angle.append(np.arccos(np.clip(c, -1.0, 1.0)))
    w = np.stack(corner_angle, axis=1)  # (m, 3)
    idx, size = (F.ravel(), len(V)) if pos is None else (pos.faces.ravel(), len(pos.first))
    out = np.stack([np.bincount(idx, weights=(w * N[:, j:j + 1]).ravel(), minlength=size) for j in range(3)],
                   axis=1)
    norm = np.linalg.norm(out, axis=1, keepdims=True)
    out = np.divide(out, norm, out=np.zeros_like(out), where=norm > 0)
    return out if pos is None else out[pos.of]


def _given_normals(nv: np.ndarray, pos: _Positions | None) -> np.ndarray:
    """Given unit normals made one per position: where the copies of a
    position disagree (a file's split normals), their normalised sum."""
    if pos is None:
        return nv
    differs = np.zeros(len(pos.first), bool)
    differs[pos.of[(nv != nv[pos.first][pos.of]).any(axis=1)]] = True
    out = nv[pos.first]
    if differs.any():
        s = np.stack([np.bincount(pos.of, weights=nv[:, j], minlength=len(pos.first)) for j in range(3)], axis=1)
        norm = np.linalg.norm(s, axis=1)
        copies = np.bincount(pos.of, minlength=len(pos.first))
        cancel = differs & (norm <= 1e-9 * copies)
        if cancel.any():
            raise LinegeoError(f"normals of the copies of {int(cancel.sum())} positions cancel out (opposite "
                               "directions at one point): every position needs one direction")
        out[differs] = s[differs] / norm[differs, None]
    return out[pos.of]


def _vertex_factor(model, per_vertex, pos=None):
    """Per-vertex thickness factor; the copies of one position take the
    smallest of theirs (as a welded position takes the smallest of its input
    vertices), so they move together."""
    n = len(model.vertices)
    if per_vertex is None:
        return np.ones(n)
    if callable(per_vertex):
        f = np.asarray(per_vertex(model.vertices.copy()), dtype=np.float64).reshape(-1)
        if f.shape != (n,):
            raise LinegeoError(f"per_vertex function must return one value per vertex ({n}), got {f.shape}")
    elif isinstance(per_vertex, str):
        channel = {"red": 0, "green": 1, "blue": 2, "alpha": 3}.get(per_vertex)
        if channel is None:
            raise LinegeoError(f"per_vertex colour channel must be red, green, blue or alpha, got {per_vertex!r}")
        colours = model.vertex_colors
        if colours is None:
            raise LinegeoError("per_vertex asks for vertex colours but the mesh has none")
        f = colours[:, channel].astype(np.float64) / 255.0
    else:
        f = np.asarray(per_vertex, dtype=np.float64).reshape(-1)
        if f.shape == (len(model.vertex_map),) and len(model.vertex_map) != n:
            # one value per input vertex: a welded position takes the smallest
            g = np.full(n, np.inf)
            np.minimum.at(g, model.vertex_map, f)
            f = g
        if f.shape != (n,):
            raise LinegeoError(f"per_vertex must have one value per vertex ({n} or {len(model.vertex_map)} "
                               f"input vertices), got {f.shape}")
    if not np.all(np.isfinite(f)) or (f < 0).any():
        raise LinegeoError("per_vertex thickness factors must be finite and >= 0")
    return _per_position_min(f, pos)


def _label_factor(model, per_label, pos=None):
    """Per-vertex factor from per-label factors: a vertex takes the smallest
    factor of the faces around its position (so a part with 0 has no
    outline, and copies of a position on a label seam move together)."""
    n = len(model.vertices)
    if not per_label:
        return np.ones(n), None
    factors = np.ones(len(model.label_names))
    colours = np.full((len(model.label_names), 4), np.nan)
    for name, value in per_label.items():
        if name not in model.label_names:
            raise LinegeoError(f"per_label names unknown label {name!r}; the mesh has {', '.join(model.label_names)}")
        i = model.label_names.index(name)
        spec = value if isinstance(value, dict) else {"thickness": value}
        try:
            factors[i] = float(spec.get("thickness", 1.0))
        except (TypeError, ValueError):
            raise LinegeoError(f"per_label thickness for {name!r} must be a number, got {spec.get('thickness')!r}") \
                from None
        if "color" in spec:
            try:
                c = np.asarray(spec["color"], dtype=np.float64).reshape(-1)
            except (TypeError, ValueError):
                c = np.zeros(0)
            if len(c) not in (3, 4) or not np.all(np.isfinite(c)):
                raise LinegeoError(f"per_label color for {name!r} must be 3 or 4 numbers, got {spec['color']!r}")
            colours[i, : len(c)] = c
            if len(c) == 3:
                colours[i, 3] = 1.0
    if not np.all(np.isfinite(factors)) or (factors < 0).any():
        raise LinegeoError("per_label thickness factors must be finite and >= 0")
    corners = model.faces if pos is None else pos.faces
    g = np.full(n if pos is None else len(pos.first), np.inf)
    np.minimum.at(g, corners.ravel(), np.repeat(factors[model.labels], 3))
    g[~np.isfinite(g)] = 1.0
    return (g if pos is None else g[pos.of]), colours


def _number_at_least(value, least, name) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise LinegeoError(f"{name} must be a number >= {least:g}, got {value!r}") from None
    if not (math.isfinite(v) and v >= least):
        raise LinegeoError(f"{name} must be finite and >= {least:g}, got {value!r}")
    return v


def inverted_hull(model: Model, thickness: float, normals="smooth", per_vertex=None, per_label=None,
                  crease_angle: float = 30.0, max_miter: float = MAX_MITER):
    """The inverted hull of a model.

    Parameters
    ----------
    model : Model
    thickness : float
        Offset in model units (>= 0).
    normals : "smooth" or (n, 3) array
        Offset directions: angle-weighted vertex normals, shared by every
        face around a position (so hard edges do not crack the hull), or
        given ones (for example exact sphere normals; where the copies of
        a position are given different ones, they share their normalised
        sum).
    per_vertex : (n,) array, callable, or "red" / "green" / "blue" / "alpha"
        Thickness factor per vertex: an array (per model vertex, or per
        input vertex), a function of the ``(n, 3)`` positions, or a channel
        of the vertex colours (0..255 -> 0..1).  The vertices at one
        position take the smallest of their factors.
    per_label : dict, optional
        Label name -> factor, or -> ``{"thickness": f, "color": (r, g, b)}``.
        A vertex takes the smallest factor of the faces around its position:
        0 turns a part's outline off (its hull lies on the surface; no face
        degenerates).
    crease_angle : float
        Vertices on an edge whose face normals differ by at least this many
        degrees get a miter: their offset is lengthened to ``thickness / min
        (n_v . n_f)`` over the faces around their position, so each
        neighbouring face of the hull keeps the distance ``thickness`` from
        its original face...
    max_miter : float
        ...but never beyond ``max_miter * thickness`` (default 3), so sharp
        corners do not spike.  Elsewhere the offset is ``thickness`` along
        the normal.

    Returns
    -------
    trimesh.Trimesh
        Faces with reversed winding (signed volume negative on a closed
        model), vertices ``model.vertices + offset``.  Kept alongside:
        ``metadata["labels"]`` and ``["label_names"]`` (per face),
        ``metadata["vertex_map"]`` (hull vertex -> model vertex: the
        identity), ``metadata["face_colors"]`` (per face RGBA from
        ``per_label``, NaN where unset), and vertex attributes
        ``"smooth_normal"`` (the unit offset direction) and ``"thickness"``
        (the offset length).  For a constant width on screen a vertex shader
        ignores the baked offset, starts from the model position and moves
        it in clip space by ``2 * normalize(n_clip.xy) / viewport * width_px
        * clip.w`` with ``n_clip`` the projected ``smooth_normal`` (the 2:
        normalised device coordinates span 2 units across the viewport).

        A model loaded with ``weld=False`` gives the hull of the welded
        model with the unwelded vertex layout: vertices at one position
        (exact duplicates) get one direction and one length, found over
        all the faces around the position, so they land on one point (no
        crack along hard edges, and one screen offset per position in the
        shader), while their uv, labels and colours stay their own.
    """
    import trimesh

    if not isinstance(model, Model):
        raise LinegeoError(f"inverted_hull needs a linegeo.Model, got {type(model).__name__}")
    t = _number_at_least(thickness, 0.0, "thickness")
    max_miter = _number_at_least(max_miter, 1.0, "max_miter")
    crease_angle = check_crease_angle(crease_angle)
    V, F = model.vertices, model.faces
    n = len(V)
    pos = _positions(model)  # None for a welded model: every vertex is a position
    if isinstance(normals, str):
        if normals != "smooth":
            raise LinegeoError(f"normals must be 'smooth' or an (n, 3) array, got {normals!r}")
        nv = _angle_weighted_normals(model, pos)
    else:
        nv = np.asarray(normals, dtype=np.float64)
        if nv.shape != (n, 3) or not np.all(np.isfinite(nv)):
            raise LinegeoError(f"normals must be a finite ({n}, 3) array, got shape {nv.shape}")
        norm = np.linalg.norm(nv, axis=1, keepdims=True)
        if (norm <= 0).any():
            raise LinegeoError(f"normals has {int((norm <= 0).sum())} zero rows: every vertex needs a direction")
        nv = _given_normals(nv / norm, pos)

    # Miter at crease vertices: the least n_v . n_f over the faces around a
    # position.  Unwelded, the creases are those of the mesh of positions
    # (a hard edge split in two copies is a boundary of the model's own
    # topology), and faces with two corners at one position, which welding
    # drops, are left out.
    topo = model.topology
    if pos is None:
        edge_cos, edges, count, corners, size = topo.edge_cos, topo.edges, topo.edge_face_count, F, n
        nf = model.face_normals
    else:
        edge_cos, edges, count, size = pos.edge_cos, pos.edges, pos.edge_face_count, len(pos.first)
        corners, nf = pos.faces[pos.real], model.face_normals[pos.real]
    with np.errstate(invalid="ignore"):
        crease = edge_cos <= math.cos(math.radians(crease_angle))
    on_crease = np.zeros(size, bool)
    on_crease[edges[crease].ravel()] = True
    miter = np.ones(size)
    if on_crease.any():
        nv_p = nv if pos is None else nv[pos.first]
        corner_dot = np.einsum("ij,ij->i", nv_p[corners.ravel()], np.repeat(nf, 3, axis=0))
        # a zero-area face has no plane to keep a distance from (its normal
        # is zero, and its 0 would ask for the longest miter)
        corner_dot[np.repeat(~nf.any(axis=1), 3)] = np.inf
        least = np.full(size, np.inf)
        np.minimum.at(least, corners.ravel(), corner_dot)
        with np.errstate(divide="ignore"):
            m_v = np.where(least > 0, 1.0 / least, max_miter)
        miter[on_crease] = np.clip(m_v[on_crease], 1.0, max_miter)
    if pos is not None:
        miter = miter[pos.of]

    lf, colours = _label_factor(model, per_label, pos)
    length = t * miter * _vertex_factor(model, per_vertex, pos) * lf
    hull_V = V + nv * length[:, None]
    hull = trimesh.Trimesh(hull_V, F[:, ::-1].copy(), process=False)
    hull.vertex_attributes["smooth_normal"] = nv
    hull.vertex_attributes["thickness"] = length
    hull.metadata.update(
        labels=model.labels.copy(),
        label_names=list(model.label_names),
        vertex_map=np.arange(n),
        face_colors=colours[model.labels] if colours is not None else np.full((len(F), 4), np.nan),
        thickness=t,
    )
    if (count == 1).any():
        warnings.warn("the mesh is open (it has boundary edges): its inverted hull is open too", stacklevel=2)
    return hull
