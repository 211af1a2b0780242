"""linegeo: the lines an illustrator or a toon renderer draws on a 3D mesh.

The whole public API::

    model = linegeo.load(source, labels=None, weld=True, up=None, objects=None)  # Model: topology, once
    model.up, model.objects, model.object_names               # the file's up axis; objects (glTF nodes, OBJ o)
    edges = linegeo.feature_edges(model, crease_angle=30.0)   # Edges: B, C, M, non-manifold
    lines = linegeo.chain(edges)                              # Polylines (CSR)

    camera = linegeo.Camera.look_at(eye, target, up=(0, 0, 1), fov=45.0, size=(800, 600))
    camera = linegeo.Camera.ortho(eye, target, up, height=2.0, size=(800, 600))
    camera = linegeo.Camera.frame(model, direction=None, fov=35.0)  # three-quarter view, upright in model.up
    camera = linegeo.Camera.from_options(model, eye=None, target=None, up=None,
                                         fov=None, ortho=None, size=(800, 600))  # the commands' camera
    sil = linegeo.silhouette_edges(model, camera)             # Edges: mesh contours (+ boundaries)
    sc = linegeo.smooth_contours(model, camera)               # ContourSegments (Hertzmann-Zorin)
    curv = linegeo.curvature(model, smooth="auto")            # Curvature: k1, k2, d1, d2, dcurv (Rusinkiewicz)
    sug = linegeo.suggestive_contours(model, camera, threshold=0.01)  # SurfaceLines (DeCarlo et al.)
    rv = linegeo.ridges_valleys(model, threshold=0.1)         # SurfaceLines: ridges and valleys (view-independent)
    ar = linegeo.apparent_ridges(model, camera, threshold=0.1)  # SurfaceLines (Judd et al.)
    light = linegeo.Light.point(xyz)                          # or Light.directional(towards); TOON_THRESHOLDS
    iso = linegeo.isophotes(model, light, levels=(0.2, 0.4, 0.5))  # SurfaceLines: toon band boundaries, bands
    lit = linegeo.terminator(model, light)                    # SurfaceLines: n . L = 0
    drawing = linegeo.draw(model, camera, lines=None,         # DRAW_KINDS, + "intersection" for several objects
                           crease_angle=30.0, smooth=False,
                           max_qi=None, hidden=True, roles=None, objects=None,
                           self_intersections=False,
                           light=None, levels=None, thresholds=None,
                           curvature_smooth="auto")           # Drawing: pieces with kind, QI, object, outline
    pm = linegeo.planar_map(drawing, model)                   # PlanarMap: vertices, edges, faces (regions)
    linegeo.write_svg(drawing, "drawing.svg", hidden="omit",  # plotter-ready SVG (svg_to_png for PNG)
                      style=None, fill=None, palette=None, hatch=None, model=None)  # styles; filled/hatched regions
    drawing.to_vpype(), drawing.to_pyvista(), drawing._repr_svg_()  # vpype Document; 3D polylines; notebooks
    hull = linegeo.inverted_hull(model, thickness=0.02)       # trimesh.Trimesh outline shell

    gb = linegeo.screen.gbuffer(model, camera)                # headless G-buffer (moderngl, EGL)
    edges, strength = linegeo.screen.depth_edges(gb)          # also normal_edges, label_edges, combined_edges
    lines_img = linegeo.compare.rasterize(drawing)            # object-space lines as an image of kinds
    metrics = linegeo.compare.compare_detector(edges, lines_img)  # precision / recall / F1, per kind
    linegeo.batch.run(["meshes/"], "out/", views=6)           # many meshes x views: pool or Dask
    linegeo.sources.SOURCES                                   # the line sources draw asks (docs/design.md)

Records are plain numpy arrays: ``Model``, ``Edges``, ``Polylines``,
``SurfaceLines``, ``Curvature``, ``Drawing``, ``PlanarMap``; line kinds are ``Kind`` codes.  Every bad input raises a
``LinegeoError`` (a ``ValueError``) naming the problem.
"""

from . import _threads  # noqa: F401  (first: how the thread pools it loads behave)
from . import axes, roles  # noqa: F401  (up axes; per-object roles)
from .camera import Camera
from .chain import chain
from .contours import ContourSegments, silhouette_edges, smooth_contours
from .curvature import Curvature, curvature
from .curvature_lines import apparent_ridges, ridges_valleys, suggestive_contours
from .isophotes import isophotes, terminator
from .lights import TOON_THRESHOLDS, Light
from .drawing import DRAW_KINDS, Drawing, draw
from .hull import inverted_hull
from .planar_map import PlanarMap, VertexType, planar_map
from .svg import svg_to_png, write_svg
from .errors import CameraError, LabelError, LinegeoError, MeshError
from .features import STATIC_KINDS, feature_edges
from .lines import PRIORITY, Edges, Kind, Polylines, SurfaceLines
from .model import Model, Report, load, weld_vertices

__version__ = "0.1.0"

#: submodules of the public API, imported on first use (a command that
#: needs none of them does not pay for their imports)
SUBMODULES = ("screen", "compare", "batch")


def __getattr__(name):
    if name in SUBMODULES:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module 'linegeo' has no attribute {name!r}")

__all__ = [
    "load", "Model", "Report", "weld_vertices",
    "feature_edges", "STATIC_KINDS", "chain",
    "Camera", "silhouette_edges", "smooth_contours", "ContourSegments",
    "curvature", "Curvature", "suggestive_contours", "ridges_valleys", "apparent_ridges",
    "isophotes", "terminator", "Light", "TOON_THRESHOLDS", "SurfaceLines",
    "draw", "Drawing", "DRAW_KINDS", "planar_map", "PlanarMap", "VertexType", "write_svg", "svg_to_png", "inverted_hull",
    "Edges", "Polylines", "Kind", "PRIORITY",
    "LinegeoError", "MeshError", "LabelError", "CameraError",
    "screen", "compare", "batch", "sources", "axes", "roles",
]
