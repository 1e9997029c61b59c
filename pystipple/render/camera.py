"""A VTK-style camera whose matrices are computed in float64 on the CPU."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from ..errors import InputError


Vec3 = tuple[float, float, float]

# Named views: direction of projection and view-up in the patient frame LPS (x = left,
# y = posterior, z = superior), radiological: anterior has the patient's right on the
# image's left, left has anterior on the image's left, inferior (the axial view from the
# feet) has anterior up and the patient's right on the image's left, superior (from
# above) anterior up and the patient's right on the image's right.
VIEWS: dict[str, tuple[Vec3, Vec3]] = {
    "anterior": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "posterior": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    "right": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "left": ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "superior": ((0.0, 0.0, -1.0), (0.0, -1.0, 0.0)),
    "inferior": ((0.0, 0.0, 1.0), (0.0, -1.0, 0.0)),
}
DEFAULT_VIEW = "anterior"  # scenes, starter scenes and (documented) bare meshes


def _unit(v: npt.ArrayLike) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """np.cross of two 3-vectors, the same products and differences without its per-call set-up."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


# The eight corners of a bounds array: b[_CORNER_ROWS, _AXES] (x slowest, z fastest).
_CORNER_ROWS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)])
_AXES = np.arange(3)


def box_corners(bounds: npt.ArrayLike) -> np.ndarray:
    """(8, 3) corners of ``bounds`` ((2, 3): low and high corner)."""
    return np.asarray(bounds, dtype=np.float64)[_CORNER_ROWS, _AXES]


def rotation(axis: npt.ArrayLike, degrees: float) -> np.ndarray:
    """3x3 rotation about ``axis`` (Rodrigues)."""
    a = _unit(axis)
    t = math.radians(degrees)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * (k @ k)


class Camera:
    """A camera: position, focal point and view-up, perspective or orthographic.

    Parameters
    ----------
    position : array-like of 3 float, optional
        Where the eye is, in world units (mm for medical data).
    focal_point : array-like of 3 float, optional
        The point looked at, in world units.
    view_up : array-like of 3 float, optional
        The direction that is up in the picture (made orthogonal to the view direction).
    view_angle : float, optional
        The vertical field of view in degrees, in (0, 180); default 30.
    orthographic : bool, optional
        Parallel projection instead of perspective.

    Examples
    --------
    >>> import pystipple as ps
    >>> camera = ps.Camera(position=(0.0, 0.0, 100.0), focal_point=(0.0, 0.0, 0.0))
    >>> camera.distance
    100.0
    >>> camera.azimuth(90.0).position.round(6).tolist()  # turned about view-up, in degrees
    [100.0, 0.0, 0.0]
    """

    def __init__(self, position: npt.ArrayLike = (0.0, 0.0, 1.0),
                 focal_point: npt.ArrayLike = (0.0, 0.0, 0.0),
                 view_up: npt.ArrayLike = (0.0, 1.0, 0.0), view_angle: float = 30.0,
                 orthographic: bool = False) -> None:
        self.position = np.asarray(position, dtype=np.float64)
        self.focal_point = np.asarray(focal_point, dtype=np.float64)
        self.view_up = _unit(view_up)
        if not 0.0 < view_angle < 180.0:
            raise InputError(f"must lie in (0, 180) degrees, got {view_angle}", "camera", "view_angle")
        self.view_angle = float(view_angle)
        self.orthographic = bool(orthographic)
        self.parallel_scale = 1.0
        self.near, self.far = 0.01, 1000.0
        self._orthogonalize_view_up()

    # -- orientation -------------------------------------------------------
    @property
    def direction_of_projection(self) -> np.ndarray:
        return _unit(self.focal_point - self.position)

    @property
    def distance(self) -> float:
        return float(np.linalg.norm(self.focal_point - self.position))

    def _orthogonalize_view_up(self) -> None:
        d = self.direction_of_projection
        up = self.view_up - d * float(self.view_up @ d)
        if np.linalg.norm(up) < 1e-9:  # looking along view-up: pick any perpendicular
            up = np.cross(d, [1.0, 0.0, 0.0] if abs(d[0]) < 0.9 else [0.0, 1.0, 0.0])
        self.view_up = _unit(up)

    def azimuth(self, degrees: float) -> Camera:
        """Rotate the position about the view-up vector through the focal point."""
        r = rotation(self.view_up, degrees)
        self.position = self.focal_point + r @ (self.position - self.focal_point)
        return self

    def elevation(self, degrees: float) -> Camera:
        """Rotate the position about the camera's right axis through the focal point."""
        right = np.cross(self.direction_of_projection, self.view_up)
        r = rotation(right, -degrees)
        self.position = self.focal_point + r @ (self.position - self.focal_point)
        self.view_up = r @ self.view_up
        self._orthogonalize_view_up()
        return self

    def look_from(self, view: str = DEFAULT_VIEW) -> Camera:
        """Point the camera along a named view of ``VIEWS`` (the focal point and distance
        kept); ``reset(bounds)`` afterwards fits a scene in view from there."""
        if view not in VIEWS:
            raise InputError(f"unknown view {view!r}; use one of {', '.join(VIEWS)}", "camera",
                             "view")
        direction, up = VIEWS[view]
        distance = self.distance if self.distance > 0.0 else 1.0
        self.position = self.focal_point - distance * np.asarray(direction, dtype=np.float64)
        self.view_up = np.asarray(up, dtype=np.float64)
        self._orthogonalize_view_up()
        return self

    def fit_zoom(self, bounds: npt.ArrayLike, aspect: float = 1.0,
                 margin: float = 0.04) -> float:
        """The ``zoom`` factor after which the corners of ``bounds`` fill the view from
        where the camera is, ``margin`` (a share of the half-height) left free: the box,
        not its bounding sphere (what ``reset`` fits), fills the frame.  ``aspect`` is
        width / height."""
        if not (math.isfinite(aspect) and aspect > 0.0):
            raise InputError(f"must be a positive number, got {aspect}", "camera", "aspect")
        if not 0.0 <= margin < 1.0:
            raise InputError(f"must lie in [0, 1), got {margin}", "camera", "margin")
        f = self.direction_of_projection
        s = _unit(_cross(f, self.view_up))
        u = _cross(s, f)
        rel = box_corners(bounds) - (self.position if not self.orthographic else self.focal_point)
        x, y = np.abs(rel @ s) / aspect, np.abs(rel @ u)
        if self.orthographic:
            needed = float(max(x.max(), y.max()))
            current = self.parallel_scale
        else:
            depth = rel @ f
            if np.any(depth <= 0.0):
                return 1.0  # the camera is inside the box: no zoom fits it
            needed = float(max((x / depth).max(), (y / depth).max()))
            current = math.tan(math.radians(self.view_angle) / 2.0)
        if needed <= 0.0:
            return 1.0
        return current * (1.0 - margin) / needed

    def zoom(self, factor: float) -> Camera:
        """Magnify by ``factor`` (narrower view angle, or smaller parallel scale)."""
        if not (math.isfinite(factor) and factor > 0.0):
            raise InputError(f"must be a positive number, got {factor}", "camera", "zoom")
        if self.orthographic:
            self.parallel_scale /= factor
        else:
            half = math.radians(self.view_angle) / 2.0
            self.view_angle = math.degrees(2.0 * math.atan(math.tan(half) / factor))
        return self

    def dolly(self, factor: float) -> Camera:
        """Move towards the focal point by ``factor`` (> 1 moves closer)."""
        if not (math.isfinite(factor) and factor > 0.0):
            raise InputError(f"must be a positive number, got {factor}", "camera", "dolly")
        self.position = self.focal_point - (self.focal_point - self.position) / factor
        return self

    def reset(self, bounds: npt.ArrayLike) -> Camera:
        """Look at the centre of ``bounds`` from the current direction, fitting it in view."""
        b = np.asarray(bounds, dtype=np.float64)
        center = 0.5 * (b[0] + b[1])
        radius = max(0.5 * float(np.linalg.norm(b[1] - b[0])), 1e-12)
        d = self.direction_of_projection
        dist = radius / math.sin(math.radians(self.view_angle) / 2.0)
        self.focal_point = center
        self.position = center - d * dist
        self.parallel_scale = radius
        self.reset_clipping_range(b)
        return self

    def reset_clipping_range(self, bounds: npt.ArrayLike) -> Camera:
        """Near and far planes that enclose ``bounds`` (near kept positive)."""
        b = np.asarray(bounds, dtype=np.float64)
        corners = box_corners(b)
        depth = (corners - self.position) @ self.direction_of_projection
        span = max(float(depth.max() - depth.min()), float(np.linalg.norm(b[1] - b[0])), 1e-12)
        far = float(depth.max()) + 0.01 * span
        near = float(depth.min()) - 0.01 * span
        # Inside the box (or very close): near must stay positive; keep depth precision sane.
        near = max(near, far * 1e-4, 1e-12)
        self.near, self.far = near, max(far, near * 2.0)
        return self

    # -- matrices ----------------------------------------------------------
    def view_matrix(self) -> np.ndarray:
        f = self.direction_of_projection
        s = _unit(_cross(f, self.view_up))
        u = _cross(s, f)
        m = np.eye(4)
        m[0, :3], m[1, :3], m[2, :3] = s, u, -f
        m[:3, 3] = -m[:3, :3] @ self.position
        return m

    def projection_matrix(self, aspect: float) -> np.ndarray:
        n, f = self.near, self.far
        m = np.zeros((4, 4))
        if self.orthographic:
            top = self.parallel_scale
            right = top * aspect
            m[0, 0], m[1, 1] = 1.0 / right, 1.0 / top
            m[2, 2], m[2, 3], m[3, 3] = -2.0 / (f - n), -(f + n) / (f - n), 1.0
        else:
            t = 1.0 / math.tan(math.radians(self.view_angle) / 2.0)
            m[0, 0], m[1, 1] = t / aspect, t
            m[2, 2], m[2, 3] = -(f + n) / (f - n), -2.0 * f * n / (f - n)
            m[3, 2] = -1.0
        return m

    def world_per_pixel(self, point: npt.ArrayLike, viewport_height: float) -> float:
        """Object-space length that one pixel spans at ``point`` (inverse mapping).

        A point behind the camera or nearer than the near plane is taken at
        the near plane, so the result stays finite and positive.
        """
        if self.orthographic:
            return 2.0 * self.parallel_scale / viewport_height
        depth = float((np.asarray(point, dtype=np.float64) - self.position) @ self.direction_of_projection)
        depth = max(depth, self.near) if math.isfinite(depth) else self.near
        return 2.0 * depth * math.tan(math.radians(self.view_angle) / 2.0) / viewport_height
