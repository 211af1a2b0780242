"""Load linegeo's C extensions with shorter OpenMP spin waits.

libgomp's idle threads spin 300,000 times after each parallel region before
they sleep.  linegeo runs many short regions with milliseconds of Python in
between, and on a machine with few cores the spinning thread holds the core
that Embree's scene build (on its own thread) and the next region want.
``linegeo draw`` on the 1.3M-face noisy mesh, 2 cores, medians of 11 runs:
1.17 s of CPU and 0.70 s wall with the default, 1.02 s and 0.65 s with
30,000 spins.  (1,000 spins gave the same draw, but slowed repeated views
by a tenth: their regions follow each other within microseconds.)

libgomp reads ``GOMP_SPINCOUNT`` once, when it loads with the first
extension: so both load here, first.  A value the user set, or an
``OMP_WAIT_POLICY``, wins; the environment is left as it was found.
"""

import os

_SET = "GOMP_SPINCOUNT" not in os.environ and "OMP_WAIT_POLICY" not in os.environ
if _SET:
    os.environ["GOMP_SPINCOUNT"] = "30000"
try:
    from . import _core, _rays  # noqa: F401  (libgomp loads with them)
finally:
    if _SET:
        del os.environ["GOMP_SPINCOUNT"]
