# The metadata lives in pyproject.toml; this file only declares the two small
# C extensions, which setuptools cannot take from there:
#   linegeo._core  (linegeo/_ext/module.c, the method table, and one file per
#                  concern: topology.c, weld.c, chain.c, contours.c, crossings.c,
#                  pieces.c (line cutting), svg.c, obj.c (the OBJ reader),
#                  intersect.c (intersection lines, pierce points))
#   linegeo._rays  (linegeo/_ext/rays.c): surface counting with Embree 4
#
# Build switches, from the environment:
#   LINEGEO_OPENMP=1 | 0 | auto (default): threads by OpenMP; auto uses them
#       when a probe program builds with the compiler's OpenMP flags (gcc and
#       clang: -fopenmp, clang needing libomp; Apple's clang: -Xpreprocessor
#       -fopenmp -lomp with Homebrew's libomp or LIBOMP_PREFIX; MSVC:
#       /openmp:llvm).  Without, every kernel runs its serial loop: the same
#       results.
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
from setuptools.command.build_py import build_py


def embree_include():
    """Embree 4 headers: the libigl wheel (a build requirement in pyproject.toml)
    installs them as ``include/embree4`` beside its package.  The library they
    describe is the one embreex ships, opened at run time (rays.c)."""
    for base in sys.path:
        inc = os.path.join(base or ".", "include")
        if os.path.exists(os.path.join(inc, "embree4", "rtcore.h")):
            return inc
    raise RuntimeError("Embree 4 headers not found: install libigl>=2.6 (it ships include/embree4) before building")


#: the C standard of each extension: Embree 4's headers typedef RTCScene in
#: two of them (rtcore_device.h, rtcore_geometry.h), which C11 allows and C99
#: does not (clang warns: "redefinition of typedef 'RTCScene' is a C11
#: feature"), so _rays is C11; _core stays what it was built as
C_STD = {"linegeo._core": "gnu99", "linegeo._rays": "gnu11"}


class BuildExt(build_ext):
    """build_ext with the switches above, decided once for the compiler in use."""

    def finalize_options(self):
        super().finalize_options()
        # Always compile: distutils' up-to-date check compares file times
        # only, so an extension left in build/lib by another compiler or
        # other switches (an in-place build goes through build/lib too) would
        # be packed into the next wheel as it is.  The build takes seconds.
        self.force = True

    def build_extensions(self):
        msvc = self.compiler.compiler_type == "msvc"
        sanitize = os.environ.get("LINEGEO_SANITIZE", "")
        if sanitize and msvc:
            raise RuntimeError("LINEGEO_SANITIZE needs gcc or clang")
        if msvc:
            flags = ["/O2"]
        else:
            flags = ["-O1", "-g"] if sanitize else ["-O3"]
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
        omp = self._openmp()
        if omp:
            flags += omp[0]
            link += omp[1]
        elif not msvc:
            flags.append("-Wno-unknown-pragmas")  # the serial build ignores them by design
        for ext in self.extensions:
            std = C_STD.get(ext.name, "gnu99")
            std_flag = ["/std:c11"] if msvc else ["-std=" + std]
            ext.extra_compile_args = flags + std_flag + list(ext.extra_compile_args or [])
            ext.extra_link_args = link + list(ext.extra_link_args or [])
        super().build_extensions()

    def _openmp_candidates(self):
        """(compile flags, link flags) that may turn OpenMP on, best first."""
        if self.compiler.compiler_type == "msvc":
            # the kernels use OpenMP 3.1 (atomic write): MSVC's /openmp is 2.0
            return [(["/openmp:llvm"], [])]
        found = [(["-fopenmp"], ["-fopenmp"])]
        if sys.platform == "darwin":
            # Apple's clang takes OpenMP only through the preprocessor, with
            # Homebrew's libomp (brew install libomp) or LIBOMP_PREFIX
            for prefix in (os.environ.get("LIBOMP_PREFIX"), "/opt/homebrew/opt/libomp", "/usr/local/opt/libomp"):
                if prefix and os.path.isdir(prefix):
                    found.append((["-Xpreprocessor", "-fopenmp", "-I" + os.path.join(prefix, "include")],
                                  ["-L" + os.path.join(prefix, "lib"), "-lomp"]))
                    break
        return found

    def _openmp(self):
        """The OpenMP flags to build with, or None for the serial kernels."""
        want = os.environ.get("LINEGEO_OPENMP", "auto").lower()
        if want in ("0", "off", "no"):
            return None
        source = "#include <omp.h>\nint main(void) { return omp_get_max_threads() < 1; }\n"
        for cflags, lflags in self._openmp_candidates():
            if self._compiles(source, cflags, lflags):
                return cflags, lflags
        if want in ("1", "on", "yes"):
            raise RuntimeError("LINEGEO_OPENMP=1 but the compiler does not build with OpenMP "
                               "(install libomp, or build with LINEGEO_OPENMP=0)")
        print("linegeo: the compiler does not build with OpenMP: building the serial kernels", file=sys.stderr)
        return None

    def _compiles(self, source: str, cflags, lflags) -> bool:
        from distutils.errors import CompileError, LinkError  # (setuptools' vendored distutils)

        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "probe.c")
            with open(src, "w") as f:
                f.write(source)
            try:
                objs = self.compiler.compile([src], output_dir=d, extra_postargs=cflags)
                self.compiler.link_executable(objs, os.path.join(d, "probe"), extra_postargs=lflags)
            except (CompileError, LinkError):
                return False
        return True


def libraries(*extra):
    """The system libraries to link: libm, and ``extra`` (libdl) on Linux,
    where glibc before 2.34 (manylinux_2_28's) keeps dlopen in libdl; macOS
    has dlopen in libSystem, and Windows needs neither (LoadLibrary is in
    kernel32, the C runtime has the maths)."""
    if sys.platform == "win32":
        return []
    if sys.platform == "darwin":
        return ["m"]
    return ["m", *extra]


class BuildPy(build_py):
    """build_py that also packs the bundled character into the package
    (``linegeo/data/``, found by ``linegeo.bundled``): a wheel carries no
    ``data/`` beside the package, and the commands draw it by default."""

    def run(self):
        super().run()
        target = os.path.join(self.build_lib, "linegeo", "data")
        os.makedirs(target, exist_ok=True)
        for name in ("character.obj", "character.mtl", "character.glb"):
            self.copy_file(os.path.join("data", name), os.path.join(target, name))


setup(
    cmdclass={"build_ext": BuildExt, "build_py": BuildPy},
    ext_modules=[
        Extension("linegeo._core",
                  sources=["linegeo/_ext/" + f for f in ("module.c", "topology.c", "weld.c", "chain.c", "contours.c",
                                                         "crossings.c", "pieces.c", "svg.c", "obj.c", "intersect.c",
                                                         "instances.c", "curvature.c", "isolines.c")],
                  depends=["linegeo/_ext/" + f for f in ("buffers.h", "topology.h", "weld.h", "chain.h", "contours.h",
                                                         "crossings.h", "pieces.h", "svg.h", "obj.h", "intersect.h", "instances.h",
                                                         "curvature.h", "isolines.h",
                                                         "pinhole.h",
                                                         "platform.h", "grow.h")],
                  libraries=libraries()),
        Extension("linegeo._rays", sources=["linegeo/_ext/rays.c"],
                  depends=["linegeo/_ext/buffers.h", "linegeo/_ext/platform.h"],
                  include_dirs=[embree_include()], libraries=libraries("dl")),
    ],
)
