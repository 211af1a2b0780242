"""``Scene``: the model and everything derived from it once, on the CPU:
vertex buffers, shading normals, the inverted hull, colours, the light's
orbit and the clip range.  The renderer uploads these; nothing here needs
OpenGL.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import linegeo
from linegeo import Camera, Model
from linegeo.axes import up_frame
from linegeo.bundled import bundled_character

from .materials import label_colors, mesh_colors
from .settings import Settings, ViewerError

#: the bundled character (``linegeo.cli.BUNDLED``)
BUNDLED = bundled_character()

#: one record per un-indexed triangle corner, shared by the G-buffer pass
#: (position, face normal, face id: ``linegeo.screen.triangle_buffer``'s
#: layout) and the shading pass (position, shading normal, label)
CORNER_DTYPE = np.dtype([("p", "f4", 3), ("n", "f4", 3), ("f", "i4"), ("s", "f4", 3), ("l", "i4")])


def corner_angles(model: Model) -> np.ndarray:
    """``(m, 3)`` interior angle of every face at each of its corners."""
    V, F = model.vertices, model.faces
    out = np.empty(F.shape)
    for i in range(3):  # three corners, not faces
        a = V[F[:, (i + 1) % 3]] - V[F[:, i]]
        b = V[F[:, (i + 2) % 3]] - V[F[:, i]]
        c = np.einsum("ij,ij->i", a, b) / np.maximum(np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-300)
        out[:, i] = np.arccos(np.clip(c, -1.0, 1.0))
    return out


def corner_normals(model: Model, crease_angle: float = 30.0) -> np.ndarray:
    """Shading normal of every corner ``(m, 3, 3)``: smooth, except across
    creases.

    A corner's normal is the angle-weighted mean of the normals of the faces
    around its vertex that turn less than ``crease_angle`` from its own face
    (Blender's auto smooth).  Only vertices on a crease edge need that
    per-corner sum; every other corner takes its vertex's normal.
    """
    V, F = model.vertices, model.faces
    N = model.face_normals
    m = len(F)
    w = corner_angles(model)
    wn = (w[:, :, None] * N[:, None, :]).reshape(-1, 3)  # weighted normal per corner
    idx = F.ravel()
    vn = np.stack([np.bincount(idx, weights=wn[:, j], minlength=len(V)) for j in range(3)], axis=1)
    out = vn[F].reshape(-1, 3)

    topo = model.topology
    cos_limit = math.cos(math.radians(crease_angle))
    with np.errstate(invalid="ignore"):
        crease = topo.edge_cos < cos_limit
    on_crease = np.zeros(len(V), bool)
    on_crease[topo.edges[crease].ravel()] = True
    corners = np.flatnonzero(on_crease[idx])
    if len(corners):
        # vertex -> corners CSR, then every (crease corner, corner of the same
        # vertex) pair: a few per crease vertex
        order = np.argsort(idx, kind="stable")
        count = np.bincount(idx, minlength=len(V))
        start = np.concatenate([[0], np.cumsum(count)])
        v = idx[corners]
        k = count[v]
        c = np.repeat(corners, k)
        local = np.arange(k.sum()) - np.repeat(np.cumsum(k) - k, k)
        other = order[start[v].repeat(k) + local]
        same = np.einsum("ij,ij->i", N[c // 3], N[other // 3]) >= cos_limit
        c, other = c[same], other[same]
        sums = np.stack([np.bincount(c, weights=wn[other, j], minlength=3 * m) for j in range(3)], axis=1)
        out[corners] = sums[corners]
    norm = np.linalg.norm(out, axis=1, keepdims=True)
    fallback = np.repeat(N, 3, axis=0)  # isolated or zero-area corners
    out = np.where(norm > 0, out / np.where(norm > 0, norm, 1.0), fallback)
    return out.reshape(m, 3, 3)


def corner_buffer(model: Model, crease_angle: float = 30.0) -> np.ndarray:
    """The ``CORNER_DTYPE`` records of ``model``: 3 per face, in face order."""
    F = model.faces
    m = len(F)
    rec = np.zeros(3 * m, CORNER_DTYPE)
    rec["p"] = model.vertices[F.ravel()]
    rec["n"] = np.repeat(model.face_normals, 3, axis=0)
    rec["f"] = np.repeat(np.arange(m, dtype=np.int32), 3)
    rec["s"] = corner_normals(model, crease_angle).reshape(-1, 3)
    rec["l"] = np.repeat(model.labels.astype(np.int32), 3)
    return rec


def cube_triangles() -> np.ndarray:
    """``(36, 3)`` corners of the cube [-1, 1]^3, wound outwards."""
    import trimesh

    box = trimesh.creation.box(extents=(2.0, 2.0, 2.0))
    return np.asarray(box.vertices, np.float32)[np.asarray(box.faces).ravel()]


@dataclass(eq=False)
class Scene:
    """A model ready to render.

    Attributes
    ----------
    model : linegeo.Model
    colors : (L, 3) float64
        Diffuse colour per label (materials, then the settings' map).
    centre : (3,) float64
        Centre of the bounding box (the orbit centre of light and camera).
    radius : float
        Bounding radius about ``centre``.
    source : str
        Where the model came from (for messages).
    """

    model: Model
    colors: np.ndarray
    centre: np.ndarray
    radius: float
    source: str = "mesh"
    file_colors: dict = field(default_factory=dict)
    _cache: dict = field(default_factory=dict, repr=False)

    @classmethod
    def from_model(cls, model: Model, settings: Settings | None = None, file_colors=None, source=None) -> "Scene":
        settings = settings or Settings()
        V = model.vertices
        centre = 0.5 * (V.min(axis=0) + V.max(axis=0))
        radius = float(np.linalg.norm(V - centre, axis=1).max()) or 1.0
        colors = label_colors(model.label_names, file_colors, settings.colors, settings.base_color)
        return cls(model, colors, centre, radius, source or model.name, dict(file_colors or {}))

    @classmethod
    def from_path(cls, path=None, settings: Settings | None = None, up=None) -> "Scene":
        """Load a mesh file (default: the bundled character) and its
        colours; ``up`` overrides the file format's up axis."""
        path = Path(path) if path else BUNDLED
        model = linegeo.load(path, up=up)
        return cls.from_model(model, settings, mesh_colors(path), str(path))

    def label_index(self, names) -> np.ndarray:
        """Label codes of ``names``; an unknown name is an error listing the labels."""
        out = []
        for n in names:
            if n not in self.model.label_names:
                raise ViewerError(f"unknown label {n!r}; the mesh has {', '.join(self.model.label_names)}")
            out.append(self.model.label_names.index(n))
        return np.asarray(out, np.int64)

    def recolor(self, settings: Settings) -> np.ndarray:
        """``(L, 3)`` colours for ``settings`` (its ``colors`` over the file's)."""
        return label_colors(self.model.label_names, self.file_colors, settings.colors, settings.base_color)

    # -- derived buffers (built on first use) ---------------------------------
    def corners(self, crease_angle: float) -> np.ndarray:
        key = ("corners", float(crease_angle))
        if key not in self._cache:
            self._cache[key] = corner_buffer(self.model, crease_angle)
        return self._cache[key]

    def hull(self, per_label: dict, crease_angle: float):
        """``(vertices, directions, factors, faces)`` of the inverted hull
        of unit thickness: ``linegeo.inverted_hull`` with ``thickness=1``,
        so ``factors`` (its ``"thickness"`` attribute: miters and per-label
        factors) scale with any width, in world units or pixels."""
        key = ("hull", tuple(sorted(per_label.items())), float(crease_angle))
        if key not in self._cache:
            import warnings

            self.label_index(per_label)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # an open mesh gives an open hull: drawn all the same
                h = linegeo.inverted_hull(self.model, 1.0, per_label=per_label or None, crease_angle=crease_angle)
            self._cache[key] = (
                self.model.vertices.astype(np.float32),
                np.asarray(h.vertex_attributes["smooth_normal"], np.float32),
                np.asarray(h.vertex_attributes["thickness"], np.float32),
                np.asarray(h.faces, np.int32),
            )
        return self._cache[key]

    def face_labels(self) -> np.ndarray:
        return self.model.labels.astype(np.int32)

    # -- light and clip range --------------------------------------------------
    def resolve_light(self, settings: Settings) -> Settings:
        """``settings`` with an explicit ``light_position`` turned into the
        orbit's angle, radius and height (so the light moves on from it)."""
        if settings.light_position is None:
            return settings
        d = up_frame(self.model.up).T @ (np.asarray(settings.light_position, np.float64) - self.centre)
        return settings.replace(light_position=None, light_angle=math.degrees(math.atan2(d[1], d[0])),
                                light_radius=float(math.hypot(d[0], d[1])) / self.radius,
                                light_height=float(d[2]) / self.radius)

    def light_position(self, settings: Settings) -> np.ndarray:
        """World position of the light for ``settings``' orbit parameters."""
        if settings.light_position is not None:
            return np.asarray(settings.light_position, np.float64)
        a = math.radians(settings.light_angle)
        r, h = settings.light_radius * self.radius, settings.light_height * self.radius
        return self.centre + up_frame(self.model.up) @ np.array([r * math.cos(a), r * math.sin(a), h])

    def hull_width(self, settings: Settings) -> float:
        if settings.hull_width is not None:
            return settings.hull_width
        return 2.0 if settings.hull_units == "px" else 0.004 * self.model.scale

    def clip_range(self, camera: Camera, settings: Settings) -> tuple[float, float]:
        """Near and far planes that hold the model, its hull and the light
        cube, as tight as that allows (depth precision for the hull)."""
        light = self.light_position(settings)
        reach = self.radius * 1.05
        if "hull" in settings.outlines and settings.hull_units == "world":
            reach += self.hull_width(settings) * 3.0  # the miter limit
        if settings.show_light:
            reach = max(reach, float(np.linalg.norm(light - self.centre)) + 2 * settings.light_size * self.radius)
        z = float(np.dot(self.centre - camera.eye, camera.forward))
        if camera.perspective:
            near = max(z - reach, 1e-3 * self.radius)
            far = max(z + reach, near * 2.0)
        else:
            near, far = z - reach, z + reach
        return near, far
