"""Which level of detail to draw: the coarsest whose error stays under epsilon pixels.

A level's error ``e`` (object units, ``surfaces.levels``) says every point
of it lies within ``e`` of the full mesh and the other way round.  Seen from
the eye, a segment of length ``e`` at distance ``r`` subtends at most
``alpha = asin(e / r)``; on the image plane an angle ``alpha`` is longest
where it points radially outward from the farthest visible direction, the
frustum's corner at ``phi`` from the axis (the gnomonic projection stretches
radially by ``sec**2``), so it spans at most

    k * (tan(phi + alpha) - tan(phi))   pixels,  k = H / (2 tan(view_angle / 2)),

and ``r`` is taken at the point of the actor's bounds nearest the eye.  For
a small error this is ``e / world_per_pixel(r) * sec(phi)**2``, with the
camera's inverse mapping taken at depth ``r``: on the axis the inverse
mapping itself, at the corner (depth ``r cos(phi)``) ``sec(phi)`` times the
inverse mapping there; ``sec(phi)**2`` is 1.14 at a 30-degree view angle and
a square image.  An eye
within ``e`` of the bounds, or ``phi + alpha`` reaching 90 degrees, gives an
unbounded error: the full mesh is drawn.  Orthographic: ``e`` over the
pixel's span.

``LevelChoice`` keeps the level an actor drew last.  It moves to a finer
level as soon as the current one projects above epsilon (the bound always
holds), and to a coarser one only when that one projects at most
``epsilon / hysteresis``: a projected error sitting at the threshold does
not make the picture flicker between two levels.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError

if TYPE_CHECKING:
    from .camera import Camera

DEFAULT_HYSTERESIS = 1.25

# What a level chain costs and saves, measured on the head skin (371,532 faces; docs/lod.md,
# the 2-core EPYC under load): its chain built in 11.6-14.5 s, and a 512 x 512 frame at
# --lod 0.5 took 32 ms less (a 36-frame ``animate --json``'s seconds): about 400 frames.
BUILD_SECONDS_PER_FACE = 3.5e-5  # 13 s
FRAME_SECONDS_SAVED_PER_FACE = 8.6e-8


def levels_pay(faces: int, frames: int) -> bool:
    """Whether ``frames`` frames of a mesh of ``faces`` faces likely save more time at
    ``auto`` than building its levels takes (an estimate, from the constants above)."""
    return frames * FRAME_SECONDS_SAVED_PER_FACE * faces > BUILD_SECONDS_PER_FACE * faces


def nearest_distance(eye: np.ndarray, bounds: np.ndarray) -> float:
    """Distance from ``eye`` to the nearest point of the box ``bounds`` (0 inside it)."""
    b = np.asarray(bounds, dtype=np.float64)
    e = np.asarray(eye, dtype=np.float64)
    return float(np.linalg.norm(e - np.clip(e, b[0], b[1])))


def corner_angle(camera: Camera, width: int, height: int) -> float:
    """Angle (radians) between the view axis and the frustum's corner ray."""
    t = math.tan(math.radians(camera.view_angle) / 2.0)
    return math.atan(t * math.hypot(1.0, width / height))


def projected_error(camera: Camera, bounds: np.ndarray, error: float, width: int,
                    height: int) -> float:
    """Pixels that an object-space ``error`` can span anywhere in ``bounds`` (module text)."""
    error = float(error)
    if error <= 0.0:
        return 0.0
    if not math.isfinite(error):
        return math.inf
    if camera.orthographic:
        return error * height / (2.0 * camera.parallel_scale)
    r = nearest_distance(camera.position, bounds)
    if not r > error:
        return math.inf
    phi = corner_angle(camera, width, height)
    alpha = math.asin(error / r)
    if phi + alpha >= 0.5 * math.pi * (1.0 - 1e-12):
        return math.inf
    k = height / (2.0 * math.tan(math.radians(camera.view_angle) / 2.0))
    return k * (math.tan(phi + alpha) - math.tan(phi))


def covered_pixels(camera: Camera, bounds: np.ndarray, width: int, height: int) -> float:
    """Pixels of the viewport the box ``bounds`` can cover (its projected corners' box;
    the whole viewport when a corner lies behind the eye)."""
    # circle: it loads pystipple.render, whose __init__ imports this one
    from .camera import box_corners

    corners = np.c_[box_corners(bounds), np.ones(8)]
    clip = corners @ (camera.projection_matrix(width / height) @ camera.view_matrix()).T
    if np.any(clip[:, 3] <= 0):
        return float(width * height)
    ndc = clip[:, :2] / clip[:, 3:4]
    lo = np.clip(ndc.min(axis=0), -1.0, 1.0)
    hi = np.clip(ndc.max(axis=0), -1.0, 1.0)
    return float(max((hi[0] - lo[0]) * width / 2.0, 0.0) * max((hi[1] - lo[1]) * height / 2.0,
                                                               0.0))


def check_epsilon(epsilon: Any, where: str = "lod", field: str = "lod") -> float:
    """A positive finite pixel count."""
    if isinstance(epsilon, bool) or not isinstance(epsilon, (int, float)) \
            or not (math.isfinite(epsilon) and epsilon > 0.0):
        raise InputError(f"must be a positive number of pixels or 'off', got {epsilon!r}",
                         where, field)
    return float(epsilon)


def coarsest_within(errors: Sequence[float], camera: Camera, bounds: np.ndarray, width: int,
                    height: int,
                    limit: float) -> int:
    """Index of the coarsest level (errors not decreasing) projecting at most ``limit`` px."""
    chosen = 0
    for index, error in enumerate(errors):
        if projected_error(camera, bounds, error, width, height) <= limit:
            chosen = index
        else:
            break
    return chosen


@dataclass(frozen=True)
class LevelPick:
    index: int
    error_px: float  # the chosen level's error, projected


class LevelChoice:
    """Per-actor choice of level across frames, with hysteresis (module text)."""

    def __init__(self, errors: Iterable[float], epsilon: float,
                 hysteresis: float = DEFAULT_HYSTERESIS) -> None:
        values = [float(e) for e in errors]
        if not values or values[0] != 0.0 or any(b < a for a, b in zip(values, values[1:])):
            raise InputError(f"level errors must start at 0 and not decrease, got {values}",
                             "lod", "errors")
        if not (math.isfinite(hysteresis) and hysteresis >= 1.0):
            raise InputError(f"must be a number >= 1, got {hysteresis!r}", "lod", "hysteresis")
        self.errors = values
        self.epsilon = check_epsilon(epsilon)
        self.hysteresis = float(hysteresis)
        self.current: int | None = None

    def update(self, camera: Camera, bounds: np.ndarray, width: int, height: int) -> LevelPick:
        """The level for this frame (and remember it)."""
        errors = self.errors
        current = self.current
        if current is not None and \
                projected_error(camera, bounds, errors[current], width, height) <= self.epsilon:
            coarser = coarsest_within(errors, camera, bounds, width, height,
                                      self.epsilon / self.hysteresis)
            index = max(current, coarser)
        else:
            index = coarsest_within(errors, camera, bounds, width, height, self.epsilon)
        self.current = index
        return LevelPick(index, projected_error(camera, bounds, errors[index], width, height))

    def reset(self) -> None:
        self.current = None
