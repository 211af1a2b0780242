"""``Renderer``: the render passes, shared by the window and the headless
command.

One frame, into any framebuffer and viewport::

    screen-space edges  linegeo's G-buffer shaders -> detectors (edges.frag)  [own targets]
    shading             diffuse / toon / specular / flat specular, depth-tested
    inverted hull       the hull mesh, culled so only its far side shows, outline colour
    screen outline      edge pixels grown to the width, over the shading
    object-space lines  quads from Drawing.pixels, no depth test (visibility is the drawing's QI)
    light cube          depth-tested against the model
    text                key list, panel names

Every pass takes the camera's own matrices (``Camera.view_matrix`` and
``projection_matrix``), so pixel ``(col, row)`` of the result is the pixel
whose centre is ``(col + 0.5, row + 0.5)`` in ``Camera.project``.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np

from linegeo import Camera
from linegeo.lines import Kind
from linegeo.screen import shader_source
from linegeo.svg import DEFAULT_STYLE, OTHER_KIND_STYLE

from .lines import LineCache, LiveLines, segment_records
from .scene import CORNER_DTYPE, Scene, cube_triangles
from .settings import MAX_BANDS, MODES, Settings

SHADERS = Path(__file__).resolve().parent / "shaders"

#: width of the face -> label texture (faces wrap onto rows)
LABEL_TEX_WIDTH = 4096

#: tile size of one max-depth reduction pass (BLOCK in maxdepth.frag.glsl)
MAX_BLOCK = 16

#: the lines that follow the light: drawn live every frame, never exact
LIGHT_KINDS = ("isophote", "terminator")

#: the live lines' pull towards the eye along their rays, in model
#: diagonals (lines3d.vert.glsl): a line a little behind a thin part shows
#: through it, the price of winning against the faces it lies on
LIVE_PULL = 0.01


def exact_kinds(kinds) -> tuple:
    """The kinds the exact drawing (``linegeo.draw``) holds: all but the light's."""
    return tuple(k for k in kinds if k not in LIGHT_KINDS)


#: the split view's panels, left to right, top to bottom
PANELS = (("shading only", frozenset()), ("inverted hull", frozenset({"hull"})),
          ("object-space lines", frozenset({"lines"})), ("screen-space", frozenset({"screen"})))


def viewer_shader(name: str) -> str:
    """Text of a shader in ``viewer/shaders``, with ``// #include X`` lines
    replaced by ``X``'s text (GLSL has no include)."""
    text = (SHADERS / name).read_text()
    return re.sub(r"^// #include (\S+)$", lambda m: (SHADERS / m.group(1)).read_text(), text, flags=re.M)


def _hex(colour: str) -> tuple:
    h = colour.lstrip("#")
    return tuple(int(h[i:i + 2], 16) / 255.0 for i in (0, 2, 4))


def _set(prog, name, value) -> None:
    """Set a uniform that the compiler kept (unused ones are optimised out)."""
    u = prog.get(name, None)
    if u is None:
        return
    if isinstance(value, np.ndarray):
        u.write(np.ascontiguousarray(value, dtype="f4").tobytes())
    else:
        u.value = value


def _matrix(prog, name, M) -> None:
    u = prog.get(name, None)
    if u is not None:
        u.write(np.asarray(M, dtype="f4").T.tobytes())  # GL is column-major


def panel_camera(camera: Camera, size) -> Camera:
    """``camera``'s view at another image size (same eye, direction, field)."""
    target = camera.eye + camera.forward
    if camera.perspective:
        return Camera.look_at(camera.eye, target, camera.rotation[1], camera.fov, size)
    return Camera.ortho(camera.eye, target, camera.rotation[1], camera.ortho_height, size)


class _ScreenTargets:
    """The G-buffer (linegeo's layout), the max-depth cell and the edge mask
    for one image size."""

    def __init__(self, ctx, size):
        W, H = size
        self.size = size
        nearest = (ctx.NEAREST, ctx.NEAREST)  # integer textures are incomplete with linear filtering
        self.depth = ctx.texture((W, H), 1, dtype="f4")
        self.normal = ctx.texture((W, H), 4, dtype="f4")
        self.face = ctx.texture((W, H), 1, dtype="i4")
        self.edges = ctx.texture((W, H), 1, dtype="f1")
        self.maxdepth = ctx.texture((1, 1), 1, dtype="f4")
        for t in (self.depth, self.normal, self.face, self.edges, self.maxdepth):
            t.filter = nearest
        self.zbuf = ctx.depth_renderbuffer((W, H))
        self.gbuffer = ctx.framebuffer([self.depth, self.normal, self.face], self.zbuf)
        self.edge_fbo = ctx.framebuffer([self.edges])
        # the max-depth reduction: images 1/16 the size of the last, down to 1 x 1
        self.levels = []
        w, h = W, H
        while True:  # at least one pass, also for a 1 x 1 image
            w, h = -(-w // MAX_BLOCK), -(-h // MAX_BLOCK)
            tex = self.maxdepth if (w, h) == (1, 1) else ctx.texture((w, h), 1, dtype="f4")
            tex.filter = nearest
            self.levels.append((tex, ctx.framebuffer([tex])))
            if (w, h) == (1, 1):
                break

    def release(self):
        for tex, fbo in self.levels:
            fbo.release()
            if tex is not self.maxdepth:
                tex.release()
        for o in (self.gbuffer, self.edge_fbo, self.zbuf, self.depth, self.normal, self.face, self.edges,
                  self.maxdepth):
            o.release()


class Renderer:
    """The viewer's passes over one ``Scene`` in one moderngl context.

    Parameters
    ----------
    ctx : moderngl.Context
        OpenGL 3.3 or later (a window's, or ``linegeo.screen.create_context()``).
    scene : Scene
    settings : Settings
        Used for what is built once (the line cache); every ``render`` call
        takes the settings of that frame.
    """

    def __init__(self, ctx, scene: Scene, settings: Settings | None = None):
        self.ctx, self.scene = ctx, scene
        settings = settings or Settings()
        self.lines = LineCache(scene.model, exact_kinds(settings.line_kinds), settings.crease_angle)
        self.live = LiveLines(scene.model, settings.line_kinds, settings.crease_angle)
        prog = lambda v, f: ctx.program(vertex_shader=v, fragment_shader=f)  # noqa: E731
        self.p_shade = prog(viewer_shader("shade.vert.glsl"), viewer_shader("shade.frag.glsl"))
        self.p_hull = prog(viewer_shader("hull.vert.glsl"), viewer_shader("solid.frag.glsl"))
        self.p_solid = prog(viewer_shader("solid.vert.glsl"), viewer_shader("solid.frag.glsl"))
        self.p_lines = prog(viewer_shader("lines.vert.glsl"), viewer_shader("lines.frag.glsl"))
        self.p_live = prog(viewer_shader("lines3d.vert.glsl"), viewer_shader("lines.frag.glsl"))
        self.p_capture = ctx.program(vertex_shader=viewer_shader("skin_capture.vert.glsl"),
                                     varyings=["out_position"])
        # the screen-space outline renders with linegeo's own G-buffer
        # shaders, built with the skinning in front (for a posed character)
        gvert = shader_source("gbuffer.vert").replace(
            "#version 330\n", "#version 330\n#define SKINNED\n" + viewer_shader("skin.glsl") + "\n", 1)
        self.p_gbuffer = prog(gvert, shader_source("gbuffer.frag"))
        full = viewer_shader("fullscreen.vert.glsl")
        self.p_clear = prog(full, viewer_shader("clear.frag.glsl"))
        self.p_max = prog(full, viewer_shader("maxdepth.frag.glsl"))
        self.p_edges = prog(full, viewer_shader("edges.frag.glsl"))
        self.p_composite = prog(full, viewer_shader("composite.frag.glsl"))
        self.p_overlay = prog(full, viewer_shader("overlay.frag.glsl"))
        self._full = {p: ctx.vertex_array(p, []) for p in (self.p_clear, self.p_max, self.p_edges,
                                                             self.p_composite, self.p_overlay)}
        cube = ctx.buffer(cube_triangles().tobytes())
        self._cube = ctx.vertex_array(self.p_solid, [(cube, "3f", "in_position")])
        quad = np.array([[0, -1], [0, 1], [1, -1], [1, 1]], "f4")  # (t, side), a triangle strip
        self._quad = ctx.buffer(quad.tobytes())
        self._objects = [cube, self._quad]
        self._mesh_key = self._mesh = None
        self._runs = []
        self._textures = None
        self._hull_key = self._hull = None
        self._mat_key = self._materials = None
        self._label_tex = None
        self._seg_key = None
        self._seg_buf = self._seg_vao = None
        self._seg_count = 0
        self._live_buf = self._live_vao = None
        self._posed_live = None
        self._targets: dict = {}
        self._texts: dict = {}

    # -- GPU data, built when first needed ------------------------------------
    def _mesh_vaos(self, crease_angle):
        if self._mesh_key != crease_angle:
            if self._mesh is not None:
                for o in self._mesh:
                    o.release()
            rec, self._runs = self.scene.corners(crease_angle)
            vbo = self.ctx.buffer(rec.tobytes())
            # one buffer, two views: the shading attributes, and linegeo's
            # G-buffer attributes (position, face normal, face id)
            shade = self.ctx.vertex_array(self.p_shade, [(vbo, "3f 16x 3f 1i 2f 4f 3f 4i 4f", "in_position",
                                                          "in_normal", "in_label", "in_uv", "in_color", "in_bind",
                                                          "in_joints", "in_weights")])
            gbuf = self.ctx.vertex_array(self.p_gbuffer, [(vbo, "3f 3f 1i 40x 3f 4i 4f", "in_position", "in_normal",
                                                           "in_face", "in_bind", "in_joints", "in_weights")])
            self._mesh, self._mesh_key = (shade, gbuf, vbo), crease_angle
        return self._mesh[0], self._mesh[1]

    def _skin(self, pose):
        """The joint palette of ``pose`` (``(animation, time)``, or None for
        the model as loaded) into the shading, hull and capture programs."""
        palette = None if pose is None else self.scene.skinning.palette(*pose)
        for p in (self.p_shade, self.p_hull, self.p_capture, self.p_gbuffer):
            _set(p, "skinned", palette is not None)
            if palette is not None:
                u = p.get("joint_matrices", None)
                if u is not None:
                    u.write(np.ascontiguousarray(palette.transpose(0, 2, 1)).tobytes())  # GL is column-major

    def skinned_positions(self, settings: Settings) -> np.ndarray:
        """``(3m, 3)``: every corner's position as the vertex shaders skin it
        for ``settings``' pose, read back by transform feedback (the model's
        corners in the shading buffer's order)."""
        self._mesh_vaos(settings.crease_angle)
        self._skin(self.scene.pose(settings))
        vbo = self._mesh[2]
        vao = self.ctx.vertex_array(self.p_capture, [(vbo, "3f 56x 3f 4i 4f", "in_position", "in_bind",
                                                      "in_joints", "in_weights")])
        n = vbo.size // CORNER_DTYPE.itemsize
        out = self.ctx.buffer(reserve=12 * n)
        # a draw call needs a complete framebuffer, even with the rasterizer
        # off (a surfaceless EGL context has none of its own)
        fbo = self.ctx.simple_framebuffer((1, 1))
        fbo.use()
        vao.transform(out, mode=self.ctx.POINTS, vertices=n)
        data = np.frombuffer(out.read(), np.float32).reshape(n, 3).copy()
        for o in (vao, out, fbo):
            o.release()
        return data

    def _group_textures(self):
        """A texture per material group with an image (None for the others)."""
        if self._textures is None:
            surface = self.scene.surface
            self._textures = []
            for img in (surface.images if surface is not None else []):
                tex = None
                if img is not None:
                    h, w = img.shape[:2]
                    tex = self.ctx.texture((w, h), 4, data=np.ascontiguousarray(img[::-1]).tobytes())
                    tex.build_mipmaps()
                    tex.filter = (self.ctx.LINEAR_MIPMAP_LINEAR, self.ctx.LINEAR)
                    tex.repeat_x = tex.repeat_y = True
                self._textures.append(tex)
        return self._textures

    def _shade_groups(self, shade):
        """Draw the shading pass one material group at a time: the opaque and
        masked ones, then the blended ones over them (no depth writes)."""
        ctx, p, surface = self.ctx, self.p_shade, self.scene.surface
        textures = self._group_textures()
        runs = sorted(self._runs, key=lambda r: surface is not None and r[0] >= 0 and surface.alpha[r[0]] == 2)
        for g, first, count in runs:  # (one per material: a few)
            tex = textures[g] if g >= 0 else None
            mode = int(surface.alpha[g]) if g >= 0 else 0
            _set(p, "has_texture", tex is not None)
            _set(p, "has_factor", g >= 0)
            _set(p, "factor", tuple(map(float, surface.factors[g])) if g >= 0 else (1.0, 1.0, 1.0, 1.0))
            _set(p, "alpha_mode", mode)
            _set(p, "cutoff", float(surface.cutoff[g]) if g >= 0 else 0.5)
            if tex is not None:
                tex.use(1)
                _set(p, "base_tex", 1)
            if mode == 2:
                ctx.enable(ctx.BLEND)
                ctx.blend_func = ctx.SRC_ALPHA, ctx.ONE_MINUS_SRC_ALPHA
                ctx.depth_mask = False
            shade.render(first=first, vertices=count)
            if mode == 2:
                ctx.disable(ctx.BLEND)
                ctx.depth_mask = True

    def _hull_vao(self, settings):
        key = (tuple(sorted(settings.hull_labels.items())), settings.crease_angle)
        if self._hull_key != key:
            if self._hull is not None:
                for o in self._hull:
                    o.release()
            V, D, f, F = self.scene.hull(settings.hull_labels, settings.crease_angle)
            rec = np.zeros(len(V), [("p", "f4", 3), ("d", "f4", 3), ("f", "f4"), ("b", "f4", 3), ("j", "i4", 4),
                                    ("w", "f4", 4)])
            rec["p"], rec["d"], rec["f"] = V, D, f
            sk = self.scene.skinning
            if sk is not None:  # (the hull's vertices are the model's)
                rec["b"], rec["j"], rec["w"] = sk.bind, sk.joints, sk.weights
            vbo, ibo = self.ctx.buffer(rec.tobytes()), self.ctx.buffer(F.tobytes())
            vao = self.ctx.vertex_array(self.p_hull, [(vbo, "3f 3f 1f 3f 4i 4f", "in_position", "in_direction",
                                                       "in_factor", "in_bind", "in_joints", "in_weights")],
                                        index_buffer=ibo, index_element_size=4)
            self._hull, self._hull_key = (vao, vbo, ibo), key
        return self._hull[0]

    def _material_texture(self, settings):
        colors = self.scene.recolor(settings)
        reflect = np.ones(len(colors))
        if settings.specular_labels is not None:
            reflect[:] = 0.0
            reflect[self.scene.label_index(settings.specular_labels)] = 1.0
        data = np.column_stack([colors, reflect]).astype("f4")
        key = data.tobytes()
        if self._mat_key != key:
            if self._materials is not None:
                self._materials.release()
            self._materials = self.ctx.texture((len(data), 1), 4, data=key, dtype="f4")
            self._materials.filter = (self.ctx.NEAREST, self.ctx.NEAREST)
            self._mat_key = key
        return self._materials

    def _labels_texture(self):
        if self._label_tex is None:
            lab = self.scene.face_labels()
            rows = -(-len(lab) // LABEL_TEX_WIDTH)
            data = np.zeros(rows * LABEL_TEX_WIDTH, np.int32)
            data[: len(lab)] = lab
            self._label_tex = self.ctx.texture((LABEL_TEX_WIDTH, rows), 1, data=data.tobytes(), dtype="i4")
            self._label_tex.filter = (self.ctx.NEAREST, self.ctx.NEAREST)
        return self._label_tex

    def _screen_targets(self, size):
        t = self._targets.get(size)
        if t is None:
            if len(self._targets) >= 6:  # a resized window leaves old sizes behind
                for old in self._targets.values():
                    old.release()
                self._targets.clear()
            t = self._targets[size] = _ScreenTargets(self.ctx, size)
        return t

    def _segments(self, drawing, hidden):
        """The instance buffer of ``drawing``'s segments, rebuilt when the
        drawing (or whether hidden lines are drawn) changes."""
        if self._seg_key is None or self._seg_key[0] is not drawing or self._seg_key[1] != hidden:
            rec = segment_records(drawing, hidden)
            self._seg_count = len(rec)
            if self._seg_count:
                data = rec.tobytes()
                if self._seg_buf is None or self._seg_buf.size < len(data):
                    if self._seg_buf is not None:
                        self._seg_vao.release()
                        self._seg_buf.release()
                    self._seg_buf = self.ctx.buffer(reserve=max(len(data), 1 << 16), dynamic=True)
                    self._seg_vao = self.ctx.vertex_array(self.p_lines, [
                        (self._quad, "2f", "in_corner"),
                        (self._seg_buf, "2f 2f 1f 1i 1i/i", "in_a", "in_b", "in_s", "in_kind", "in_hidden")])
                self._seg_buf.write(data)
            self._seg_key = (drawing, hidden)
        return self._seg_vao, self._seg_count

    # -- passes ----------------------------------------------------------------
    def screen_edges(self, camera: Camera, settings: Settings, near_far=None):
        """Run the screen-space detectors for ``camera``; returns the targets
        (``targets.edges`` holds the mask)."""
        ctx = self.ctx
        W, H = camera.size
        t = self._screen_targets((W, H))
        near, far = near_far or self.scene.clip_range(camera, settings)
        _, gbuf = self._mesh_vaos(settings.crease_angle)
        t.gbuffer.use()
        ctx.viewport = (0, 0, W, H)
        ctx.scissor = None
        t.gbuffer.clear(depth=1.0)
        ctx.disable(ctx.DEPTH_TEST | ctx.BLEND | ctx.CULL_FACE)
        self._full[self.p_clear].render(vertices=3)
        ctx.enable(ctx.DEPTH_TEST)
        _matrix(self.p_gbuffer, "view", camera.view_matrix())
        _matrix(self.p_gbuffer, "projection", camera.projection_matrix(near, far))
        gbuf.render()
        ctx.disable(ctx.DEPTH_TEST)
        # farthest covered depth, for the background value of the depth detector
        src = t.depth
        t.face.use(1)
        _set(self.p_max, "face_tex", 1)
        _set(self.p_max, "src", 0)
        for i, (tex, level_fbo) in enumerate(t.levels):  # log16 of the size: two or three passes
            level_fbo.use()
            ctx.viewport = (0, 0, *tex.size)
            src.use(0)
            _set(self.p_max, "first", i == 0)
            self._full[self.p_max].render(vertices=3)
            src = tex
        # the detectors
        t.edge_fbo.use()
        ctx.viewport = (0, 0, W, H)
        t.depth.use(0)
        t.face.use(1)
        t.normal.use(2)
        self._labels_texture().use(3)
        t.maxdepth.use(4)
        p = self.p_edges
        for name, unit in (("depth_tex", 0), ("face_tex", 1), ("normal_tex", 2), ("label_tex", 3),
                           ("max_depth_tex", 4)):
            _set(p, name, unit)
        det = set(settings.screen_detectors)
        _set(p, "use_depth", "depth" in det)
        _set(p, "use_normal", "normal" in det)
        _set(p, "use_label", "label" in det)
        _set(p, "roberts", settings.screen_operator == "roberts")
        _set(p, "depth_threshold", float(settings.depth_threshold))
        _set(p, "normal_angle", float(settings.normal_angle))
        self._full[p].render(vertices=3)
        return t

    def render(self, camera: Camera, settings: Settings, fbo, origin=(0, 0), lines="sync", clear=True,
               text=None):
        """Draw one frame of ``camera`` into ``fbo`` at ``origin`` (GL pixels
        from the bottom-left), ``camera.size`` pixels large.

        ``lines``: ``"sync"`` computes the object-space drawing if it is not
        cached (headless), ``"cached"`` draws it only if it is ready (the
        window, while a worker computes it), or a ``Drawing`` to draw.
        ``text``: lines of text for the top-left corner.
        """
        ctx, scene = self.ctx, self.scene
        W, H = camera.size
        vp = (int(origin[0]), int(origin[1]), W, H)
        outlines = settings.outlines
        near, far = scene.clip_range(camera, settings)
        view, proj = camera.view_matrix(), camera.projection_matrix(near, far)
        light = scene.light_position(settings)
        shade, _ = self._mesh_vaos(settings.crease_angle)
        pose = scene.pose(settings)
        self._skin(pose)
        edges = self.screen_edges(camera, settings, (near, far)) if "screen" in outlines else None

        fbo.use()
        ctx.viewport = vp
        ctx.scissor = vp
        if clear:
            fbo.clear(*settings.background, 1.0, depth=1.0, viewport=vp)
        ctx.disable(ctx.BLEND | ctx.CULL_FACE)
        ctx.enable(ctx.DEPTH_TEST)

        # shading
        p = self.p_shade
        _matrix(p, "view", view)
        _matrix(p, "projection", proj)
        _set(p, "mode", MODES.index(settings.mode))
        _set(p, "light_pos", tuple(map(float, light)))
        _set(p, "eye_pos", tuple(map(float, camera.eye)))
        _set(p, "view_dir", tuple(map(float, camera.forward)))
        _set(p, "ortho", not camera.perspective)
        _set(p, "ambient", float(settings.ambient))
        _set(p, "n_bands", len(settings.levels))
        th = np.zeros(MAX_BANDS)
        th[: len(settings.thresholds)] = settings.thresholds
        lv = np.zeros(MAX_BANDS)
        lv[: len(settings.levels)] = settings.levels
        _set(p, "thresholds", th)
        _set(p, "levels", lv)
        self._material_texture(settings).use(0)
        _set(p, "materials", 0)
        _set(p, "specular_on", bool(settings.specular))
        _set(p, "specular_model", 0 if settings.specular_model == "phong" else 1)
        _set(p, "shininess", float(settings.shininess))
        _set(p, "specular_strength", float(settings.specular_strength))
        _set(p, "specular_color", settings.specular_color)
        _set(p, "flat_threshold", float(settings.flat_threshold))
        _set(p, "flat_color", settings.flat_color)
        self._shade_groups(shade)

        outline = (*settings.outline_color, 1.0)
        if "hull" in outlines:
            vao = self._hull_vao(settings)
            p = self.p_hull
            _matrix(p, "view", view)
            _matrix(p, "projection", proj)
            _set(p, "width", float(scene.hull_width(settings)))
            _set(p, "push", float(scene.hull_push(settings)))
            _set(p, "pixel_units", settings.hull_units == "px")
            _set(p, "viewport", (float(W), float(H)))
            _set(self.p_hull, "color", outline)
            # linegeo's hull is already inside out (reversed winding): culling
            # its back faces is culling the front faces of the outward shell,
            # so only the shell's far side, the rim around the model, shows
            ctx.enable(ctx.CULL_FACE)
            ctx.front_face = "ccw"
            ctx.cull_face = "back"
            vao.render()
            ctx.disable(ctx.CULL_FACE)

        ctx.disable(ctx.DEPTH_TEST)
        if edges is not None:
            p = self.p_composite
            edges.edges.use(0)
            _set(p, "edge_tex", 0)
            _set(p, "origin", (vp[0], vp[1]))
            w = int(settings.screen_width)
            _set(p, "lo", -((w - 1) // 2))
            _set(p, "hi", w // 2)
            _set(p, "color", outline)
            self._full[p].render(vertices=3)

        posed = None if pose is None else scene.model_at(pose)
        if "lines" in outlines and posed is not None and not settings.animation_paused:
            # a playing animation: the live lines of the frame's pose
            self._draw_live(camera, settings, settings.line_kinds, light, view, proj, (W, H), model=posed)
        elif "lines" in outlines:
            # at rest (a paused pose too): linegeo.draw of the mesh shown
            drawing, exact = lines, exact_kinds(settings.line_kinds)
            if isinstance(lines, str):
                self.lines.configure(exact, settings.crease_angle, posed if posed is not None else scene.model)
                drawing = None if lines == "live" or not exact else (
                    self.lines.compute(camera) if lines == "sync" else self.lines.get(camera))
            # while the exact drawing is not there (the camera moves), the live
            # lines; the light's lines follow the light, live always
            live = tuple(k for k in settings.line_kinds if drawing is None or k in LIGHT_KINDS)
            if live:
                self._draw_live(camera, settings, live, light, view, proj, (W, H), model=posed)
            if drawing is not None:
                self._draw_lines(drawing, settings, (W, H))

        if settings.show_light:
            ctx.enable(ctx.DEPTH_TEST)
            p = self.p_solid
            _matrix(p, "view", view)
            _matrix(p, "projection", proj)
            _set(p, "offset", tuple(map(float, light)))
            _set(p, "scale", float(settings.light_size * scene.radius))
            _set(p, "color", (*settings.light_color, 1.0))
            self._cube.render()
            ctx.disable(ctx.DEPTH_TEST)

        if text:
            self.draw_text(text, (vp[0] + 6, vp[1] + H - 6))
        ctx.scissor = None

    def _draw_live(self, camera, settings, kinds, light, view, proj, size, model=None):
        """The live lines (``LiveLines``) of ``kinds`` (of ``model``: a posed
        one; default the scene's), depth-tested against the model drawn in
        this frame."""
        live = self.live
        if model is not None and model is not self.scene.model:
            if self._posed_live is None or self._posed_live.model is not model:
                self._posed_live = LiveLines(model, kinds, settings.crease_angle)
            live = self._posed_live
        live.configure(kinds, settings.crease_angle)
        rec = live.records(camera, light)
        if not len(rec):
            return
        data = rec.tobytes()
        if self._live_buf is None or self._live_buf.size < len(data):
            if self._live_buf is not None:
                self._live_vao.release()
                self._live_buf.release()
            self._live_buf = self.ctx.buffer(reserve=max(2 * len(data), 1 << 16), dynamic=True)
            self._live_vao = self.ctx.vertex_array(self.p_live, [
                (self._quad, "2f", "in_corner"), (self._live_buf, "3f 3f 1i/i", "in_a", "in_b", "in_kind")])
        self._live_buf.write(data)
        ctx, p = self.ctx, self.p_live
        _matrix(p, "view", view)
        _matrix(p, "projection", proj)
        _set(p, "viewport", (float(size[0]), float(size[1])))
        _set(p, "width", float(settings.line_width))
        _set(p, "pull", LIVE_PULL * float(self.scene.model.scale))
        self._line_colours(p, settings)
        ctx.enable(ctx.DEPTH_TEST | ctx.BLEND)
        ctx.blend_func = ctx.SRC_ALPHA, ctx.ONE_MINUS_SRC_ALPHA
        ctx.depth_func = "<="
        self._live_vao.render(mode=ctx.TRIANGLE_STRIP, vertices=4, instances=len(rec))
        ctx.depth_func = "<"
        ctx.disable(ctx.DEPTH_TEST | ctx.BLEND)

    def _line_colours(self, p, settings):
        """The lines' colour uniforms: the outline colour, or the SVG's per kind."""
        kinds = np.zeros((16, 3))  # (the shader's kind_colors[16])
        kinds[:] = settings.outline_color
        for k in Kind:
            kinds[int(k)] = _hex(DEFAULT_STYLE.get(k.label, OTHER_KIND_STYLE)["stroke"])
        _set(p, "color", (*settings.outline_color, 1.0))
        _set(p, "by_kind", bool(settings.color_lines_by_kind))
        _set(p, "kind_colors", kinds)

    def _draw_lines(self, drawing, settings, size):
        hidden = settings.hidden == "dashed"
        vao, n = self._segments(drawing, hidden)
        if not n:
            return
        ctx, p = self.ctx, self.p_lines
        style = DEFAULT_STYLE
        dash, gap = (float(x) for x in style["hidden"]["dash"].split())
        _set(p, "viewport", (float(size[0]), float(size[1])))
        _set(p, "width", float(settings.line_width))
        _set(p, "hidden_scale", float(style["hidden"]["width_scale"]))
        self._line_colours(p, settings)
        _set(p, "dash", dash)
        _set(p, "gap", gap)
        _set(p, "hidden_opacity", float(style["hidden"]["opacity"]))
        ctx.enable(ctx.BLEND)
        ctx.blend_func = ctx.SRC_ALPHA, ctx.ONE_MINUS_SRC_ALPHA
        vao.render(mode=ctx.TRIANGLE_STRIP, vertices=4, instances=n)
        ctx.disable(ctx.BLEND)

    def draw_text(self, lines, top_left, size=12):
        """Draw ``lines`` of text with its top-left corner at ``top_left``
        (GL pixels) into the bound framebuffer."""
        from .overlay import text_image

        key = (tuple(lines), size)
        tex = self._texts.get(key)
        if tex is None:
            if len(self._texts) > 32:
                for old in self._texts.values():
                    old.release()
                self._texts.clear()
            img = text_image(lines, size)
            tex = self.ctx.texture((img.shape[1], img.shape[0]), 4, data=img.tobytes())
            tex.filter = (self.ctx.NEAREST, self.ctx.NEAREST)
            self._texts[key] = tex
        ctx, p = self.ctx, self.p_overlay
        tex.use(0)
        _set(p, "text", 0)
        _set(p, "origin", (int(top_left[0]), int(top_left[1])))
        ctx.enable(ctx.BLEND)
        ctx.blend_func = ctx.SRC_ALPHA, ctx.ONE_MINUS_SRC_ALPHA
        self._full[p].render(vertices=3)
        ctx.disable(ctx.BLEND)

    def render_split(self, camera: Camera, settings: Settings, fbo, lines="sync", labels=True):
        """The outline methods side by side: 2 x 2 panels of ``camera``'s view
        at half size (shading only, inverted hull, object-space lines,
        screen-space), one frame."""
        W, H = camera.size
        pw, ph = max(W // 2, 1), max(H // 2, 1)
        cam = panel_camera(camera, (pw, ph))
        fbo.use()
        self.ctx.scissor = None
        fbo.clear(0.55, 0.55, 0.55, 1.0, depth=1.0, viewport=(0, 0, W, H))
        for i, (name, methods) in enumerate(PANELS):  # four panels
            col, row = i % 2, i // 2
            s = dataclasses.replace(settings, outlines=methods)
            self.render(cam, s, fbo, origin=(col * pw, H - (row + 1) * ph), lines=lines,
                        text=[name] if labels else None)
        # thin separators between the panels
        fbo.clear(0.55, 0.55, 0.55, 1.0, depth=1.0, viewport=(pw - 1, 0, 2, H))
        fbo.clear(0.55, 0.55, 0.55, 1.0, depth=1.0, viewport=(0, H - ph - 1, W, 2))
        self.ctx.scissor = None

    def release(self):
        """Free every GPU object this renderer made."""
        for t in self._targets.values():
            t.release()
        for t in self._texts.values():
            t.release()
        groups = [self._mesh or (), self._hull or (), self._objects, list(self._full.values()), [self._cube]]
        for g in groups:
            for o in g:
                o.release()
        for o in (self._materials, self._label_tex, self._seg_vao, self._seg_buf, self._live_vao, self._live_buf,
                  *(self._textures or ())):
            if o is not None:
                o.release()
        for p in (self.p_shade, self.p_hull, self.p_solid, self.p_lines, self.p_live, self.p_capture, self.p_gbuffer, self.p_clear, self.p_max,
                  self.p_edges, self.p_composite, self.p_overlay):
            p.release()
