"""The ``linegeo draw`` command, run as a real subprocess (the console
script): a default run whose SVG, PNG and JSON agree with each other and
with the library, camera options, and clean one-line failures that leave no
file behind (not even a temporary one)."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

import linegeo
from linegeo.cli import BUNDLED

import meshes
from clitools import assert_clean_failure, files_under, run_linegeo
from test_svg import ink_mask, read_svg, sample_lines

def run_draw(*args, cwd):
    return run_linegeo("draw", *args, cwd=cwd)


def run_main(argv, capfd):
    """``linegeo.cli.main`` in this process (fast): status, stdout, stderr.
    An exception escaping ``main`` fails the test, as a traceback would."""
    from linegeo.cli import main

    capfd.readouterr()
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse errors exit through the parser
        rc = exc.code
    out, err = capfd.readouterr()
    return subprocess.CompletedProcess(argv, rc, out, err)


@pytest.fixture(scope="module")
def cube_obj(tmp_path_factory):
    path = tmp_path_factory.mktemp("mesh") / "cube.obj"
    V, F = meshes.unit_cube()
    trimesh.Trimesh(V, F, process=False).export(path)
    return path


@pytest.fixture(scope="module")
def character_model():
    return linegeo.load(BUNDLED)


def kind_lengths(svg, hidden=False):
    out = {}
    for n, layer in svg.layers.items():
        if layer.hidden == hidden:
            out[layer.kind] = out.get(layer.kind, 0.0) + layer.length()
    return out


# ----------------------------------------------------------- default run


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    """``make draw``: the bundled character with every default."""
    cwd = tmp_path_factory.mktemp("default")
    proc = run_draw("-o", "out/character.svg", "--png", "out/character.png", "--json", "out/character.json",
                    cwd=cwd)
    return proc, cwd / "out"


def test_default_run_writes_svg_png_and_json(default_run):
    proc, out = default_run
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no progress noise when stderr is not a terminal
    assert files_under(out) == ["character.json", "character.png", "character.svg"]  # and no temp files
    assert "wrote out/character.svg, out/character.png, out/character.json" in proc.stdout
    assert (out / "character.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((out / "character.json").read_text())
    assert summary["camera"]["size"] == [800, 600] and summary["camera"]["fov"] == 35.0
    assert summary["camera"]["ortho_height"] is None
    read_svg((out / "character.svg").read_bytes(), (800, 600))


def test_default_run_is_the_documented_default_camera(default_run, character_model):
    """With no camera option, ``draw`` frames the mesh: the JSON lines are
    those of ``draw(model, Camera.frame(vertices, size=(800, 600), fov=35),
    max_qi=1)`` (hidden lines left out, so only visible-or-hidden counts)."""
    proc, out = default_run
    summary = json.loads((out / "character.json").read_text())
    cam = linegeo.Camera.frame(character_model, size=(800, 600), fov=35)
    assert np.allclose(summary["camera"]["eye"], cam.eye)
    assert np.allclose(summary["camera"]["forward"], cam.forward)
    want = linegeo.draw(character_model, cam, max_qi=1).summary()
    assert set(summary["lines"]) == set(want) == {"silhouette", "crease", "material"}
    exact = linegeo.draw(character_model, cam).summary()  # same lengths, more pieces
    for kind, row in exact.items():
        assert summary["lines"][kind]["visible_px"] == pytest.approx(row["visible_px"], rel=1e-9)
        assert summary["lines"][kind]["hidden_px"] == pytest.approx(row["hidden_px"], rel=1e-9)
    for kind, row in want.items():
        got = summary["lines"][kind]
        assert got["pieces"] == row["pieces"]
        assert got["visible_px"] == pytest.approx(row["visible_px"], rel=1e-9)
        assert got["hidden_px"] == pytest.approx(row["hidden_px"], rel=1e-9)


def test_default_json_matches_its_svg(default_run):
    proc, out = default_run
    summary = json.loads((out / "character.json").read_text())
    svg = read_svg((out / "character.svg").read_bytes(), (800, 600))
    assert all(n < 20 for n in svg.layers)  # hidden lines (21 to 32) are left out by default
    lengths = kind_lengths(svg)
    for kind, row in summary["lines"].items():
        assert lengths.get(kind, 0.0) == pytest.approx(row["visible_px"], abs=0.5), kind
    assert summary["svg"]["layers"] == {layer.label: len(layer.paths) for layer in svg.layers.values()}
    assert summary["svg"]["paths"] == len(svg.paths)
    assert summary["svg"]["penup_px_after"] <= summary["svg"]["penup_px_before"]


def test_default_png_shows_the_svg(default_run):
    """The PNG is the SVG rendered: ink only near its lines (in the PNG's
    own scale), and the lines inked."""
    proc, out = default_run
    svg = read_svg((out / "character.svg").read_bytes(), (800, 600))
    img, ink = ink_mask(out / "character.png")
    h, w = ink.shape
    sx, sy = w / 800, h / 600
    assert sx == pytest.approx(sy, rel=0.01)
    ys, xs = np.nonzero(ink)
    centres = np.column_stack([(xs + 0.5) / sx, (ys + 0.5) / sy])  # back in drawing pixels
    pts = sample_lines(svg)
    dist, _ = cKDTree(pts).query(centres)
    assert dist.max() <= 2.5
    near, _ = cKDTree(centres).query(pts, distance_upper_bound=2.5)
    assert np.isfinite(near).mean() >= 0.99


def test_png_has_the_image_size(tmp_path, cube_obj, capfd):
    """``--size WxH`` is the image size: the PNG is W x H pixels, pixel for
    pixel the SVG's (and the camera's) frame."""
    from PIL import Image

    proc = run_main(["draw", cube_obj, "-o", tmp_path / "c.svg", "--png", tmp_path / "c.png",
                     "--size", "640x480"], capfd)
    assert proc.returncode == 0, proc.stderr
    assert Image.open(tmp_path / "c.png").size == (640, 480)


def test_hidden_dashed_json_matches_its_svg(tmp_path):
    proc = run_draw("-o", "c.svg", "--json", "c.json", "--hidden", "dashed", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "c.json").read_text())
    svg = read_svg((tmp_path / "c.svg").read_bytes(), (800, 600))
    vis, hid = kind_lengths(svg), kind_lengths(svg, hidden=True)
    for kind, row in summary["lines"].items():
        assert vis.get(kind, 0.0) == pytest.approx(row["visible_px"], abs=0.5), kind
        assert hid.get(kind, 0.0) == pytest.approx(row["hidden_px"], abs=0.5), kind
        # Every piece is one path (the character has no line twice, no join asked for).
        n = sum(len(layer.paths) for layer in svg.layers.values() if layer.kind == kind)
        assert n == row["pieces"], kind
    assert any(layer.hidden for layer in svg.layers.values())


# --------------------------------------------------------------- cameras


def test_negative_eye_is_glued_and_equals_the_equals_form(tmp_path, character_model, capfd):
    a = run_draw("--eye", "-3,-4,2", "-o", "a.svg", "--json", "a.json", cwd=tmp_path)  # a real shell argv
    b = run_main(["draw", "--eye=-3,-4,2", "-o", tmp_path / "b.svg", "--json", tmp_path / "b.json"], capfd)
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    assert (tmp_path / "a.svg").read_text() == (tmp_path / "b.svg").read_text()
    cam = json.loads((tmp_path / "a.json").read_text())["camera"]
    assert cam["eye"] == [-3.0, -4.0, 2.0]
    V = character_model.vertices
    centre = 0.5 * (V.min(0) + V.max(0))  # the default target: the middle of the bounding box
    f = centre - np.array([-3.0, -4.0, 2.0])
    assert np.allclose(cam["forward"], f / np.linalg.norm(f))
    assert cam["fov"] == 35.0
    read_svg((tmp_path / "a.svg").read_bytes(), (800, 600))


def test_eye_target_up_fov_size(tmp_path, cube_obj, capfd):
    proc = run_main(["draw", cube_obj, "--eye", "2.5,-3.2,1.9", "--target", "0,0,0", "--up", "0,0,1", "--fov", "35",
                     "--size", "400x300", "-o", tmp_path / "c.svg", "--json", tmp_path / "c.json"], capfd)
    assert proc.returncode == 0, proc.stderr
    # The same drawing as the library's for that camera.
    cam = linegeo.Camera.look_at((2.5, -3.2, 1.9), (0, 0, 0), (0, 0, 1), 35, (400, 300))
    want = linegeo.draw(linegeo.load(cube_obj), cam)
    svg = read_svg((tmp_path / "c.svg").read_bytes(), (400, 300))
    px = np.concatenate([p.points for p in svg.paths])
    got = {tuple(np.round(p, 2)) for p in px}
    assert got == {tuple(np.round(p, 2)) for p in want.pixels[np.repeat(want.visible, want.counts())]}
    assert json.loads((tmp_path / "c.json").read_text())["camera"]["size"] == [400, 300]


def test_ortho(tmp_path, character_model, capfd):
    proc = run_main(["draw", "--ortho", "3", "-o", tmp_path / "o.svg", "--json", tmp_path / "o.json"], capfd)
    assert proc.returncode == 0, proc.stderr
    cam = json.loads((tmp_path / "o.json").read_text())["camera"]
    assert cam["fov"] is None and cam["ortho_height"] == 3.0
    # The framing direction is kept; the view is 3 units tall.
    framed = linegeo.Camera.frame(character_model, size=(800, 600), fov=35)
    assert np.allclose(cam["forward"], framed.forward)
    svg = read_svg((tmp_path / "o.svg").read_bytes(), (800, 600))
    assert 1 in svg.layers
    # Orthographic, 600 px for 3 units: the drawing spans the mesh's extent
    # across and up the view at 200 px per unit (the outline passes through
    # the extreme vertices).
    up, fwd = np.array(cam["up"]), np.array(cam["forward"])
    right = np.cross(fwd, up)
    V = character_model.vertices
    pts = np.concatenate([p.points for p in svg.paths])
    assert np.ptp(pts[:, 0]) == pytest.approx(np.ptp(V @ right) * 200, abs=1.0)
    assert np.ptp(pts[:, 1]) == pytest.approx(np.ptp(V @ up) * 200, abs=1.0)


def test_ortho_with_eye(tmp_path, cube_obj, capfd):
    """An orthographic view along -y of the unit cube, 2 units tall on a
    400 px image: the outline is the square of side 200 px."""
    proc = run_main(["draw", cube_obj, "--eye", "0,-5,0", "--target", "0,0,0", "--ortho", "2", "--size", "400x400",
                     "-o", tmp_path / "c.svg"], capfd)
    assert proc.returncode == 0, proc.stderr
    svg = read_svg((tmp_path / "c.svg").read_bytes(), (400, 400))
    pts = np.concatenate([p.points for layer in svg.layers.values() for p in layer.paths])
    assert np.allclose(pts.min(0), [100, 100], atol=1e-3) and np.allclose(pts.max(0), [300, 300], atol=1e-3)


# -------------------------------------------------------------- failures


FAILURES = {
    "fov and ortho": ["--fov", "30", "--ortho", "3"],
    "no line kinds": ["--lines", ""],
    "bogus line kind": ["--lines", "bogus"],
    "one bogus line kind": ["--lines", "silhouette,bogus"],
    "missing mesh": [],  # the mesh is tmp_path / nope.obj
    "size 0x10": ["--size", "0x10"],
    "size 800": ["--size", "800"],
    "size huge": ["--size", "100000x10"],
    "target without eye": ["--target", "0,0,0"],
    "eye at target": ["--eye", "1,2,3", "--target", "1,2,3"],
    "eye at the default target": ["--eye", "0,0,0"],  # the cube's centre
    "up along the view": ["--eye", "5,0,0", "--up", "1,0,0"],
    "eye of two numbers": ["--eye", "1,2"],
    "eye not finite": ["--eye", "nan,0,0"],
    "fov 180": ["--fov", "180"],
    "fov 0": ["--fov", "0"],
    "ortho 0": ["--ortho", "0"],
    "ortho negative": ["--ortho", "-1"],
    "crease angle 200": ["--crease-angle", "200"],
    "hidden bogus": ["--hidden", "bogus"],
    "join negative": ["--join", "-1"],
    "join nan": ["--join", "nan"],
}


def failure_args(case, tmp_path, cube_obj):
    mesh = tmp_path / "nope.obj" if case == "missing mesh" else cube_obj
    out = tmp_path / "out"
    return ["draw", mesh] + FAILURES[case] + ["-o", out / "c.svg", "--png", out / "c.png", "--json", out / "c.json"]


@pytest.mark.parametrize("case", list(FAILURES))
def test_bad_input_fails_cleanly_and_writes_nothing(tmp_path, cube_obj, capfd, case):
    proc = run_main(failure_args(case, tmp_path, cube_obj), capfd)
    assert_clean_failure(proc, status=2)
    if case == "missing mesh":
        assert "nope.obj" in proc.stderr
    assert files_under(tmp_path) == []  # no output, no temporary file, nothing beside them


@pytest.mark.parametrize("case", ["bogus line kind", "hidden bogus", "size 0x10"])
def test_bad_input_fails_cleanly_from_the_console_script(tmp_path, cube_obj, case):
    proc = run_draw(*failure_args(case, tmp_path, cube_obj)[1:], cwd=tmp_path)
    assert_clean_failure(proc, status=2)
    assert files_under(tmp_path) == []


def test_missing_mesh_writes_no_default_svg(tmp_path):
    """Without -o the SVG would be drawing.svg in the working folder."""
    proc = run_draw("nope.obj", cwd=tmp_path)
    assert_clean_failure(proc, status=2)
    assert files_under(tmp_path) == []


def test_unwritable_second_output_leaves_no_first_output(tmp_path, cube_obj, capfd):
    """The PNG cannot be written (its folder is a file): the SVG, written
    first under a temporary name, is not left behind either."""
    out = tmp_path / "out"
    blocker = out / "not-a-folder"
    out.mkdir()
    blocker.write_text("x")
    proc = run_main(["draw", cube_obj, "-o", out / "c.svg", "--png", blocker / "c.png", "--json", out / "c.json"],
                    capfd)
    assert_clean_failure(proc, status=2)
    assert files_under(tmp_path / "out") == ["not-a-folder"]  # only what was there before


def test_output_onto_a_folder_fails_cleanly(tmp_path, cube_obj, capfd):
    (tmp_path / "out" / "c.svg").mkdir(parents=True)
    proc = run_main(["draw", cube_obj, "-o", tmp_path / "out/c.svg", "--json", tmp_path / "out/c.json"], capfd)
    assert_clean_failure(proc, status=2)
    assert files_under(tmp_path / "out") == []
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["c.svg"]  # the folder, untouched
