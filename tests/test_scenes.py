"""Real scenes: the file's up axis, objects and instances.

glTF scenes are written with trimesh (node transforms with translation,
rotation and non-uniform scale; one mesh instanced by two nodes) and read
back; the answers are the transforms' own (vertices moved exactly as the
node's matrix says) and the formats' conventions (glTF +Y up).
"""

import numpy as np
import pytest
import trimesh
import trimesh.transformations as tf

import linegeo
from linegeo.axes import AxisError, front, up_frame, up_vector
from linegeo.bundled import bundled_character
from linegeo.cli import main

BOX = trimesh.creation.box((1.0, 1.0, 1.0))
#: translation, rotation and non-uniform scale
STRETCH = tf.translation_matrix([2.0, 0.5, 0.0]) @ tf.rotation_matrix(0.5, [0, 1, 0]) @ np.diag([1.0, 2.0, 0.5, 1.0])


def instanced_scene():
    """One box mesh on two nodes, and a sphere on a third."""
    s = trimesh.Scene()
    s.add_geometry(BOX, node_name="left", geom_name="box", transform=tf.translation_matrix([-2.0, 0.0, 0.0]))
    s.graph.update(frame_to="right", frame_from=s.graph.base_frame, matrix=STRETCH, geometry="box")
    s.add_geometry(trimesh.creation.icosphere(2, 0.6), node_name="ball", geom_name="sphere",
                   transform=tf.translation_matrix([0.0, 1.5, 0.0]))
    return s


@pytest.fixture(scope="module")
def glb(tmp_path_factory):
    path = tmp_path_factory.mktemp("scene") / "scene.glb"
    path.write_bytes(instanced_scene().export(file_type="glb"))
    return path


# -- the up axis --------------------------------------------------------------

@pytest.mark.parametrize("suffix, up", [("obj", "y"), ("glb", "y"), ("gltf", "y"), ("ply", "z"), ("stl", "z"),
                                        ("off", "z")])
def test_up_comes_from_the_format(tmp_path, suffix, up):
    path = tmp_path / f"box.{suffix}"
    BOX.export(path)
    model = linegeo.load(path)
    np.testing.assert_array_equal(model.up, up_vector(up))
    np.testing.assert_allclose(np.sort(model.vertices, axis=0), np.sort(BOX.vertices, axis=0), atol=1e-6)


def test_arrays_are_z_up_unless_told():
    assert linegeo.load((BOX.vertices, BOX.faces)).up.tolist() == [0, 0, 1]
    assert linegeo.load(BOX).up.tolist() == [0, 0, 1]
    assert linegeo.load(BOX, up="-x").up.tolist() == [-1, 0, 0]
    np.testing.assert_allclose(linegeo.load(BOX, up=(0, 3, 4)).up, [0, 0.6, 0.8])
    model = linegeo.load(bundled_character(), up="z")
    assert model.up.tolist() == [0, 0, 1]


@pytest.mark.parametrize("bad, words", [("w", "one of x, y, z"), ((0, 0, 0), "zero vector"),
                                        ((1, np.nan, 0), "finite"), ((1, 2), "three")])
def test_bad_up_axes(bad, words):
    with pytest.raises(AxisError, match=words):
        linegeo.load(BOX, up=bad)


def test_up_frame_takes_blender_s_frame_to_the_axis():
    for axis in ("x", "y", "z", "-x", "-y", "-z"):
        R = up_frame(axis)
        np.testing.assert_array_equal(R @ [0, 0, 1], up_vector(axis))
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
        assert np.linalg.det(R) == pytest.approx(1.0)
    assert front("z").tolist() == [0, -1, 0] and front("y").tolist() == [0, 0, 1]  # Blender's, glTF's
    u = np.array([1.0, 2.0, 2.0]) / 3
    np.testing.assert_allclose(up_frame(u) @ [0, 0, 1], u, atol=1e-15)


def _upright_from_the_front(model, camera):
    """The model's up points up the image, and the eye is on its front."""
    centre = 0.5 * (model.bounds[0] + model.bounds[1])
    px, _ = camera.project(np.stack([centre, centre + 0.1 * model.scale * model.up]))
    assert px[1, 1] < px[0, 1] - 10 and abs(px[1, 0] - px[0, 0]) < 1e-6 * camera.width
    assert (camera.eye - centre) @ front(model.up) > 0.5 * np.linalg.norm(camera.eye - centre)


@pytest.mark.parametrize("suffix", ["obj", "glb"])
def test_default_camera_shows_the_character_upright_from_the_front(suffix):
    model = linegeo.load(bundled_character().with_suffix(f".{suffix}"))
    assert model.up.tolist() == [0, 1, 0]
    _upright_from_the_front(model, linegeo.Camera.frame(model))
    _upright_from_the_front(model, linegeo.Camera.from_options(model))


def test_the_default_view_is_the_same_view_in_any_up_frame():
    """The same character, z up or y up: the default cameras see the same
    image (the y-up file is the z-up one turned, (x, y, z) -> (x, z, -y))."""
    y_up = linegeo.load(bundled_character())
    V = y_up.vertices @ up_frame("y")  # back to z up
    z_up = linegeo.load((V, y_up.faces), labels=np.asarray(y_up.label_names)[y_up.labels])
    a = linegeo.Camera.frame(y_up)
    b = linegeo.Camera.frame(z_up)
    np.testing.assert_allclose(a.project(y_up.vertices)[0], b.project(V)[0], atol=1e-9)
    da, db = linegeo.draw(y_up, a).summary(), linegeo.draw(z_up, b).summary()
    assert da.keys() == db.keys()
    for kind in da:
        assert da[kind]["pieces"] == db[kind]["pieces"], kind
        assert da[kind]["visible_px"] == pytest.approx(db[kind]["visible_px"], rel=1e-9), kind


def test_glb_scene_is_upright_from_the_front(glb):
    model = linegeo.load(glb)
    _upright_from_the_front(model, linegeo.Camera.frame(model))


def test_an_eye_straight_above_takes_the_back_as_image_up():
    """A default up that lies along the view is replaced, as a top view's:
    the model's back is up the image (an explicit --up along it stays an error)."""
    model = linegeo.load(bundled_character())
    cam = linegeo.Camera.from_options(model, eye=(0, 10, 0), target=(0, 0, 0))
    np.testing.assert_allclose(cam.rotation[1], -front(model.up), atol=1e-12)
    with pytest.raises(linegeo.CameraError, match="parallel"):
        linegeo.Camera.from_options(model, eye=(0, 10, 0), target=(0, 0, 0), up=(0, 1, 0))


def test_up_axis_on_the_command_line(tmp_path, capsys):
    import json

    out = tmp_path / "s.json"
    for axis in ("y", "z", "-x", "0,0.6,0.8"):
        assert main(["draw", "--up-axis", axis, "-o", str(tmp_path / "d.svg"), "--json", str(out)]) == 0
        up = json.loads(out.read_text())["model"]["up"]
        np.testing.assert_allclose(up, up_vector(axis if "," not in axis else (0, 0.6, 0.8)))
    assert main(["edges", "--up-axis", "-z"]) == 0
    capsys.readouterr()
    for bad in ("w", "0,0,0"):
        with pytest.raises(SystemExit) as exc:
            main(["draw", "--up-axis", bad, "-o", str(tmp_path / "bad.svg")])
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--up-axis" in err
    assert not (tmp_path / "bad.svg").exists()


# -- objects and instances ------------------------------------------------------

def test_glb_objects_are_nodes_with_their_transforms(glb):
    model = linegeo.load(glb)
    assert sorted(model.object_names) == ["ball", "left", "right"]
    assert model.label_names  # materials are the other partition
    for name, T in (("left", tf.translation_matrix([-2.0, 0.0, 0.0])), ("right", STRETCH)):
        sel = model.objects == model.object_names.index(name)
        assert sel.sum() == len(BOX.faces)
        got = model.vertices[np.unique(model.faces[sel])]
        want = trimesh.transform_points(BOX.vertices, T)
        np.testing.assert_allclose(np.sort(got, axis=0), np.sort(want, axis=0), atol=1e-6)
    assert model.report.components == 3


def test_nested_nodes_multiply_their_transforms(tmp_path):
    """A mesh two levels under the root: its world matrix is its parents'
    times its own (a parent with no mesh is no object)."""
    s = trimesh.Scene()
    s.graph.update(frame_to="body", frame_from=s.graph.base_frame, matrix=STRETCH)
    inner = tf.translation_matrix([0.0, 1.0, 0.0]) @ tf.rotation_matrix(0.7, [0, 0, 1])
    s.add_geometry(BOX, node_name="arm", geom_name="box", parent_node_name="body", transform=inner)
    path = tmp_path / "nested.glb"
    path.write_bytes(s.export(file_type="glb"))
    model = linegeo.load(path)
    assert model.object_names == ("arm",)
    want = trimesh.transform_points(BOX.vertices, STRETCH @ inner)
    np.testing.assert_allclose(np.sort(model.vertices, axis=0), np.sort(want, axis=0), atol=1e-6)


def test_the_same_scene_as_obj_with_o_groups_gives_the_same_objects(glb, tmp_path):
    model = linegeo.load(glb)
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in model.vertices.tolist()]
    for i, name in enumerate(model.object_names):  # one per object
        lines.append(f"o {name}")
        lines += [f"f {a} {b} {c}" for a, b, c in (model.faces[model.objects == i] + 1).tolist()]
    path = tmp_path / "scene.obj"
    path.write_text("\n".join(lines) + "\n")
    again = linegeo.load(path)
    assert again.object_names == model.object_names and again.up.tolist() == [0, 1, 0]
    np.testing.assert_array_equal(again.objects, model.objects)
    np.testing.assert_array_equal(again.vertices[again.faces], model.vertices[model.faces])


def test_obj_objects_share_no_vertex(tmp_path):
    """Two o objects whose faces use the same vertex lines get vertices of
    their own: no edge joins them."""
    path = tmp_path / "shared.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\no a\nf 1 2 3\no b\nf 2 4 3\n")
    model = linegeo.load(path)
    assert model.object_names == ("a", "b") and len(model.vertices) == 6 and len(model.edges) == 6
    plain = tmp_path / "plain.obj"
    plain.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n")
    assert linegeo.load(plain).object_names == ("plain",) and len(linegeo.load(plain).edges) == 5


def test_welding_never_joins_objects():
    """Two triangles sharing an edge, as two objects: four boundary edges
    each, no shared edge; as one object, the edge is shared."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]])
    F = [[0, 1, 2], [1, 3, 2]]
    two = linegeo.load((V, F), objects=["a", "b"])
    one = linegeo.load((V, F))
    assert two.object_names == ("a", "b") and two.objects.tolist() == [0, 1]
    assert len(two.vertices) == 6 and len(two.edges) == 6 and len(one.edges) == 5
    # coincident copies (a GLB's per-node buffers) weld within an object only
    W, G = np.concatenate([V, V]), np.concatenate([F, np.add(F, 4)])
    assert len(linegeo.load((W, G), objects=[0, 0, 1, 1]).edges) == 10
    assert len(linegeo.load((W, G)).edges) == 5
    assert np.all(np.isin(two.vertex_map, np.arange(6)))


def test_a_list_of_sources_is_one_object_each(tmp_path):
    a, b = tmp_path / "a.ply", tmp_path / "b.stl"
    BOX.export(a)
    trimesh.creation.icosphere(1).export(b)
    model = linegeo.load([a, b, (BOX.vertices + 3, BOX.faces)])
    assert model.object_names == ("a", "b", "mesh")
    assert np.bincount(model.objects).tolist() == [12, 80, 12]
    assert model.up.tolist() == [0, 0, 1]  # the first entry's format


def test_zero_scale_and_pointless_nodes_are_skipped_with_a_note(tmp_path):
    s = instanced_scene()
    s.graph.update(frame_to="flat", frame_from=s.graph.base_frame, matrix=np.diag([1.0, 0.0, 1.0, 1.0]),
                   geometry="box")
    s.add_geometry(trimesh.PointCloud(np.random.default_rng(0).random((5, 3))), node_name="dots")
    path = tmp_path / "s.glb"
    path.write_bytes(s.export(file_type="glb"))
    model = linegeo.load(path)
    assert sorted(model.object_names) == ["ball", "left", "right"]
    notes = model.report.lines()
    assert any("'flat'" in n and "zero scale" in n for n in notes) and any("'dots'" in n for n in notes)
    only = trimesh.Scene()
    only.add_geometry(trimesh.PointCloud(np.zeros((3, 3)) + [0, 1, 2]), node_name="dots")
    bad = tmp_path / "dots.glb"
    bad.write_bytes(only.export(file_type="glb"))
    with pytest.raises(linegeo.MeshError, match="no triangle mesh"):
        linegeo.load(bad)


def test_objects_argument_is_checked():
    with pytest.raises(linegeo.LabelError, match="objects must have one entry per face"):
        linegeo.load((BOX.vertices, BOX.faces), objects=[0, 1])
    with pytest.raises(linegeo.LabelError, match="pair"):
        linegeo.load(BOX, objects=np.zeros(12))


# -- per-object roles -----------------------------------------------------------

@pytest.fixture(scope="module")
def ball_before_box():
    """A ball between the eye and a box (two objects, apart): the ball hides
    part of the box's lines."""
    box = (BOX.vertices * 2.0, BOX.faces)
    ball = trimesh.creation.icosphere(3, 1.2)
    return linegeo.load([box, (ball.vertices + [0.0, -2.5, 0.0], ball.faces)], up="z")


def _kind_lengths(drawing, obj):
    sel = drawing.objects == obj
    lengths = drawing.lengths()
    return float(lengths[sel & drawing.visible].sum()), float(lengths[sel & ~drawing.visible].sum())


def _camera():
    return linegeo.Camera.look_at((0.0, -9.0, 0.6), (0.0, 0.0, 0.0), size=(400, 300))


def test_roles(ball_before_box):
    model, cam = ball_before_box, _camera()
    assert model.object_names == ("mesh", "mesh.1")
    full = linegeo.draw(model, cam)
    box_alone = linegeo.draw(linegeo.load((BOX.vertices * 2.0, BOX.faces)), cam)
    seen, hidden = _kind_lengths(full, 0)
    assert hidden > 10 and _kind_lengths(full, 1)[0] > 100  # the ball hides some of the box, and is drawn
    occluded = linegeo.draw(model, cam, roles={"mesh.1": "occlude"})
    assert set(occluded.objects.tolist()) == {0}
    assert _kind_lengths(occluded, 0) == pytest.approx((seen, hidden), rel=1e-9)
    only = linegeo.draw(model, cam, objects=["mesh"])
    assert _kind_lengths(only, 0) == pytest.approx((seen, hidden), rel=1e-9)
    excluded = linegeo.draw(model, cam, roles={"mesh.1": "exclude"})
    assert _kind_lengths(excluded, 0) == pytest.approx(_kind_lengths(box_alone, 0), rel=1e-9)
    assert _kind_lengths(excluded, 0)[1] < hidden
    nothing = linegeo.draw(model, cam, roles={"mesh": "intersect", "mesh.1": "intersect"})
    assert len(nothing) == 0  # (apart: no intersection lines)


@pytest.mark.parametrize("kwargs, words", [
    (dict(roles={"lid": "occlude"}), "unknown object 'lid'; the model's objects are mesh, mesh.1"),
    (dict(roles={"mesh": "hide"}), "unknown role 'hide' for object 'mesh'; expected one of lines, occlude"),
    (dict(objects=["lid"]), "unknown object 'lid'"),
    (dict(roles={"mesh": "exclude", "mesh.1": "exclude"}), "every object is excluded"),
])
def test_bad_roles(ball_before_box, kwargs, words):
    with pytest.raises(linegeo.LinegeoError, match=words):
        linegeo.draw(ball_before_box, _camera(), **kwargs)


def test_svg_paths_carry_their_object(ball_before_box, tmp_path):
    from linegeo.svg import svg_document

    d = linegeo.draw(ball_before_box, _camera())
    text, report = svg_document(d, hidden="dashed")
    assert text.count('<g data-object="mesh"') >= 2 and text.count('<g data-object="mesh.1"') >= 1
    import re

    paths = re.findall(r'<path data-kind="(\w+)" data-object="([\w.]+)"( data-outline="true")? data-qi="(\d+)"', text)
    assert len(paths) == report.paths
    single, _ = svg_document(linegeo.draw(linegeo.load(BOX), _camera()))
    assert "data-object" not in single


def test_roles_on_the_command_line(tmp_path, capsys):
    a, b = tmp_path / "a.ply", tmp_path / "b.ply"
    BOX.export(a)
    trimesh.creation.icosphere(2, 0.3).export(b)
    scene = tmp_path / "ab.glb"
    s = trimesh.Scene()
    s.add_geometry(BOX, node_name="box", geom_name="box")
    s.add_geometry(trimesh.creation.icosphere(2, 0.3), node_name="ball", geom_name="ball",
                   transform=tf.translation_matrix([0, 0, 1.0]))
    scene.write_bytes(s.export(file_type="glb"))
    out = tmp_path / "d.svg"
    assert main(["draw", str(scene), "--role", "ball=occlude", "-o", str(out)]) == 0
    assert 'data-object="ball"' not in out.read_text() and 'data-object="box"' in out.read_text()
    assert main(["draw", str(scene), "--objects", "ball", "-o", str(out)]) == 0
    assert 'data-object="box"' not in out.read_text()
    capsys.readouterr()
    for argv, words in ((["--role", "lid=occlude"], "unknown object 'lid'"), (["--role", "ball"], "NAME=ROLE"),
                        (["--objects", "lid"], "unknown object"), (["--role", "ball=hide"], "unknown role")):
        bad = tmp_path / "bad.svg"
        code = None
        try:
            code = main(["draw", str(scene), *argv, "-o", str(bad)])
        except SystemExit as exc:
            code = exc.code
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1 and words in err, (argv, err)
        assert not bad.exists()


# -- the outline -----------------------------------------------------------------

@pytest.mark.parametrize("x, rim", [(0.0, False), (3.0, True)])
def test_outline_is_the_silhouette_against_the_background(x, rim):
    """A small ball in front of a box: over the box's image its silhouette
    is not outline; beside it, against the background, it is.  The box's
    seen silhouette is outline where nothing is behind it, wherever the ball is."""
    ball = trimesh.creation.icosphere(3, 0.5)
    model = linegeo.load([(BOX.vertices * 2.0, BOX.faces), (ball.vertices + [x, -2.5, 0.0], ball.faces)], up="z")
    cam = _camera()
    d = linegeo.draw(model, cam)
    sil = (d.kinds == linegeo.Kind.SILHOUETTE) & d.visible
    on_ball = sil & (d.objects == 1)
    assert on_ball.any() and (d.outline[on_ball] == rim).all()
    assert d.outline[sil & (d.objects == 0)].all()
    assert not d.outline[~sil].any()


def test_outline_of_a_lone_sphere_is_all_its_silhouette():
    ball = trimesh.creation.icosphere(3)
    d = linegeo.draw(linegeo.load(ball), _camera())
    sil = (d.kinds == linegeo.Kind.SILHOUETTE) & d.visible
    assert sil.any() and d.outline[sil].all()


# -- intersection lines by default -------------------------------------------------

def _two_spheres(tmp_path, as_objects):
    a, b = trimesh.creation.icosphere(3, 1.0), trimesh.creation.icosphere(3, 0.8)
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in np.concatenate([a.vertices, b.vertices + [1.2, 0, 0]]).tolist()]
    lines.append("o a" if as_objects else "g a")
    lines += [f"f {i} {j} {k}" for i, j, k in (a.faces + 1).tolist()]
    lines.append("o b" if as_objects else "g b")
    lines += [f"f {i} {j} {k}" for i, j, k in (b.faces + 1 + len(a.vertices)).tolist()]
    path = tmp_path / ("objects.obj" if as_objects else "one.obj")
    path.write_text("\n".join(lines) + "\n")
    return path


def test_intersection_lines_are_drawn_by_default_for_several_objects(tmp_path, capsys):
    import re

    two = linegeo.load(_two_spheres(tmp_path, True))
    assert linegeo.Kind.INTERSECTION in linegeo.draw(two, linegeo.Camera.frame(two)).kinds
    one = linegeo.load((two.vertices, two.faces), up="y")  # the same spheres as one object, two components
    assert one.report.components == 2
    assert linegeo.Kind.INTERSECTION in linegeo.draw(one, linegeo.Camera.frame(one)).kinds
    import meshes

    tube = linegeo.load(meshes.figure_eight_tube())  # one surface crossing itself
    cam = linegeo.Camera.look_at((0.3, -0.4, 3.0), (0, 0, 0), size=(400, 300))
    assert tube.report.components == 1 and linegeo.Kind.INTERSECTION not in linegeo.draw(tube, cam).kinds
    both = linegeo.draw(tube, cam, self_intersections=True)
    assert linegeo.Kind.INTERSECTION in both.kinds
    out = tmp_path / "d.svg"
    assert main(["draw", str(_two_spheres(tmp_path, True)), "--hidden", "dashed", "-o", str(out)]) == 0
    layers = set(re.findall(r'inkscape:label="(\d+ [a-z ]+)"', out.read_text()))
    assert {"6 intersection", "26 hidden intersection"} <= layers
    path = _two_spheres(tmp_path, False)  # g groups, no o: objects by g
    assert linegeo.load(path).object_names == ("a", "b")
    single = tmp_path / "single.ply"
    trimesh.Trimesh(tube.vertices, tube.faces, process=False).export(single)
    for flag, drawn in (([], False), (["--self-intersections"], True)):
        assert main(["draw", str(single), *flag, "--eye=0.3,-0.4,3", "--target=0,0,0", "-o", str(out)]) == 0
        assert ('data-kind="intersection"' in out.read_text()) == drawn, flag
    capsys.readouterr()


def test_any_object_name_makes_a_valid_svg(tmp_path):
    """Object names are whatever the file says: non-ASCII, markup, control
    bytes and invalid UTF-8 (the fuzzer's find) still give XML that parses,
    with the name as its value (what XML cannot hold as U+FFFD)."""
    import xml.etree.ElementTree as ET

    from linegeo.svg import write_svg

    box = BOX.vertices * 0.5
    text = b"".join(b"v %r %r %r\n" % tuple(v) for v in box.tolist())
    faces = b"".join(b"f %d %d %d\n" % tuple(f) for f in (BOX.faces + 1).tolist())
    faces2 = b"".join(b"f %d %d %d\n" % tuple(f) for f in (BOX.faces + 9).tolist())
    far = b"".join(b"v %r %r %r\n" % tuple(v) for v in (box + [2.0, 0, 0]).tolist())
    path = tmp_path / "names.obj"
    path.write_bytes(text + far + b"o caf\xc3\xa9 <&\"'>\x01\n" + faces + b"o bad \xff\xfe\n" + faces2)
    model = linegeo.load(path)
    d = linegeo.draw(model, linegeo.Camera.frame(model, size=(200, 150)))
    out = tmp_path / "names.svg"
    write_svg(d, out)
    root = ET.parse(out).getroot()
    names = {g.get("data-object") for g in root.iter("{http://www.w3.org/2000/svg}g") if g.get("data-object")}
    assert names == {"café <&\"'>\ufffd", "bad \ufffd\ufffd"}, names


def test_the_gltf_reader_and_trimesh_s_scene_agree(tmp_path):
    """linegeo reads glTF files with trimesh's glTF reader but not through
    a ``trimesh.Scene``; the arrays are the scene's all the same (nested
    nodes, instances, a mesh of two primitives, vertex colours)."""
    s = instanced_scene()
    s.graph.update(frame_to="body", frame_from=s.graph.base_frame, matrix=STRETCH)
    painted = trimesh.creation.icosphere(1, 0.3)
    painted.visual.vertex_colors = np.random.default_rng(1).integers(0, 255, (len(painted.vertices), 4))
    s.add_geometry(painted, node_name="arm", geom_name="painted", parent_node_name="body",
                   transform=tf.translation_matrix([0.0, 1.0, 0.0]))
    for path in (tmp_path / "s.glb", tmp_path / "s.gltf"):
        if path.suffix == ".glb":
            path.write_bytes(s.export(file_type="glb"))
        else:
            s.export(path)
        direct, via = linegeo.load(path), linegeo.load(trimesh.load(path, process=False))
        for field in ("vertices", "faces", "labels", "objects"):
            np.testing.assert_array_equal(getattr(direct, field), getattr(via, field))
        assert direct.object_names == via.object_names and direct.label_names == via.label_names


def test_a_cyclic_node_graph_is_an_error(tmp_path):
    import base64
    import json
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    I = np.array([0, 1, 2], np.uint16)
    blob = V.tobytes() + I.tobytes()
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
           "nodes": [{"name": "a", "children": [1]}, {"name": "b", "children": [0], "mesh": 0}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
           "buffers": [{"byteLength": len(blob),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                           {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "min": [0, 0, 0], "max": [1, 1, 0]},
                         {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]}
    path = tmp_path / "cycle.gltf"
    path.write_text(json.dumps(doc))
    with pytest.raises(linegeo.MeshError, match="cycle|not under the scene's root"):
        linegeo.load(path)
