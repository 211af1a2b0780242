"""The versions that made a data file, for its header: the bundled files
come from third-party libraries (manifold3d's booleans, trimesh's
exporters) whose output changes in its last digits and order between
releases, so each file says what made it."""

import platform
from importlib.metadata import version


def made_with(script: str, *packages: str) -> str:
    """``'made by data/<script> with Python 3.11.7, numpy 2.4.6, ...'``."""
    parts = [f"Python {platform.python_version()}"] + [f"{p} {version(p)}" for p in ("numpy", *packages)]
    return f"made by data/{script} with {', '.join(parts)}"
