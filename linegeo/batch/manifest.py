"""The records a batch keeps on disk: ``OUTDIR/index.jsonl`` (one entry per
mesh, merged over runs) and each mesh's ``.batch-state.json`` (what its
finished views were drawn with, for restarts)."""

from __future__ import annotations

import json
from pathlib import Path

from ..files import write_text

#: the manifest, one JSON line per mesh
MANIFEST = "index.jsonl"
#: per-mesh record of the views that are done and what they were drawn with
STATE = ".batch-state.json"


def read_manifest(outdir) -> dict:
    """The entries of ``OUTDIR/index.jsonl`` by mesh path (unreadable lines
    are left out)."""
    out = {}
    try:
        text = (Path(outdir) / MANIFEST).read_text(encoding="utf-8")
    except OSError:
        return out
    for line in text.splitlines():
        try:
            entry = json.loads(line)
        except ValueError:
            continue
        if isinstance(entry, dict) and isinstance(entry.get("path"), str):
            out[entry["path"]] = entry
    return out


def write_manifest(outdir, entries: dict):
    """Write ``OUTDIR/index.jsonl`` whole: one line per entry, by path."""
    text = "".join(json.dumps(entries[k]) + "\n" for k in sorted(entries))
    write_text(Path(outdir) / MANIFEST, text)


def read_state(folder: Path, mesh: str) -> dict:
    """The state record of a mesh's output folder; a fresh one where there is
    none, it is unreadable, or it was written for another mesh."""
    try:
        state = json.loads((folder / STATE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        state = None
    if not isinstance(state, dict) or not isinstance(state.get("views"), dict) or state.get("mesh") != mesh:
        state = {"mesh": mesh, "views": {}}
    return state


def write_state(folder: Path, state: dict):
    write_text(folder / STATE, json.dumps(state, indent=1))
