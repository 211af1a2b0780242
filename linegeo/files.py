"""Files: output written whole or not at all, and settings tables read.

Every command writes each file under a temporary name in its folder and
renames them all only once every one is complete, so an error or an
interrupt never leaves a partial file behind.
"""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import numpy as np

from .errors import LinegeoError


def read_table(path, what: str = "settings") -> dict:
    """The table of a ``.json`` or ``.toml`` file (a style, the viewer's
    settings), as a dict; a clear error for a missing file, another suffix,
    bad syntax or a file that is not a table."""
    import json

    path = Path(path)
    if not path.is_file():
        raise LinegeoError(f"no such {what} file: {path}")
    text = path.read_text(encoding="utf-8", errors="replace")
    suffix = path.suffix.lower()
    if suffix not in (".json", ".toml"):
        raise LinegeoError(f"{what} file {path} must end in .json or .toml")
    try:
        if suffix == ".json":
            data = json.loads(text)
        else:
            try:
                import tomllib
            except ModuleNotFoundError:  # Python 3.10: the same parser, as a package
                import tomli as tomllib
            data = tomllib.loads(text)
    except ValueError as exc:  # (json's and tomllib's decode errors are ValueErrors)
        raise LinegeoError(f"cannot read {what} file {path}: {' '.join(str(exc).split())}") from None
    if not isinstance(data, dict):
        raise LinegeoError(f"{what} file {path} must hold a table")
    return data


def write_all(outputs):
    """Write every ``(path, write)`` pair: ``write(tmp)`` fills a temporary
    file beside ``path``; once all are written they are renamed into place.
    On any error (or interrupt) the temporaries are removed."""
    done = []
    try:
        for path, write in outputs:
            path = Path(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            os.close(fd)
            done.append((tmp, path))
            write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        for tmp, path in done:
            os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files
            os.replace(tmp, path)
        done = []
    finally:
        for tmp, _ in done:
            if os.path.exists(tmp):
                os.unlink(tmp)


def write_text(path, text: str):
    """Write one text file whole."""
    write_all([(Path(path), lambda p: Path(p).write_text(text, encoding="utf-8"))])


def savez(path, arrays: dict):
    """``np.savez_compressed`` to exactly ``path`` (numpy adds no ``.npz``
    suffix to a temporary name this way).

    The archive is built in memory and written in one call: an interrupt
    inside numpy's zip writer then leaves a ZipFile on a buffer, which
    closes quietly, rather than one on a closed file, whose ``__del__``
    prints a traceback (a batch worker stopped by SIGTERM did).
    """
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    with open(path, "wb") as f:
        f.write(buffer.getbuffer())


def sweep_temps(folder):
    """Remove temporary files a killed run left in ``folder``."""
    folder = Path(folder)
    if folder.is_dir():
        for p in folder.glob(".*.tmp"):
            try:
                p.unlink()
            except FileNotFoundError:
                pass
