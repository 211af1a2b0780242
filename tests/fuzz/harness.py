"""One fuzz case through the whole pipeline: ``load``, ``feature_edges``,
``draw`` and ``write_svg``.  It must end in a result or a ``LinegeoError``;
any other exception is a bug and propagates, and a crash or a sanitizer
report ends the process (``run`` watches for both)."""

from __future__ import annotations

from pathlib import Path

import linegeo

#: small images: the fuzzer looks for crashes, not lines
SIZE = (160, 120)


def run_case(case, folder: Path) -> str:
    """``"ok"``, or the name of the ``LinegeoError`` the case ended in."""
    path = Path(folder) / f"case{case.suffix}"
    svg = Path(folder) / "case.svg"
    path.write_bytes(case.data)
    try:
        model = linegeo.load(path, weld=case.weld)
        linegeo.feature_edges(model, crease_angle=case.crease_angle)
        camera = linegeo.Camera.frame(model.vertices, size=SIZE)
        drawing = linegeo.draw(model, camera, crease_angle=case.crease_angle, smooth=case.smooth)
        linegeo.write_svg(drawing, svg, hidden=case.hidden)
        assert svg.stat().st_size > 0
        return "ok"
    except linegeo.LinegeoError as exc:
        assert not svg.exists(), "an SVG was written for a case that failed"
        return type(exc).__name__
    finally:
        svg.unlink(missing_ok=True)
