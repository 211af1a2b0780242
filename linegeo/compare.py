"""Object-space lines against screen-space detectors: rasterised lines, the
matching metrics, and the report that ``linegeo compare`` writes."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .drawing import Drawing
from .lines import Kind, kind_code

#: default match tolerance in pixels
TOLERANCE = 1.5


def rasterize(drawing: Drawing, visible_only: bool = True, step: float = 0.25) -> np.ndarray:
    """The drawing's lines as an ``(H, W)`` image of kind codes (0 = none),
    1 px wide: each segment is sampled every ``step`` px and the pixel under
    each sample is set.  Where lines overlap the lower kind code wins."""
    W, H = drawing.camera.width, drawing.camera.height
    d = drawing.select(drawing.visible) if visible_only else drawing
    seg, line = d.polylines().segments()
    return rasterize_segments(d.pixels[seg[:, 0]], d.pixels[seg[:, 1]], d.kinds[line], W, H, step)


def rasterize_segments(a, b, codes, W, H, step: float = 0.25) -> np.ndarray:
    """Pixel segments ``a -> b`` (``(S, 2)`` each) as an ``(H, W)`` int8
    image of their ``codes`` (0 = none): each segment, clipped to the image,
    is sampled every ``step`` px (ends included) and the pixel
    ``floor(x), floor(y)`` under each sample set.  Where segments overlap
    the lower code wins.  Non-finite segments are skipped."""
    img = np.zeros((H, W), np.int8)
    a, b = np.asarray(a, np.float64).reshape(-1, 2), np.asarray(b, np.float64).reshape(-1, 2)
    codes = np.broadcast_to(np.asarray(codes, np.int8), (len(a),))
    ok = np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1)
    a, b, code = _clip_to_image(a[ok], b[ok], codes[ok], W, H)
    L = np.linalg.norm(b - a, axis=1)
    n = np.maximum(np.ceil(L / step).astype(np.int64), 1) + 1
    sid = np.repeat(np.arange(len(a)), n)
    t = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.maximum(n[sid] - 1, 1)
    p = a[sid] + t[:, None] * (b[sid] - a[sid])
    col, row = np.floor(p[:, 0]).astype(np.int64), np.floor(p[:, 1]).astype(np.int64)
    inside = (col >= 0) & (col < W) & (row >= 0) & (row < H)
    kind = code[sid][inside]
    order = np.argsort(-kind, kind="stable")  # lower codes written last, so they win
    img[row[inside][order], col[inside][order]] = kind[order]
    return img


def _clip_to_image(a, b, line, W, H, margin=1.0):
    """Clip segments to the image (plus a margin), Liang-Barsky, so a
    segment reaching far off the image is sampled only where it shows."""
    d = b - a
    t0, t1 = np.zeros(len(a)), np.ones(len(a))
    for k, (lo, hi) in enumerate(((-margin, W + margin), (-margin, H + margin))):
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = (lo - a[:, k]) / d[:, k]
            tb = (hi - a[:, k]) / d[:, k]
        flat = d[:, k] == 0
        inside = (a[:, k] >= lo) & (a[:, k] <= hi)
        t0 = np.where(flat, np.where(inside, t0, 1.0), np.maximum(t0, np.minimum(ta, tb)))
        t1 = np.where(flat, np.where(inside, t1, 0.0), np.minimum(t1, np.maximum(ta, tb)))
    keep = t1 >= t0
    a2 = a[keep] + t0[keep, None] * d[keep]
    b2 = a[keep] + t1[keep, None] * d[keep]
    return a2, b2, line[keep]


@dataclass(frozen=True)
class Match:
    """Precision, recall and F1 of a detector against object-space lines."""

    precision: float
    recall: float
    f1: float
    detected: int
    reference: int

    def as_dict(self):
        return {"precision": self.precision, "recall": self.recall, "f1": self.f1,
                "detected_px": self.detected, "reference_px": self.reference}


def _f1(p, r):
    return 0.0 if p + r == 0 else 2 * p * r / (p + r)


def match(detected: np.ndarray, reference: np.ndarray, tolerance: float = TOLERANCE) -> Match:
    """Match two boolean line images within ``tolerance`` px (Euclidean
    distance transform): precision is the share of detected pixels within
    the tolerance of a reference pixel, recall the share of reference pixels
    within it of a detected pixel."""
    detected, reference = np.asarray(detected, bool), np.asarray(reference, bool)
    nd, nr = int(detected.sum()), int(reference.sum())
    dist_to_ref = ndimage.distance_transform_edt(~reference) if nr else np.full(detected.shape, np.inf)
    dist_to_det = ndimage.distance_transform_edt(~detected) if nd else np.full(detected.shape, np.inf)
    p = float((dist_to_ref[detected] <= tolerance).mean()) if nd else 0.0
    r = float((dist_to_det[reference] <= tolerance).mean()) if nr else 0.0
    return Match(p, r, _f1(p, r), nd, nr)


def compare_detector(edges: np.ndarray, lines: np.ndarray, tolerance: float = TOLERANCE) -> dict:
    """Metrics of one detector against rasterised lines (kind codes).

    Overall precision/recall/F1, and per kind: recall of that kind's pixels,
    the share of detected pixels that lie within the tolerance of that kind
    (``share``), and F1 of (share, recall).  ``false_lines`` is the share of
    detected pixels that match no object-space line; ``missed`` lists per
    kind the share of its pixels the detector misses.
    """
    overall = match(edges, lines > 0, tolerance)
    false_lines = 1.0 - overall.precision if overall.detected else 0.0  # nothing detected: nothing false
    out = {"overall": overall.as_dict(), "per_kind": {}, "false_lines": false_lines, "missed": {}}
    nd = int(edges.sum())
    for k in Kind:
        ref = lines == k
        if not ref.any():
            continue
        m = match(edges, ref, tolerance)
        share = m.precision  # detected pixels explained by this kind
        out["per_kind"][k.label] = {"recall": m.recall, "share": share, "f1": _f1(share, m.recall),
                                    "reference_px": m.reference}
        out["missed"][k.label] = 1.0 - m.recall
    out["overall"]["detected_px"] = nd
    return out


def overlay(edges: np.ndarray, lines: np.ndarray, tolerance: float = TOLERANCE) -> np.ndarray:
    """RGB image: matched line pixels green, missed object-space lines red,
    false screen-space pixels blue, on white."""
    ref = lines > 0
    dist_to_ref = ndimage.distance_transform_edt(~ref) if ref.any() else np.full(ref.shape, np.inf)
    dist_to_det = ndimage.distance_transform_edt(~edges) if edges.any() else np.full(ref.shape, np.inf)
    img = np.full(ref.shape + (3,), 255, np.uint8)
    img[ref & (dist_to_det <= tolerance)] = (30, 160, 60)
    img[ref & (dist_to_det > tolerance)] = (220, 40, 40)
    img[edges & (dist_to_ref > tolerance)] = (40, 80, 220)
    return img


def markdown_table(results: dict) -> str:
    """The metrics as a Markdown table: one row per detector."""
    kinds = sorted({k for r in results.values() for k in r["per_kind"]}, key=lambda k: int(kind_code(k)))
    head = "| detector | precision | recall | F1 | false lines | " + " | ".join(f"recall {k}" for k in kinds) + " |"
    sep = "|---|---:|---:|---:|---:|" + "---:|" * len(kinds)
    rows = [head, sep]
    for name, r in results.items():
        o = r["overall"]
        per = " | ".join(f"{r['per_kind'][k]['recall']:.3f}" if k in r["per_kind"] else "-" for k in kinds)
        rows.append(f"| {name} | {o['precision']:.3f} | {o['recall']:.3f} | {o['f1']:.3f} | "
                    f"{r['false_lines']:.3f} | {per} |")
    return "\n".join(rows) + "\n"


def report_json(results: dict, meta: dict) -> str:
    return json.dumps({"meta": meta, "detectors": results}, indent=2)
