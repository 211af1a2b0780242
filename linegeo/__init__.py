"""linegeo: the lines an illustrator or a toon renderer draws on a 3D mesh.

The whole public API::

    model = linegeo.load(source, labels=None, weld=True)      # Model: topology, once
    edges = linegeo.feature_edges(model, crease_angle=30.0)   # Edges: B, C, M, non-manifold
    lines = linegeo.chain(edges)                              # Polylines (CSR)

Records are plain numpy arrays: ``Model``, ``Edges``, ``Polylines``; line
kinds are ``Kind`` codes.  Every bad input raises a ``LinegeoError`` (a
``ValueError``) naming the problem.
"""

from .chain import chain
from .errors import CameraError, LabelError, LinegeoError, MeshError
from .features import STATIC_KINDS, feature_edges
from .lines import PRIORITY, Edges, Kind, Polylines
from .model import Model, Report, load, weld_vertices

__version__ = "0.1.0"

__all__ = [
    "load", "Model", "Report", "weld_vertices",
    "feature_edges", "STATIC_KINDS", "chain",
    "Edges", "Polylines", "Kind", "PRIORITY",
    "LinegeoError", "MeshError", "LabelError", "CameraError",
]
