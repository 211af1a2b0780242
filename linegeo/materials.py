"""Material colours: the diffuse colour of each label of a mesh (the toon
viewer's colours, and the planar map's fills).

``linegeo.load`` names a face's label after its material, so the colours
come from the same file: ``Kd`` of the OBJ's MTL libraries (read here; the
format is a few keywords), or the base / diffuse colour of each material
trimesh finds in other formats (glTF, PLY, ...).
"""

from __future__ import annotations

import colorsys
import re
from pathlib import Path

import numpy as np


def read_mtl(path) -> dict:
    """``{material name: (r, g, b)}`` from the ``Kd`` lines of an MTL file."""
    out, name = {}, None
    for line in Path(path).read_text(encoding="utf-8", errors="replace").splitlines():
        parts = line.split("#", 1)[0].split()
        if not parts:
            continue
        if parts[0] == "newmtl" and len(parts) > 1:
            name = " ".join(parts[1:])
        elif parts[0] == "Kd" and name is not None and len(parts) >= 4:
            try:
                out[name] = tuple(float(x) for x in parts[1:4])
            except ValueError:
                continue  # a malformed Kd keeps the fallback colour
    return out


def mtl_libraries(path) -> list:
    """The MTL files an OBJ file's ``mtllib`` lines name that exist.

    A regular-expression scan of the head, where exporters put ``mtllib``,
    and of the whole file only when the head has none (a scanned mesh's OBJ
    has millions of lines)."""
    path = Path(path)
    pattern = re.compile(rb"^mtllib[ \t]+([^\r\n]+)", re.M)
    with open(path, "rb") as f:
        text = f.read(1 << 20)
        found = pattern.findall(text)
        if not found and len(text) == 1 << 20:
            found = pattern.findall(text + f.read())
    libs = [path.parent / lib for line in found for lib in line.decode("utf-8", "replace").split()]
    return [mtl for mtl in libs if mtl.is_file()]


def obj_colors(path) -> dict:
    """Colours of the materials an OBJ file's ``mtllib`` lines name."""
    out = {}
    for mtl in mtl_libraries(path):
        out.update(read_mtl(mtl))
    return out


def trimesh_colors(path) -> dict:
    """Colours of the materials of any file trimesh reads (best effort)."""
    import trimesh

    try:
        loaded = trimesh.load(str(path), process=False)
    except Exception:  # the mesh itself was read by linegeo; colours are optional
        return {}
    geoms = loaded.dump() if isinstance(loaded, trimesh.Scene) else [loaded]
    out = {}
    for g in geoms:  # one iteration per geometry
        mat = getattr(getattr(g, "visual", None), "material", None)
        name = getattr(mat, "name", None)
        if name is None:
            continue
        colour = getattr(mat, "baseColorFactor", None)
        if colour is None:
            colour = getattr(mat, "diffuse", None)
        if colour is None:
            continue
        c = np.asarray(colour, dtype=np.float64).reshape(-1)[:3]
        out[name] = tuple((c / 255.0 if c.max() > 1.0 else c).tolist())
    return out


def mesh_colors(path) -> dict:
    """``{label: (r, g, b)}`` for a mesh file (empty when it has none)."""
    path = Path(path)
    if path.suffix.lower() == ".obj":
        return obj_colors(path)
    return trimesh_colors(path)


def fallback_color(i: int, base=(0.8, 0.8, 0.8), n: int = 1) -> tuple:
    """``base`` for a lone label, else evenly spaced soft hues, so parts stay
    apart where the file names no colours."""
    if n <= 1:
        return tuple(base)
    return colorsys.hsv_to_rgb((0.08 + i / n) % 1.0, 0.35, 0.85)


def label_colors(label_names, file_colors=None, overrides=None, base=(0.8, 0.8, 0.8)) -> np.ndarray:
    """``(L, 3)`` colours for ``label_names``: ``overrides`` first, then the
    file's material colours, then ``fallback_color``."""
    file_colors, overrides = file_colors or {}, overrides or {}
    n = len(label_names)
    rows = []
    for i, name in enumerate(label_names):  # one iteration per label
        c = overrides.get(name, file_colors.get(name))
        rows.append(fallback_color(i, base, n) if c is None else c)
    return np.asarray(rows, dtype=np.float64).reshape(n, 3)


def model_colors(model, overrides=None) -> np.ndarray:
    """``(L, 3)`` colours of ``model``'s labels, from the file it was read
    from (``Model.source``), ``overrides`` first; made once per model."""
    key = tuple(sorted((overrides or {}).items()))
    cached = model.cache.colors.get(key)
    if cached is None:
        named = model.source and tuple(model.label_names) != ("default",)  # (no materials: nothing to read)
        found = mesh_colors(model.source) if named else {}
        cached = model.cache.colors[key] = label_colors(model.label_names, found, overrides)
    return cached
