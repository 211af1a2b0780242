"""Interaction without a toolkit: the orbit camera, the key bindings and the
``Controller`` that turns input into settings, a camera, and requests for
object-space lines.  ``viewer.app`` only forwards the window's events here,
so everything the keys do can be driven (and tested) headless.
"""

from __future__ import annotations

import dataclasses
import math
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from linegeo import Camera

from .lines import LineCache, camera_key
from .settings import MODES, Settings

#: (key names in moderngl-window's Keys, shown as, what it does)
KEYS = (
    (("NUMBER_1", "NUMBER_2", "NUMBER_3", "NUMBER_4"), "1-4",
     "shading: 1 diffuse, 2 toon, 3 specular, 4 flat specular"),
    (("M",), "M", "next shading mode"),
    (("O",), "O", "inverted-hull outline on/off"),
    (("L",), "L", "object-space lines on/off"),
    (("E",), "E", "screen-space (edge detection) outline on/off"),
    (("C",), "C", "cycle the outlines: none, hull, lines, screen, all"),
    (("V",), "V", "split view: the outline methods side by side"),
    (("U",), "U", "hull width in pixels / in world units"),
    (("D",), "D", "hidden lines dashed / left out"),
    (("K",), "K", "lines in one colour / coloured by kind"),
    (("S",), "S", "specular term on/off"),
    (("B",), "B", "Phong / Blinn-Phong"),
    (("SPACE",), "Space", "pause / resume the light's orbit"),
    (("LEFT", "RIGHT"), "Left/Right", "scrub the light round its orbit (5 degrees)"),
    (("UP", "DOWN"), "Up/Down", "light higher / lower"),
    (("G",), "G", "light cube shown / hidden"),
    (("A",), "A", "play / pause the animation (a rigged glTF)"),
    (("N",), "N", "next animation"),
    (("COMMA", "PERIOD"), ",/.", "scrub the animation back / on (0.1 s)"),
    (("P",), "P", "screenshot (PNG in the current folder)"),
    (("R",), "R", "reset the camera"),
    (("H",), "H", "this key list on/off"),
    (("ESCAPE",), "Esc", "quit"),
)
MOUSE = "mouse: left drag orbit, right or shift-left drag pan, wheel zoom"

#: what the C key steps through
CYCLE = (frozenset(), frozenset({"hull"}), frozenset({"lines"}), frozenset({"screen"}),
         frozenset({"hull", "lines", "screen"}))

#: seconds the camera must rest before object-space lines are recomputed
LINES_IDLE = 0.15


def key_help() -> str:
    """The key list as text (for ``--help`` and the screen)."""
    rows = [f"  {shown:<11s} {what}" for _, shown, what in KEYS]
    return "\n".join(["keys:", *rows, f"  {MOUSE}"])


@dataclass
class Orbit:
    """A camera orbiting ``target`` about the ``up`` axis.

    ``yaw`` and ``pitch`` are degrees from the start direction ``base``
    (a unit vector perpendicular to ``up``); ``distance`` is in world
    units (for an orthographic camera the view height zooms instead).
    """

    target: np.ndarray
    distance: float
    yaw: float
    pitch: float
    up: np.ndarray
    base: np.ndarray
    fov: float | None
    ortho_height: float | None
    size: tuple

    @classmethod
    def from_camera(cls, camera: Camera, target, up=(0.0, 0.0, 1.0)) -> "Orbit":
        target = np.asarray(target, np.float64)
        up = np.asarray(up, np.float64) / np.linalg.norm(up)
        if abs(np.dot(camera.forward, up)) > 0.999:  # looking along the axis: orbit about the view's up
            up = camera.rotation[1].copy()
        off = camera.eye - target
        d = float(np.linalg.norm(off)) or 1.0
        u = off / d
        pitch = math.degrees(math.asin(float(np.clip(np.dot(u, up), -1.0, 1.0))))
        flat = u - np.dot(u, up) * up
        base = flat / np.linalg.norm(flat) if np.linalg.norm(flat) > 1e-9 else camera.rotation[0]
        return cls(target, d, 0.0, pitch, up, base, camera.fov, camera.ortho_height, camera.size)

    def eye(self) -> np.ndarray:
        y, p = math.radians(self.yaw), math.radians(self.pitch)
        side = np.cross(self.up, self.base)
        d = math.cos(p) * (math.cos(y) * self.base + math.sin(y) * side) + math.sin(p) * self.up
        return self.target + self.distance * d

    def camera(self) -> Camera:
        if self.ortho_height is not None:
            return Camera.ortho(self.eye(), self.target, self.up, self.ortho_height, self.size)
        return Camera.look_at(self.eye(), self.target, self.up, self.fov, self.size)

    def rotate(self, dx: float, dy: float, degrees_per_px: float = 0.4) -> None:
        self.yaw -= dx * degrees_per_px
        self.pitch = float(np.clip(self.pitch + dy * degrees_per_px, -89.0, 89.0))

    def pan(self, dx: float, dy: float) -> None:
        cam = self.camera()
        if cam.perspective:
            per_px = 2.0 * self.distance * math.tan(math.radians(self.fov) / 2.0) / self.size[1]
        else:
            per_px = self.ortho_height / self.size[1]
        self.target = self.target - cam.rotation[0] * dx * per_px + cam.rotation[1] * dy * per_px

    def zoom(self, steps: float) -> None:
        f = 0.9 ** steps
        if self.ortho_height is not None:
            self.ortho_height *= f
        else:
            self.distance *= f


class Controller:
    """The viewer's state between frames.

    Parameters
    ----------
    scene : Scene
    settings : Settings
    camera : linegeo.Camera
        The start view (``R`` returns to it).
    target : (3,), optional
        The orbit centre (default: the scene's centre).
    """

    def __init__(self, scene, settings: Settings, camera: Camera, target=None, up=None,
                 screenshot_dir="."):
        self.scene = scene
        self.settings = scene.resolve_light(settings)
        self.start = camera
        self.target = scene.centre if target is None else np.asarray(target, np.float64)
        self.up = scene.model.up if up is None else up
        self.orbit = Orbit.from_camera(camera, self.target, self.up)
        self.show_keys = True
        self.message = ""
        self.screenshot_dir = Path(screenshot_dir)
        self.screenshot_requested = False
        self.quit_requested = False
        self._moved = -math.inf
        self._clock = time.monotonic
        self.line_cache: LineCache | None = None  # the renderer's, set by whoever draws
        self._pool = None
        self._pending: dict = {}
        self._failed: set = set()

    # -- camera ------------------------------------------------------------------
    def camera(self) -> Camera:
        return self.orbit.camera()

    def cameras(self) -> list:
        """The cameras of the current layout (the split view's four panels
        share one camera at half size)."""
        cam = self.camera()
        if not self.settings.split:
            return [cam]
        from .renderer import panel_camera

        return [panel_camera(cam, (max(cam.width // 2, 1), max(cam.height // 2, 1)))]

    def _touch(self):
        self._moved = self._clock()

    def drag(self, dx, dy, pan=False):
        (self.orbit.pan if pan else self.orbit.rotate)(dx, dy)
        self._touch()

    def scroll(self, steps):
        self.orbit.zoom(steps)
        self._touch()

    def resize(self, width, height):
        self.orbit.size = (max(int(width), 1), max(int(height), 1))
        self._touch()

    def moving(self) -> bool:
        """Whether the camera moved within the last ``LINES_IDLE`` seconds."""
        return self._clock() - self._moved < LINES_IDLE

    # -- keys --------------------------------------------------------------------
    def _set(self, **changes):
        self.settings = dataclasses.replace(self.settings, **changes)

    def _toggle_outline(self, name):
        self._set(outlines=self.settings.outlines ^ {name})

    def press(self, key: str) -> bool:
        """Act on a key (a name of ``KEYS``); returns whether it was bound."""
        s = self.settings
        actions = {
            "NUMBER_1": lambda: self._set(mode=MODES[0]),
            "NUMBER_2": lambda: self._set(mode=MODES[1]),
            "NUMBER_3": lambda: self._set(mode=MODES[2]),
            "NUMBER_4": lambda: self._set(mode=MODES[3]),
            "M": lambda: self._set(mode=MODES[(MODES.index(s.mode) + 1) % len(MODES)]),
            "O": lambda: self._toggle_outline("hull"),
            "L": lambda: self._toggle_outline("lines"),
            "E": lambda: self._toggle_outline("screen"),
            "C": lambda: self._set(outlines=CYCLE[(CYCLE.index(s.outlines) + 1) % len(CYCLE)]
                                   if s.outlines in CYCLE else CYCLE[0]),
            "V": lambda: self._set(split=not s.split),
            "U": lambda: self._set(hull_units="world" if s.hull_units == "px" else "px", hull_width=None),
            "D": lambda: self._set(hidden="omit" if s.hidden == "dashed" else "dashed"),
            "K": lambda: self._set(color_lines_by_kind=not s.color_lines_by_kind),
            "S": lambda: self._set(specular=not s.specular),
            "B": lambda: self._set(specular_model="phong" if s.specular_model == "blinn" else "blinn"),
            "SPACE": lambda: self._set(light_paused=not s.light_paused),
            "LEFT": lambda: self._set(light_angle=(s.light_angle - 5.0) % 360.0),
            "RIGHT": lambda: self._set(light_angle=(s.light_angle + 5.0) % 360.0),
            "UP": lambda: self._set(light_height=s.light_height + 0.1),
            "DOWN": lambda: self._set(light_height=s.light_height - 0.1),
            "G": lambda: self._set(show_light=not s.show_light),
            "A": lambda: self._set(animation_paused=not s.animation_paused),
            "N": lambda: self._set(animation=(s.animation or 0) + 1, animation_time=0.0),
            "COMMA": lambda: self._set(animation_time=max(s.animation_time - 0.1, 0.0)),
            "PERIOD": lambda: self._set(animation_time=s.animation_time + 0.1),
            "P": lambda: setattr(self, "screenshot_requested", True),
            "R": self.reset,
            "H": lambda: setattr(self, "show_keys", not self.show_keys),
            "ESCAPE": lambda: setattr(self, "quit_requested", True),
        }
        act = actions.get(key)
        if act is None:
            return False
        act()
        return True

    def reset(self):
        size = self.orbit.size
        self.orbit = Orbit.from_camera(self.start, self.target, self.up)
        self.orbit.size = size
        self._touch()

    # -- time --------------------------------------------------------------------
    def tick(self, dt: float) -> None:
        """Move the light on by ``dt`` seconds of its orbit (unless paused)."""
        from .headless import advance

        self.settings = advance(self.settings, dt)

    def lines_mode(self) -> str:
        """How the renderer gets object-space lines this frame: ``"cached"``
        (drawn if a worker has finished them for this camera).  Requests the
        drawings once the camera has rested."""
        playing = self.scene.pose(self.settings) is not None and not self.settings.animation_paused
        if "lines" in self.settings.outlines or self.settings.split:
            if not self.moving() and not playing:  # (a playing animation's lines are live)
                self.request_lines(self.cameras())
        return "cached"

    def request_lines(self, cameras, cache: LineCache | None = None) -> None:
        """Compute the drawings of ``cameras`` on a worker thread."""
        cache = cache or self.line_cache
        if cache is None:
            return
        from .renderer import exact_kinds

        exact = exact_kinds(self.settings.line_kinds)
        if not exact:  # only the light's lines: live, nothing to compute
            return
        cache.configure(exact, self.settings.crease_angle)
        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="linegeo-draw")
        for cam in cameras:
            if cache.get(cam) is not None:
                continue
            key = camera_key(cam)
            if key not in self._pending and key not in self._failed:
                self._pending[key] = self._pool.submit(cache.compute, cam)
        # forget finished requests (their drawings are in the cache); a
        # failed one is said on screen and not tried again for that view
        for k, f in list(self._pending.items()):
            if f.done():
                if f.exception() is not None:
                    self.message = f"object-space lines failed: {f.exception()}"
                    self._failed.add(k)
                del self._pending[k]

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)

    # -- text ------------------------------------------------------------------
    def status(self) -> str:
        s = self.settings
        outl = ", ".join(sorted(s.outlines)) or "none"
        light = "paused" if s.light_paused else f"{s.light_speed:g} deg/s"
        spec = ""
        if s.mode in ("specular", "flat-specular"):
            spec = f" | specular {'on' if s.specular else 'off'} ({s.specular_model})"
        return (f"{s.mode}{spec} | outlines: {outl}{' (split)' if s.split else ''} | hull {s.hull_units} | "
                f"light {s.light_angle:.0f} deg, {light}")

    def text(self) -> list:
        """Lines for the screen: status, then the keys when shown."""
        lines = [self.status()]
        if self.message:
            lines.append(self.message)
        if self.show_keys:
            lines += [(shown, what) for _, shown, what in KEYS] + [("mouse", MOUSE.split(": ", 1)[1])]
        return lines

    def screenshot_path(self) -> Path:
        """A new file name in ``screenshot_dir`` (never overwrites)."""
        self.screenshot_dir.mkdir(parents=True, exist_ok=True)
        i = 1
        while (self.screenshot_dir / f"linegeo-view-{i:04d}.png").exists():
            i += 1
        return self.screenshot_dir / f"linegeo-view-{i:04d}.png"
