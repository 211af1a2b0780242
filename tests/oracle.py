"""Dense visibility oracle and the 26-camera protocol used to check ``draw``.

``disagreement`` samples every segment of every piece of a ``Drawing``
every half pixel (in the image) and ray-casts each sample on its own with
``linegeo.rays.occluder_count`` (with the ``exclude`` faces and ``min_dist``
of the segment's first point, which the drawing records for exactly this
purpose).  A sample disagrees when the oracle calls it visible and the
piece hidden, or the other way round; the result is the disagreeing
fraction of the drawn length in pixels.  ``draw`` casts one ray per piece
and relies on its cuts being in the right places; the oracle casts one ray
per half pixel and relies on nothing.

``cameras`` is the protocol's set of 26 views around a target: the
directions of the 3 x 3 x 3 grid minus its centre.  Exactly axis-aligned
views of axis-aligned parts (a cube face seen face on, a cylinder seen
along its axis) put lines exactly on top of occluding contours in the
image, where visibility is undefined (a sample on the line is as much in
front of the contour as behind it); ``tilt`` nudges every direction by one
fixed generic vector before normalising, so no view is degenerate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import linegeo
from linegeo.rays import occluder_count

#: the fixed generic nudge of the protocol's view directions
NUDGE = np.array([0.31, -0.17, 0.23])


@dataclass(frozen=True)
class Verdict:
    """What the oracle found for one drawing.

    Attributes
    ----------
    fraction : float
        Disagreeing length / total length (pixels); 0 for an empty drawing.
    wrong_px, total_px : float
        Disagreeing and total drawn length in pixels.
    samples : int
    oracle_qi : (N,) int64
        The oracle's QI at each sample.
    drawn_qi : (N,) int64
        The QI ``draw`` gave the sample's piece.
    piece : (N,) int64
        The piece of each sample.
    weight : (N,) float64
        Pixel length each sample stands for.
    """

    fraction: float
    wrong_px: float
    total_px: float
    samples: int
    oracle_qi: np.ndarray
    drawn_qi: np.ndarray
    piece: np.ndarray
    weight: np.ndarray

    @property
    def wrong(self) -> np.ndarray:
        return (self.oracle_qi == 0) != (self.drawn_qi == 0)


def samples(drawing, spacing=0.5):
    """Sample points along every piece segment, about ``spacing`` pixels
    apart (at least one per segment, at sub-segment midpoints).

    Returns ``(points, first_point, piece, weight)``: 3D samples, the
    drawing point each sample's segment starts at, the piece, the pixel
    length each sample stands for.
    """
    seg, piece = drawing.polylines().segments()
    a, b = seg[:, 0], seg[:, 1]
    length = np.linalg.norm(drawing.pixels[b] - drawing.pixels[a], axis=1)
    length = np.nan_to_num(length, nan=0.0)
    n = np.maximum(np.ceil(length / spacing).astype(np.int64), 1)
    sid = np.repeat(np.arange(len(seg)), n)
    k = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
    t = (k + 0.5) / n[sid]
    P = drawing.points[a[sid]] + t[:, None] * (drawing.points[b[sid]] - drawing.points[a[sid]])
    w = (length / n)[sid]
    return P, a[sid], piece[sid], w


def disagreement(model, drawing, spacing=0.5) -> Verdict:
    """Compare the visibility ``draw`` gave every piece with a ray per sample."""
    P, first, piece, w = samples(drawing, spacing)
    if len(P) == 0:
        z = np.zeros(0, np.int64)
        return Verdict(0.0, 0.0, 0.0, 0, z, z, z, np.zeros(0))
    qi = occluder_count(model, drawing.camera, P, drawing.exclude[first], drawing.min_dist[first])
    drawn = drawing.qi[piece]
    wrong = (qi == 0) != (drawn == 0)
    total = float(w.sum())
    bad = float(w[wrong].sum())
    return Verdict(bad / total if total > 0 else 0.0, bad, total, len(P), qi, drawn, piece, w)


def directions(tilt=0.05):
    """The 26 unit view directions (from the target to the eye) of the
    3 x 3 x 3 grid, each nudged by ``tilt * NUDGE`` then normalised."""
    out = []
    for x in (-1, 0, 1):
        for y in (-1, 0, 1):
            for z in (-1, 0, 1):
                if x == y == z == 0:
                    continue
                v = np.array([x, y, z], np.float64) + tilt * NUDGE
                out.append(v / np.linalg.norm(v))
    return out


def cameras(radius, target=(0.0, 0.0, 0.0), ortho=False, size=(320, 240), tilt=0.05, fov=40.0):
    """The protocol's 26 cameras at ``radius`` from ``target``: perspective
    (``fov`` degrees) or orthographic (view height ``radius``)."""
    target = np.asarray(target, np.float64)
    out = []
    for v in directions(tilt):
        up = (0.0, 0.0, 1.0) if abs(v[2]) < 0.99 else (0.0, 1.0, 0.0)
        eye = target + radius * v
        if ortho:
            out.append(linegeo.Camera.ortho(eye, target, up, height=radius, size=size))
        else:
            out.append(linegeo.Camera.look_at(eye, target, up, fov=fov, size=size))
    return out


def protocol(model, radius, target=(0.0, 0.0, 0.0), smooth=False, size=(320, 240), tilt=0.05, max_qi=None,
             **draw_options):
    """Draw ``model`` from the 26 perspective and 26 orthographic cameras
    and ask the oracle about each drawing (``draw_options``: more of
    ``draw``'s arguments, such as ``lines``).

    Returns ``(fraction, worst, rows)``: the disagreeing fraction of the
    total length over all views, the worst view's ``(fraction, label)``,
    and a row ``(label, verdict)`` per view.
    """
    rows = []
    for ortho in (False, True):
        for i, cam in enumerate(cameras(radius, target, ortho, size, tilt)):
            d = linegeo.draw(model, cam, smooth=smooth, max_qi=max_qi, **draw_options)
            label = f"{'ortho' if ortho else 'persp'} #{i} eye={np.round(cam.eye, 3).tolist()}"
            rows.append((label, disagreement(model, d)))
    wrong = sum(v.wrong_px for _, v in rows)
    total = sum(v.total_px for _, v in rows)
    worst = max(((v.fraction, label) for label, v in rows), default=(0.0, ""))
    return (wrong / total if total > 0 else 0.0), worst, rows


def crosses_exactly(model, point, direction, own) -> bool:
    """Whether the ray from ``point`` along ``direction`` crosses a face
    other than ``own``, by a float64 test against every face (Moeller and
    Trumbore; no BVH and no tolerances): the check of last resort for the
    few samples where the float32 rays' tolerances decide, a grazing ray
    whose exit lies a hair away."""
    T = model.vertices[model.faces]
    e1, e2 = T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    h = np.cross(direction, e2)
    det = np.einsum("ij,ij->i", e1, h)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = point - T[:, 0]
        u = np.einsum("ij,ij->i", s, h) / det
        q = np.cross(s, e1)
        v = (q @ direction) / det
        t = np.einsum("ij,ij->i", e2, q) / det
    hit = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & np.isfinite(t)
    hit[np.asarray(own)[np.asarray(own) >= 0]] = False
    return bool(hit.any())
