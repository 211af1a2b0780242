"""Screen-space lines: a G-buffer rendered headless with moderngl, and the
classic edge detectors on it (Saito and Takahashi 1990; Decaudin 1996).

``gbuffer`` renders with the camera's exact projection (OpenGL matrices
from ``Camera``), so pixel ``(row, col)`` is the pixel whose centre is
``(col + 0.5, row + 0.5)`` in ``Camera.project``'s convention.  The shaders
(``linegeo/shaders/gbuffer.*``) are the ones the viewer's post-process uses.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

from .camera import Camera
from .errors import LinegeoError
from .model import Model
from .rays import NEAR_PLANE  # (times the model scale) where the lines are cut too

SHADERS = Path(__file__).resolve().parent / "shaders"


def shader_source(name: str) -> str:
    """Text of a shader shipped in ``linegeo/shaders``."""
    return (SHADERS / name).read_text()


@dataclass(frozen=True, eq=False)
class GBuffer:
    """Per-pixel geometry of a view; rows go down from the top.

    Attributes
    ----------
    depth : (H, W) float32
        Camera z (linear depth); ``inf`` where nothing is drawn.
    normals : (H, W, 3) float32
        View-space unit normals (x right, y up, z towards the eye); 0 where
        empty.
    face : (H, W) int64
        Face index, -1 where empty.
    label : (H, W) int64
        Face label (``Model.labels``), -1 where empty.
    mask : (H, W) bool
        Covered pixels.
    """

    depth: np.ndarray
    normals: np.ndarray
    face: np.ndarray
    label: np.ndarray
    mask: np.ndarray


def context_backends(platform: str = None) -> list:
    """The moderngl standalone-context backends to try, in order, as
    ``(name, keyword arguments)``: on Linux EGL (no display needed; Mesa's
    llvmpipe will do), then GLX (a display); elsewhere the platform's own,
    which is moderngl's default there (CGL on macOS, WGL on Windows)."""
    platform = sys.platform if platform is None else platform
    if platform.startswith("linux"):
        return [("EGL", {"backend": "egl"}), ("GLX", {})]
    if platform == "darwin":
        return [("CGL", {})]
    if platform in ("win32", "cygwin"):
        return [("WGL", {})]
    return [("default", {})]


def create_context():
    """A headless OpenGL 3.3+ context: EGL on Linux (no display needed), else
    the platform's own (``context_backends``).  A ``LinegeoError`` of one
    line says what each backend answered when none gives one."""
    try:
        import moderngl
    except ImportError as exc:
        raise LinegeoError(f"screen-space rendering needs moderngl: {exc}") from None
    failed = []
    for name, kwargs in context_backends():
        try:
            return moderngl.create_standalone_context(require=330, **kwargs)
        except Exception as exc:
            why = " ".join(str(exc).split()) or type(exc).__name__
            failed.append(f"{name}: {why}")
    raise LinegeoError(f"no OpenGL 3.3 context could be created ({'; '.join(failed)})")


def gbuffer_program(ctx):
    return ctx.program(vertex_shader=shader_source("gbuffer.vert"), fragment_shader=shader_source("gbuffer.frag"))


def triangle_buffer(model: Model) -> np.ndarray:
    """Un-indexed corners: position (3 f32), face normal (3 f32), face id (i32)."""
    F = model.faces
    m = len(F)
    rec = np.zeros(3 * m, dtype=[("p", "f4", 3), ("n", "f4", 3), ("f", "i4")])
    rec["p"] = model.vertices[F.ravel()]
    rec["n"] = np.repeat(model.face_normals, 3, axis=0)
    rec["f"] = np.repeat(np.arange(m, dtype=np.int32), 3)
    return rec


def gbuffer(model: Model, camera: Camera, ctx=None) -> GBuffer:
    """Render the G-buffer of ``model`` seen by ``camera`` (headless)."""
    if not isinstance(model, Model) or not isinstance(camera, Camera):
        raise LinegeoError("gbuffer needs a linegeo.Model and a linegeo.Camera")
    own = ctx is None
    ctx = create_context() if own else ctx
    try:
        W, H = camera.width, camera.height
        # Near and far hug the model's bounding sphere (24-bit depth: a loose
        # near plane makes close parallel surfaces fight); what lies behind
        # the eye's plane is clipped, as draw() does not see it either.
        centre = 0.5 * (model.bounds[0] + model.bounds[1])
        radius = 0.5 * model.scale
        zc = float((centre - camera.eye) @ camera.forward)
        near = max(zc - 1.01 * radius, NEAR_PLANE * model.scale)
        far = max(zc + 1.01 * radius, 2 * near)
        prog = gbuffer_program(ctx)
        prog["view"].write(camera.view_matrix().T.astype("f4").tobytes())
        prog["projection"].write(camera.projection_matrix(near, far).T.astype("f4").tobytes())
        vbo = ctx.buffer(triangle_buffer(model).tobytes())
        vao = ctx.vertex_array(prog, [(vbo, "3f 3f 1i", "in_position", "in_normal", "in_face")])
        depth_tex = ctx.texture((W, H), 1, dtype="f4")
        normal_tex = ctx.texture((W, H), 4, dtype="f4")
        face_tex = ctx.texture((W, H), 1, dtype="i4")
        zbuf = ctx.depth_renderbuffer((W, H))
        fbo = ctx.framebuffer(color_attachments=[depth_tex, normal_tex, face_tex], depth_attachment=zbuf)
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        ctx.enable(ctx.DEPTH_TEST)
        ctx.disable(ctx.CULL_FACE)
        vao.render()
        depth = np.frombuffer(depth_tex.read(), dtype="f4").reshape(H, W)[::-1]
        normals = np.frombuffer(normal_tex.read(), dtype="f4").reshape(H, W, 4)[::-1, :, :3]
        face = np.frombuffer(face_tex.read(), dtype="i4").reshape(H, W)[::-1].astype(np.int64) - 1
        for obj in (vao, vbo, fbo, zbuf, depth_tex, normal_tex, face_tex, prog):
            obj.release()
    finally:
        if own:
            ctx.release()
    mask = face >= 0
    depth = np.where(mask, depth, np.inf).astype(np.float32)
    normals = np.where(mask[..., None], normals, 0).astype(np.float32)
    label = np.where(mask, model.labels[np.maximum(face, 0)], -1)
    return GBuffer(depth, normals, face, label, mask)


# -- detectors ----------------------------------------------------------------
def _background_depth(gb: GBuffer) -> np.ndarray:
    """Depth with the background pushed far behind everything (finite)."""
    d = gb.depth.astype(np.float64)
    far = 4.0 * float(d[gb.mask].max()) if gb.mask.any() else 1.0
    return np.where(gb.mask, d, far)


def depth_edges(gb: GBuffer, threshold: float = 0.05, operator: str = "sobel"):
    """Depth discontinuities: the gradient of linear depth relative to the
    depth itself (so distant objects are not lost), above ``threshold``.

    ``operator`` is ``"sobel"`` (3x3, normalised so a unit step gives about
    1) or ``"roberts"`` (2x2 cross).  A pixel is marked only on the near
    side of a jump, where the line lies.  Returns ``(edges, strength)``.
    """
    d = _background_depth(gb)
    if operator == "sobel":
        gx = ndimage.sobel(d, axis=1, mode="nearest") / 4.0
        gy = ndimage.sobel(d, axis=0, mode="nearest") / 4.0
        g = np.hypot(gx, gy)
    elif operator == "roberts":
        p = np.pad(d, ((0, 1), (0, 1)), mode="edge")
        block = np.hypot(p[1:, 1:] - p[:-1, :-1], p[1:, :-1] - p[:-1, 1:])  # per 2x2 block
        # a pixel takes the largest of the four blocks it belongs to, so a
        # step is seen whichever side of it the near surface is on
        b = np.pad(block, ((1, 0), (1, 0)), mode="edge")
        g = np.maximum(np.maximum(b[1:, 1:], b[:-1, 1:]), np.maximum(b[1:, :-1], b[:-1, :-1]))
    else:
        raise LinegeoError(f"operator must be 'sobel' or 'roberts', got {operator!r}")
    strength = g / d
    # near side: some 8-neighbour is farther by more than the threshold
    farther = ndimage.maximum_filter(d, size=3, mode="nearest") > d * (1.0 + threshold)
    edges = (strength > threshold) & gb.mask & farther
    return edges, strength


def normal_edges(gb: GBuffer, angle: float = 30.0):
    """Normal discontinuities: the angle (degrees) between a pixel's normal
    and a 4-neighbour's above ``angle``.  Returns ``(edges, strength)``
    with the strength in degrees."""
    n = gb.normals.astype(np.float64)
    best = np.zeros(gb.mask.shape)
    for dy, dx in ((0, 1), (1, 0), (0, -1), (-1, 0)):  # four neighbours, not pixels
        m = np.roll(n, (dy, dx), axis=(0, 1))
        ok = np.roll(gb.mask, (dy, dx), axis=(0, 1)) & gb.mask
        c = np.clip(np.einsum("ijk,ijk->ij", n, m), -1.0, 1.0)
        a = np.where(ok, np.degrees(np.arccos(c)), 0.0)
        best = np.maximum(best, a)
    best[0, :] = best[-1, :] = 0.0  # np.roll wraps around the border
    best[:, 0] = best[:, -1] = 0.0
    return (best > angle) & gb.mask, best


def label_edges(gb: GBuffer):
    """Label discontinuities (material boundaries) between covered pixels.
    Returns ``(edges, strength)`` with strength 1 on an edge."""
    lab = gb.label
    edge = np.zeros(lab.shape, bool)
    for axis in (0, 1):
        a = np.swapaxes(lab, 0, axis)
        m = np.swapaxes(gb.mask, 0, axis)
        d = (a[1:] != a[:-1]) & m[1:] & m[:-1]
        e = np.swapaxes(edge, 0, axis)
        e[1:] |= d
    return edge, edge.astype(np.float64)


def combined_edges(gb: GBuffer, depth_threshold=0.05, angle=30.0):
    """Depth, normal and label edges together.  Returns ``(edges, strength)``
    with strength the number of detectors that fired."""
    a, _ = depth_edges(gb, depth_threshold)
    b, _ = normal_edges(gb, angle)
    c, _ = label_edges(gb)
    return a | b | c, a.astype(np.float64) + b + c


DETECTORS = {
    "depth": depth_edges,
    "normal": normal_edges,
    "label": label_edges,
    "combined": combined_edges,
}
