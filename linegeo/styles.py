"""Stroke styles of an SVG drawing: a small dict (or a TOML / JSON file of
the same tables, ``--style FILE``), merged over ``DEFAULT_STYLE``.

    [silhouette]            # any kind: its pen colour and width (px)
    stroke = "#000000"
    width = 2.0
    [hidden]                # hidden lines ("dashed" or "thin")
    dash = "4 3"
    width_scale = 0.5       # "thin": the width times this, per level of QI
    opacity = 0.6
    levels = false          # each QI level a layer of its own (21..32, 41..52, ...)
    [outline]               # the outline of the whole figure (Drawing.outline)
    width_scale = 1.5
    [depth]                 # width by depth: nearer is heavier
    near = 1.4              # width scale at the nearest line...
    far = 0.6               # ...and at the farthest
    [taper]
    length = 10.0           # px over which each open line's ends thin to a point
    [output]
    variable = "outline"    # widths that vary along a line: filled outlines,
                            # or "stroke": one width per layer (plotters)

A plotter draws one pen width, so with ``variable = "stroke"`` (the CLI's
``--plotter``) every layer keeps a single stroke width and depth and taper
are left out.
"""

from __future__ import annotations

import math

from .errors import LinegeoError
from .fills import hex_color, parse_color

#: default stroke colour and width (px) per kind, and the other tables
DEFAULT_STYLE = {
    "silhouette": {"stroke": "#000000", "width": 2.0},
    "boundary": {"stroke": "#000000", "width": 2.0},
    "crease": {"stroke": "#1f3a93", "width": 1.2},
    "material": {"stroke": "#b03a2e", "width": 1.2},
    "nonmanifold": {"stroke": "#7d3c98", "width": 1.2},
    "intersection": {"stroke": "#000000", "width": 1.6},
    "suggestive": {"stroke": "#202020", "width": 1.2},
    "ridge": {"stroke": "#8a4b08", "width": 1.0},
    "valley": {"stroke": "#0b5d75", "width": 1.0},
    "apparent-ridge": {"stroke": "#3b3b3b", "width": 1.0},
    "isophote": {"stroke": "#7f7f7f", "width": 0.8},
    "terminator": {"stroke": "#404040", "width": 1.2},
    "hidden": {"dash": "4 3", "width_scale": 0.5, "opacity": 0.6, "levels": False},
    "outline": {"width_scale": 1.5},
    "depth": {"near": 1.0, "far": 1.0},
    "taper": {"length": 0.0},
    "output": {"variable": "outline"},
}

#: the style of a kind with no entry of its own (a kind a new line source adds)
OTHER_KIND_STYLE = {"stroke": "#000000", "width": 1.2}

#: the tables that are not kinds
TABLES = ("hidden", "outline", "depth", "taper", "output")

VARIABLE = ("outline", "stroke")


def check_style(style) -> dict:
    """``style`` (a dict, a path to a TOML or JSON file, or None) merged
    over ``DEFAULT_STYLE`` and checked: unknown tables or keys, and values
    of the wrong kind, are errors."""
    from pathlib import Path

    if isinstance(style, (str, Path)):
        from .files import read_table

        style = read_table(style, "style")
    out = {k: dict(v) for k, v in DEFAULT_STYLE.items()}
    if style is None:
        return out
    if not isinstance(style, dict):
        raise LinegeoError(f"a style is a dict of tables (or a .toml / .json file), got {type(style).__name__}")
    for table, values in style.items():
        if table not in out:
            raise LinegeoError(f"unknown style key {table!r}; expected one of {', '.join(out)}")
        if not isinstance(values, dict):
            raise LinegeoError(f"style[{table!r}] must be a table of {', '.join(out[table])}")
        unknown = sorted(set(values) - set(out[table]))
        if unknown:
            raise LinegeoError(f"unknown style key {table}.{unknown[0]}; expected {', '.join(out[table])}")
        out[table].update(values)
    for table, values in out.items():
        for key, value in values.items():
            out[table][key] = _checked(table, key, value)
    return out


def _checked(table, key, value):
    where = f"style {table}.{key}"
    if key == "stroke":
        rgb = parse_color(value, where)
        return str(value) if isinstance(value, str) else hex_color(rgb)
    if key == "dash":
        parts = str(value).replace(",", " ").split()
        try:
            ok = bool(parts) and all(float(p) > 0 and math.isfinite(float(p)) for p in parts)
        except ValueError:
            ok = False
        if not ok:
            raise LinegeoError(f"{where} must be dash and gap lengths in px, like \"4 3\", got {value!r}")
        return " ".join(parts)
    if key == "levels":
        if not isinstance(value, bool):
            raise LinegeoError(f"{where} must be true or false, got {value!r}")
        return value
    if key == "variable":
        if value not in VARIABLE:
            raise LinegeoError(f"{where} must be one of {', '.join(VARIABLE)}, got {value!r}")
        return value
    lo = 0.0 if key in ("length",) else None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise LinegeoError(f"{where} must be a number, got {value!r}") from None
    if isinstance(value, bool) or not math.isfinite(v) or (v < 0 if lo is not None else v <= 0) \
            or (key == "opacity" and v > 1):
        bound = ">= 0" if lo is not None else "> 0" if key != "opacity" else "in (0, 1]"
        raise LinegeoError(f"{where} must be a number {bound}, got {value!r}")
    return v


def varies(style: dict) -> bool:
    """Whether widths vary along a line (depth or taper), written as
    filled outlines."""
    if style["output"]["variable"] != "outline":
        return False
    return style["depth"]["near"] != style["depth"]["far"] or style["taper"]["length"] > 0
