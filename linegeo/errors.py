"""The errors linegeo raises on bad input.

Every one is a ``ValueError`` so callers that already catch that keep
working; the command line catches ``LinegeoError`` and prints one line.
"""


class LinegeoError(ValueError):
    """Base class of every error linegeo raises for bad input."""


class MeshError(LinegeoError):
    """The mesh cannot be read or is not a usable triangle mesh."""


class LabelError(LinegeoError):
    """Face labels do not fit the mesh."""


class CameraError(LinegeoError):
    """Camera values make no sense (eye at target, zero field of view...)."""
