"""``Scene``: the model and everything derived from it once, on the CPU:
vertex buffers, shading normals, the inverted hull, colours, the light's
orbit and the clip range.  The renderer uploads these; nothing here needs
OpenGL.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import linegeo
from linegeo import Camera, Model
from linegeo.axes import up_frame
from linegeo.bundled import bundled_character

from linegeo.normals import corner_normals
from linegeo.skins import posed_model  # (the shading normals: isophotes' and the planar map's too)

from .materials import label_colors, mesh_colors
from .skinning import Skinning
from .textures import Surface, has_visuals, read_surface
from .settings import Settings, ViewerError

#: the bundled character (``linegeo.cli.BUNDLED``)
BUNDLED = bundled_character()

#: the pixel-wide hull's push back along the view ray, in hull widths
#: (``Settings.hull_push``): enough to hide the shell where it pokes through
#: at concave junctions, little enough to keep the outlines where one part
#: is in front of another (docs/viewer.md measures both)
HULL_PUSH = 1.0

#: one record per un-indexed triangle corner, shared by the G-buffer pass
#: (position, face normal, face id: ``linegeo.screen.triangle_buffer``'s
#: layout, and the skinning's fields) and the shading pass (position, shading
#: normal, label, texture coordinates, vertex colour, and the skinning's
#: bind position, joints and weights)
CORNER_DTYPE = np.dtype([("p", "f4", 3), ("n", "f4", 3), ("f", "i4"), ("s", "f4", 3), ("l", "i4"),
                         ("uv", "f4", 2), ("c", "f4", 4), ("b", "f4", 3), ("j", "i4", 4), ("w", "f4", 4)])


def corner_buffer(model: Model, crease_angle: float = 30.0, surface: Surface | None = None, skinning=None):
    """The ``CORNER_DTYPE`` records of ``model``, 3 per face, the faces in
    runs of one material group (``surface``; -1 first, then in order), and
    the runs as ``(group, first corner, corners)``."""
    F = model.faces
    m = len(F)
    group = surface.group if surface is not None else np.full(m, -1, np.int32)
    order = np.argsort(group, kind="stable")
    rec = np.zeros(3 * m, CORNER_DTYPE)
    Fo = F[order]
    rec["p"] = model.vertices[Fo.ravel()]
    rec["n"] = np.repeat(model.face_normals[order], 3, axis=0)
    rec["f"] = np.repeat(order.astype(np.int32), 3)
    rec["s"] = corner_normals(model, crease_angle)[order].reshape(-1, 3)
    rec["l"] = np.repeat(model.labels[order].astype(np.int32), 3)
    rec["c"] = 1.0
    if surface is not None:
        rec["uv"] = surface.uv[order].reshape(-1, 2)
    if model.vertex_colors is not None:
        rec["c"] = model.vertex_colors[Fo.ravel()].astype(np.float32) / 255.0
    if skinning is not None:
        corners = Fo.ravel()
        rec["b"], rec["j"], rec["w"] = skinning.bind[corners], skinning.joints[corners], skinning.weights[corners]
    g = group[order]
    starts = np.flatnonzero(np.r_[True, g[1:] != g[:-1]]) if m else np.zeros(0, np.int64)
    counts = np.diff(np.r_[starts, m])
    runs = [(int(g[a]), 3 * int(a), 3 * int(n)) for a, n in zip(starts.tolist(), counts.tolist())]
    return rec, runs


def _rig_of(path):
    """A glTF's rig when it has skins and animations (and pygltflib is
    there), else None."""
    if path.suffix.lower() not in (".glb", ".gltf"):
        return None
    try:
        from linegeo.skins import read_rig

        rig = read_rig(path)
    except Exception:  # (no pygltflib, or a file it cannot read: the bind pose, as trimesh reads it)
        return None
    return rig if rig.skins and rig.animations else None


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
    surface : textures.Surface or None
        The file's textures and base colours per corner (glTF, OBJ with
        ``map_Kd``); None: the label colours alone.
    skinning : skinning.Skinning or None
        A rigged glTF's skins and animations, per model vertex (the model
        then comes from ``linegeo.load(path, pose=(None, 0))``).
    """

    model: Model
    colors: np.ndarray
    centre: np.ndarray
    radius: float
    source: str = "mesh"
    file_colors: dict = field(default_factory=dict)
    surface: Surface | None = None
    skinning: Skinning | None = None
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
        rig = _rig_of(path)
        model = linegeo.load(path, up=up) if rig is None else posed_model(rig, None, 0.0, path, up=up)
        surface = read_surface(model, path) if has_visuals(path) else None
        gltf = path.suffix.lower() in (".glb", ".gltf")
        # (a glTF's material colours are its surface's factors: not read again)
        colors = surface.colors if surface is not None and gltf else mesh_colors(path)
        scene = cls.from_model(model, settings, colors, str(path))
        scene.surface = surface
        scene.skinning = None if rig is None else Skinning.of(rig, model)
        for note in surface.notes if surface is not None else ():  # (one line each: a texture that failed)
            print(f"linegeo-view: warning: {note}", file=sys.stderr)
        return scene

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
    def corners(self, crease_angle: float):
        """``(records, runs)``: ``corner_buffer`` of the model and its surface."""
        key = ("corners", float(crease_angle))
        if key not in self._cache:
            self._cache[key] = corner_buffer(self.model, crease_angle, self.surface, self.skinning)
        return self._cache[key]

    def pose(self, settings: Settings):
        """``(animation, time)`` for ``settings``, or None: no rig, or no animation."""
        if self.skinning is None or settings.animation is None:
            return None
        a = int(settings.animation) % len(self.skinning.names())
        d, t = self.skinning.duration(a), float(settings.animation_time)
        if d <= 0:
            return a, 0.0
        wrapped = t % d  # (looping; a time at the very end shows the end)
        return a, d if wrapped == 0.0 and t > 0 else wrapped

    def model_at(self, pose):
        """The model posed on the CPU: its vertices skinned as the shaders
        skin them (``linegeo.skins.skin_vertices`` with the frame's palette),
        its faces, labels and objects kept; the last few kept."""
        from linegeo.skins import skin_vertices

        key = ("posed", pose)
        if key not in self._cache:
            for k in [k for k in self._cache if k[0] == "posed"][:-3]:
                del self._cache[k]
            sk, m = self.skinning, self.model
            V = skin_vertices(sk.bind.astype(np.float64), sk.joints, sk.weights.astype(np.float64),
                              sk.palette(*pose).astype(np.float64))
            self._cache[key] = linegeo.load((V, m.faces), weld=False, up=m.up, name=m.name,
                                            labels=np.asarray(m.label_names)[m.labels],
                                            objects=np.asarray(m.object_names)[m.objects])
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

    def hull_push(self, settings: Settings) -> float:
        """How far back (in pixels' worth of depth) the pixel-wide hull is
        pushed behind the model's front faces (``hull.vert.glsl``)."""
        if settings.hull_push is not None:
            return settings.hull_push
        return HULL_PUSH * self.hull_width(settings)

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
