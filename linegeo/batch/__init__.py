"""``linegeo batch``: line drawings of many meshes, from many views each.

The work unit is one mesh: it is loaded once (``linegeo.load``: welding,
topology) and drawn from every view, so the model and the Embree scene
cached on it serve all of its views.  Units run in a local pool of
processes (the default), in this process (``workers=0``), or on a Dask
cluster (``scheduler="local"`` or ``"tcp://HOST:PORT"``).

Output, per mesh and view, under ``OUTDIR/<name>/``::

    view_<k>.svg    the drawing (the same bytes ``linegeo draw`` writes for the view)
    view_<k>.png    optional raster of the SVG
    view_<k>.npz    the ``Drawing`` arrays (``Drawing.arrays()``)
    view_<k>.json   summary: model, camera, the ``linegeo draw`` arguments
                    that redraw the view, line lengths, SVG report, timings
    .batch-state.json   what each finished view was drawn with (for restarts)

and ``OUTDIR/index.jsonl``: one line per mesh (path, status, error, views,
outputs, seconds), merged with earlier runs and rewritten whole at the end of
every run.  ``<name>`` is the file's stem, with a short hash of its path
added where two inputs share a stem.

Every file is written under a temporary name in its own folder and renamed
only when all the files of its view are complete, so a run that is
interrupted (Ctrl-C) or killed leaves no partial file.  A second run skips
the views that are complete (same mesh file, camera and settings, all asked
formats present) and redoes the rest.

Modules, one concern each: ``inputs`` (finding the meshes), ``views``
(directions and cameras.json), ``unit`` (one mesh: its drawing and manifest
entry), ``manifest`` (the records on disk), ``executors`` (this process, the
pool, Dask), ``signals``, ``lock``, ``runner`` (``run``) and ``command``
(``linegeo batch``).
"""

from .command import add_arguments, cmd_batch, main
from .errors import BatchError
from .inputs import MESH_EXTENSIONS, find_meshes, output_names
from .lock import LOCK
from .manifest import MANIFEST, STATE, read_manifest
from .runner import FORMATS, run
from .unit import Entry, Unit, draw_mesh
from .views import CAMERA_KEYS, draw_arguments, fibonacci_directions, read_cameras

__all__ = [
    "run", "find_meshes", "output_names", "fibonacci_directions", "read_cameras", "draw_arguments",
    "draw_mesh", "Unit", "Entry", "read_manifest", "add_arguments", "cmd_batch", "main", "BatchError",
    "MESH_EXTENSIONS", "FORMATS", "MANIFEST", "STATE", "LOCK", "CAMERA_KEYS",
]
