"""What differs by platform: where embreex's Embree library is, which
OpenGL backend makes a headless context, and that the C sources keep their
platform calls in linegeo/_ext/platform.h."""

import os
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

import glskip
from linegeo import rays, screen
from linegeo.errors import LinegeoError

EXT = Path(__file__).resolve().parents[1] / "linegeo" / "_ext"


@pytest.fixture
def fresh_library():
    rays._library.cache_clear()
    yield
    rays._library.cache_clear()


class FakeFile:
    """A file of a distribution's record (importlib.metadata.PackagePath)."""

    def __init__(self, path):
        self.path = Path(path)
        self.name = self.path.name

    def locate(self):
        return self.path


def no_system_embree(monkeypatch):
    import ctypes.util

    monkeypatch.setattr(ctypes.util, "find_library", lambda name: None)


def fake_embreex(monkeypatch, tmp_path, files=()):
    """embreex as an empty package in tmp_path, with its record ``files``."""
    (tmp_path / "embreex").mkdir(exist_ok=True)
    (tmp_path / "embreex" / "__init__.py").write_text("")
    spec = type("Spec", (), {"submodule_search_locations": [str(tmp_path / "embreex")]})()
    from importlib import util

    real = util.find_spec
    monkeypatch.setattr(util, "find_spec", lambda name, *a: spec if name == "embreex" else real(name, *a))
    monkeypatch.setattr(metadata, "files", lambda name: [FakeFile(tmp_path / f) for f in files])


# -- embreex's Embree --------------------------------------------------------
def test_library_is_the_one_embreex_installed(fresh_library):
    path = Path(rays._library())
    assert path.is_file() and rays._is_embree4(path.name)
    record = {Path(f.locate()).resolve() for f in metadata.files("embreex") or []}
    assert path.resolve() in record


@pytest.mark.parametrize("layout", ["embreex.libs/libembree4-4aef3270.so.4",  # auditwheel
                                    "embreex/.dylibs/libembree4.4.dylib",  # delocate
                                    "embreex.libs/embree4.dll",  # delvewheel
                                    "embreex.libs/embree4-0a1b2c3d.dll"])  # delvewheel, mangled
def test_library_found_in_each_wheel_layout(fresh_library, monkeypatch, tmp_path, layout):
    lib = tmp_path / layout
    lib.parent.mkdir(parents=True, exist_ok=True)
    lib.write_bytes(b"")
    for other in ("embreex.libs/libtbb-dcf63f8c.so.12", "embreex/.dylibs/libtbb.12.11.dylib", "embreex.libs/tbb12.dll"):
        (tmp_path / other).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / other).write_bytes(b"")
    no_system_embree(monkeypatch)
    fake_embreex(monkeypatch, tmp_path, files=["embreex/__init__.py", layout])  # from the record
    assert Path(rays._library()) == lib
    rays._library.cache_clear()
    fake_embreex(monkeypatch, tmp_path, files=[])  # no record: the folders the repair tools use
    assert Path(rays._library()) == lib


def test_embreex_without_its_library_is_one_line_naming_it(fresh_library, monkeypatch, tmp_path):
    no_system_embree(monkeypatch)
    fake_embreex(monkeypatch, tmp_path, files=["embreex/__init__.py"])
    with pytest.raises(LinegeoError) as info:
        rays._library()
    msg = str(info.value)
    assert "\n" not in msg and f"embreex {metadata.version('embreex')}" in msg and "embreex>=4.4" in msg


def test_no_embreex_is_one_line(fresh_library, monkeypatch):
    from importlib import util

    real = util.find_spec
    monkeypatch.setattr(util, "find_spec", lambda name, *a: None if name == "embreex" else real(name, *a))

    def files(name):
        raise metadata.PackageNotFoundError(name)

    monkeypatch.setattr(metadata, "files", files)
    no_system_embree(monkeypatch)
    with pytest.raises(LinegeoError, match=r"^Embree 4 not found: embreex is not installed \(pip install"):
        rays._library()


def test_unloadable_library_is_one_line_naming_embreex():
    # (in a fresh process: once loaded, the library is not opened again)
    code = ("from linegeo import rays\n"
            "rays._library = lambda: '/nonexistent/libembree4.so.4'\n"
            "try: rays._load()\n"
            "except rays.LinegeoError as e: print(e)\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(Path(rays.__file__).parents[1])] +
                                                      os.environ.get("PYTHONPATH", "").split(os.pathsep)))
    out = subprocess.run([sys.executable, "-c", code], check=True, env=env, capture_output=True, text=True,
                         timeout=60).stdout
    assert out.count("\n") == 1 and out.startswith(f"cannot open Embree 4 from embreex {metadata.version('embreex')}")


# -- OpenGL ------------------------------------------------------------------
def test_context_backends_by_platform():
    assert [n for n, _ in screen.context_backends("linux")] == ["EGL", "GLX"]
    assert screen.context_backends("linux")[0][1] == {"backend": "egl"}
    assert screen.context_backends("darwin") == [("CGL", {})]  # moderngl's default there
    assert screen.context_backends("win32") == [("WGL", {})]


def test_no_context_is_one_line_naming_each_backend(monkeypatch):
    import moderngl

    def fail(**kwargs):
        raise RuntimeError("cannot open display\n(multi-line detail)")

    monkeypatch.setattr(moderngl, "create_standalone_context", fail)
    with pytest.raises(LinegeoError) as info:
        screen.create_context()
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("no OpenGL 3.3 context could be created (")
    assert all(f"{name}: cannot open display" in msg for name, _ in screen.context_backends())


def test_rendering_tests_skip_with_one_line_without_gl(monkeypatch):
    monkeypatch.setattr(glskip, "_FAILED", [])  # (this process's other tests keep their context)

    def fail():
        raise LinegeoError("no OpenGL 3.3 context could be created (EGL: no\ndevice)")

    monkeypatch.setattr(glskip, "create_context", fail)
    with pytest.raises(pytest.skip.Exception, match=r"^no OpenGL context: no OpenGL 3.3 context") as info:
        glskip.context_or_skip()
    assert "\n" not in str(info.value)
    with pytest.raises(pytest.skip.Exception):  # remembered: not tried again
        glskip.require_context()


# -- the C sources -----------------------------------------------------------
@pytest.mark.skipif(not EXT.is_dir(), reason="the C sources are not here (an installed wheel)")
def test_platform_calls_live_in_platform_h():
    calls = re.compile(r"\b(dlopen|dlsym|dlerror|dlclose|LoadLibrary\w*|GetProcAddress|mmap|munmap)\s*\(|<dlfcn\.h>|"
                       r"<windows\.h>|<unistd\.h>|<sys/mman\.h>|<pthread\.h>")
    for src in ("rays.c", "obj.c"):
        found = calls.findall((EXT / src).read_text())
        assert not found, f"{src} calls {found}: put them behind platform.h"
