"""Line sources: every kind of line comes from one (see ``base``).

``SOURCES`` lists them in drawing order; ``draw`` asks each one that a
view wants for its ``Segments``.  To add a kind of line, write a module
here with a ``LineSource`` and register an instance below (and give the
kind its ``lines.Kind`` code); nothing in ``draw`` changes.
"""

from .base import LineSource, Segments, SurfaceOptions, View
from .intersections import IntersectionLines
from .mesh_edges import MeshEdges, incident_faces
from .smooth_contours import SmoothContours
from .surface_lines import CurvatureLines, Isophotes

SOURCES = [MeshEdges(), SmoothContours(), IntersectionLines(), CurvatureLines(), Isophotes()]

__all__ = ["LineSource", "Segments", "View", "SurfaceOptions", "SOURCES", "MeshEdges", "SmoothContours",
           "IntersectionLines", "CurvatureLines", "Isophotes", "incident_faces"]
