"""Textures and base colours of a model's materials, per triangle corner.

``linegeo.load`` keeps geometry, labels and objects; the visuals (UVs,
images, glTF's ``baseColorFactor`` and alpha mode, OBJ's ``map_Kd``) are
read here with trimesh, from the same file, and matched to the model's
faces by position: each model face takes the source face whose centre is
nearest (a KD-tree; the same triangle in world coordinates, before
welding), and each of its corners the source corner at the same place.
So welding, dropped faces and winding flips do not matter.

trimesh hands glTF UVs flipped to OpenGL's convention (v up), and images
with row 0 at the top; textures are uploaded bottom row first.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: glTF alpha modes, as the shader numbers them
ALPHA_MODES = ("OPAQUE", "MASK", "BLEND")


@dataclass(eq=False)
class Surface:
    """Per-corner visuals of a model's faces.

    Attributes
    ----------
    uv : (m, 3, 2) float32
        Texture coordinates of every corner (0 where the face has none).
    group : (m,) int32
        The material group of every face, -1 for none (the label colour).
    images : list of (h, w, 4) uint8 or None
        Each group's base colour texture, rows from the top.
    factors : (G, 4) float32
        Each group's base colour factor (RGBA, 0..1).
    alpha : (G,) int32
        Each group's alpha mode (index into ``ALPHA_MODES``).
    cutoff : (G,) float32
        Each group's alpha cutoff (MASK).
    names : list of str
    colors : dict
        Each material's base colour (RGB) where the file gives one: the
        label colours of a glTF, so it is not read a third time for them.
    notes : list of str
        What could not be read (a texture that failed to load).
    """

    uv: np.ndarray
    group: np.ndarray
    images: list
    factors: np.ndarray
    alpha: np.ndarray
    cutoff: np.ndarray
    names: list = field(default_factory=list)
    colors: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @classmethod
    def none(cls, m: int) -> "Surface":
        return cls(np.zeros((m, 3, 2), np.float32), np.full(m, -1, np.int32), [], np.zeros((0, 4), np.float32),
                   np.zeros(0, np.int32), np.zeros(0, np.float32))

    @property
    def textured(self) -> bool:
        return any(img is not None for img in self.images)


def has_visuals(path) -> bool:
    """Whether ``path`` may carry textures or base colour factors worth a
    second read: glTF always; OBJ when one of its MTL files has ``map_Kd``."""
    import re

    from linegeo.materials import mtl_libraries

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".glb", ".gltf"):
        return True
    return suffix == ".obj" and any(re.search(rb"^\s*map_Kd\s", mtl.read_bytes(), re.M)
                                    for mtl in mtl_libraries(path))


def read_surface(model, path) -> Surface:
    """The visuals of ``path`` matched to ``model``'s faces (see the module);
    no groups where the file has no textures, or trimesh cannot read it."""
    import trimesh

    m = len(model.faces)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = trimesh.load(str(path), process=False)
    except Exception as exc:  # (the mesh itself was read by linegeo: the visuals are extra)
        out = Surface.none(m)
        out.notes.append(f"could not read the visuals of {Path(path).name}: {' '.join(str(exc).split())}")
        return out
    meshes = loaded.dump() if isinstance(loaded, trimesh.Scene) else [loaded]
    meshes = [g for g in meshes if isinstance(g, trimesh.Trimesh) and len(g.faces)]
    groups, parts = [], []
    for g in meshes:  # (one per mesh of the file: a few)
        visual = getattr(g, "visual", None)
        mat = getattr(visual, "material", None)
        uv = getattr(visual, "uv", None)
        if mat is None:
            continue
        image, factor, mode, cutoff, notes = _material(mat)
        groups.append((getattr(mat, "name", None) or f"material {len(groups)}", image, factor, mode, cutoff, notes))
        V, F = np.asarray(g.vertices, np.float64), np.asarray(g.faces, np.int64)
        has_uv = uv is not None and len(uv) == len(V)
        UV = np.asarray(uv, np.float32)[F] if has_uv else np.zeros((len(F), 3, 2), np.float32)
        parts.append((V[F], UV, len(groups) - 1))
    if not parts:
        return Surface.none(m)
    corners = np.concatenate([p[0] for p in parts])  # (k, 3, 3) world positions of the source corners
    uvs = np.concatenate([p[1] for p in parts])
    owner = np.concatenate([np.full(len(p[0]), p[2], np.int32) for p in parts])
    out = _match(model, corners, uvs, owner)
    out.names = [gr[0] for gr in groups]
    out.colors = {gr[0]: tuple(gr[2][:3]) for gr in groups if gr[2] is not None}
    out.images = [gr[1] for gr in groups]
    out.factors = np.array([gr[2] if gr[2] is not None else (1.0, 1.0, 1.0, 1.0) for gr in groups], np.float32)
    out.alpha = np.array([ALPHA_MODES.index(gr[3]) for gr in groups], np.int32)
    out.cutoff = np.array([gr[4] for gr in groups], np.float32)
    out.notes = [n for gr in groups for n in gr[5]]
    return out


def _material(mat):
    """``(image rgba or None, factor or None, alpha mode, cutoff, notes)``."""
    notes = []
    image = getattr(mat, "baseColorTexture", None)
    if image is None:
        image = getattr(mat, "image", None)  # OBJ's map_Kd (SimpleMaterial)
    rgba = None
    if image is not None:
        try:
            rgba = np.asarray(image.convert("RGBA"), np.uint8)
        except Exception as exc:  # a texture that fails to load: the flat colour
            notes.append(f"texture of {getattr(mat, 'name', 'a material')!r} not loaded "
                         f"({' '.join(str(exc).split())}): its flat colour is used")
    factor = getattr(mat, "baseColorFactor", None)
    if factor is None:
        factor = getattr(mat, "diffuse", None)
    if factor is not None:
        f = np.asarray(factor, np.float64).reshape(-1)
        f = np.concatenate([f, [255.0 if f.max() > 1 else 1.0]])[:4] if len(f) == 3 else f[:4]
        factor = tuple((f / 255.0 if f.max() > 1.0 else f).tolist())
    mode = str(getattr(mat, "alphaMode", None) or "OPAQUE").upper()
    mode = mode if mode in ALPHA_MODES else "OPAQUE"
    cutoff = getattr(mat, "alphaCutoff", None)
    return rgba, factor, mode, 0.5 if cutoff is None else float(cutoff), notes


def _match(model, corners, uvs, owner) -> Surface:
    """Each model face's source face (the nearest centre) and corners."""
    from scipy.spatial import cKDTree

    P = model.vertices[model.faces]  # (m, 3, 3)
    dist, idx = cKDTree(corners.mean(axis=1)).query(P.mean(axis=1))
    ok = dist <= 1e-6 * model.scale
    src = corners[idx]  # (m, 3, 3)
    # each model corner takes the source corner nearest it
    d = np.linalg.norm(P[:, :, None, :] - src[:, None, :, :], axis=-1)  # (m, 3 model, 3 source)
    pick = np.argmin(d, axis=2)
    uv = np.take_along_axis(uvs[idx], pick[:, :, None], axis=1).astype(np.float32)
    uv[~ok] = 0.0
    group = np.where(ok, owner[idx], -1).astype(np.int32)
    return Surface(uv, group, [], np.zeros((0, 4), np.float32), np.zeros(0, np.int32), np.zeros(0, np.float32))
