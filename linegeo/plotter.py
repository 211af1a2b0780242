"""A drawing as a ``vpype.Document``: the plotter users' line data model.

One layer per SVG layer, numbered as ``write_svg`` numbers them (the kind;
hidden lines the kind plus 20, or by QI level with ``hidden.levels``), each
named and given the layer's pen colour and width.  Coordinates are vpype's
CSS pixels (1/96 inch) at the SVG's page scale, cropped to the page, so
the document is what ``vpype read`` makes of linegeo's SVG.
"""

from __future__ import annotations

import numpy as np

from .drawing import Drawing
from .errors import LinegeoError
from .lines import Kind

#: vpype's unit: CSS pixels per millimetre
PX_PER_MM = 96.0 / 25.4


def to_vpype(drawing: Drawing, hidden: str = "omit", style=None, mm_per_px: float = 0.25):
    """``drawing`` as a ``vpype.Document`` (see the module's docstring).

    Parameters
    ----------
    drawing : Drawing
    hidden : {"omit", "dashed", "thin"}
        Leave hidden lines out, or put them in layers of their own (vpype
        has no dashes: both modes give the same lines).
    style : dict or path, optional
        The SVG style (``styles.check_style``): pen colours and widths, and
        ``hidden.levels``.
    mm_per_px : float
        The SVG's page scale.
    """
    try:
        import vpype
    except ImportError:
        raise LinegeoError("to_vpype needs vpype (pip install 'linegeo[plot]')") from None
    from .svg import HIDDEN_LAYER, HIDDEN_MODES, layered_paths
    from .styles import OTHER_KIND_STYLE, check_style

    if hidden not in HIDDEN_MODES:
        raise LinegeoError(f"hidden must be one of {', '.join(HIDDEN_MODES)}, got {hidden!r}")
    if not (np.isfinite(mm_per_px) and mm_per_px > 0):
        raise LinegeoError(f"mm_per_px must be positive, got {mm_per_px!r}")
    st = check_style(style)
    scale = mm_per_px * PX_PER_MM
    d, pt, poff, closed, src, qi, layer, _ = layered_paths(drawing, hidden, st)
    doc = vpype.Document(page_size=(drawing.camera.width * scale, drawing.camera.height * scale))
    # each path's points, a closed one's first point again at its end
    n = np.diff(poff)
    c = n + closed
    local = np.arange(c.sum()) - np.repeat(np.cumsum(c) - c, c)
    rows = pt[np.repeat(poff[:-1], c) + np.where(local < np.repeat(n, c), local, 0)]
    xy = d.pixels[rows] * scale
    lines = np.split(xy[:, 0] + 1j * xy[:, 1], np.cumsum(c)[:-1])  # (vpype's model: an array per line)
    for key in np.unique(layer).tolist():  # (one per layer: a few)
        lc = vpype.LineCollection([lines[i] for i in np.flatnonzero(layer == key).tolist()])
        lc.crop(0.0, 0.0, *doc.page_size)  # (the page: as the SVG shows, and vpype reads it)
        q, kind = key // HIDDEN_LAYER, Kind(key % HIDDEN_LAYER)
        s = st.get(kind.label, OTHER_KIND_STYLE)
        width = float(s["width"]) * (1.0 if q == 0 else float(st["hidden"]["width_scale"]) ** q
                                     if hidden == "thin" else 1.0)
        doc.add(lc, layer_id=int(key))
        doc.layers[int(key)].set_property(vpype.METADATA_FIELD_NAME, f"{'' if q == 0 else 'hidden '}{kind.label}")
        doc.layers[int(key)].set_property(vpype.METADATA_FIELD_COLOR, vpype.Color(s["stroke"]))
        doc.layers[int(key)].set_property(vpype.METADATA_FIELD_PEN_WIDTH, width * scale)
    return doc
