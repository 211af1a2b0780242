"""Rendering without a window: a standalone OpenGL context
(``linegeo.screen.create_context``: EGL on Linux, CGL on macOS, WGL on
Windows), an offscreen framebuffer, and images read back as numpy arrays.

    h = Headless(Scene.from_path("mesh.obj"))
    image = h.frame(camera, settings)          # (H, W, 3) uint8, rows down
    h.save(image, "frame.png")
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from linegeo import Camera
from linegeo.screen import create_context

from .renderer import Renderer
from .scene import Scene
from .settings import Settings


class _current:
    """Make ``ctx`` current and leave it current (a shared context is used
    directly by its owner afterwards, as ``linegeo.screen.gbuffer`` does)."""

    def __init__(self, ctx):
        self.ctx = ctx

    def __enter__(self):
        self.ctx.__enter__()
        return self.ctx

    def __exit__(self, *exc):
        return False


class Headless:
    """A ``Renderer`` on an offscreen framebuffer.

    Parameters
    ----------
    scene : Scene
    settings : Settings, optional
        Default settings of ``frame``.
    ctx : moderngl.Context, optional
        A context to share (the tests use one per module); else one is
        created and released by ``release``.
    """

    def __init__(self, scene: Scene, settings: Settings | None = None, ctx=None):
        self.own = ctx is None
        self.ctx = create_context() if ctx is None else ctx
        self.scene = scene
        self.settings = settings or Settings()
        with _current(self.ctx):
            self.renderer = Renderer(self.ctx, scene, self.settings)
        self._fbos: dict = {}
        self._last = None  # the framebuffer the last frame can be read from

    def _fbo(self, size, samples=0):
        """The frame's framebuffer (multisampled with ``samples`` > 1) and
        the single-sample one it resolves into for reading."""
        key = (size, samples)
        found = self._fbos.get(key)
        if found is None:
            self._release_fbos()  # one size at a time is the common case
            n = samples if samples > 1 else 0
            colour = self.ctx.renderbuffer(size, 4, samples=n)
            depth = self.ctx.depth_renderbuffer(size, samples=n)
            fbo = self.ctx.framebuffer([colour], depth)
            resolve = fbo if not n else self.ctx.framebuffer([self.ctx.renderbuffer(size, 4)])
            found = self._fbos[key] = (fbo, resolve)
        return found

    def _release_fbos(self):
        done = set()
        for fbo, resolve in self._fbos.values():
            for f in (fbo, resolve):
                if id(f) in done:
                    continue
                done.add(id(f))
                for a in (*f.color_attachments, f.depth_attachment):
                    if a is not None:
                        a.release()
                f.release()
        self._fbos.clear()

    def draw(self, camera: Camera, settings: Settings | None = None, text=None, lines="sync"):
        """Render one frame into the offscreen framebuffer (no read back).
        ``lines``: the object-space lines exact (``"sync"``: ``linegeo.draw``)
        or ``"live"`` (made every frame, as while the camera moves)."""
        settings = settings or self.settings
        with _current(self.ctx):  # other contexts may have been made current since
            fbo, resolve = self._fbo(camera.size, settings.msaa)
            if settings.split:
                self.renderer.render_split(camera, settings, fbo, lines=lines)
            else:
                self.renderer.render(camera, settings, fbo, text=text, lines=lines)
            if resolve is not fbo:
                self.ctx.copy_framebuffer(resolve, fbo)  # the samples averaged into one pixel each
            self._last = resolve
        return resolve

    def read(self, camera: Camera) -> np.ndarray:
        """The last frame as ``(H, W, 3)`` uint8, row 0 at the top."""
        W, H = camera.size
        with _current(self.ctx):
            data = self._last.read(components=3, viewport=(0, 0, W, H))
        return np.frombuffer(data, np.uint8).reshape(H, W, 3)[::-1].copy()

    def frame(self, camera: Camera, settings: Settings | None = None, text=None, lines="sync") -> np.ndarray:
        """Render and read one frame."""
        self.draw(camera, settings, text, lines)
        return self.read(camera)

    def edge_mask(self, camera: Camera, settings: Settings | None = None) -> np.ndarray:
        """The screen-space detectors' output ``(H, W)`` bool, rows down (the
        mask before it is grown to ``screen_width``)."""
        with _current(self.ctx):
            t = self.renderer.screen_edges(camera, settings or self.settings)
            data = t.edges.read()
        W, H = camera.size
        e = np.frombuffer(data, np.uint8).reshape(H, W)[::-1]
        return e > 127

    def finish(self) -> None:
        """Wait for the GPU (for timings)."""
        with _current(self.ctx):
            self.ctx.finish()

    def release(self) -> None:
        with _current(self.ctx):
            self.renderer.release()
            self._release_fbos()
        if self.own:
            self.ctx.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()

    @staticmethod
    def save(image: np.ndarray, path) -> None:
        """Write an ``(H, W, 3)`` uint8 image as PNG (or any format Pillow
        knows from the suffix)."""
        from PIL import Image

        Image.fromarray(image).save(str(path))


def advance(settings: Settings, seconds: float) -> Settings:
    """``settings`` with the light moved on by ``seconds`` of its orbit and
    the animation by ``seconds`` of its time (each unless paused)."""
    import dataclasses

    out = settings
    if not settings.light_paused and settings.light_speed:
        out = dataclasses.replace(out, light_angle=(settings.light_angle + settings.light_speed * seconds) % 360.0)
    if settings.animation is not None and not settings.animation_paused and settings.animation_speed:
        out = dataclasses.replace(out, animation_time=out.animation_time + settings.animation_speed * seconds)
    return out


def render_frames(scene: Scene, camera: Camera, settings: Settings, frames: int = 1, fps: float = 30.0,
                  on_frame=None, ctx=None):
    """Render ``frames`` frames, the light moving ``1 / fps`` seconds of its
    orbit between them; ``on_frame(i, image)`` receives each one.  Returns
    the last image and the median seconds per frame (render and read)."""
    times, image = [], None
    with Headless(scene, settings, ctx) as h:
        s = settings
        for i in range(frames):  # one iteration per frame
            t0 = time.perf_counter()
            image = h.frame(camera, s)
            times.append(time.perf_counter() - t0)
            if on_frame is not None:
                on_frame(i, image)
            s = advance(s, 1.0 / fps)
    return image, float(np.median(times))


def out_path(pattern, i: int, frames: int) -> Path:
    """Where frame ``i`` goes: ``pattern`` with ``{frame}`` filled in, or the
    plain path (the last frame wins) when it has no ``{frame}``."""
    pattern = str(pattern)
    if "{frame" not in pattern:
        return Path(pattern)
    try:
        return Path(pattern.format(frame=i))
    except (KeyError, IndexError, ValueError) as exc:
        from .settings import ViewerError

        raise ViewerError(f"--out {pattern!r}: use {{frame}} (or e.g. {{frame:04d}}) for the frame number "
                          f"({type(exc).__name__}: {exc})") from None
