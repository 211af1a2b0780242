"""Text for the screen (the key list, panel names) as RGBA images, drawn with
Pillow: the window toolkit need not have a font system of its own."""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=8)
def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: one bitmap size only
        return ImageFont.load_default()


def text_image(lines, size: int = 12, color=(20, 20, 20), background=(255, 255, 255, 210), pad: int = 4) -> np.ndarray:
    """``(h, w, 4)`` uint8 image of ``lines`` on a translucent box, rows down.

    A line is a string, or a ``(key, text)`` pair: the keys form a column
    of their own so the descriptions line up whatever the font.
    """
    from PIL import Image, ImageDraw

    lines = list(lines) or [""]
    font = _font(size)
    probe = ImageDraw.Draw(Image.new("RGBA", (1, 1)))
    width = lambda t: probe.textbbox((0, 0), t or " ", font=font)[2]  # noqa: E731
    keys = [ln[0] for ln in lines if isinstance(ln, tuple)]
    col = max(map(width, keys)) + 10 if keys else 0
    widths = [col + width(ln[1]) if isinstance(ln, tuple) else width(ln) for ln in lines]
    step = size + 3
    img = Image.new("RGBA", (int(max(widths)) + 2 * pad, step * len(lines) + 2 * pad), background)
    draw = ImageDraw.Draw(img)
    for i, ln in enumerate(lines):  # one iteration per text line
        y = pad + i * step
        if isinstance(ln, tuple):
            draw.text((pad, y), ln[0], fill=(*color, 255), font=font)
            draw.text((pad + col, y), ln[1], fill=(*color, 255), font=font)
        else:
            draw.text((pad, y), ln, fill=(*color, 255), font=font)
    return np.asarray(img, np.uint8)
