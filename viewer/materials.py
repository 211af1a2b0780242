"""Material colours (``linegeo.materials``: the viewer and the planar map's
fills share them)."""

from linegeo.materials import fallback_color, label_colors, mesh_colors, obj_colors, read_mtl, trimesh_colors  # noqa: F401  (re-exported)
