"""Lights for the lines that depend on one (isophotes and the terminator),
and the seed's toon bands.

A light is a point (``Light.point``: a lamp at a position, as the toon
viewer's) or a direction (``Light.directional``: towards the light, as the
sun).  Anywhere linegeo takes a light, three numbers are a point light's
position, as the viewer's ``--light`` is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .axes import up_frame
from .errors import LinegeoError
from .model import Model

#: the seed's toon shading: ``U = L . N`` below ``TOON_THRESHOLDS[0]`` is
#: band 0, and so on; the viewer's bands use the same numbers
TOON_THRESHOLDS = (0.2, 0.4, 0.5)
#: the shade of each band, times the material colour
TOON_LEVELS = (0.0, 0.2, 0.4, 1.0)

#: the toon viewer's starting light, in bounding radii from the centre, in
#: the model's up frame: angle (degrees from the front-right), radius, height
VIEWER_LIGHT = (-30.0, 1.6, 1.2)


class LightError(LinegeoError):
    """A light that cannot light the model."""


@dataclass(frozen=True, eq=False)
class Light:
    """A point light (``position``) or a directional one (``direction``,
    unit, towards the light); exactly one is set."""

    position: np.ndarray | None = None
    direction: np.ndarray | None = None

    @classmethod
    def point(cls, position) -> "Light":
        return cls(position=_three("a point light's position", position))

    @classmethod
    def directional(cls, toward) -> "Light":
        d = _three("a light's direction", toward)
        n = float(np.linalg.norm(d))
        if not n > 0:
            raise LightError("a directional light needs a non-zero direction (towards the light)")
        return cls(direction=d / n)

    def toward(self, points) -> np.ndarray:
        """``(k, 3)`` unit vectors from ``points`` towards the light."""
        points = np.asarray(points, np.float64)
        if self.direction is not None:
            return np.broadcast_to(self.direction, points.shape)
        d = self.position - points
        n = np.linalg.norm(d, axis=1, keepdims=True)
        return np.divide(d, n, out=np.zeros_like(d), where=n > 0)

    @property
    def key(self) -> tuple:
        """A hashable value: equal for equal lights (what caches go by)."""
        if self.direction is not None:
            return ("direction", *self.direction.tolist())
        return ("position", *self.position.tolist())

    def describe(self) -> dict:
        if self.direction is not None:
            return {"direction": self.direction.tolist()}
        return {"position": self.position.tolist()}


def default_light(model: Model) -> Light:
    """The toon viewer's starting light for ``model``: a point above the
    front-right, in the model's up frame (``VIEWER_LIGHT``)."""
    lo, hi = model.bounds
    centre = 0.5 * (lo + hi)
    radius = float(np.linalg.norm(model.vertices - centre, axis=1).max()) or 1.0
    angle, r, h = VIEWER_LIGHT
    a = np.radians(angle)
    return Light.point(centre + up_frame(model.up) @ (radius * np.array([r * np.cos(a), r * np.sin(a), h])))


def light_of(model: Model, light) -> Light:
    """``light`` checked against ``model``: a ``Light``, three numbers (a
    point light's position) or None (``default_light``).  A point light
    inside the model's bounding box would light it from within: an error."""
    if light is None:
        return default_light(model)
    if not isinstance(light, Light):
        light = Light.point(light)
    if light.position is not None:
        lo, hi = model.bounds
        if np.all(light.position >= lo) and np.all(light.position <= hi):
            raise LightError(f"a point light at {light.position.tolist()} is inside the model's bounding box; "
                             "put it outside, or use a directional light")
    return light


def check_levels(levels) -> tuple:
    """Isophote levels of ``U = L . N``: numbers in (-1, 1), sorted, distinct."""
    try:
        values = tuple(float(x) for x in (levels.split(",") if isinstance(levels, str) else levels))
    except (TypeError, ValueError):
        raise LinegeoError(f"isophote levels must be numbers like 0.2,0.4,0.5, got {levels!r}") from None
    if not values or any(not -1.0 < v < 1.0 for v in values) or len(set(values)) < len(values):
        raise LinegeoError(f"isophote levels must be distinct numbers between -1 and 1, got {levels!r}")
    return tuple(sorted(values))


def _three(what, value) -> np.ndarray:
    try:
        a = np.asarray(value, np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise LightError(f"{what} must be three numbers, got {value!r}") from None
    if a.shape != (3,) or not np.isfinite(a).all():
        raise LightError(f"{what} must be three finite numbers, got {value!r}")
    return a
