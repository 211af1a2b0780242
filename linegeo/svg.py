"""``write_svg()``: a ``Drawing`` as a plotter-ready SVG, and as a PNG.

The SVG is in the camera's pixel frame: ``viewBox="0 0 W H"`` with the page
size in millimetres, so its coordinates are the camera's pixels (and
Blender's).  Lines go in Inkscape layers numbered by kind, which AxiDraw and
vpype select by number:

    1 silhouette   2 boundary   3 crease   4 material   5 nonmanifold   6 intersection
    7..12          the lines on the surface (suggestive ... terminator)
    21..32         the same kinds, hidden (when ``hidden`` is not "omit"); with the
                   style's ``hidden.levels``, QI 2 in 41..52, 3 in 61..72, 4+ in 81..92
    100 +          hatching, one layer per band, label or object (``fills``)
    % fill         the regions' fill, under the lines (a layer plotters skip)

Each path says its kind (``data-kind``) and QI (``data-qi``); in a drawing
of several objects each also says its object (``data-object``), and a
layer's paths are grouped by object (``<g data-object="...">``).  The
silhouette pieces on the outline of the whole figure
(``Drawing.outline``) are ``data-outline="true"``, in a group of their own
at the head of their layer (or object group), drawn heavier
(``styles``: ``outline.width_scale``).  Stroke styles, widths that vary
along a line (written as filled outlines) and the plotters' one width per
layer are ``styles.py`` and ``strokes.py``.

No segment is drawn twice, closed loops are closed paths (``Z``), and
optionally chains that meet end to end are joined and the paths ordered to
cut pen-up travel (greedy nearest neighbour, with reversal).
"""

from __future__ import annotations

import html
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _kernels
from .drawing import Drawing
from .strokes import outline_elements, path_widths, resample
from .errors import LinegeoError
from .lines import Kind, segment_counts, segment_rows

from .styles import DEFAULT_STYLE, OTHER_KIND_STYLE, check_style, varies  # noqa: F401  (the viewer's colours)

HIDDEN_MODES = ("omit", "dashed", "thin")

#: a hidden kind's layer number is its kind code plus this (visible: the
#: code); with ``hidden.levels`` in the style, plus this times its QI level
HIDDEN_LAYER = 20

#: with hidden levels, QI from this up share the last level's layers
MAX_LEVEL = 4


@dataclass
class SvgReport:
    """What ``write_svg`` wrote: path counts per layer and pen-up travel
    (pixels) before and after ordering."""

    layers: dict = field(default_factory=dict)
    paths: int = 0
    segments: int = 0
    duplicates_removed: int = 0
    joined: int = 0
    penup_before: float = 0.0
    penup_after: float = 0.0


#: characters XML 1.0 does not allow, even as references (C0 controls but tab, LF, CR; surrogates; U+FFFE/F)
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def xml_attribute(text) -> str:
    """``text`` as the ASCII value of an XML attribute: escaped, what XML
    cannot hold replaced by U+FFFD, the rest of non-ASCII as character
    references (an object's name is whatever its file says)."""
    text = _NOT_XML.sub("\ufffd", str(text))
    return html.escape(text, quote=True).encode("ascii", "xmlcharrefreplace").decode("ascii")


def _first_of_each(lo, hi):
    """Index of the first row of each distinct ``(lo, hi)`` pair of integer
    points.  Coordinates within 32 bits pack into two int64 keys and one
    lexsort (several times faster than ``np.unique(axis=0)``, which sorts
    rows as structured values); wider ones take ``np.unique``."""
    if len(lo) and max(np.abs(lo).max(), np.abs(hi).max()) < 2**31:
        k1 = (lo[:, 0] << 32) | (lo[:, 1] & 0xFFFFFFFF)
        k2 = (hi[:, 0] << 32) | (hi[:, 1] & 0xFFFFFFFF)
        srt = np.lexsort((np.arange(len(k1)), k2, k1))
        k1, k2 = k1[srt], k2[srt]
        new = np.ones(len(srt), bool)
        new[1:] = (k1[1:] != k1[:-1]) | (k2[1:] != k2[:-1])
        return srt[new]
    return np.unique(np.column_stack([lo, hi]), axis=0, return_index=True)[1]


def _dedupe(pixels, offsets, closed, rank):
    """Drop segments drawn before (same end points to 1e-3 px, either way),
    earlier ``rank`` first; lines split where a segment is dropped.

    Returns the paths as CSR point ids ``(pt, poff)``, whether each is
    closed, its source line, and the number of segments dropped.
    """
    seg, line = segment_rows(offsets, closed)
    a, b = seg[:, 0], seg[:, 1]
    nseg = segment_counts(offsets, closed)
    q = np.round(pixels * 1000).astype(np.int64)
    qa, qb = np.take(q, a, axis=0), np.take(q, b, axis=0)
    swap = (qa[:, 0] > qb[:, 0]) | ((qa[:, 0] == qb[:, 0]) & (qa[:, 1] > qb[:, 1]))
    lo = np.where(swap[:, None], qb, qa)
    hi = np.where(swap[:, None], qa, qb)
    order = np.lexsort((np.arange(len(line)), rank[line]))
    keep = np.zeros(len(line), bool)
    keep[order[_first_of_each(lo[order], hi[order])]] = True
    keep &= ~np.all(lo == hi, axis=1)  # zero-length in the image
    removed = int((~keep).sum())
    # Runs of kept segments become lines; a closed line with every segment
    # kept stays closed.
    brk = np.ones(len(line), bool)
    brk[1:] = (line[1:] != line[:-1]) | ~keep[:-1]
    run = np.cumsum(brk) - 1
    seg_of = np.flatnonzero(keep)
    if len(seg_of) == 0:
        return np.zeros(0, np.int64), np.zeros(1, np.int64), np.zeros(0, bool), np.zeros(0, np.int64), removed
    run_k, run_line = run[keep], line[keep]
    starts = np.concatenate([[0], np.flatnonzero(np.diff(run_k)) + 1])
    ends = np.concatenate([starts[1:], [len(seg_of)]])
    src_line = run_line[starts]
    whole = ((ends - starts) == nseg[src_line]) & closed[src_line]
    # A run's points are the first point of each segment, plus the last
    # segment's end unless the run is a whole closed line: scattered into
    # place, each run shifted by the end points of the runs before it.
    tail = ~whole
    shift = np.cumsum(tail) - tail
    pt = np.empty(len(seg_of) + int(tail.sum()), np.int64)
    pt[np.arange(len(seg_of)) + np.repeat(shift, ends - starts)] = a[seg_of]
    pt[(ends + shift)[tail]] = b[seg_of[ends[tail] - 1]]
    poff = np.concatenate([[0], np.cumsum(ends - starts + tail)])
    return pt, poff, whole, src_line, removed


def _take_paths(pt, poff, idx, rev=None):
    """Paths ``idx`` of the CSR ``(pt, poff)``, each reversed where ``rev``."""
    idx = np.asarray(idx, np.int64)
    counts = poff[idx + 1] - poff[idx]
    off = np.concatenate([[0], np.cumsum(counts)])
    local = np.arange(off[-1]) - np.repeat(off[:-1], counts)
    if rev is not None:
        local = np.where(np.repeat(rev, counts), np.repeat(counts - 1, counts) - local, local)
    return pt[np.repeat(poff[idx], counts) + local], off


def _join(paths, closed, pixels, tol):
    """Join open paths whose ends meet within ``tol`` px (one layer, one QI);
    a path whose own ends then meet is closed."""
    from scipy.spatial import cKDTree

    joined = 0
    while True:
        open_ids = [i for i, c in enumerate(closed) if not c and len(paths[i]) >= 2]
        pairs = np.zeros((0, 2), np.int64)
        if len(open_ids) >= 2:
            ends = np.array([[pixels[paths[i][0]], pixels[paths[i][-1]]] for i in open_ids]).reshape(-1, 2)
            pairs = cKDTree(ends).query_pairs(tol, output_type="ndarray")
            pairs = pairs[(pairs[:, 0] // 2) != (pairs[:, 1] // 2)]
        used, merged = set(), 0
        for p, q in pairs:  # one iteration per candidate join
            i, j = p // 2, q // 2
            if i in used or j in used:
                continue
            A, B = paths[open_ids[i]], paths[open_ids[j]]
            A = A if p % 2 == 1 else A[::-1]  # A ends at the meeting point
            B = B if q % 2 == 0 else B[::-1]  # B starts there
            paths[open_ids[i]] = np.concatenate([A, B[1:]])
            paths[open_ids[j]] = np.zeros(0, np.int64)
            used.update((i, j))
            merged += 1
        keep = [k for k in range(len(paths)) if len(paths[k])]
        paths = [paths[k] for k in keep]
        closed = [closed[k] for k in keep]
        joined += merged
        if merged == 0:
            break
    for k, (p, c) in enumerate(zip(paths, closed)):  # close loops a join completed
        if not c and len(p) >= 4 and np.linalg.norm(pixels[p[0]] - pixels[p[-1]]) <= min(tol, 1e-3):
            paths[k], closed[k] = p[:-1], True  # the end is the start (to the file's precision)
    return paths, closed, joined


def _order(pt, poff, closed, pixels, start=(0.0, 0.0)):
    """Greedy nearest-neighbour order with reversal (in C, over a grid of the
    ends) of CSR paths; returns the new order, the reversal flags and the
    pen-up travel before and after."""
    n = len(poff) - 1
    if n == 0:
        return np.zeros(0, np.int64), np.zeros(0, bool), 0.0, 0.0
    heads = pixels[pt[poff[:-1]]]
    tails = pixels[pt[np.where(closed, poff[:-1], poff[1:] - 1)]]
    before = float(np.linalg.norm(heads[0] - np.asarray(start)) + np.linalg.norm(heads[1:] - tails[:-1], axis=1).sum())
    order, rev, after = _kernels.order_paths(heads, tails, np.asarray(closed, np.int64), start)
    return order, rev, before, after


def region_layers(drawing: Drawing, fill=None, palette=None, hatch=None, regions=None, model=None,
                  report: SvgReport = None, order=True) -> list:
    """The SVG layers of the regions (``fills``): the fill under the lines,
    then a numbered layer of hatching per band, label or object."""
    from . import fills
    from .planar_map import PlanarMap, planar_map

    if fill is None and hatch is None:
        if palette is not None:
            raise LinegeoError("a palette colours a fill: give fill='object', 'label' or 'band' with it")
        return []
    if regions is None:
        if model is None:
            raise LinegeoError("fill and hatch need the regions: give model= (the model drawn) or regions= "
                               "(its planar map)")
        regions = planar_map(drawing, model)
    elif not isinstance(regions, PlanarMap):
        raise LinegeoError(f"regions must be a PlanarMap (linegeo.planar_map), got {type(regions).__name__}")
    body = []
    if fill is not None:
        fills.check_fill(fill, regions)
        body += fills.fill_layer(regions, fills.face_colors(regions, model, fill, palette))
    if hatch is not None:
        runs, h = fills.hatch_lines(regions, hatch)
        names = fills.value_names(regions, h["by"])
        pen = np.zeros(2)
        for v, (xy, off) in sorted(runs.items()):
            number = fills.HATCH_LAYER + int(v)
            label = f"{number} hatch {h['by']} {xml_attribute(names[v])}"
            pt = np.arange(len(xy), dtype=np.int64)
            closed = np.zeros(len(off) - 1, bool)
            if order:
                idx, rev, before, after = _order(pt, off, closed, xy, pen)
                report.penup_before += before
                report.penup_after += after
                pt, off = _take_paths(pt, off, idx, rev)
                pen = xy[pt[-1]]
            body.append(f'  <g inkscape:groupmode="layer" inkscape:label="{label}" id="layer{number}" fill="none" '
                        f'stroke="#000000" stroke-width="0.5" stroke-linecap="round">')
            body.append(_kernels.path_elements(xy, pt, off, closed, np.zeros(len(closed), np.int64),
                                               '    <path data-kind="hatch" data-qi="'))
            body.append("  </g>")
            report.layers[label] = len(off) - 1
            report.paths += len(off) - 1
    return body


def layered_paths(drawing: Drawing, hidden="omit", style=None):
    """The paths an SVG of ``drawing`` holds, before joining and ordering:
    ``(d, pt, poff, closed, src, qi, layer, removed)``: the pieces
    written, CSR point ids into ``d.pixels``, the closed flag, source
    piece and QI of each path, its layer number (kind; plus
    ``HIDDEN_LAYER`` times the hidden level), and the segments dropped
    as drawn before.  ``write_svg`` and ``Drawing.to_vpype`` share them."""
    st = style if isinstance(style, dict) and "output" in style else check_style(style)
    sel = np.ones(len(drawing), bool) if hidden != "omit" else drawing.visible
    finite = np.isfinite(drawing.pixels).all(axis=1)
    ok_piece = np.add.reduceat(~finite, drawing.offsets[:-1]) == 0 if len(drawing) else np.zeros(0, bool)
    sel &= ok_piece
    d = drawing.select(sel)
    # Visible lines claim a segment before hidden ones, then by kind number.
    rank = np.where(d.visible, 0, 100) + d.kinds.astype(np.int64)
    empty = (np.zeros(0, np.int64), np.zeros(1, np.int64), np.zeros(0, bool), np.zeros(0, np.int64), 0)
    pt, poff, closed, src, removed = _dedupe(d.pixels, d.offsets, d.closed, rank) if len(d) else empty
    qi = d.qi[src]
    level = np.minimum(qi, MAX_LEVEL) if st["hidden"]["levels"] else np.minimum(qi, 1)
    layer = level * HIDDEN_LAYER + d.kinds[src].astype(np.int64)
    return d, pt, poff, closed, src, qi, layer, int(removed)


def svg_document(drawing: Drawing, style=None, hidden="omit", mm_per_px=0.25, join=None, order=True,
                 metadata=None, fill=None, palette=None, hatch=None, regions=None,
                 model=None) -> tuple[str, SvgReport]:
    """The SVG text of ``drawing`` and a report (see ``write_svg``)."""
    if hidden not in HIDDEN_MODES:
        raise LinegeoError(f"hidden must be one of {', '.join(HIDDEN_MODES)}, got {hidden!r}")
    if not (np.isfinite(mm_per_px) and mm_per_px > 0):
        raise LinegeoError(f"mm_per_px must be positive, got {mm_per_px!r}")
    if join is not None and not (np.isfinite(join) and join >= 0):
        raise LinegeoError(f"join must be a distance in px >= 0, got {join!r}")
    st = check_style(style)
    cam = drawing.camera
    W, H = cam.width, cam.height
    report = SvgReport()
    regions_body = region_layers(drawing, fill, palette, hatch, regions, model, report, order)

    d, pt, poff, closed, src, qi, layer, report.duplicates_removed = layered_paths(drawing, hidden, st)
    by_layer = np.argsort(layer, kind="stable")
    variable = varies(st)
    depth_range = (0.0, 1.0)
    if variable:  # the visible lines' depths: where the width scale runs from near to far
        seen = d.depth[np.isfinite(d.depth) & np.repeat(d.visible, np.diff(d.offsets))]
        depth_range = (float(seen.min()), float(seen.max())) if len(seen) else depth_range
    body = []
    pen = np.zeros(2)
    many = len(d.object_names) > 1
    obj = d.objects[src]
    rim = d.outline[src]
    for key in np.unique(layer).tolist():
        in_layer = by_layer[layer[by_layer] == key]
        q, kind = key // HIDDEN_LAYER, Kind(key % HIDDEN_LAYER)
        vis = q == 0
        s = st.get(kind.label, OTHER_KIND_STYLE)
        width = float(s["width"])
        number = key
        named = "hidden " if q == 1 and not st["hidden"]["levels"] else f"hidden {q}{'+' if q == MAX_LEVEL else ''} "
        label = f"{number} {'' if vis else named}{kind.label}"
        attrs = f'stroke="{s["stroke"]}" stroke-width="{width:g}"'
        if not vis:
            h = st["hidden"]
            if hidden == "dashed":
                dash = " ".join(f"{float(x) / q:g}" for x in h["dash"].split())  # deeper: finer dashes
                attrs += f' stroke-dasharray="{dash}" stroke-opacity="{h["opacity"]:g}"'
            else:
                width *= float(h["width_scale"]) ** q
                attrs = f'stroke="{s["stroke"]}" stroke-width="{width:g}" stroke-opacity="{h["opacity"]:g}"'
        outlined = variable and vis
        if outlined:  # filled outlines: the pen colour fills, nothing strokes
            attrs = f'fill="{s["stroke"]}" stroke="none" fill-rule="nonzero"'
            body.append(f'  <g inkscape:groupmode="layer" inkscape:label="{label}" id="layer{number}" {attrs}>')
        else:
            body.append(f'  <g inkscape:groupmode="layer" inkscape:label="{label}" id="layer{number}" '
                        f'fill="none" {attrs} stroke-linecap="round" stroke-linejoin="round">')
        # One group per object in a drawing of several: paths join and are
        # ordered within their object, so each group is its object's lines.
        groups = [(None, in_layer)] if not many else [(o, in_layer[obj[in_layer] == o])
                                                      for o in np.unique(obj[in_layer]).tolist()]
        # the figure's outline first, in a group of its own (a heavier pen)
        groups = [(o, part, flag) for o, sel in groups for flag in (True, False)
                  for part in [sel[rim[sel] == flag]] if len(part)]
        npaths = 0
        rim_scale = float(st["outline"]["width_scale"])
        for o, sel, on_rim in groups:
            lpt, loff = _take_paths(pt, poff, sel)
            cs, qs = closed[sel], qi[sel]
            if join is not None:  # only paths of the same QI join, so data-qi stays true
                lists, cl, ql = [], [], []
                for qv in np.unique(qs).tolist():
                    g = np.flatnonzero(qs == qv)
                    gpt, goff = _take_paths(lpt, loff, g)
                    gp, gc, nj = _join(np.split(gpt, goff[1:-1]), cs[g].tolist(), d.pixels, float(join))
                    lists += gp
                    cl += gc
                    ql += [qv] * len(gp)
                    report.joined += nj
                lens = np.fromiter((len(p) for p in lists), np.int64, len(lists))
                lpt = np.concatenate(lists) if lists else np.zeros(0, np.int64)
                loff = np.concatenate([[0], np.cumsum(lens)])
                cs, qs = np.array(cl, bool), np.array(ql, np.int64)
            if order and len(cs):
                idx, rev, before, after = _order(lpt, loff, cs, d.pixels, pen)
                report.penup_before += before
                report.penup_after += after
                lpt, loff = _take_paths(lpt, loff, idx, rev)
                cs, qs = cs[idx], qs[idx]
                pen = d.pixels[lpt[loff[-2]]] if cs[-1] else d.pixels[lpt[-1]]
            group = []
            if o is not None:
                group.append(f'data-object="{xml_attribute(d.object_names[o])}"')
            if on_rim:
                group.append('data-outline="true"')
            if on_rim and rim_scale != 1.0 and not outlined:  # the outline's heavier pen
                group_attrs = [*group, f'stroke-width="{width * rim_scale:g}"']
            else:
                group_attrs = group
            if group_attrs:
                body.append(f'   <g {" ".join(group_attrs)}>')
            if len(loff) > 1:
                head = " ".join([f'    <path data-kind="{kind.label}"', *group, 'data-qi="'])
                if outlined:
                    taper = st["taper"]["length"]
                    xy, z, off = d.pixels[lpt], d.depth[lpt], loff
                    if taper > 0:
                        xy, z, off = resample(xy, z, loff, cs, taper / 4)
                    w = path_widths(xy, z, off, cs, width * (rim_scale if on_rim else 1.0), st, depth_range)
                    body.append(outline_elements(xy, off, cs, w, head + '0"'))
                else:
                    body.append(_kernels.path_elements(d.pixels, lpt, loff, cs, qs, head))
            if group_attrs:
                body.append("   </g>")
            npaths += len(loff) - 1
            report.segments += int(np.diff(loff).sum()) - (len(loff) - 1) + int(cs.sum())
        body.append("  </g>")
        report.layers[label] = npaths
        report.paths += npaths

    meta = {"generator": "linegeo", "mesh": drawing.model_name, "camera": cam.describe(),
            "counts": report.layers, **(metadata or {})}
    head = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" '
        f'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
        f'version="1.1" width="{W * mm_per_px:g}mm" height="{H * mm_per_px:g}mm" viewBox="0 0 {W} {H}">',
        f'  <metadata><linegeo:drawing xmlns:linegeo="https://linegeo.invalid/ns">'
        f'{html.escape(json.dumps(meta))}</linegeo:drawing></metadata>',
    ]
    return "\n".join(head + regions_body + body + ["</svg>", ""]), report


def map_document(regions, fill: str = None, palette=None, model=None) -> str:
    """An SVG of a planar map: its faces filled (by object, label or band;
    ``fills.face_colors``; default by object where there are several, else
    by label, in the fallback hues unless ``model`` gives the materials),
    and its edges (the image border left out), one path each, in the
    kind's pen colour."""
    from . import fills

    W, H = regions.camera.size
    if fill is None:
        fill = "object" if len(regions.object_names) > 1 else "label"
    body = fills.fill_layer(regions, fills.face_colors(regions, model, fill, palette))
    kinds = regions.edge_kinds
    for k in np.unique(kinds[kinds >= 0]).tolist():
        kind = Kind(k)
        s = DEFAULT_STYLE.get(kind.label, OTHER_KIND_STYLE)
        e = np.flatnonzero(kinds == k)
        pt, off = _take_paths(np.arange(len(regions.edge_pixels)), regions.edge_offsets, e)
        body.append(f'  <g inkscape:label="{k} {kind.label}" fill="none" stroke="{s["stroke"]}" '
                    f'stroke-width="{float(s["width"]):g}" stroke-linecap="round" stroke-linejoin="round">')
        body.append(_kernels.path_elements(regions.edge_pixels, pt, off, np.zeros(len(e), bool),
                                           np.zeros(len(e), np.int64), f'    <path data-kind="{kind.label}" data-qi="'))
        body.append("  </g>")
    head = ['<?xml version="1.0" encoding="UTF-8"?>',
            f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
            f'version="1.1" width="{W}" height="{H}" viewBox="0 0 {W} {H}">']
    return "\n".join(head + body + ["</svg>", ""])


def write_svg(drawing: Drawing, path, style=None, hidden="omit", mm_per_px=0.25, join=None, order=True,
              metadata=None, fill=None, palette=None, hatch=None, regions=None, model=None) -> SvgReport:
    """Write ``drawing`` as an SVG file.

    Parameters
    ----------
    drawing : Drawing
    path : str or Path
    style : dict, optional
        Per kind ``{"stroke": colour, "width": px}``, and for ``"hidden"``
        ``{"dash": "4 3", "width_scale": 0.5, "opacity": 0.6}``; merged
        over ``DEFAULT_STYLE``.
    hidden : {"omit", "dashed", "thin"}
        Leave hidden lines out (default), or draw them dashed or thin in
        layers of their own (21 to 32: the kind's code plus 20).
    mm_per_px : float
        Page scale: the page is ``W * mm_per_px`` by ``H * mm_per_px`` mm.
    join : float, optional
        Join paths of a layer that meet end to end within this many px.
    order : bool
        Order each layer's paths greedily to cut pen-up travel.
    metadata : dict, optional
        More entries for the file's metadata.
    fill : {"object", "label", "band"}, optional
        Fill the image regions (the planar map's faces) under the lines
        with the colour of what each shows: its object, its material, or
        its toon band (``lights.TOON_LEVELS`` times the material colour:
        vector toon shading; needs a drawing made with a light).  The fill
        is the documentation layer ``% fill``, which plotters skip.
    palette : dict, optional
        Name -> colour (``"#rrggbb"`` or three numbers in 0..1) of the
        objects (``fill="object"``) or labels; ``"background"`` fills the
        background too.  Every name shown must have one.
    hatch : dict, optional
        Hatch the regions for a plotter (``fills.check_hatch``): ``by``
        ("band", "label" or "object"), ``spacing`` (px), ``angle``
        (degrees), ``cross``, ``margin`` (px kept clear of every line) and
        ``values`` (per band, label or object: its own settings, or None).
        Each value is a layer of its own, numbered 100 + its index.
    regions : PlanarMap, optional
        The planar map to fill (``linegeo.planar_map``); else made from
        ``drawing`` and ``model``.
    model : Model, optional
        The model drawn: what the regions are made from, and the material
        colours.

    Returns
    -------
    SvgReport
    """
    text, report = svg_document(drawing, style, hidden, mm_per_px, join, order, metadata, fill, palette, hatch,
                                regions, model)
    Path(path).write_text(text, encoding="utf-8")
    return report


def svg_to_png(svg_text: str, path, width=None, height=None, background="white"):
    """Rasterise SVG text with cairosvg (a real SVG renderer) to a PNG file."""
    try:
        import cairosvg
    except (ImportError, OSError) as exc:  # OSError: the cairo library is missing
        raise LinegeoError(f"PNG output needs cairosvg and the cairo library: {exc}") from None
    cairosvg.svg2png(bytestring=svg_text.encode("utf-8"), write_to=str(path), output_width=width,
                     output_height=height, background_color=background)
