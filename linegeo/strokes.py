"""Strokes whose width varies along a line (by depth, tapered ends) as
filled outlines: SVG has no variable-width stroke.

Each path's points are offset by half their width to either side along the
mean normal of their two segments (a miter, capped at twice the width), and
the two sides joined into one closed ring (two, for a closed line), filled
with the non-zero rule so the ring's folds at sharp turns stay filled.
"""

from __future__ import annotations

import numpy as np


def resample(xy, depth, poff, closed, step: float):
    """CSR paths ``xy (P, 2)``, ``depth (P,)`` with points added so no
    segment of an open path is longer than ``step`` px (a taper's width
    changes within a segment; closed paths are kept as they are)."""
    n = np.diff(poff)
    path = np.repeat(np.arange(len(n)), n)
    last = np.zeros(len(xy), bool)
    last[poff[1:] - 1] = True
    seg = ~last & ~np.asarray(closed, bool)[path]
    L = np.zeros(len(xy))
    L[seg] = np.hypot(*(xy[np.flatnonzero(seg) + 1] - xy[seg]).T)
    k = np.where(seg, np.maximum(np.ceil(L / step), 1), 1).astype(np.int64)  # points each point stands for
    i = np.repeat(np.arange(len(xy)), k)
    f = (np.arange(k.sum()) - np.repeat(np.cumsum(k) - k, k)) / k[i]
    j = np.minimum(i + 1, len(xy) - 1)
    out_xy = xy[i] + f[:, None] * (xy[j] - xy[i])
    out_z = depth[i] + f * (depth[j] - depth[i])
    counts = np.bincount(path[i], minlength=len(n))
    return out_xy, out_z, np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)


def path_widths(xy, depth, poff, closed, width: float, style: dict, depth_range) -> np.ndarray:
    """The width at every point of CSR paths ``xy``: ``width`` times the
    depth scale (``style["depth"]``: ``near`` at the nearest depth of
    ``depth_range``, ``far`` at the farthest) times the taper
    (``style["taper"]["length"]`` px from each end of an open path)."""
    w = np.full(len(xy), float(width))
    near, far = style["depth"]["near"], style["depth"]["far"]
    if near != far:
        lo, hi = depth_range
        t = np.clip((depth - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.zeros(len(xy))
        w *= near + t * (far - near)
    taper = style["taper"]["length"]
    if taper > 0 and len(xy):
        n = np.diff(poff)
        path = np.repeat(np.arange(len(n)), n)
        step = np.zeros(len(xy))
        inner = np.ones(len(xy), bool)
        inner[poff[:-1]] = False
        step[inner] = np.hypot(*(xy[inner] - xy[np.flatnonzero(inner) - 1]).T)
        s = np.cumsum(step)
        s -= np.repeat(s[poff[:-1]], n)
        total = np.repeat(s[poff[1:] - 1], n)
        scale = np.clip(np.minimum(s, total - s) / taper, 0.0, 1.0)
        w *= np.where(np.asarray(closed)[path], 1.0, scale)
    return w


def outline_elements(p, poff, closed, widths, head: str) -> str:
    """One ``<path>`` per CSR path of points ``p``: its outline for
    per-point ``widths``, as ``head`` (an opening ``<path`` with its
    attributes) then ``d``."""
    out = []
    n = np.diff(poff)
    for i in range(len(n)):  # (one string per path of the drawing, as path_elements makes them)
        a, b = poff[i], poff[i + 1]
        if b - a < 2:
            continue
        q, w = p[a:b], widths[a:b]
        left, right = _sides(q, w, bool(closed[i]))
        if closed[i]:
            d = "M" + _coords(left) + "Z M" + _coords(right[::-1]) + "Z"
        else:
            d = "M" + _coords(np.concatenate([left, right[::-1]])) + "Z"
        out.append(f'{head} d="{d}"/>')
    return "\n".join(out)


def _sides(q, w, closed):
    d = np.diff(q, axis=0)
    if closed:
        d = np.concatenate([d, q[:1] - q[-1:]])
    L = np.hypot(*d.T)
    u = np.divide(d, L[:, None], out=np.zeros_like(d), where=L[:, None] > 0)
    if closed:
        before, after = np.roll(u, 1, axis=0), u
    else:
        before = np.concatenate([u[:1], u])
        after = np.concatenate([u, u[-1:]])
    t = before + after
    tn = np.hypot(*t.T)
    t = np.divide(t, tn[:, None], out=after.copy(), where=tn[:, None] > 1e-9)
    normal = np.column_stack([-t[:, 1], t[:, 0]])
    cos = np.abs(np.einsum("ij,ij->i", normal, np.column_stack([-after[:, 1], after[:, 0]])))
    miter = 1.0 / np.maximum(cos, 0.5)  # capped at twice the half-width
    off = normal * (0.5 * w * miter)[:, None]
    return q + off, q - off


def _coords(xy) -> str:
    return " ".join(f"{x:.2f},{y:.2f}" for x, y in xy.tolist())
