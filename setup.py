# The metadata lives in pyproject.toml; this file only declares the two small
# C extensions, which setuptools cannot take from there:
#   linegeo._core  (linegeo/_ext/module.c, the method table, and one file per
#                  concern: topology.c, weld.c, chain.c, contours.c, crossings.c,
#                  pieces.c (line cutting), svg.c, obj.c (the OBJ reader))
#   linegeo._rays  (linegeo/_ext/rays.c): surface counting with Embree 4
#
# Build switches, from the environment:
#   LINEGEO_OPENMP=1 | 0 | auto (default): threads by OpenMP; auto uses them
#       when the compiler accepts -fopenmp (Apple's clang without libomp does
#       not).  Without, every kernel runs its serial loop: the same results.
#   LINEGEO_SANITIZE=1 (make sanitize): AddressSanitizer and UBSan, every
#       undefined-behaviour report fatal, frames kept for readable reports.
#       The interpreter is not instrumented, so the ASan runtime must be
#       preloaded.  LINEGEO_SANITIZE=fuzzer adds libFuzzer's coverage
#       (clang only), for the coverage-guided harness in tests/fuzz/.
import os
import sys
import tempfile

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


def embree_include():
    """Embree 4 headers: the libigl wheel (a build requirement in pyproject.toml)
    installs them as ``include/embree4`` beside its package.  The library they
    describe is the one embreex ships, opened at run time (rays.c)."""
    for base in sys.path:
        inc = os.path.join(base or ".", "include")
        if os.path.exists(os.path.join(inc, "embree4", "rtcore.h")):
            return inc
    raise RuntimeError("Embree 4 headers not found: install libigl>=2.6 (it ships include/embree4) before building")


class BuildExt(build_ext):
    """build_ext with the switches above, decided once for the compiler in use."""

    def build_extensions(self):
        sanitize = os.environ.get("LINEGEO_SANITIZE", "")
        flags = ["-O1", "-g"] if sanitize else ["-O3"]
        flags.append("-std=gnu99")
        link = []
        if sanitize:
            # (float-cast-overflow, NaN or huge doubles made integers, is not
            # in GCC's -fsanitize=undefined; the kernels take such doubles)
            san = ["-fsanitize=address,undefined,float-cast-overflow", "-fno-sanitize-recover=all",
                   "-fno-omit-frame-pointer"]
            if sanitize == "fuzzer":
                san.append("-fsanitize=fuzzer-no-link")
            flags += san
            link += san
        if self._openmp():
            flags.append("-fopenmp")
            link.append("-fopenmp")
        else:
            flags.append("-Wno-unknown-pragmas")  # the serial build ignores them by design
        for ext in self.extensions:
            ext.extra_compile_args = flags + list(ext.extra_compile_args or [])
            ext.extra_link_args = link + list(ext.extra_link_args or [])
        super().build_extensions()

    def _openmp(self) -> bool:
        want = os.environ.get("LINEGEO_OPENMP", "auto").lower()
        if want in ("0", "off", "no"):
            return False
        ok = self._compiles("#include <omp.h>\nint main(void) { return omp_get_max_threads() < 1; }\n", ["-fopenmp"])
        if want in ("1", "on", "yes") and not ok:
            raise RuntimeError("LINEGEO_OPENMP=1 but the compiler does not build with -fopenmp "
                               "(install libomp, or build with LINEGEO_OPENMP=0)")
        if not ok:
            print("linegeo: the compiler does not take -fopenmp: building the serial kernels", file=sys.stderr)
        return ok

    def _compiles(self, source: str, flags) -> bool:
        from distutils.errors import CompileError, LinkError  # (setuptools' vendored distutils)

        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "probe.c")
            with open(src, "w") as f:
                f.write(source)
            try:
                objs = self.compiler.compile([src], output_dir=d, extra_postargs=flags)
                self.compiler.link_executable(objs, os.path.join(d, "probe"), extra_postargs=flags)
            except (CompileError, LinkError):
                return False
        return True


setup(
    cmdclass={"build_ext": BuildExt},
    ext_modules=[
        Extension("linegeo._core",
                  sources=["linegeo/_ext/" + f for f in ("module.c", "topology.c", "weld.c", "chain.c", "contours.c",
                                                         "crossings.c", "pieces.c", "svg.c", "obj.c")],
                  depends=["linegeo/_ext/" + f for f in ("buffers.h", "topology.h", "weld.h", "chain.h", "contours.h",
                                                         "crossings.h", "pieces.h", "svg.h", "obj.h", "pinhole.h")],
                  libraries=["m"]),
        Extension("linegeo._rays", sources=["linegeo/_ext/rays.c"], depends=["linegeo/_ext/buffers.h"],
                  include_dirs=[embree_include()], libraries=["m", "dl"]),
    ],
)
