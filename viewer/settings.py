"""``Settings``: everything the viewer draws with, from defaults, a JSON or
TOML config file, and the command line (in that order of precedence).

A config file holds the same names as the fields below (dashes or
underscores), for example::

    mode = "toon"
    thresholds = [0.2, 0.4, 0.5]
    levels = [0.0, 0.2, 0.4, 1.0]
    outline_color = "#203040"
    outlines = ["hull", "lines"]
    [colors]
    eyes = "#101018"

Every bad value raises ``ViewerError`` (a ``linegeo.LinegeoError``) naming
the key and the value, which the command prints as one line.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from linegeo import DRAW_KINDS, LinegeoError
from linegeo.lights import TOON_LEVELS, TOON_THRESHOLDS

#: the multisample counts a frame may have (0 and 1: none)
MSAA = (0, 1, 2, 4, 8)

MODES = ("diffuse", "toon", "specular", "flat-specular")
OUTLINES = ("hull", "lines", "screen")
SPECULAR_MODELS = ("phong", "blinn")
HULL_UNITS = ("px", "world")
HIDDEN = ("omit", "dashed")
DETECTORS = ("depth", "normal", "label")
OPERATORS = ("sobel", "roberts")
#: the object-space kinds the viewer draws; the isophotes (at the toon
#: thresholds) and the terminator follow the moving light, drawn live
LINE_KINDS = ("silhouette", "boundary", "crease", "material", "nonmanifold", "intersection", "suggestive", "ridge",
              "valley", "apparent-ridge", "isophote", "terminator")

#: most bands the shader holds (uniform arrays are fixed size)
MAX_BANDS = 16


class ViewerError(LinegeoError):
    """A bad viewer setting, config file or command-line value."""


# -- colours -----------------------------------------------------------------
_NAMED = {
    "black": (0.0, 0.0, 0.0), "white": (1.0, 1.0, 1.0), "red": (1.0, 0.0, 0.0), "green": (0.0, 0.6, 0.0),
    "blue": (0.0, 0.0, 1.0), "yellow": (1.0, 0.9, 0.0), "magenta": (1.0, 0.0, 1.0), "cyan": (0.0, 1.0, 1.0),
    "grey": (0.5, 0.5, 0.5), "gray": (0.5, 0.5, 0.5), "navy": (0.08, 0.1, 0.3),
}


def parse_color(value, name="colour") -> tuple[float, float, float]:
    """An RGB triple in 0..1 from ``"#rgb"``, ``"#rrggbb"``, ``"r,g,b"`` (0..1),
    a name (black, white, red, ...) or a sequence of three numbers."""
    if isinstance(value, str):
        s = value.strip().lower()
        if s in _NAMED:
            return _NAMED[s]
        if s.startswith("#"):
            h = s[1:]
            if len(h) == 3:
                h = "".join(c * 2 for c in h)
            if len(h) == 6:
                try:
                    return tuple(int(h[i:i + 2], 16) / 255.0 for i in (0, 2, 4))
                except ValueError:
                    pass
            raise ViewerError(f"{name}: {value!r} is not a #rgb or #rrggbb colour")
        value = s.split(",")
    try:
        rgb = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise ViewerError(f"{name}: {value!r} is not a colour (use #rrggbb, r,g,b in 0..1, or a name)") from None
    if len(rgb) != 3 or not all(math.isfinite(c) and 0.0 <= c <= 1.0 for c in rgb):
        raise ViewerError(f"{name}: {value!r} must be three numbers in 0..1")
    return rgb


# -- the settings --------------------------------------------------------------
@dataclass
class Settings:
    """What the renderer draws, and how.

    Shading
    -------
    mode : {"diffuse", "toon", "specular", "flat-specular"}
        ``diffuse`` is Lambert, ``toon`` quantises ``U = L.N`` into bands,
        ``specular`` adds a Phong / Blinn-Phong term to the toon bands, and
        ``flat-specular`` paints the highlight one flat colour with a hard
        edge.
    thresholds, levels : sequences of float
        Toon bands: ``U < thresholds[0]`` gives ``levels[0]``,
        ``thresholds[i-1] <= U < thresholds[i]`` gives ``levels[i]``, and
        ``U >= thresholds[-1]`` the last level.
    ambient : float
        Constant ambient term.  A pixel is ``kd * (ambient + (1 - ambient)
        * I)`` with ``I`` the Lambert term or the band level, so the ambient
        lifts every band by the same amount after quantisation: it neither
        merges nor adds bands, and ``I = 1`` gives exactly the material
        colour ``kd``.

    Light (a point light orbiting the model's centre about the up axis)
    -------------------------------------------------------------------
    light_angle : float
        Orbit angle in degrees about the model's up axis, in its up frame
        (``linegeo.axes.up_frame``; for +Z up, 0 = +x and 90 = +y; for +Y
        up, 0 = +x and 90 = -z).
    light_radius, light_height : float
        Orbit radius and height above the centre (along up), in bounding radii.
    light_position : (3,) or None
        An explicit start position (world units); turned into angle, radius
        and height when the scene is set up.
    light_speed : float
        Degrees per second of orbit; ``light_paused`` stops it.
    show_light, light_color, light_size
        The small cube drawn where the light is (size in bounding radii).

    Specular
    --------
    specular : bool
        Switches the specular term of the specular modes on or off.
    specular_model : {"phong", "blinn"}
    shininess, specular_strength, specular_color
    flat_threshold, flat_color
        ``flat-specular``: where the specular term reaches
        ``flat_threshold`` the pixel takes ``flat_color``.
    specular_labels : tuple of str or None
        Only faces of these labels reflect (None: all).

    Colours
    -------
    colors : dict label -> RGB
        Over the mesh's materials (MTL ``Kd``, glTF base colour).
    base_color, background

    Outlines
    --------
    outlines : set of {"hull", "lines", "screen"}
    outline_color : RGB
    hull_width, hull_units
        Inverted-hull width, in pixels (constant on screen) or world units;
        ``hull_width`` None means 2 px, or 0.4% of the model's diagonal in
        world units.
    hull_push
        In pixel units, how far the hull is pushed back along the view ray,
        in pixels' worth of depth, so it loses the depth test against the
        model's front faces where parts meet (no specks); None means
        ``scene.HULL_PUSH`` times the width.
    hull_labels : dict label -> factor
        Per-label hull thickness factors (0 turns a part's hull off).
    line_kinds, line_width, hidden, color_lines_by_kind
        Object-space lines: kinds drawn (``linegeo.draw``), width in px,
        hidden lines left out or drawn dashed, colours per kind (the SVG's
        colours) instead of ``outline_color``.
    screen_detectors, depth_threshold, normal_angle, screen_operator, screen_width
        Screen-space outline: which ``linegeo.screen`` detectors run, their
        parameters, and the width in pixels the edge pixels are grown to.
    crease_angle : float
        Creases for the object-space lines, the shading normals and the
        hull's miters.
    animation, animation_time, animation_paused, animation_speed
        A rigged glTF's animation (index; None: the bind pose), the time in
        it (seconds, wrapping at its end), whether it is paused, and its
        speed (1: real time).
    msaa : int
        Samples per pixel of the frame (0 or 1: off; 2, 4 or 8): anti-aliased
        edges, lines and hull.  The screen-space detectors' G-buffer (its
        integer face ids) stays single-sample in its own targets.
    split : bool
        Show the outline methods side by side (2 x 2 panels).
    """

    mode: str = "toon"
    thresholds: tuple = TOON_THRESHOLDS  # the same bands as linegeo's isophotes
    levels: tuple = TOON_LEVELS
    ambient: float = 0.2

    light_angle: float = -30.0
    light_radius: float = 1.6
    light_height: float = 1.2
    light_position: tuple | None = None
    light_speed: float = 30.0
    light_paused: bool = False
    show_light: bool = True
    light_color: tuple = (1.0, 0.85, 0.1)
    light_size: float = 0.035

    specular: bool = True
    specular_model: str = "blinn"
    shininess: float = 40.0
    specular_strength: float = 0.6
    specular_color: tuple = (1.0, 1.0, 1.0)
    flat_threshold: float = 0.5
    flat_color: tuple = (1.0, 1.0, 1.0)
    specular_labels: tuple | None = None

    colors: dict = field(default_factory=dict)
    base_color: tuple = (0.8, 0.8, 0.8)
    background: tuple = (1.0, 1.0, 1.0)

    outlines: frozenset = frozenset({"hull"})
    outline_color: tuple = (0.0, 0.0, 0.0)
    hull_width: float | None = None
    hull_push: float | None = None
    hull_units: str = "px"
    hull_labels: dict = field(default_factory=dict)
    line_kinds: tuple = DRAW_KINDS
    line_width: float = 2.0
    hidden: str = "omit"
    color_lines_by_kind: bool = False
    screen_detectors: tuple = DETECTORS
    depth_threshold: float = 0.05
    normal_angle: float = 30.0
    screen_operator: str = "sobel"
    screen_width: int = 2
    crease_angle: float = 30.0
    msaa: int = 4
    animation: int | None = 0
    animation_time: float = 0.0
    animation_paused: bool = False
    animation_speed: float = 1.0
    split: bool = False

    # -- checks ---------------------------------------------------------------
    def validate(self) -> "Settings":
        """Check every value; returns ``self`` (normalised in place)."""
        _choice("mode", self.mode, MODES)
        if self.animation is not None:
            self.animation = int(_number("animation", self.animation, 0.0))
        self.animation_time = _number("animation_time", self.animation_time, 0.0)
        self.animation_speed = _number("animation_speed", self.animation_speed, 0.0)
        self.animation_paused = bool(self.animation_paused)
        if isinstance(self.msaa, bool) or self.msaa not in MSAA:
            raise ViewerError(f"msaa must be one of {', '.join(map(str, MSAA))} samples, got {self.msaa!r}")
        _choice("specular_model", self.specular_model, SPECULAR_MODELS)
        _choice("hull_units", self.hull_units, HULL_UNITS)
        _choice("hidden", self.hidden, HIDDEN)
        _choice("screen_operator", self.screen_operator, OPERATORS)
        self.thresholds = tuple(_number("thresholds", t) for t in _seq("thresholds", self.thresholds))
        self.levels = tuple(_number("levels", v, 0.0, 1.0) for v in _seq("levels", self.levels))
        if len(self.levels) != len(self.thresholds) + 1:
            raise ViewerError(f"toon bands need one more level than thresholds: {len(self.thresholds)} "
                              f"thresholds {list(self.thresholds)} and {len(self.levels)} levels {list(self.levels)}")
        if len(self.levels) > MAX_BANDS:
            raise ViewerError(f"at most {MAX_BANDS} toon bands, got {len(self.levels)}")
        if any(b <= a for a, b in zip(self.thresholds, self.thresholds[1:])):
            raise ViewerError(f"toon thresholds must increase strictly, got {list(self.thresholds)}")
        self.ambient = _number("ambient", self.ambient, 0.0, 1.0)
        for k in ("light_angle", "light_speed"):
            setattr(self, k, _number(k, getattr(self, k)))
        self.light_radius = _number("light_radius", self.light_radius, 0.0)
        self.light_height = _number("light_height", self.light_height)
        self.light_size = _number("light_size", self.light_size, 0.0)
        if self.light_position is not None:
            p = tuple(_number("light_position", x) for x in _seq("light_position", self.light_position))
            if len(p) != 3:
                raise ViewerError(f"light_position must be three numbers, got {self.light_position!r}")
            self.light_position = p
        self.shininess = _number("shininess", self.shininess, 0.0)
        self.specular_strength = _number("specular_strength", self.specular_strength, 0.0)
        self.flat_threshold = _number("flat_threshold", self.flat_threshold, 0.0, 1.0)
        for k in ("light_color", "specular_color", "flat_color", "base_color", "background", "outline_color"):
            setattr(self, k, parse_color(getattr(self, k), k))
        if not isinstance(self.colors, dict):
            raise ViewerError(f"colors must map label names to colours, got {self.colors!r}")
        self.colors = {str(k): parse_color(v, f"colors.{k}") for k, v in self.colors.items()}
        if self.specular_labels is not None:
            self.specular_labels = tuple(str(s) for s in _names("specular_labels", self.specular_labels))
        self.outlines = frozenset(_names("outlines", self.outlines, OUTLINES, allow_none=True))
        if self.hull_width is not None:
            self.hull_width = _number("hull_width", self.hull_width, 0.0)
        if self.hull_push is not None:
            self.hull_push = _number("hull_push", self.hull_push, 0.0)
        if not isinstance(self.hull_labels, dict):
            raise ViewerError(f"hull_labels must map label names to factors, got {self.hull_labels!r}")
        self.hull_labels = {str(k): _number(f"hull_labels.{k}", v, 0.0) for k, v in self.hull_labels.items()}
        self.line_kinds = tuple(_names("line_kinds", self.line_kinds, LINE_KINDS))
        if not self.line_kinds:
            raise ViewerError("line_kinds is empty: name at least one of " + ", ".join(LINE_KINDS))
        self.line_width = _number("line_width", self.line_width, 0.0)
        self.screen_detectors = tuple(_names("screen_detectors", self.screen_detectors, DETECTORS))
        if not self.screen_detectors:
            raise ViewerError("screen_detectors is empty: name at least one of " + ", ".join(DETECTORS))
        self.depth_threshold = _number("depth_threshold", self.depth_threshold, 0.0)
        self.normal_angle = _number("normal_angle", self.normal_angle, 0.0, 180.0)
        w = _number("screen_width", self.screen_width, 1.0, 32.0)
        if w != int(w):
            raise ViewerError(f"screen_width must be a whole number of pixels, got {self.screen_width!r}")
        self.screen_width = int(w)
        self.crease_angle = _number("crease_angle", self.crease_angle, 0.0, 180.0)
        for k in ("light_paused", "show_light", "specular", "color_lines_by_kind", "split"):
            v = getattr(self, k)
            if not isinstance(v, bool):
                raise ViewerError(f"{k} must be true or false, got {v!r}")
        return self

    def replace(self, **changes) -> "Settings":
        """A checked copy with ``changes``."""
        return dataclasses.replace(self, **changes).validate()

    def update(self, values: dict, source: str = "settings") -> "Settings":
        """A checked copy with the keys of ``values`` (dashes allowed);
        unknown keys are an error that names them and ``source``."""
        names = {f.name for f in dataclasses.fields(self)}
        changes = {}
        for key, value in values.items():
            k = str(key).replace("-", "_")
            if k not in names:
                raise ViewerError(f"{source}: unknown setting {key!r}")
            changes[k] = value
        try:
            return self.replace(**changes)
        except ViewerError as exc:
            raise ViewerError(f"{source}: {exc}") from None


def _choice(name, value, options):
    if value not in options:
        raise ViewerError(f"{name} must be one of {', '.join(options)}, got {value!r}")


def _number(name, value, lo=-math.inf, hi=math.inf) -> float:
    if isinstance(value, bool):
        raise ViewerError(f"{name} must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ViewerError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and lo <= v <= hi):
        rng = f" in [{lo:g}, {hi:g}]" if math.isfinite(hi) else (f" >= {lo:g}" if math.isfinite(lo) else "")
        raise ViewerError(f"{name} must be a finite number{rng}, got {value!r}")
    return v


def _seq(name, value):
    if isinstance(value, str):
        value = [s for s in value.split(",") if s.strip()]
    try:
        return list(value)
    except TypeError:
        raise ViewerError(f"{name} must be a list of numbers, got {value!r}") from None


def _names(name, value, options=None, allow_none=False):
    if isinstance(value, str):
        value = [s.strip() for s in value.split(",") if s.strip()]
    try:
        out = [str(v) for v in value]
    except TypeError:
        raise ViewerError(f"{name} must be a list of names, got {value!r}") from None
    if allow_none and out in (["none"], ["off"]):
        return []
    if options is not None:
        bad = [v for v in out if v not in options]
        if bad:
            raise ViewerError(f"{name}: unknown {', '.join(map(repr, bad))}; choose from {', '.join(options)}")
    return out


# -- config files --------------------------------------------------------------
def read_config(path) -> dict:
    """The settings of a ``.json`` or ``.toml`` file, as a dict."""
    from linegeo.errors import LinegeoError
    from linegeo.files import read_table

    try:
        return read_table(path, "config")
    except LinegeoError as exc:
        raise ViewerError(str(exc)) from None


def load_settings(config=None, overrides=None) -> Settings:
    """Defaults, then ``config`` (a path or a dict), then ``overrides``."""
    s = Settings().validate()
    if config is not None:
        data = read_config(config) if isinstance(config, (str, Path)) else dict(config)
        s = s.update(data, source=str(config) if isinstance(config, (str, Path)) else "config")
    if overrides:
        s = s.update(overrides, source="command line")
    return s
