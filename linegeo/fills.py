"""Regions of a planar map as SVG: filled (vector toon shading) and hatched
(for pen plotters).

A face of the map (``planar_map.PlanarMap``) is filled with the colour of
what it shows: its object (``fill="object"``), its material (``"label"``:
the file's material colours, ``materials.model_colors``) or its toon band
(``"band"``: the seed's ``lights.TOON_LEVELS`` times the material colour,
the toon viewer's shading as vector regions).  Hatching draws parallel
lines clipped exactly to each face (shapely), a margin away from every
visible line, in numbered layers of their own, one per band, label or
object.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import LinegeoError
from .lights import TOON_LEVELS
from .materials import fallback_color, model_colors

FILL_MODES = ("object", "label", "band")

#: the keys of a ``hatch`` dict
HATCH_KEYS = ("by", "spacing", "angle", "cross", "margin", "values")

#: hatch layers are numbered from here: 100 + band, label or object index
#: (past the hidden lines' layers, 21 to 92 by level)
HATCH_LAYER = 100

#: by band, the default spacing of each band (times ``spacing``), and
#: cross-hatching of the darkest; the lit band is left white
BAND_SPACING = (1.0, 1.5, 2.5)


def check_fill(fill, regions) -> None:
    if fill is None:
        return
    if fill not in FILL_MODES:
        raise LinegeoError(f"fill must be one of {', '.join(FILL_MODES)} or None, got {fill!r}")
    if fill == "band" and not (regions.face_bands >= 0).any() and not regions.background.all():
        raise LinegeoError("fill='band' needs a light: draw with light= (and lines including 'isophote', the "
                           "bands' boundaries), or give planar_map a light")


def parse_color(value, what: str) -> tuple:
    """``(r, g, b)`` in 0..1 from ``"#rrggbb"``, ``"#rgb"`` or three numbers in 0..1."""
    if isinstance(value, str):
        h = value.strip().lstrip("#")
        if len(h) == 3:
            h = "".join(c * 2 for c in h)
        try:
            if len(h) != 6:
                raise ValueError
            return tuple(int(h[i:i + 2], 16) / 255.0 for i in (0, 2, 4))
        except ValueError:
            raise LinegeoError(f"{what}: colour {value!r} is not #rrggbb") from None
    try:
        c = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise LinegeoError(f"{what}: colour {value!r} must be #rrggbb or three numbers in 0..1") from None
    if len(c) != 3 or not all(0.0 <= x <= 1.0 for x in c):
        raise LinegeoError(f"{what}: colour {value!r} must be #rrggbb or three numbers in 0..1")
    return c


def face_colors(regions, model, fill: str, palette=None) -> np.ndarray:
    """``(F, 3)`` colour in 0..1 of each face for ``fill``; NaN rows for
    the background (not filled) unless ``palette`` names ``"background"``.

    ``palette`` maps names to colours: object names (``fill="object"``), or
    label (material) names (``"label"`` and ``"band"``, whose bands scale
    the label's colour).  Every name a face shows must be in it.
    """
    check_fill(fill, regions)
    seen = ~regions.background
    names = regions.object_names if fill == "object" else regions.label_names
    index = regions.face_objects if fill == "object" else regions.face_labels
    if palette is not None:
        if not isinstance(palette, dict):
            raise LinegeoError(f"palette must be a dict of name -> colour, got {type(palette).__name__}")
        wanted = {names[i] for i in np.unique(index[seen]).tolist()}
        missing = sorted(wanted - set(palette))
        if missing:
            kind = "object" if fill == "object" else "label"
            raise LinegeoError(f"the palette has no colour for {kind} {missing[0]!r} "
                               f"(it needs {', '.join(sorted(wanted))})")
        table = np.array([parse_color(palette[n], f"palette[{n!r}]") if n in palette else (0.0, 0.0, 0.0)
                          for n in names]).reshape(len(names), 3)  # (one row per name: a handful)
    elif fill == "object" or model is None:
        table = np.array([fallback_color(i, n=len(names)) for i in range(len(names))]).reshape(len(names), 3)
    else:
        table = model_colors(model)
    out = np.full((len(index), 3), np.nan)
    out[seen] = table[index[seen]]
    if fill == "band":
        out[seen] *= np.asarray(TOON_LEVELS)[np.clip(regions.face_bands[seen], 0, len(TOON_LEVELS) - 1), None]
    if palette is not None and "background" in palette:
        out[~seen] = parse_color(palette["background"], "palette['background']")
    return out


def hex_color(rgb) -> str:
    r, g, b = (int(round(255 * min(max(float(x), 0.0), 1.0))) for x in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


def polygon_path(poly) -> str:
    """SVG path data of a shapely polygon: its shell and holes, each closed
    (drawn with ``fill-rule="evenodd"``)."""
    import shapely

    parts = []
    for ring in [poly.exterior, *poly.interiors]:  # (a face's rings: a few)
        xy = shapely.get_coordinates(ring)[:-1]
        if len(xy) < 3:
            continue
        coords = " ".join(f"{x:.2f},{y:.2f}" for x, y in xy.tolist())
        parts.append(f"M{coords}Z")
    return "".join(parts)


def fill_layer(regions, colors) -> list:
    """The fill as a documentation layer (AxiDraw does not plot layers named
    ``%...``), one closed even-odd path per face, under the lines."""
    lines = ['  <g inkscape:groupmode="layer" inkscape:label="% fill" id="fill" stroke="none" '
             'fill-rule="evenodd">']
    ok = np.isfinite(colors).all(axis=1)
    for f in np.flatnonzero(ok).tolist():  # (the map's faces: hundreds)
        d = polygon_path(regions.faces[f])
        if d:
            lines.append(f'    <path d="{d}" fill="{hex_color(colors[f])}" data-face="{f}"/>')
    lines.append("  </g>")
    return lines


def check_hatch(hatch, regions) -> dict:
    """``hatch`` with its defaults: ``by`` (band where the map has bands,
    else label), ``spacing`` (px, > 0), ``angle`` (degrees), ``cross``,
    ``margin`` (px kept clear of every visible line) and ``values``: per
    band index, label or object name, its own ``spacing``/``angle``/``cross``
    or None (not hatched)."""
    if not isinstance(hatch, dict):
        raise LinegeoError(f"hatch must be a dict of {', '.join(HATCH_KEYS)}, got {type(hatch).__name__}")
    unknown = sorted(set(hatch) - set(HATCH_KEYS))
    if unknown:
        raise LinegeoError(f"unknown hatch key {unknown[0]!r}; expected {', '.join(HATCH_KEYS)}")
    has_bands = bool((regions.face_bands >= 0).any())
    h = {"by": "band" if has_bands else "label", "spacing": 4.0, "angle": 45.0, "cross": False, "margin": 0.75,
         **hatch}
    if h["by"] not in FILL_MODES:
        raise LinegeoError(f"hatch 'by' must be one of {', '.join(FILL_MODES)}, got {h['by']!r}")
    if h["by"] == "band" and not has_bands:
        raise LinegeoError("hatching by band needs a light: draw with light= and lines including 'isophote'")
    h["spacing"] = _positive(h["spacing"], "hatch spacing")
    h["margin"] = _number(h["margin"], "hatch margin", 0.0)
    h["angle"] = _number(h["angle"], "hatch angle")
    h["cross"] = _flag(h["cross"], "hatch cross")
    names = value_names(regions, h["by"])
    given = h.get("values")
    if given is None:
        if h["by"] == "band":
            given = {b: {"spacing": h["spacing"] * BAND_SPACING[b], "cross": b == 0} for b in range(len(BAND_SPACING))}
            given[len(BAND_SPACING)] = None
        else:
            given = {}
    if not isinstance(given, dict):
        raise LinegeoError("hatch 'values' must be a dict of band, label or object -> settings or None")
    per = {}
    for i, name in enumerate(names):
        v = given.get(name, given.get(i, given.get(str(i), {})))
        if v is None:
            continue
        if not isinstance(v, dict) or set(v) - {"spacing", "angle", "cross"}:
            raise LinegeoError(f"hatch values[{name!r}] must be None or a dict of spacing, angle, cross")
        per[i] = {"spacing": _positive(v.get("spacing", h["spacing"]), f"hatch spacing of {name!r}"),
                  "angle": _number(v.get("angle", h["angle"]), f"hatch angle of {name!r}"),
                  "cross": _flag(v.get("cross", h["cross"]), f"hatch cross of {name!r}")}
    known = set(names) | set(range(len(names))) | {str(i) for i in range(len(names))}
    stray = [k for k in given if k not in known]
    if stray:
        raise LinegeoError(f"hatch values name {stray[0]!r}, which is no {h['by']} of this map "
                           f"({', '.join(map(str, names))})")
    h["per"] = per
    return h


def value_names(regions, by):
    """The names of the bands (their indices), labels or objects."""
    if by == "band":
        return tuple(range(len(TOON_LEVELS)))
    return regions.object_names if by == "object" else regions.label_names


def _flag(value, what):
    if not isinstance(value, (bool, np.bool_)):
        raise LinegeoError(f"{what} must be true or false, got {value!r}")
    return bool(value)


def _positive(value, what):
    v = _number(value, what)
    if not v > 0:
        raise LinegeoError(f"{what} must be > 0 px, got {value!r}")
    return v


def _number(value, what, lo=None):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise LinegeoError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(v) or (lo is not None and v < lo):
        raise LinegeoError(f"{what} must be a finite number{'' if lo is None else f' >= {lo:g}'}, got {value!r}")
    return v


def hatch_lines(regions, hatch: dict):
    """The hatching of each hatched band, label or object, as polylines
    ``{index: (points (P, 2), offsets (L + 1,))}``: parallel lines at one
    phase across the image (so they run on from face to face), clipped
    exactly to the faces less a margin around every visible line, the
    lines that end inside a face included.  Also returns the checked
    ``hatch`` (``check_hatch``)."""
    import shapely

    h = check_hatch(hatch, regions)
    by = h["by"]
    value = regions.face_of(by)
    faces = regions.faces
    seen = ~regions.background
    # every visible line, thickened by the margin: hatching keeps clear of it
    line = regions.edge_kinds >= 0
    keep_out = None
    if h["margin"] > 0 and line.any():
        idx = np.repeat(np.arange(len(regions.edge_kinds)), np.diff(regions.edge_offsets))
        sel = line[idx]
        strokes = shapely.linestrings(regions.edge_pixels[sel], indices=idx[sel])
        strokes = strokes[shapely.is_geometry(strokes)]
        # (a buffer's arcs are chords: grown so the chords keep the margin)
        grown = h["margin"] / math.cos(math.pi / (4 * 4))
        keep_out = shapely.union_all(shapely.buffer(strokes, grown, quad_segs=4))
    out = {}
    for v, s in h["per"].items():  # (one per band or label: a handful)
        sel = np.flatnonzero(seen & (value == v))
        if not len(sel):
            continue
        area = shapely.union_all(faces[sel])
        if keep_out is not None:
            area = shapely.difference(area, keep_out)
        if area.is_empty:
            continue
        angles = (s["angle"], s["angle"] + 90.0) if s["cross"] else (s["angle"],)
        runs = [_clip(_parallel_lines(area.bounds, s["spacing"], a), area) for a in angles]
        xy = np.concatenate([r[0] for r in runs])
        starts = np.cumsum([0] + [len(r[0]) for r in runs[:-1]])  # (each run's first point in xy)
        offsets = np.concatenate([[0]] + [r[1][1:] + k for r, k in zip(runs, starts)]).astype(np.int64)
        if len(offsets) > 1:
            out[v] = (xy, offsets)
    return out, h


def _parallel_lines(bounds, spacing, angle):
    """Lines at ``angle`` degrees (in the image, rows down), ``spacing``
    apart at phases ``k * spacing`` from the origin, across ``bounds``."""
    x0, y0, x1, y1 = bounds
    a = math.radians(angle)
    u = np.array([math.cos(a), math.sin(a)])
    n = np.array([-u[1], u[0]])
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    on_n, on_u = corners @ n, corners @ u
    k = np.arange(math.ceil(on_n.min() / spacing), math.floor(on_n.max() / spacing) + 1)
    c = k[:, None] * spacing * n
    lo, hi = on_u.min() - 1.0, on_u.max() + 1.0
    return np.stack([c + lo * u, c + hi * u], axis=1)


def _clip(lines, area):
    """Polylines of ``lines (K, 2, 2)`` inside ``area``: ``(points, offsets)``."""
    import shapely

    if not len(lines):
        return np.zeros((0, 2)), np.zeros(1, np.int64)
    parts = shapely.get_parts(shapely.intersection(shapely.multilinestrings(lines), area))
    parts = shapely.get_parts(parts)  # (a collection's members)
    parts = parts[shapely.get_type_id(parts) == 1]  # line strings (not the points where a line grazes)
    xy, idx = shapely.get_coordinates(parts, return_index=True)
    offsets = np.concatenate([[0], np.cumsum(np.bincount(idx, minlength=len(parts)))]).astype(np.int64)
    return xy, offsets
