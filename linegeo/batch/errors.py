"""The error of a bad batch argument."""

from __future__ import annotations

from ..errors import LinegeoError


class BatchError(LinegeoError):
    """A bad batch argument: inputs, cameras, formats, workers, scheduler."""
