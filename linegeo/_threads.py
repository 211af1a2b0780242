"""How the thread pools linegeo loads behave: imported first, before numpy
and the C extensions load them.

OpenMP (linegeo's C kernels).  libgomp's idle threads spin 300,000 times
after each parallel region before they sleep.  linegeo runs many short
regions with milliseconds of Python in between, and on a machine with few
cores the spinning thread holds the core that Embree's scene build (on its
own thread) and the next region want.  ``linegeo draw`` on the 1.3M-face
noisy mesh, 2 cores, medians of 11 runs: 1.17 s of CPU and 0.70 s wall with
the default, 1.02 s and 0.65 s with 30,000 spins.  (1,000 spins gave the
same draw, but slowed repeated views by a tenth: their regions follow each
other within microseconds.)  libgomp reads ``GOMP_SPINCOUNT`` once, when it
loads with the first extension, so both load here; the environment is then
left as it was found.

OpenBLAS (numpy's).  Its threads start when numpy loads and spin for about
a tenth of a second of CPU before they sleep (0.075 s of the command's 1.02
s in a perf profile).  The ``linegeo`` command does no linear algebra worth
a thread, so there, and only there, OpenBLAS gets one; the setting stays in
the command's environment, for the batch workers it starts.

A value the user set wins in both cases.

The command also holds Python's garbage collector off while linegeo and
numpy import (some 10 ms of the command's 80 ms of imports), then freezes
what they made out of later collections (``command_started``).
"""

import gc
import os
import sys


def _in_child_process() -> bool:
    """A process started by multiprocessing (``linegeo batch``'s workers):
    it has the command's argv but not its ``main``."""
    mp = sys.modules.get("multiprocessing")
    return mp is not None and mp.parent_process() is not None


_COMMAND = (os.path.basename(sys.argv[0] if sys.argv else "") == "linegeo" and "numpy" not in sys.modules
            and not _in_child_process())
_HELD = _COMMAND and gc.isenabled()
if _COMMAND:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
if _HELD:
    gc.disable()


def command_started():
    """The ``linegeo`` command has imported what it needs: the collector runs
    again, over what is made from now on."""
    global _HELD
    if _HELD:
        gc.freeze()
        gc.enable()
        _HELD = False

_SET = "GOMP_SPINCOUNT" not in os.environ and "OMP_WAIT_POLICY" not in os.environ
if _SET:
    os.environ["GOMP_SPINCOUNT"] = "30000"
try:
    from . import _core, _rays  # noqa: F401  (libgomp loads with them)
finally:
    if _SET:
        del os.environ["GOMP_SPINCOUNT"]
