"""The viewer's camera: a turntable about the scene's centre, held as a scene file's camera keys.

Dragging changes ``azimuth`` (about the base view's up, the image's vertical)
and ``elevation`` (clamped to the poles, so the image never rolls); the wheel
changes ``zoom``; panning shifts the view along the image's right and up.
The Camera is always made from the ``[camera]`` table a saved scene would
hold, through the loader and ``scene.to_renderer.place_camera``, so that a
saved view loads to the very same numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from ..render.camera import Camera
from ..scene.loader import camera_settings
from ..scene.model import VIEWS, CameraSettings
from ..scene.to_renderer import place_camera

DEGREES_PER_PIXEL = 0.4
ZOOM_RANGE = (0.05, 100.0)   # the scene loader takes zoom in (0, 100]
WHEEL_PIXELS_PER_OCTAVE = 400.0  # wheel delta that halves or doubles the zoom


def _vector(value, size, name):
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        out = ()
    if len(out) != size or not all(math.isfinite(v) for v in out):
        raise InputError(f"expected {size} finite numbers, got {value!r}", "view camera", name)
    return out


def wrap_degrees(angle):
    """``angle`` in [-180, 180)."""
    return (float(angle) + 180.0) % 360.0 - 180.0


@dataclass(frozen=True)
class OrbitCamera:
    """The base view (``direction``, ``view_up``), turned by ``azimuth`` and ``elevation``
    (degrees), magnified by ``zoom``, shifted by ``pan``; ``fit`` is the box fitted in view."""

    direction: tuple
    view_up: tuple
    fit: tuple
    azimuth: float = 0.0
    elevation: float = 0.0
    zoom: float = 1.0
    pan: tuple = (0.0, 0.0)
    view_angle: float = 30.0
    orthographic: bool = False

    def __post_init__(self):
        object.__setattr__(self, "direction", _vector(self.direction, 3, "direction"))
        object.__setattr__(self, "view_up", _vector(self.view_up, 3, "view_up"))
        object.__setattr__(self, "pan", _vector(self.pan, 2, "pan"))
        fit = tuple(_vector(corner, 3, "fit") for corner in self.fit)
        if len(fit) != 2:
            raise InputError(f"expected two corners, got {self.fit!r}", "view camera", "fit")
        object.__setattr__(self, "fit", fit)
        for name in ("azimuth", "elevation", "zoom", "view_angle"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise InputError(f"expected a finite number, got {value!r}", "view camera", name)
            object.__setattr__(self, name, float(value))
        self.settings()  # the loader's own checks (ranges, view-up not along the direction)

    @classmethod
    def from_settings(cls, settings: CameraSettings, fit) -> OrbitCamera:
        """The turntable of a scene's camera, fitted to ``settings.fit`` or ``fit``."""
        box = settings.fit if settings.fit is not None else fit
        return cls(direction=settings.direction, view_up=settings.view_up,
                   fit=tuple(tuple(float(v) for v in corner) for corner in box),
                   azimuth=settings.azimuth, elevation=settings.elevation, zoom=settings.zoom,
                   pan=settings.pan, view_angle=settings.view_angle,
                   orthographic=settings.orthographic)

    # -- what a scene file holds -----------------------------------------------------
    def table(self) -> dict:
        """The ``[camera]`` table of a scene file (plain floats: TOML keeps them exactly)."""
        return {"direction": list(self.direction), "view_up": list(self.view_up),
                "azimuth": self.azimuth, "elevation": self.elevation, "zoom": self.zoom,
                "view_angle": self.view_angle, "orthographic": self.orthographic,
                "pan": list(self.pan), "fit": [list(c) for c in self.fit]}

    def settings(self) -> CameraSettings:
        return camera_settings(self.table(), "view camera")

    def camera(self) -> Camera:
        """The Camera a scene with ``table()`` gets (``scene_to_renderer``)."""
        return place_camera(Camera(), self.settings(), np.asarray(self.fit, dtype=np.float64))

    # -- input -----------------------------------------------------------------------
    def orbited(self, dx: float, dy: float) -> OrbitCamera:
        """Turn for a drag of (dx, dy) pixels: right turns the front to the right, down
        brings the top towards the viewer; the elevation stops at the poles."""
        azimuth = wrap_degrees(self.azimuth - DEGREES_PER_PIXEL * float(dx))
        elevation = min(max(self.elevation + DEGREES_PER_PIXEL * float(dy), -90.0), 90.0)
        return replace(self, azimuth=azimuth, elevation=elevation)

    def zoomed(self, factor: float) -> OrbitCamera:
        """Magnify by ``factor`` (> 0), within ZOOM_RANGE."""
        factor = float(factor)
        if not (math.isfinite(factor) and factor > 0.0):
            raise InputError(f"must be a positive number, got {factor!r}", "view camera", "zoom")
        return replace(self, zoom=min(max(self.zoom * factor, ZOOM_RANGE[0]), ZOOM_RANGE[1]))

    def wheeled(self, delta: float) -> OrbitCamera:
        """Zoom for a wheel ``delta`` (pixels, as the browser reports: negative zooms in)."""
        octaves = min(max(-float(delta) / WHEEL_PIXELS_PER_OCTAVE, -64.0), 64.0)
        return self.zoomed(2.0 ** octaves)

    def panned(self, dx: float, dy: float, height: int) -> OrbitCamera:
        """Shift for a drag of (dx, dy) pixels in a view ``height`` pixels high: the
        point under the pointer at the focal depth follows it."""
        cam = self.camera()
        step = cam.world_per_pixel(cam.focal_point, height)
        return replace(self, pan=(self.pan[0] - step * float(dx), self.pan[1] + step * float(dy)))

    def viewed(self, name: str) -> OrbitCamera:
        """The named view (radiological, see scene.model.VIEWS), keeping the zoom."""
        if name not in VIEWS:
            raise InputError(f"expected one of {', '.join(VIEWS)}, got {name!r}", "view camera",
                             "view")
        direction, up = VIEWS[name]
        return replace(self, direction=direction, view_up=up, azimuth=0.0, elevation=0.0,
                       pan=(0.0, 0.0))
