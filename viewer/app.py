"""The interactive window (moderngl-window): events go to ``Controller``,
frames to ``Renderer``; nothing else lives here."""

from __future__ import annotations

import logging

import numpy as np

from .controls import KEYS, Controller
from .renderer import Renderer


def _window_config_class():
    import moderngl_window as mglw

    class ViewerWindow(mglw.WindowConfig):
        """moderngl-window's entry point; the class attributes below the
        standard ones are filled in by ``run`` before the window opens."""

        gl_version = (3, 3)
        title = "linegeo-view"
        window_size = (1024, 768)
        aspect_ratio = None  # the camera follows the window's shape
        resizable = True
        vsync = True
        samples = 4  # (Settings.msaa: set by create) the G-buffer has targets of its own, single-sample
        log_level = logging.WARNING
        clear_color = None

        scene = None
        start_settings = None
        start_camera = None
        start_target = None
        start_up = None  # the model's up axis

        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            self.renderer = Renderer(self.ctx, self.scene, self.start_settings)
            self.controller = Controller(self.scene, self.start_settings, self.start_camera, self.start_target,
                                         self.start_up)
            self.controller.line_cache = self.renderer.lines
            self.controller.resize(*self.wnd.buffer_size)
            # moderngl-window's key codes differ per toolkit: look ours up by name
            self.key_names = {}
            for names, _, _ in KEYS:
                for name in names:
                    code = getattr(self.wnd.keys, name, None)
                    if code is not None and code != "undefined":
                        self.key_names[code] = name
            self.buttons = set()

        def on_render(self, time, frame_time):
            c = self.controller
            c.tick(frame_time)
            lines = c.lines_mode()
            cam = c.camera()
            fbo = self.wnd.fbo
            if c.settings.split:
                self.renderer.render_split(cam, c.settings, fbo, lines=lines)
                fbo.use()
                self.ctx.viewport = (0, 0, cam.width, cam.height)
                self.renderer.draw_text(c.text(), (6, cam.height - 26))  # under the first panel's name
            else:
                self.renderer.render(cam, c.settings, fbo, lines=lines, text=c.text())
            if c.screenshot_requested:
                c.screenshot_requested = False
                path = c.screenshot_path()
                self.save_screenshot(path, cam.size)
                c.message = f"saved {path}"
            if c.quit_requested:
                self.wnd.close()

        def save_screenshot(self, path, size):
            from PIL import Image

            W, H = size
            data = self.wnd.fbo.read(components=3, viewport=(0, 0, W, H))
            Image.fromarray(np.frombuffer(data, np.uint8).reshape(H, W, 3)[::-1]).save(str(path))

        def on_resize(self, width, height):
            self.controller.resize(width, height)

        def on_key_event(self, key, action, modifiers):
            if action == self.wnd.keys.ACTION_PRESS and key in self.key_names:
                self.controller.press(self.key_names[key])

        def on_mouse_press_event(self, x, y, button):
            self.buttons.add(button)

        def on_mouse_release_event(self, x, y, button):
            self.buttons.discard(button)

        def on_mouse_drag_event(self, x, y, dx, dy):
            pan = bool(self.buttons & {2, 3}) or bool(getattr(self.wnd.modifiers, "shift", False))
            self.controller.drag(dx, dy, pan=pan)

        def on_mouse_scroll_event(self, x_offset, y_offset):
            self.controller.scroll(y_offset)

        def on_close(self):
            self.controller.close()

    return ViewerWindow


def create(scene, settings, camera, target=None, up=None, window_args=()):
    """The window config instance (the window is open; the loop is not
    running).  ``window_args`` go to moderngl-window's own parser, e.g.
    ``["--window", "headless", "--backend", "egl"]``."""
    import moderngl_window as mglw

    cls = _window_config_class()
    cls.scene, cls.start_settings, cls.start_camera = scene, settings, camera
    cls.start_target, cls.start_up = target, up
    cls.window_size = camera.size
    cls.samples = settings.msaa if settings.msaa > 1 else 0
    # never empty: moderngl-window parses sys.argv (ours) when given no arguments
    args = ["--size", f"{camera.width}x{camera.height}", *window_args]
    return mglw.create_window_config_instance(cls, args=args)


def run(scene, settings, camera, target=None, up=None, window_args=()) -> None:
    """Open the window and run until it is closed."""
    import moderngl_window as mglw

    mglw.run_window_config_instance(create(scene, settings, camera, target, up, window_args))
