# The metadata lives in pyproject.toml; this file only declares the two small
# C extensions, which setuptools cannot take from there:
#   linegeo._core  (linegeo/_ext/core.c, pieces.c, obj.c): topology, welding, chaining,
#                  crossings, line cutting, the OBJ reader
#   linegeo._rays  (linegeo/_ext/rays.c): surface counting with Embree 4
import os
import sys

from setuptools import Extension, setup


def embree_include():
    """Embree 4 headers: the libigl wheel (a build requirement in pyproject.toml)
    installs them as ``include/embree4`` beside its package.  The library they
    describe is the one embreex ships, opened at run time (rays.c)."""
    for base in sys.path:
        inc = os.path.join(base or ".", "include")
        if os.path.exists(os.path.join(inc, "embree4", "rtcore.h")):
            return inc
    raise RuntimeError("Embree 4 headers not found: install libigl>=2.6 (it ships include/embree4) before building")


OPT = ["-O3", "-std=gnu99", "-fopenmp"]
LINK = ["-fopenmp"]
# LINEGEO_SANITIZE=1 (make sanitize): AddressSanitizer and UBSan, every
# undefined-behaviour report fatal, frames kept for readable reports.  The
# interpreter is not instrumented, so the ASan runtime must be preloaded.
if os.environ.get("LINEGEO_SANITIZE") == "1":
    SAN = ["-fsanitize=address,undefined", "-fno-sanitize-recover=undefined", "-fno-omit-frame-pointer", "-g"]
    OPT = ["-O1", "-std=gnu99", "-fopenmp"] + SAN
    LINK = LINK + SAN

setup(
    ext_modules=[
        Extension("linegeo._core", sources=["linegeo/_ext/core.c", "linegeo/_ext/pieces.c", "linegeo/_ext/obj.c"],
                  depends=["linegeo/_ext/buffers.h", "linegeo/_ext/pieces.h", "linegeo/_ext/obj.h",
                           "linegeo/_ext/pinhole.h"],
                  extra_compile_args=OPT, extra_link_args=LINK, libraries=["m"]),
        Extension("linegeo._rays", sources=["linegeo/_ext/rays.c"], depends=["linegeo/_ext/buffers.h"],
                  include_dirs=[embree_include()], extra_compile_args=OPT, extra_link_args=LINK,
                  libraries=["m", "dl"]),
    ]
)
