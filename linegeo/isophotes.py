"""Isophotes and the terminator: the boundaries of the toon bands.

The seed's toon shading quantises ``U = L . N`` into bands at
``lights.TOON_THRESHOLDS``; the lines where ``U`` crosses a threshold are
the bands' boundaries (isophotes), and ``U = 0`` is where the lit side
ends (the terminator; Line Art's "light contour").  They are level sets of
``U`` at the vertices, with the vertex normals (``Model.vertex_normals``)
and the light's direction from each vertex, in straight segments across
faces (``isolines``), as interpolated contours are.  The normals are the
toon viewer's shading normals, split at creases (``normals.split_mesh``):
a band boundary ends at a crease, where the shading breaks.  Each segment records
the band on its darker and on its lighter side, so that regions can be
filled by band.
"""

from __future__ import annotations

import numpy as np

from .isolines import isolines
from .lights import TOON_THRESHOLDS, check_levels, light_of
from .lines import Kind, SurfaceLines
from .model import Model
from .normals import split_mesh


def light_values(model: Model, light, crease_angle: float = 30.0) -> np.ndarray:
    """``U = n . L`` at every vertex of the crease-split mesh
    (``normals.split_mesh``), for ``light`` (``lights.light_of``)."""
    split = split_mesh(model, crease_angle)
    L = light_of(model, light).toward(model.vertices[split.origin])
    return np.einsum("ij,ij->i", split.normals, L)


def isophotes(model: Model, light=None, levels=TOON_THRESHOLDS, faces=None,
              thresholds=TOON_THRESHOLDS, crease_angle: float = 30.0) -> SurfaceLines:
    """The isophotes ``n . L = c`` for ``c`` in ``levels`` (level 0 is the
    terminator, ``Kind.TERMINATOR``; the others ``Kind.ISOPHOTE``).

    Parameters
    ----------
    model : Model
    light : Light, three numbers (a point light's position) or None
        None: the toon viewer's starting light (``lights.default_light``).
    levels : sequence of float
        In (-1, 1); the default is the toon bands' thresholds.
    faces : (m,) bool, optional
        Only on these faces (``draw`` gives the front-facing ones).
    thresholds : sequence of float
        The toon bands that ``bands`` numbers.
    crease_angle : float
        Shading normals split at creases of this angle (degrees between
        face normals; the viewer's and ``draw``'s 30 by default; 180 keeps
        them smooth across every edge).
    """
    levels = check_levels(levels)
    iso = isolines(model, light_values(model, light, crease_angle), levels, faces,
                   split=split_mesh(model, crease_angle))
    c = np.asarray(levels)[iso.levels]
    T = np.asarray(check_levels(thresholds))
    bands = np.column_stack([np.searchsorted(T, c, "left"), np.searchsorted(T, c, "right")]).astype(np.int8)
    kinds = np.where(c == 0.0, int(Kind.TERMINATOR), int(Kind.ISOPHOTE)).astype(np.int8)
    return SurfaceLines(iso.points, iso.point_edges, iso.pairs, iso.faces, kinds, np.ones(len(iso)), bands)


def terminator(model: Model, light=None, faces=None, crease_angle: float = 30.0) -> SurfaceLines:
    """``n . L = 0``: the line where the lit side ends."""
    return isophotes(model, light, (0.0,), faces, crease_angle=crease_angle)
