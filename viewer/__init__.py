"""The toon viewer of linegeo (moderngl): shading modes from Lambert to flat
specular, a moving point light, and three ways to outline.

    linegeo-view [MESH]                                   # window (moderngl-window)
    linegeo-view MESH --headless --out frame.png          # no window (EGL on Linux)

Modules, one concern each:

    settings   Settings, config files (JSON / TOML), validation
    materials  label colours from the mesh's materials
    scene      the model's CPU-side buffers, shading normals, hull, light orbit
    lines      linegeo.draw per camera (cached) and its segments as quads
    renderer   the render passes, shared by window and headless
    headless   offscreen rendering to numpy arrays and PNG files
    controls   orbit camera, key bindings, the interaction state
    app        the moderngl-window window (thin: events to controls)
    shaders/   the GLSL (the G-buffer pass uses linegeo/shaders/gbuffer.*)

The viewer depends on linegeo; linegeo never imports it.
"""

from .headless import Headless
from .renderer import Renderer
from .scene import BUNDLED, Scene
from .settings import MODES, OUTLINES, Settings, ViewerError, load_settings

__all__ = ["Settings", "load_settings", "ViewerError", "MODES", "OUTLINES", "Scene", "BUNDLED", "Renderer",
           "Headless"]
