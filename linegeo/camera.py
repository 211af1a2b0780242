"""``Camera``: a pinhole or orthographic camera with Blender's pixel convention.

Camera coordinates: x to the right, y up, z forward from the eye.  Pixels:
``px = W/2 + (x/z) f`` and ``py = H/2 - (y/z) f`` with
``f = H / (2 tan(fov/2))``; origin at the top-left, y down.  For an
orthographic camera of view height ``h``: ``px = W/2 + x H/h``,
``py = H/2 - y H/h``.  Drawings in this frame lie over Blender's renders of
the same camera pixel for pixel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _kernels
from .axes import AxisError, front, up_frame
from .axes import up_vector as axis_vector
from .errors import CameraError


def _vec3(value, name) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise CameraError(f"{name} must be three numbers, got {value!r}") from None
    if v.shape != (3,):
        raise CameraError(f"{name} must be three numbers, got {value!r}")
    if not np.all(np.isfinite(v)):
        raise CameraError(f"{name} must be finite, got {value!r}")
    return v


def _size(size) -> tuple[int, int]:
    try:
        w, h = (int(round(float(s))) for s in size)
    except (TypeError, ValueError):
        raise CameraError(f"size must be (width, height) in pixels, got {size!r}") from None
    if w <= 0 or h <= 0 or w > 1 << 16 or h > 1 << 16:
        raise CameraError(f"size must be positive pixels (at most 65536), got {size!r}")
    return w, h


def _points(points) -> np.ndarray:
    """The finite points a camera frames or aims at; none is an error."""
    if points is None:
        raise CameraError("without an eye (or a target) the camera needs the mesh's points to frame or aim at")
    try:
        P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    except (TypeError, ValueError):
        raise CameraError(f"points must be an (N, 3) array of numbers, got a {type(points).__name__}") from None
    if len(P) == 0 or not np.all(np.isfinite(P)):
        raise CameraError("cannot frame an empty or non-finite set of points")
    return P


#: ``Camera.frame``'s default direction, in Blender's frame (+Z up, front -Y):
#: a three-quarter view from the front right, above
THREE_QUARTER = (0.8, -1.6, 0.6)


def _subject(points, up, need=True):
    """The points a camera frames and its up: a ``Model`` gives its
    vertices and, unless ``up`` is given, its up axis."""
    if hasattr(points, "vertices") and hasattr(points, "up"):
        up = points.up if up is None else up
        points = points.vertices
    up = _up((0.0, 0.0, 1.0) if up is None else up)
    if points is None and not need:
        return None, up
    return _points(points), up


def _up(value):
    """An up given as three numbers or an axis name (``"y"``, ``"-z"``);
    its length is kept (``look_at`` only needs its direction)."""
    if isinstance(value, str):
        try:
            return axis_vector(value)
        except AxisError as exc:
            raise CameraError(str(exc)) from None
    return _vec3(value, "up")


def clear_up(up, forward):
    """``up``, or the back of its frame (``-axes.front``) where ``up`` lies
    along ``forward``: the default up of a camera looking straight down (or
    up) a model's up axis, as a top view's image up is the model's back."""
    n = float(np.linalg.norm(forward))
    if n > 0 and abs(float(up @ forward)) > (1 - 1e-9) * n * float(np.linalg.norm(up)):
        return -front(up)
    return up


@dataclass(frozen=True, eq=False)
class Camera:
    """A look-at camera.

    Attributes
    ----------
    eye : (3,) float64
    rotation : (3, 3) float64
        Rows are the camera's right, up and forward axes in world space.
    fov : float or None
        Vertical field of view in degrees (perspective), else None.
    ortho_height : float or None
        View height in world units (orthographic), else None.
    width, height : int
        Image size in pixels.
    """

    eye: np.ndarray
    rotation: np.ndarray
    fov: float | None
    ortho_height: float | None
    width: int
    height: int

    # -- construction -------------------------------------------------------
    @staticmethod
    def _frame(eye, target, up):
        eye, target, up = _vec3(eye, "eye"), _vec3(target, "target"), _up(up)
        forward = target - eye
        with np.errstate(over="ignore"):
            dist = float(np.linalg.norm(forward))
            reach = float(np.linalg.norm(eye))
        if not (np.isfinite(dist) and np.isfinite(reach)):
            raise CameraError("eye and target are too far apart to compute with (their distance overflows)")
        if dist <= 1e-12 * max(1.0, reach):
            raise CameraError("eye and target are the same point: the view direction is undefined")
        forward /= dist
        if np.linalg.norm(up) == 0:
            raise CameraError("up must not be the zero vector")
        right = np.cross(forward, up)
        rn = float(np.linalg.norm(right))
        if rn <= 1e-9 * float(np.linalg.norm(up)):
            raise CameraError("up is parallel to the view direction; pick another up vector")
        right /= rn
        true_up = np.cross(right, forward)
        return eye, np.stack([right, true_up, forward])

    @classmethod
    def look_at(cls, eye, target, up=(0, 0, 1), fov=45.0, size=(800, 600)) -> "Camera":
        """A perspective camera at ``eye`` looking at ``target``.

        ``fov`` is the vertical field of view in degrees, ``size`` is
        ``(width, height)`` in pixels.
        """
        eye, R = cls._frame(eye, target, up)
        try:
            fov = float(fov)
        except (TypeError, ValueError):
            raise CameraError(f"fov must be a number of degrees, got {fov!r}") from None
        if not (math.isfinite(fov) and 0.0 < fov < 180.0):
            raise CameraError(f"fov must be between 0 and 180 degrees (exclusive), got {fov!r}")
        w, h = _size(size)
        return cls(eye, R, fov, None, w, h)

    @classmethod
    def ortho(cls, eye, target, up=(0, 0, 1), height=2.0, size=(800, 600)) -> "Camera":
        """An orthographic camera whose view is ``height`` world units tall."""
        eye, R = cls._frame(eye, target, up)
        try:
            height = float(height)
        except (TypeError, ValueError):
            raise CameraError(f"ortho height must be a number, got {height!r}") from None
        if not (math.isfinite(height) and height > 0):
            raise CameraError(f"ortho height must be positive and finite, got {height!r}")
        w, h = _size(size)
        return cls(eye, R, None, height, w, h)

    @classmethod
    def from_matrices(cls, view, projection, size) -> "Camera":
        """A camera from OpenGL 4x4 view and projection matrices.

        The view matrix maps world to eye space (looking down -z, y up); the
        projection is a symmetric perspective or orthographic frustum with
        square pixels for ``size``.
        """
        try:
            V = np.asarray(view, dtype=np.float64).reshape(4, 4)
            P = np.asarray(projection, dtype=np.float64).reshape(4, 4)
        except (TypeError, ValueError):
            raise CameraError("view and projection must be 4x4 matrices") from None
        if not (np.all(np.isfinite(V)) and np.all(np.isfinite(P))):
            raise CameraError("view and projection matrices must be finite")
        w, h = _size(size)
        A = V[:3, :3]
        if not np.allclose(A @ A.T, np.eye(3), atol=1e-6) or np.linalg.det(A) < 0:
            raise CameraError("the view matrix must be a rigid motion (rotation and translation)")
        R = A.copy()
        R[2] = -R[2]  # OpenGL looks down -z; ours looks down +z
        eye = -A.T @ V[:3, 3]
        if abs(P[0, 2]) > 1e-9 or abs(P[1, 2]) > 1e-9:
            raise CameraError("off-centre projections are not supported")
        if P[1, 1] <= 0 or P[0, 0] <= 0:
            raise CameraError("the projection matrix has a non-positive focal scale")
        if not math.isclose(P[0, 0] * w, P[1, 1] * h, rel_tol=1e-6):
            raise CameraError("the projection's aspect ratio does not match the image size (pixels must be square)")
        if abs(P[3, 2] + 1) < 1e-9 and abs(P[3, 3]) < 1e-9:
            fov = math.degrees(2 * math.atan(1.0 / P[1, 1]))
            return cls(eye, R, fov, None, w, h)
        if abs(P[3, 2]) < 1e-9 and abs(P[3, 3] - 1) < 1e-9:
            return cls(eye, R, None, 2.0 / P[1, 1], w, h)
        raise CameraError("the projection matrix is neither perspective nor orthographic")

    @classmethod
    def frame(cls, points, direction=None, up=None, fov=35.0, size=(800, 600), ortho=False,
              margin=1.08) -> "Camera":
        """A camera that frames the bounding sphere of ``points``, looking at
        its centre from ``direction``.

        Parameters
        ----------
        points : (N, 3) array_like or Model
            A model brings its up axis (``Model.up``) as the default ``up``.
        direction : three numbers, optional
            From the centre towards the eye, in world coordinates.  Default:
            the three-quarter view from the front right, above, expressed
            in the frame of ``up`` (``axes.up_frame``): ``(0.8, -1.6, 0.6)``
            for +Z up, where the front is -Y (Blender's), and
            ``(0.8, 0.6, 1.6)`` for +Y up, where it is +Z (glTF's).
        up : axis name or three numbers, optional
            Default: the model's up, else +Z.
        """
        P, up = _subject(points, up)
        centre = 0.5 * (P.min(axis=0) + P.max(axis=0))
        radius = float(np.linalg.norm(P - centre, axis=1).max()) or 1.0
        d = up_frame(up) @ np.array(THREE_QUARTER) if direction is None else _vec3(direction, "direction")
        if np.linalg.norm(d) == 0:
            raise CameraError("direction must not be the zero vector")
        d = d / np.linalg.norm(d)
        w, h = _size(size)
        if ortho:
            return cls.ortho(centre + 4 * radius * d, centre, up, 2 * radius * margin * max(1.0, h / w), (w, h))
        # checks fov and up before they are used (at the origin: one unit
        # from a far centre, 1e16 out, is lost to rounding)
        cls.look_at(d, np.zeros(3), up, fov, (w, h))
        half = math.radians(float(fov)) / 2
        half_min = min(half, math.atan(math.tan(half) * w / h))  # the narrower of the two fields
        dist = radius * margin / math.sin(half_min)
        return cls.look_at(centre + dist * d, centre, up, fov, (w, h))

    @classmethod
    def from_options(cls, points=None, eye=None, target=None, up=None, fov=None, ortho=None,
                     size=(800, 600)) -> "Camera":
        """The camera of the command-line options ``--eye``, ``--target``,
        ``--up``, ``--fov``, ``--ortho`` and ``--size``, as ``linegeo draw``,
        ``linegeo compare`` and ``linegeo-view`` build it (None: not given).

        Parameters
        ----------
        points : (N, 3) array_like or Model, optional
            The mesh's vertices, or the model.  Without ``eye`` the camera
            frames them as ``Camera.frame`` does (its default direction);
            without ``target`` it looks at the centre of their bounding box.
            Needed only then.
        eye, target : three numbers, optional
        up : axis name or three numbers, optional
            Defaults to the model's up (``Model.up``), else (0, 0, 1).
        fov : float, optional
            Vertical field of view in degrees (default 35).
        ortho : float, optional
            An orthographic camera whose view is ``ortho`` world units tall;
            without ``eye`` it looks from where the framing camera would.
        size : (int, int)
            Image size in pixels.

        Returns
        -------
        Camera

        Raises
        ------
        CameraError
            ``fov`` with ``ortho``, ``target`` without ``eye`` (the messages
            name the options, as the commands print them), no ``points``
            where they are needed, or a value ``look_at``, ``ortho`` or
            ``frame`` rejects.
        """
        if fov is not None and ortho is not None:
            raise CameraError("--fov and --ortho exclude each other")
        given_up = up
        points, up = _subject(points, up, need=False)
        lens = 35.0 if fov is None else fov
        if eye is None:
            if target is not None:
                raise CameraError("--target needs --eye (without --eye the view frames the whole mesh)")
            cam = cls.frame(_points(points), size=size, fov=lens, ortho=ortho is not None, up=up)
            if ortho is None:
                return cam
            # the framing camera's place and axes, ``ortho`` units tall
            return cls.ortho(cam.eye, cam.eye + cam.forward, cam.rotation[1], ortho, size)
        if target is None:
            lo, hi, _ = _kernels.bounds(_points(points))
            target = 0.5 * (lo + hi)
        if given_up is None:  # looking along the model's up: the image's up is its back, as in a top view
            up = clear_up(up, _vec3(target, "target") - _vec3(eye, "eye"))
        if ortho is not None:
            return cls.ortho(eye, target, up, ortho, size)
        return cls.look_at(eye, target, up, lens, size)

    # -- properties ---------------------------------------------------------
    @property
    def perspective(self) -> bool:
        return self.fov is not None

    @property
    def forward(self) -> np.ndarray:
        return self.rotation[2]

    @property
    def size(self) -> tuple[int, int]:
        return self.width, self.height

    @property
    def focal(self) -> float:
        """Pixels per unit of x/z (perspective) or per world unit (ortho)."""
        if self.perspective:
            return self.height / (2.0 * math.tan(math.radians(self.fov) / 2.0))
        return self.height / self.ortho_height

    # -- mapping ------------------------------------------------------------
    def to_camera(self, points) -> np.ndarray:
        """World points ``(N, 3)`` to camera coordinates (x right, y up, z forward)."""
        P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return (P - self.eye) @ self.rotation.T

    @property
    def pinhole(self) -> tuple:
        """The camera as the C kernels take it (``_ext/pinhole.h``): the
        rotation's rows and the eye, ``(12,) float64``, then width, height,
        focal and whether it is perspective."""
        M = np.concatenate([np.asarray(self.rotation, np.float64).reshape(9), np.asarray(self.eye, np.float64)])
        return M, float(self.width), float(self.height), float(self.focal), bool(self.perspective)

    def project(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Pixel positions ``(N, 2)`` and depths ``(N,)`` (camera z) of points.

        Points at or behind the eye (z <= 0, perspective) get NaN pixels.
        """
        # One C pass (``_kernels.project``) for the camera transform and the
        # pinhole: a drawing projects millions of points per view.
        return _kernels.project(points, self)

    def rays(self, pixels) -> tuple[np.ndarray, np.ndarray]:
        """The rays through pixel positions ``(N, 2)``: origins (the eye,
        or the point on the eye's plane) and unit directions, ``(N, 3)``
        each; ``project`` takes any point on a ray back to its pixel."""
        px = np.asarray(pixels, np.float64).reshape(-1, 2)
        x = (px[:, 0] - 0.5 * self.width) / self.focal
        y = (0.5 * self.height - px[:, 1]) / self.focal
        right, up, forward = self.rotation
        if self.perspective:
            d = x[:, None] * right + y[:, None] * up + forward
            d /= np.linalg.norm(d, axis=1, keepdims=True)
            return np.broadcast_to(self.eye, d.shape).copy(), d
        o = self.eye + x[:, None] * right + y[:, None] * up
        return o, np.broadcast_to(forward, o.shape).copy()

    def view_vectors(self, points) -> np.ndarray:
        """Unit directions from points ``(N, 3)`` to the eye (for an
        orthographic camera, minus the view direction everywhere)."""
        P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if not self.perspective:
            return np.broadcast_to(-self.forward, P.shape).copy()
        d = self.eye - P
        n = np.linalg.norm(d, axis=1, keepdims=True)
        return np.divide(d, n, out=np.zeros_like(d), where=n > 0)

    # -- OpenGL -------------------------------------------------------------
    def view_matrix(self) -> np.ndarray:
        """The OpenGL view matrix (world to eye space, looking down -z)."""
        A = self.rotation.copy()
        A[2] = -A[2]
        M = np.eye(4)
        M[:3, :3] = A
        M[:3, 3] = -A @ self.eye
        return M

    def projection_matrix(self, near=None, far=None, scale=1.0) -> np.ndarray:
        """The OpenGL projection matrix; ``near``/``far`` default to a range
        that holds a scene of size ``scale`` around the target."""
        w, h = self.width, self.height
        near = 1e-3 * scale if near is None else float(near)
        far = 1e3 * scale if far is None else float(far)
        P = np.zeros((4, 4))
        if self.perspective:
            t = 1.0 / math.tan(math.radians(self.fov) / 2.0)
            P[0, 0], P[1, 1] = t * h / w, t
            P[2, 2] = (far + near) / (near - far)
            P[2, 3] = 2 * far * near / (near - far)
            P[3, 2] = -1.0
        else:
            P[0, 0], P[1, 1] = 2.0 / self.ortho_height * h / w, 2.0 / self.ortho_height
            P[2, 2] = -2.0 / (far - near)
            P[2, 3] = -(far + near) / (far - near)
            P[3, 3] = 1.0
        return P

    def describe(self) -> dict:
        """The camera as plain values (for JSON and SVG metadata)."""
        return {
            "eye": self.eye.tolist(),
            "forward": self.forward.tolist(),
            "up": self.rotation[1].tolist(),
            "fov": self.fov,
            "ortho_height": self.ortho_height,
            "size": [self.width, self.height],
        }
