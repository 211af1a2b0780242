"""Where users already are: ``Drawing.to_vpype`` and the ``vpype linegeo``
plugin against linegeo's own SVG as vpype reads it, notebooks'
``_repr_svg_``, and ``to_pyvista``."""

import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import linegeo

vpype = pytest.importorskip("vpype")

CHARACTER = Path(__file__).resolve().parents[1] / "data" / "character.obj"


def lengths_by_layer(doc):
    return {lid: lc.length() for lid, lc in doc.layers.items()}


def drawing(hidden=True):
    m = linegeo.load(CHARACTER)
    return m, linegeo.draw(m, linegeo.Camera.from_options(m, eye=(2.0, 3.0, -1.5)), hidden=hidden)


@pytest.mark.parametrize("hidden", ["omit", "dashed"])
def test_to_vpype_holds_the_svgs_lines(tmp_path, hidden):
    m, d = drawing()
    svg = tmp_path / "d.svg"
    linegeo.write_svg(d, svg, hidden=hidden)
    read = vpype.read_multilayer_svg(str(svg), quantization=0.1)
    doc = d.to_vpype(hidden=hidden)
    assert set(doc.layers) == set(read.layers)
    want, got = lengths_by_layer(read), lengths_by_layer(doc)
    for lid in want:
        assert got[lid] == pytest.approx(want[lid], rel=1e-3)
    assert doc.page_size == pytest.approx(read.page_size, rel=1e-6)
    assert doc.layers[1].property(vpype.METADATA_FIELD_NAME) == "silhouette"


def test_the_vpype_plugin_writes_the_same_lines_per_layer(tmp_path):
    vp = Path(sys.executable).with_name("vpype")
    if not vp.exists():
        pytest.skip("no vpype command beside this Python")
    out = tmp_path / "plugin.svg"
    proc = subprocess.run([str(vp), "linegeo", "--eye", "2,3,-1.5", "--hidden", "thin", str(CHARACTER),
                           "write", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    m, d = drawing()
    ours = tmp_path / "ours.svg"
    linegeo.write_svg(d, ours, hidden="thin")
    a = lengths_by_layer(vpype.read_multilayer_svg(str(out), quantization=0.1))
    b = lengths_by_layer(vpype.read_multilayer_svg(str(ours), quantization=0.1))
    assert set(a) == set(b) and len(a) >= 4
    for lid in b:
        assert a[lid] == pytest.approx(b[lid], rel=1e-3)
    # a bad option is one line from vpype, nothing written
    bad = subprocess.run([str(vp), "linegeo", "--size", "12", str(CHARACTER), "write", str(tmp_path / "x.svg")],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode != 0 and "WIDTHxHEIGHT" in bad.stderr and "Traceback" not in bad.stderr
    assert not (tmp_path / "x.svg").exists()


def test_notebooks_show_drawings_and_maps():
    m, d = drawing(hidden=False)
    svg = d._repr_svg_()
    assert svg == linegeo.svg.svg_document(d)[0]
    ET.fromstring(svg)
    pm = linegeo.planar_map(d, m)
    root = ET.fromstring(pm._repr_svg_())
    faces = [p for p in root.iter("{http://www.w3.org/2000/svg}path") if p.get("data-face") is not None]
    assert len(faces) == int((~pm.background).sum())


def test_to_pyvista_carries_kind_qi_and_object():
    pytest.importorskip("pyvista")
    m, d = drawing()
    poly = d.to_pyvista()
    assert poly.n_cells == len(d)
    np.testing.assert_array_equal(poly.cell_data["qi"], d.qi)
    np.testing.assert_array_equal(poly.cell_data["kind"], d.kinds)
    np.testing.assert_array_equal(poly.cell_data["object"], d.objects)
    np.testing.assert_allclose(poly.points, d.points)
    mesh = m.to_pyvista()
    assert mesh.n_cells == len(m.faces) and (mesh.cell_data["label"] == m.labels).all()
