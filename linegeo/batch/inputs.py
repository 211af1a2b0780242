"""The inputs of a batch: the mesh files that files, folders and glob
patterns name, and the output folder name of each."""

from __future__ import annotations

import glob
import hashlib
import os
from collections import Counter
from pathlib import Path

from .errors import BatchError
from .lock import LOCK
from .manifest import MANIFEST

#: file extensions read from folders (any file named explicitly is tried)
MESH_EXTENSIONS = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")


def _is_pattern(text: str) -> bool:
    return any(c in text for c in "*?[")


def _mesh_files(folder: Path, skip: Path | None) -> list[Path]:
    """Mesh files under ``folder`` (recursively), sorted; hidden files and
    folders, and anything under ``skip``, are left out."""
    found = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        rootp = Path(root)
        if skip is not None and (rootp == skip or skip in rootp.parents):
            dirs[:] = []
            continue
        for f in sorted(files):
            if not f.startswith(".") and Path(f).suffix.lower() in MESH_EXTENSIONS:
                found.append(rootp / f)
    return found


def find_meshes(inputs, exclude=None) -> list[Path]:
    """The mesh files named by ``inputs``.

    Parameters
    ----------
    inputs : str, Path or iterable of them
        Files (taken as they are, whatever their extension), folders
        (searched recursively for ``MESH_EXTENSIONS``, hidden entries left
        out) and glob patterns (``**`` matches folders recursively).
    exclude : Path, optional
        A folder whose files are never inputs (the output folder).

    Returns
    -------
    list of Path
        Absolute (symbolic links are kept, so a link's name names its
        output), each once, in the order the inputs name them.

    Raises
    ------
    BatchError
        An input that does not exist, a pattern that matches nothing, or no
        mesh at all.
    """
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    inputs = [os.fspath(i) for i in inputs]
    if not inputs:
        raise BatchError("no inputs: give mesh files, folders or glob patterns")
    skip = Path(os.path.abspath(exclude)) if exclude is not None else None
    out, seen = [], set()

    def add(p: Path):
        p = Path(os.path.abspath(p))
        if p not in seen and not (skip is not None and skip in p.parents):
            seen.add(p)
            out.append(p)

    for item in inputs:
        p = Path(os.path.abspath(item))
        if p.is_dir():
            for f in _mesh_files(p, skip):
                add(f)
        elif p.exists():
            add(p)
        elif _is_pattern(item):
            matches = sorted(glob.glob(item, recursive=True))
            if not matches:
                raise BatchError(f"no files match {item!r}")
            for m in map(Path, matches):
                if m.is_dir():
                    for f in _mesh_files(m, skip):
                        add(f)
                elif m.suffix.lower() in MESH_EXTENSIONS:
                    add(m)
        else:
            raise BatchError(f"no such file or folder: {item}")
    if not out:
        raise BatchError(f"no mesh files ({', '.join(MESH_EXTENSIONS)}) found in {', '.join(inputs)}")
    return out


def output_names(paths) -> list[str]:
    """The output folder name of each mesh: its stem, or where stems
    collide (ignoring case) the stem and 8 hex digits of the SHA-1 of its
    absolute path.  Deterministic for a given set of paths."""
    paths = [Path(p) for p in paths]
    stems = [p.stem for p in paths]
    counts = Counter(s.casefold() for s in stems)
    reserved = {MANIFEST.casefold(), LOCK.casefold()}
    names = []
    for p, s in zip(paths, stems):
        if counts[s.casefold()] > 1 or s.casefold() in reserved or s.startswith(".") or not s:
            s = f"{s.lstrip('.') or 'mesh'}-{hashlib.sha1(str(p).encode()).hexdigest()[:8]}"
        names.append(s)
    if len({n.casefold() for n in names}) < len(names):  # a stem that looks like a hashed name
        names = [f"{p.stem.lstrip('.') or 'mesh'}-{hashlib.sha1(str(p).encode()).hexdigest()[:16]}" for p in paths]
    return names
