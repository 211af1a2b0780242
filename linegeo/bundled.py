"""Where the bundled character is: the default model of ``linegeo draw``,
``linegeo compare`` and ``linegeo-view``.

In a source tree it is ``data/character.obj`` beside the package (made by
``data/make_character.py``); a wheel carries a copy inside the package
(``setup.py``'s build_py puts it there), as no wheel carries ``data/``.
"""

from pathlib import Path

_HERE = Path(__file__).resolve().parent


def bundled_character() -> Path:
    """The path of the bundled character's OBJ (its MTL beside it)."""
    packed = _HERE / "data" / "character.obj"
    return packed if packed.exists() else _HERE.parent / "data" / "character.obj"
