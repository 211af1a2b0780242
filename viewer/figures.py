"""Regenerate the pictures of docs/viewer.md (docs/images/viewer_*.png), each
with the ``linegeo-view --headless`` command line printed above it in the
docs:

    python -m viewer.figures
"""

from __future__ import annotations

import sys
from pathlib import Path

from .__main__ import main

IMAGES = Path(__file__).resolve().parents[1] / "docs" / "images"

#: the view of every picture: three-quarter front, far enough back that the
#: light's cube is in the frame
VIEW = ["--size", "480x400", "--eye=1.7,2.2,4.3", "--target=0,1.05,0", "--light=1.4,2.1,1.6", "--pause"]

FIGURES = {
    "viewer_diffuse": ["--mode", "diffuse", "--outline", "none"],
    "viewer_toon": ["--mode", "toon", "--outline", "none"],
    "viewer_specular": ["--mode", "specular", "--outline", "none"],
    "viewer_flat_specular": ["--mode", "flat-specular", "--specular-labels", "eyes", "--shininess", "12",
                             "--outline", "none"],
    "viewer_hull": ["--outline", "hull", "--hull-width", "2.5"],
    "viewer_lines": ["--outline", "lines", "--hidden", "dashed", "--kind-colors", "--line-width", "1.6"],
    "viewer_lines_exact": ["--outline", "lines", "--kind-colors", "--line-width", "1.6"],
    "viewer_lines_live": ["--outline", "lines", "--kind-colors", "--line-width", "1.6", "--live-lines"],
    "viewer_isophotes": ["--outline", "lines", "--lines", "silhouette,isophote", "--kind-colors", "--line-width",
                         "1.4", "--live-lines"],
    "viewer_screen": ["--outline", "screen", "--outline-color", "#202040"],
    "viewer_split": ["--split", "--size", "800x640"],
}


def command(name) -> list:
    """The command-line arguments of figure ``name`` (less the output)."""
    return VIEW + FIGURES[name]


def run() -> int:
    IMAGES.mkdir(parents=True, exist_ok=True)
    for name in FIGURES:  # one command per picture
        rc = main(["--headless", "--out", str(IMAGES / f"{name}.png"), *command(name)])
        if rc:
            return rc
    return 0


if __name__ == "__main__":
    sys.exit(run())
