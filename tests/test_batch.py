"""``linegeo.batch``: a batch of generated meshes drawn by the process pool,
by a Dask ``LocalCluster`` and in this process gives the same SVG bytes and
arrays as ``linegeo.draw`` / ``linegeo draw``; bad meshes are recorded and
skipped; a run killed midway (SIGKILL) is completed by the next one with no
duplicate manifest lines and no partial file; interrupts leave no temporary
file; a worker that dies is isolated."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import manifold3d
import numpy as np
import pytest
import trimesh

import linegeo
from linegeo.axes import up_frame
from linegeo import batch
from linegeo.svg import svg_document

import meshes

ROOT = Path(__file__).resolve().parents[1]
VIEWS = 3
SETTINGS = {"crease_angle": 30.0, "smooth": False}


# -- the data set -------------------------------------------------------------
def _solids():
    """Small closed and open meshes: trimesh primitives and manifold3d
    booleans, ``(stem, vertices, faces)``."""
    M = manifold3d.Manifold
    out = [
        ("box", *meshes.arrays(trimesh.creation.box(extents=(1.0, 0.6, 0.4)))),
        ("ico1", *meshes.arrays(trimesh.creation.icosphere(subdivisions=1))),
        ("ico2", *meshes.arrays(trimesh.creation.icosphere(subdivisions=2))),
        ("cyl12", *meshes.cylinder(sections=12)),
        ("cyl20", *meshes.cylinder(radius=0.5, height=1.5, sections=20)),
        ("capsule", *meshes.arrays(trimesh.creation.capsule(height=1.0, radius=0.4, count=(12, 12)))),
        ("cone", *meshes.arrays(trimesh.creation.cone(radius=0.6, height=1.2, sections=16))),
        ("torus", *meshes.arrays(trimesh.creation.torus(1.0, 0.3, major_sections=24, minor_sections=12))),
        ("annulus", *meshes.arrays(trimesh.creation.annulus(r_min=0.3, r_max=0.8, height=0.3, sections=18))),
        ("tube", *meshes.open_cylinder(n=16)),
        ("holed_cube", *meshes.arrays((M.cube((1, 1, 1), True) - M.sphere(0.62, 24)).to_mesh())),
        ("cross", *meshes.arrays((M.cube((1.4, 0.3, 0.3), True) + M.cube((0.3, 1.4, 0.3), True)
                                  + M.cube((0.3, 0.3, 1.4), True)).to_mesh())),
        ("peg", *meshes.arrays((M.cylinder(1.0, 0.5, 0.5, 20, True) + M.cube((0.3, 1.4, 0.3), True)).to_mesh())),
        ("nut", *meshes.arrays((M.cylinder(0.4, 0.6, 0.6, 6, True) - M.cylinder(1.0, 0.25, 0.25, 16, True))
                               .to_mesh())),
        ("bowl", *meshes.arrays((M.sphere(0.7, 24) - M.sphere(0.6, 24) - M.cube((2, 2, 1), True)
                                 .translate((0, 0, 0.5))).to_mesh())),
        ("knob", *meshes.arrays((M.sphere(0.5, 16) + M.cylinder(0.8, 0.2, 0.2, 12)).to_mesh())),
        ("step", *meshes.arrays((M.cube((1, 1, 0.3)) + M.cube((0.6, 1, 0.6))).to_mesh())),
        ("wedge", *meshes.arrays(trimesh.creation.cone(radius=0.8, height=0.5, sections=4))),
        ("slab", *meshes.arrays(trimesh.creation.box(extents=(2.0, 1.0, 0.1)))),
        ("ring", *meshes.arrays(trimesh.creation.torus(0.8, 0.1, major_sections=32, minor_sections=8))),
        ("quad_cube", *meshes.quad_cube()),
    ]
    return out


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    """22 meshes with random rotations, scales and offsets, as .obj, .ply and
    .stl in two folders (two of them named "part"), plus a truncated PLY and
    a mesh whose every face is degenerate."""
    root = tmp_path_factory.mktemp("batch_in")
    rng = np.random.default_rng(20240)
    files = []
    exts = (".obj", ".ply", ".stl")
    solids = _solids()
    for i, (stem, V, F) in enumerate(solids):
        R = trimesh.transformations.random_rotation_matrix(rng.random(3))[:3, :3]
        V = (V @ R.T) * rng.uniform(0.5, 3.0) + rng.uniform(-5, 5, 3)
        folder = root / ("a" if i % 2 else "b")
        name = "part" if stem in ("cross", "peg") else stem
        path = folder / f"{name}{exts[i % 3] if len(F[0]) == 3 else '.obj'}"
        folder.mkdir(exist_ok=True)
        if len(F[0]) == 3:
            trimesh.Trimesh(V, F, process=False).export(path)
        else:  # quads: OBJ keeps them, linegeo fans them
            path.write_text("".join(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in V)
                            + "".join("f " + " ".join(str(j + 1) for j in f) + "\n" for f in F))
        files.append(path)
    data = trimesh.creation.icosphere(2).export(file_type="ply")
    bad = root / "b" / "broken.ply"
    bad.write_bytes(data[: len(data) // 2])
    degenerate = root / "a" / "flat.obj"
    degenerate.write_text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 1 2\nf 2 3 3\n")
    (root / "b" / "notes.txt").write_text("not a mesh")
    return {"root": root, "good": files, "bad": [bad, degenerate]}


def _entries(outdir):
    lines = (Path(outdir) / batch.MANIFEST).read_text().splitlines()
    return [json.loads(line) for line in lines]


@pytest.fixture(scope="module")
def pool_run(dataset, tmp_path_factory):
    out = tmp_path_factory.mktemp("batch_pool")
    result = batch.run([dataset["root"]], out, views=VIEWS, formats="svg,npz,json", workers=2, progress=False)
    return out, result


def _folder(outdir, path):
    entry = {e["path"]: e for e in _entries(outdir)}[os.path.abspath(path)]
    return Path(outdir) / entry["name"]


def _assert_same_arrays(npz_path, arrays):
    with np.load(npz_path) as z:
        assert sorted(z.files) == sorted(arrays)
        for k, v in arrays.items():
            assert z[k].dtype == v.dtype and z[k].shape == v.shape, k
            assert np.array_equal(z[k], v), k


# -- the batch against the library, the command and each other ----------------
def test_pool_matches_linegeo_draw_in_process(dataset, pool_run):
    out, result = pool_run
    n = len(dataset["good"])
    assert result["meshes"] == n + 2 and result["ok"] == n and result["failed"] == 2
    assert result["views"] == result["views_drawn"] == VIEWS * n
    directions = batch.fibonacci_directions(VIEWS)
    for path in dataset["good"]:
        model = linegeo.load(path)
        folder = _folder(out, path)
        for k, d in enumerate(directions):
            # the directions are Blender's frame, turned to the model's up (OBJ: +Y)
            camera = linegeo.Camera.frame(model, direction=up_frame(model.up) @ d, fov=35.0, size=(800, 600))
            drawing = linegeo.draw(model, camera, crease_angle=30.0)
            text, _ = svg_document(drawing, hidden="omit", metadata=SETTINGS)
            assert (folder / f"view_{k}.svg").read_bytes() == text.encode("utf-8"), (path, k)
            _assert_same_arrays(folder / f"view_{k}.npz", drawing.arrays())
            summary = json.loads((folder / f"view_{k}.json").read_text())
            assert summary["camera"] == json.loads(json.dumps(camera.describe()))
            assert summary["lines"] == json.loads(json.dumps(drawing.summary()))
    # the stems that collide got distinct folders
    names = [e["name"] for e in _entries(out)]
    assert len(set(names)) == len(names) and sum(n.startswith("part-") for n in names) == 2


def test_local_cluster_matches_pool(dataset, pool_run, tmp_path):
    pytest.importorskip("dask.distributed")
    out, _ = pool_run
    result = batch.run([dataset["root"]], tmp_path, views=VIEWS, formats="svg,npz", workers=2, scheduler="local",
                       progress=False)
    assert result["ok"] == len(dataset["good"]) and result["failed"] == 2
    assert result["executor"].startswith("dask local")
    a = {e["path"]: e for e in _entries(out)}
    b = {e["path"]: e for e in _entries(tmp_path)}
    assert a.keys() == b.keys()
    for path, ea in a.items():
        eb = b[path]
        assert (ea["name"], ea["status"], ea["views_done"]) == (eb["name"], eb["status"], eb["views_done"])
        for k in range(ea["views_done"]):
            pa, pb = out / ea["name"] / f"view_{k}", tmp_path / eb["name"] / f"view_{k}"
            assert pa.with_suffix(".svg").read_bytes() == pb.with_suffix(".svg").read_bytes()
            with np.load(pb.with_suffix(".npz")) as zb:
                _assert_same_arrays(pa.with_suffix(".npz"), dict(zb))


def test_linegeo_draw_command_writes_the_same_svg(dataset, pool_run, tmp_path):
    """The real command, with the camera printed at repr precision, for one
    mesh of each format: the same bytes."""
    out, _ = pool_run
    picks = [next(p for p in dataset["good"] if p.suffix == ext) for ext in (".obj", ".ply", ".stl")]
    procs = []
    for i, path in enumerate(picks):
        k = i % VIEWS
        look = json.loads((_folder(out, path) / f"view_{k}.json").read_text())["look_at"]
        vec = lambda v: ",".join(repr(float(x)) for x in v)  # noqa: E731
        svg = tmp_path / f"cli_{i}.svg"
        cmd = [sys.executable, "-m", "linegeo.cli", "draw", str(path), "-o", str(svg),
               "--eye", vec(look["eye"]), "--target", vec(look["target"]), "--up", vec(look["up"]),
               "--fov", repr(look["fov"]), "--size", "800x600", "--lines", "silhouette,boundary,crease,material",
               "--crease-angle", "30.0"]
        procs.append((subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT),
                      svg, _folder(out, path) / f"view_{k}.svg"))
    # other settings, and the command line the view's JSON records
    path = dataset["good"][4]
    other = batch.run([path], tmp_path / "other", views=2, lines="silhouette,crease", crease_angle=20,
                      smooth=True, hidden="dashed", join=2.0, size=(640, 480), fov=50, workers=0, progress=False)
    folder = tmp_path / "other" / other["entries"][0]["name"]
    args = json.loads((folder / "view_1.json").read_text())["draw_args"]
    assert "--smooth" in args and args[args.index("--join") + 1] == "2.0"
    cmd = [sys.executable, "-m", "linegeo.cli", "draw", str(path), "-o", str(tmp_path / "other.svg"), *args]
    procs.append((subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT),
                  tmp_path / "other.svg", folder / "view_1.svg"))
    for proc, svg, mine in procs:
        _, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        assert svg.read_bytes() == mine.read_bytes(), mine


def test_bad_meshes_are_recorded_and_skipped(dataset, pool_run):
    out, result = pool_run
    entries = {e["path"]: e for e in _entries(out)}
    assert len(entries) == len(dataset["good"]) + 2  # notes.txt is not a mesh
    for bad, words in zip(dataset["bad"], ("cannot read", "degenerate")):
        e = entries[os.path.abspath(bad)]
        assert e["status"] == "failed" and words in e["error"] and e["views_done"] == 0 and e["outputs"] == []
        assert not (out / e["name"]).exists()
    for path in dataset["good"]:
        e = entries[os.path.abspath(path)]
        assert e["status"] == "ok" and e["error"] is None and e["views_done"] == VIEWS
        assert all((out / o).is_file() for o in e["outputs"]) and len(e["outputs"]) == 3 * VIEWS


# -- restarts -----------------------------------------------------------------
def _assert_clean(outdir, n_meshes, views, formats):
    assert not list(Path(outdir).rglob("*.tmp"))
    entries = _entries(outdir)
    assert len(entries) == n_meshes and len({e["path"] for e in entries}) == n_meshes
    for e in entries:
        if e["status"] != "ok":
            continue
        assert e["views_done"] == views
        for k in range(views):
            base = Path(outdir) / e["name"] / f"view_{k}"
            if "svg" in formats:
                root = ET.fromstring(base.with_suffix(".svg").read_bytes())
                assert root.tag.endswith("svg")
            if "npz" in formats:
                with np.load(base.with_suffix(".npz")) as z:
                    assert {"points", "offsets", "kinds", "qi"} <= set(z.files)
            if "json" in formats:
                json.loads(base.with_suffix(".json").read_text())


def test_killed_run_is_completed_by_the_next(dataset, tmp_path):
    views, formats = 6, "svg,npz,json"
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "linegeo.batch", str(dataset["root"]), "-o", str(out), "--views", str(views),
           "--formats", formats, "--workers", "1", "--quiet"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 90
    while len(list(out.glob("*/view_*.svg"))) < 4 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)  # the run and its workers, as a crashed node would
    proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    total = views * len(dataset["good"])
    before = len(list(out.glob("*/view_*.svg")))
    assert 4 <= before < total
    (out / "box").mkdir(exist_ok=True)
    (out / "box" / ".view_0.svg.leftover.tmp").write_text("<svg")  # as a kill between write and rename

    result = batch.run(dataset["root"], out, views=views, formats=formats, workers=2, progress=False)
    assert result["views"] == total and result["failed"] == 2
    assert result["views_skipped"] >= before - 1  # views are complete when all their files are
    assert result["views_drawn"] == total - result["views_skipped"]
    _assert_clean(out, len(dataset["good"]) + 2, views, formats)
    again = batch.run(dataset["root"], out, views=views, formats=formats, workers=2, progress=False)
    assert again["views_drawn"] == 0 and again["views_skipped"] == total
    _assert_clean(out, len(dataset["good"]) + 2, views, formats)


@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
def test_interrupted_run_stops_cleanly(dataset, tmp_path, how):
    """Ctrl-C in a terminal (SIGINT to the run and its workers) or a job
    scheduler's SIGTERM to the run alone: status 130, one line, no temporary
    file, a manifest of the meshes that finished."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "linegeo.batch", str(dataset["root"]), "-o", str(out), "--views", "6",
           "--formats", "svg,npz", "--workers", "2", "--quiet"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + 90
    while len(list(out.glob("*/view_*.svg"))) < 4 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    if how == "ctrl-c":
        os.killpg(proc.pid, signal.SIGINT)
    else:
        os.kill(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.splitlines() == ["linegeo: interrupted"]
    assert not list(out.rglob("*.tmp"))
    entries = _entries(out)
    assert len({e["path"] for e in entries}) == len(entries) < len(dataset["good"]) + 2
    for e in entries:
        for o in e["outputs"]:
            assert (out / o).is_file()
    for svg in out.glob("*/view_*.svg"):
        ET.fromstring(svg.read_bytes())


def test_partial_and_changed_views_are_redone(dataset, tmp_path):
    inputs = dataset["good"][:2]
    r1 = batch.run(inputs, tmp_path, views=2, formats=["svg", "npz"], workers=0, progress=False)
    assert r1["views_drawn"] == 4 and r1["executor"] == "this process"
    name = r1["entries"][0]["name"]
    svg = (tmp_path / name / "view_1.svg").read_bytes()
    (tmp_path / name / "view_1.npz").unlink()  # as if killed between two renames
    r2 = batch.run(inputs, tmp_path, views=2, formats="svg,npz", workers=0, progress=False)
    assert (r2["views_drawn"], r2["views_skipped"]) == (1, 3)
    assert (tmp_path / name / "view_1.npz").is_file() and (tmp_path / name / "view_1.svg").read_bytes() == svg
    r3 = batch.run(inputs, tmp_path, views=2, formats="svg", workers=0, progress=False)
    assert r3["views_drawn"] == 0  # fewer formats: still complete
    r4 = batch.run(inputs, tmp_path, views=2, formats="svg", crease_angle=10, workers=0, progress=False)
    assert r4["views_drawn"] == 4  # other settings: drawn again
    assert len(_entries(tmp_path)) == 2


def test_interrupt_leaves_no_temporary_file(dataset, tmp_path, monkeypatch):
    def interrupted(path, arrays):
        Path(path).write_bytes(b"PK\x03\x04 half a zip")
        raise KeyboardInterrupt

    done = batch.run(dataset["good"][:1], tmp_path, views=1, formats="svg,npz", workers=0, progress=False)
    monkeypatch.setattr(batch.unit, "savez", interrupted)
    with pytest.raises(KeyboardInterrupt):
        batch.run(dataset["good"][:3], tmp_path, views=1, formats="svg,npz", workers=0, progress=False)
    assert not list(tmp_path.rglob("*.tmp"))
    # the view being written has no file at all (all or none); the manifest
    # was rewritten whole and still holds the finished mesh
    entries = _entries(tmp_path)
    assert [e["path"] for e in entries] == [done["entries"][0]["path"]]
    views = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.glob("*/view_*"))
    assert views == sorted(done["entries"][0]["outputs"])


def _crash_or_name(unit):
    if unit.name == "crash":
        os._exit(3)
    time.sleep(0.05)
    return unit.name


def test_a_worker_that_dies_is_isolated_and_recorded():
    units = [batch.Unit(f"/m/{n}", n, "/m", [None], {}, None, "") for n in ("a", "b", "crash", "c", "d")]
    results = list(batch.executors.run_pool(units, 2, target=_crash_or_name))
    names = sorted(r for r in results if isinstance(r, str))
    failed = [r for r in results if isinstance(r, batch.Entry)]
    assert names == ["a", "b", "c", "d"]
    assert len(failed) == 1 and failed[0].name == "crash" and "worker process died" in failed[0].error


# -- inputs, views, cameras ---------------------------------------------------
def test_inputs_folders_globs_and_names(tmp_path):
    for rel in ("x/cube.obj", "x/deep/er/cube.ply", "y/Cube.STL", "y/cone.off", "x/.hidden/s.obj",
                "x/readme.md", "out/old.obj"):
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("")
    found = batch.find_meshes([tmp_path / "x", str(tmp_path / "y" / "*.*")], exclude=tmp_path / "out")
    rel = [p.relative_to(tmp_path).as_posix() for p in found]
    assert rel == ["x/cube.obj", "x/deep/er/cube.ply", "y/Cube.STL", "y/cone.off"]
    assert batch.find_meshes([tmp_path], exclude=tmp_path / "out") == found
    assert batch.find_meshes(str(tmp_path / "**" / "cube.*")) == found[:2]
    names = batch.output_names(found)
    assert names[3] == "cone" and len({n.lower() for n in names}) == 4
    assert all(n.lower().startswith("cube-") and len(n) == len("cube-") + 8 for n in names[:3])
    assert batch.output_names(found) == names  # deterministic
    assert batch.find_meshes(tmp_path / "x" / "readme.md")  # a named file is tried whatever its extension
    (tmp_path / "alias.obj").symlink_to(tmp_path / "y" / "cone.off")
    linked = batch.find_meshes([tmp_path / "alias.obj"])
    assert linked == [tmp_path / "alias.obj"] and batch.output_names(linked) == ["alias"]  # the link names it
    with pytest.raises(batch.BatchError, match="no such file or folder"):
        batch.find_meshes([tmp_path / "nope.obj"])
    with pytest.raises(batch.BatchError, match="no files match"):
        batch.find_meshes([str(tmp_path / "*.glb")])
    (tmp_path / "z").mkdir()
    (tmp_path / "z" / "notes.txt").write_text("")
    with pytest.raises(batch.BatchError, match="no mesh files"):
        batch.find_meshes([tmp_path / "z"])


def test_fibonacci_directions_spread_and_avoid_the_poles():
    for n in (1, 2, 3, 7, 50):
        d = batch.fibonacci_directions(n)
        assert d.shape == (n, 3) and np.allclose(np.linalg.norm(d, axis=1), 1.0)
        assert np.all(np.abs(d[:, 2]) < 1.0 - 0.5 / n)
        assert np.array_equal(d, batch.fibonacci_directions(n))
    d = batch.fibonacci_directions(50)
    assert np.linalg.norm(d.mean(axis=0)) < 0.05
    cos = d @ d.T - 2 * np.eye(50)
    assert np.degrees(np.arccos(cos.max())) > 15  # no two views nearly the same


def test_cameras_json_draws_those_cameras(dataset, tmp_path):
    path = dataset["good"][1]
    cams = [{"eye": [9.0, -7.0, 4.0], "target": [0.5, 0.0, 0.0], "fov": 50},
            {"eye": [0.0, 0.0, 12.0], "up": [0, 1, 0], "ortho": 6.0, "size": [320, 240]}]
    (tmp_path / "cameras.json").write_text(json.dumps(cams))
    result = batch.run([path], tmp_path / "out", cameras=tmp_path / "cameras.json", formats="svg,json", workers=0,
                       progress=False)
    assert result["ok"] == 1 and result["views"] == 2
    model = linegeo.load(path)
    centre = 0.5 * (model.vertices.min(0) + model.vertices.max(0))
    expected = [linegeo.Camera.look_at([9, -7, 4], [0.5, 0, 0], (0, 0, 1), 50.0, (800, 600)),
                linegeo.Camera.ortho([0, 0, 12], centre, (0, 1, 0), 6.0, (320, 240))]
    folder = tmp_path / "out" / result["entries"][0]["name"]
    for k, cam in enumerate(expected):
        text, _ = svg_document(linegeo.draw(model, cam), metadata=SETTINGS)
        assert (folder / f"view_{k}.svg").read_text(encoding="utf-8") == text
        args = json.loads((folder / f"view_{k}.json").read_text())["draw_args"]
        assert ("--ortho" in args) == (k == 1)


@pytest.mark.parametrize("cameras, words", [
    ([], "non-empty JSON list"),
    ([{"target": [0, 0, 0]}], "camera 0 has no \"eye\""),
    ([{"eye": [1, 2, 3]}, {"eye": [1, 2]}], "camera 1 eye must be three numbers"),
    ([{"eye": [1, 2, 3], "fov": 30, "ortho": 2}], "both \"fov\" and \"ortho\""),
    ([{"eye": [1, 2, 3], "fov": 200}], "between 0 and 180"),
    ([{"eye": [1, 2, 3], "lens": 50}], "unknown key(s) 'lens'"),
    ([{"eye": [1, 2, 3], "size": [800, -1]}], "positive whole numbers"),
    ([{"eye": [1, 1, 1], "target": [1, 1, 1]}], "same point"),
    ("{not json", "not valid JSON"),
])
def test_bad_cameras_name_the_problem(tmp_path, cameras, words):
    f = tmp_path / "cameras.json"
    f.write_text(cameras if isinstance(cameras, str) else json.dumps(cameras))
    with pytest.raises(batch.BatchError) as exc:
        batch.read_cameras(f)
    assert words in str(exc.value)


@pytest.mark.parametrize("camera, options", [
    ({"eye": [1, 2, 3], "fov": 200}, dict(eye=[1, 2, 3], target=[0, 0, 0], fov=200)),
    ({"eye": [1, 2, 3], "ortho": -1}, dict(eye=[1, 2, 3], target=[0, 0, 0], ortho=-1)),
    ({"eye": [1, 1, 1], "target": [1, 1, 1]}, dict(eye=[1, 1, 1], target=[1, 1, 1])),
    ({"eye": [1, 2, 3], "up": [0, 0, 0]}, dict(eye=[1, 2, 3], target=[0, 0, 0], up=[0, 0, 0])),
    ({"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 0, 1]}, dict(eye=[0, 0, 5], target=[0, 0, 0], up=[0, 0, 1])),
])
def test_camera_values_are_judged_by_the_library(camera, options):
    """Before any mesh is loaded, with the library's message, naming the camera."""
    with pytest.raises(linegeo.CameraError) as library:
        linegeo.Camera.from_options(**options)
    with pytest.raises(batch.BatchError) as mine:
        batch.read_cameras([camera])
    assert str(mine.value) == f"cameras: camera 0: {library.value}"


def test_a_camera_aimed_at_each_centre_is_judged_only_by_what_is_known():
    """Where a camera aimed at each mesh's centre looks depends on the
    mesh: the file is accepted, and a view that fails is recorded for its
    mesh."""
    assert batch.read_cameras([{"eye": [0, 0, 10]}])[0]["target"] is None


def test_unit_and_entry(tmp_path):
    mesh = tmp_path / "m.obj"
    mesh.write_text("v 0 0 0\n")
    unit = batch.Unit.of(mesh, "m", tmp_path, [{"direction": [1.0, 0.0, 0.0]}], {"formats": ["svg"]})
    st = mesh.stat()
    assert unit.stat == [st.st_size, st.st_mtime_ns] and unit.version == linegeo.__version__
    assert unit.path == str(mesh) and unit.folder == tmp_path / "m"
    ok = batch.Entry.of(unit).finish(started=time.perf_counter()).as_dict()
    assert list(ok) == ["path", "name", "status", "error", "views", "views_done", "views_drawn", "views_skipped",
                        "faces", "outputs", "seconds", "finished"]
    assert ok["status"] == "ok" and ok["error"] is None and ok["views"] == 1 and ok["seconds"]["total"] >= 0
    bad = batch.Entry.of(unit).finish(["a", "b", "c", "d"])
    assert bad.status == "failed" and bad.error == "a; b; c; and 1 more" and bad.finished


@pytest.mark.parametrize("kwargs, words", [
    ({"views": 0}, "views must be"),
    ({"formats": "svg,gif"}, "unknown output format"),
    ({"formats": ""}, "no output formats"),
    ({"workers": -1}, "workers must be"),
    ({"lines": "silhouette,outline"}, "unknown line kind"),
    ({"hidden": "ghost"}, "hidden must be"),
    ({"size": (0, 600)}, "size must be"),
    ({"fov": 0}, "fov must be"),
    ({"crease_angle": -5}, "crease_angle"),
    ({"scheduler": ""}, "scheduler must be"),
])
def test_bad_arguments_raise_linegeo_errors(dataset, tmp_path, kwargs, words):
    with pytest.raises(linegeo.LinegeoError, match=words):
        batch.run(dataset["good"][:1], tmp_path / "out", **kwargs)
    assert not (tmp_path / "out").exists()


def test_missing_dask_is_a_clear_error(dataset, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(batch.BatchError, match=r"needs Dask: pip install"):
        batch.run(dataset["good"][:1], tmp_path, scheduler="local")


def test_a_second_run_on_the_same_folder_is_refused(dataset, tmp_path):
    with batch.lock.OutputLock(tmp_path):
        with pytest.raises(batch.BatchError, match="another linegeo batch"):
            batch.run(dataset["good"][:1], tmp_path, workers=0)


# -- command line and progress ------------------------------------------------
def _cmd(argv):
    parser = batch.add_arguments(argparse.ArgumentParser(prog="linegeo batch"))
    return parser.parse_args([str(a) for a in argv])


def test_cmd_batch_summary_and_status(dataset, tmp_path, capsys):
    inputs = [dataset["good"][0], dataset["bad"][0]]
    args = _cmd([*inputs, "-o", tmp_path, "--views", "2", "--workers", "0", "--size", "400x300",
                 "--formats", "svg,png", "--quiet"])
    assert args.func is batch.cmd_batch
    assert batch.cmd_batch(args) == 1
    out, err = capsys.readouterr()
    assert len(out.splitlines()) == 1 and "2 meshes (1 ok, 1 failed)" in out and "2 views drawn" in out
    assert len(err.splitlines()) == 1 and err.startswith("linegeo: batch: failed: ")
    name = next(e["name"] for e in _entries(tmp_path) if e["status"] == "ok")
    png = (tmp_path / name / "view_0.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert batch.cmd_batch(_cmd([inputs[0], "-o", tmp_path, "--views", "2", "--workers", "0", "--quiet"])) == 0


def test_main_prints_one_line_errors(tmp_path, capsys):
    assert batch.main([str(tmp_path / "missing.obj"), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("linegeo: error: no such file or folder") and len(err.splitlines()) == 1
    with pytest.raises(SystemExit) as exc:
        batch.main(["m.obj", "-o", "o", "--views", "2", "--cameras", "c.json"])
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.splitlines()) == 1


def test_progress_bar_and_callback(dataset, tmp_path, capsys):
    seen = []
    batch.run(dataset["good"][:2], tmp_path / "a", views=1, workers=0, progress=True)
    err = capsys.readouterr().err
    assert "2/2 meshes, 2/2 views, 0 failed" in err and "\r" in err
    batch.run(dataset["good"][:2], tmp_path / "b", views=1, workers=0, progress=seen.append)
    assert [e["status"] for e in seen] == ["ok", "ok"] and capsys.readouterr().err == ""
