"""Lines: which feature lines a structure gets (frozen), and the segments of one frame, GL-free.

Silhouettes are the interpolated contours of ``geometry.feature_lines``
(closed curves that move smoothly with the view), creases the edges
sharper than ``crease_angle``, suggestive contours the view-dependent
continuation of contours into folds.  ``render.gl.lines`` draws them with
depth testing, so only the visible parts show.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from .color import check_color
from .projection import to_pixels

if TYPE_CHECKING:
    from ..geometry.feature_lines import FeatureGeometry
    from .camera import Camera

KINDS = ("silhouette", "crease", "suggestive")
DEFAULT_CREASE_ANGLE = 60.0
MAX_WIDTH = 32.0
# Pull lines towards the eye by this many pixels (at the structure's centre)
# plus their width, so they win over their own surface but not over others.
DEPTH_BIAS_PIXELS = 3.0
# View-dependent lines are drawn as chords about this many pixels long between points
# of the exact curve (it crosses a face every fraction of a pixel on a fine mesh): the
# chord leaves the curve by step^2 / (8 r) for a curve of radius r pixels.
CHORD_PIXELS = 2.0


@dataclass(frozen=True)
class Lines:
    """Which feature lines a structure gets, and how they look (frozen).

    Parameters
    ----------
    silhouette : bool, optional
        Draw the interpolated contours; default True.
    crease_angle : float, optional
        Draw the edges sharper than this dihedral angle, in degrees in (0, 180); None: no
        creases.
    suggestive : bool, optional
        Draw suggestive contours (the continuation of contours into folds).
    width : float, optional
        Line width in pixels, in (0, 32]; default 1.5.
    color : tuple of 3 float, optional
        RGB in [0, 1]; default black.
    min_length : float, optional
        View-dependent pieces shorter than this many pixels are dropped (noise).
    through : bool, optional
        Show through translucent structures in front (a focus's outline).

    Examples
    --------
    >>> import pystipple as ps
    >>> ps.Lines(crease_angle=45.0).kinds
    ('silhouette', 'crease')
    >>> ps.Lines.from_kinds(["suggestive"], width=2.0).width
    2.0
    """

    silhouette: bool = True
    crease_angle: float | None = None
    suggestive: bool = False
    width: float = 1.5
    color: tuple[float, float, float] = (0.0, 0.0, 0.0)
    min_length: float = 12.0  # pixels: shorter view-dependent pieces are noise and dropped
    through: bool = False  # an opaque structure's lines show through translucent ones in front

    def __post_init__(self) -> None:
        for name in ("silhouette", "suggestive", "through"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"expected true or false, got {getattr(self, name)!r}",
                                 "lines", name)
        if self.crease_angle is not None:
            a = self.crease_angle
            if isinstance(a, bool) or not isinstance(a, (int, float)) or not 0.0 < a < 180.0:
                raise InputError(f"must lie in (0, 180) degrees, got {a!r}", "lines",
                                 "crease_angle")
            object.__setattr__(self, "crease_angle", float(a))
        w = self.width
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not (
                math.isfinite(w) and 0.0 < w <= MAX_WIDTH):
            raise InputError(f"must lie in (0, {MAX_WIDTH:g}] pixels, got {w!r}", "lines", "width")
        object.__setattr__(self, "width", float(w))
        m = self.min_length
        if isinstance(m, bool) or not isinstance(m, (int, float)) or not (
                math.isfinite(m) and m >= 0.0):
            raise InputError(f"must be a number of pixels >= 0, got {m!r}", "lines", "min_length")
        object.__setattr__(self, "min_length", float(m))
        object.__setattr__(self, "color", check_color(self.color, "lines"))

    @classmethod
    def of(cls, value: Lines | dict[str, Any] | bool | None) -> Lines | None:
        """A Lines from a Lines, a dict of its fields, True (silhouettes), or None/False."""
        if value is None or value is False:
            return None
        if value is True:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, dict):
            unknown = set(value) - {f.name for f in dataclasses.fields(cls)}
            if unknown:
                raise InputError(f"unknown key {sorted(unknown)[0]!r} (known keys: "
                                 f"{', '.join(f.name for f in dataclasses.fields(cls))})",
                                 "property", "lines")
            return cls(**value)
        raise InputError(f"expected a Lines, a table or true/false, got {value!r}", "property",
                         "lines")

    @classmethod
    def from_kinds(cls, kinds: Iterable[str], crease_angle: float | None = None,
                   **fields: Any) -> Lines | None:
        """From names such as ``("silhouette", "crease")`` (the command line's --lines)."""
        kinds = tuple(kinds)
        for kind in kinds:
            if kind not in KINDS:
                raise InputError(f"unknown line kind {kind!r}; use {', '.join(KINDS)} or none",
                                 "--lines")
        if not kinds:
            return None
        angle = (crease_angle or DEFAULT_CREASE_ANGLE) if "crease" in kinds else None
        return cls(silhouette="silhouette" in kinds, crease_angle=angle,
                   suggestive="suggestive" in kinds, **fields)

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(k for k, on in zip(KINDS, (self.silhouette, self.crease_angle is not None,
                                                self.suggestive)) if on)

    def replace(self, **changes: Any) -> Lines:
        return dataclasses.replace(self, **changes)

    def describe(self) -> dict[str, Any]:
        return {"kinds": list(self.kinds), "crease_angle": self.crease_angle,
                "width": self.width, "color": list(self.color), "min_length": self.min_length,
                "through": self.through}


def frame_segments(features: FeatureGeometry, lines: Lines, camera: Camera,
                   anchor: npt.ArrayLike, viewport_height: float) -> dict[str, np.ndarray]:
    """{kind: (S, 2, 3) float64 segments relative to ``anchor``} for one frame.

    ``features`` is the mapper's ``FeatureGeometry`` (anchor-relative).
    Silhouette and suggestive pieces shorter than ``lines.min_length``
    pixels (at the structure's centre) are left out, and the rest come as
    chains of chords about ``CHORD_PIXELS`` long, each chord starting where
    the one before it ends.
    """
    return view_segments(features, lines, *frame_view(lines, camera, anchor, viewport_height))


def frame_view(lines: Lines, camera: Camera, anchor: npt.ArrayLike,
               viewport_height: float) -> tuple[dict[str, np.ndarray], float]:
    """What the segments need of the camera, taken apart from it (so another thread can
    work on them): the eye relative to ``anchor`` or the direction of projection, and
    the object length of a pixel at ``anchor``."""
    per_pixel = camera.world_per_pixel(anchor, viewport_height)
    if camera.orthographic:
        view = dict(direction=np.array(camera.direction_of_projection, dtype=np.float64))
    else:
        view = dict(eye=np.asarray(camera.position, float) - np.asarray(anchor, float))
    return view, per_pixel


def view_segments(features: FeatureGeometry, lines: Lines, view: dict[str, np.ndarray],
                  per_pixel: float) -> dict[str, np.ndarray]:
    """``frame_segments`` for a ``frame_view``."""
    from ..geometry.feature_lines import chains

    shortest, step = lines.min_length * per_pixel, CHORD_PIXELS * per_pixel
    out: dict[str, np.ndarray] = {}
    if lines.silhouette:
        out["silhouette"] = chains(features.contours(**view), shortest, step).lines()
    if lines.crease_angle is not None:
        out["crease"] = features.creases(lines.crease_angle)
    if lines.suggestive:
        out["suggestive"] = chains(features.suggestive(**view), shortest, step).lines()
    return out


# A chain joint turning by more than this gets a dot, or a wide line shows a notch there.
DOT_TURN_DEGREES = 20.0


def joint_dots(segments: npt.ArrayLike, per_pixel: float, every_joint: bool = False) -> np.ndarray:
    """Where the line pass draws a dot (one line width across) on chained segments.

    Chords that follow one another (``frame_segments``' chains) leave a gap
    only where the chain turns, or where a chord shorter than a pixel lights
    no pixel; elsewhere the chords themselves cover the joint.  Returns the
    (K, 3) joints that turn by more than ``DOT_TURN_DEGREES`` or touch a chord
    under a pixel long (``every_joint``: all of them), and every chain end.
    """
    s = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 3)
    if len(s) == 0:
        return np.zeros((0, 3))
    start, end = s[:, 0], s[:, 1]
    along = end - start
    length = np.linalg.norm(along, axis=1)
    before, before_length = np.roll(along, 1, axis=0), np.roll(length, 1)
    joined = np.all(start == np.roll(end, 1, axis=0), axis=1)  # chord i follows chord i-1
    turn = np.einsum("ij,ij->i", along, before) < (
        math.cos(math.radians(DOT_TURN_DEGREES)) * length * before_length)
    short = (length < per_pixel) | (before_length < per_pixel)
    followed = np.roll(joined, -1)  # chord i+1 starts where chord i ends
    return np.concatenate([start[~joined | turn | short | every_joint], end[~followed]])


def depth_bias(lines: Lines, camera: Camera, anchor: npt.ArrayLike, viewport_height: float,
               radius: float = 0.0) -> float:
    """Eye-space distance lines are pulled towards the eye (see ``glsl120/lines.vert``).

    Near a silhouette the surface turns away from the eye, so the pixels a
    line of width w covers on the inner side lie up to sqrt(2 r w) pixels
    nearer than the line (r: the structure's radius in pixels, ``radius``
    in object units); the pull covers that, or the line breaks into dashes.
    """
    per_pixel = camera.world_per_pixel(anchor, viewport_height)
    radius_px = radius / per_pixel
    return (DEPTH_BIAS_PIXELS + lines.width
            + math.sqrt(2.0 * radius_px * (lines.width + 1.0))) * per_pixel


class _WithLines(Protocol):
    @property
    def lines(self) -> Lines | None: ...


class _Anchored(Protocol):
    @property
    def anchor(self) -> np.ndarray: ...


class LinedActor(Protocol):
    """What ``line_bias`` reads of an actor: a ``render.actor.Actor``, named by its shape
    because ``actor`` imports this module (through ``property``)."""

    @property
    def name(self) -> str: ...

    @property
    def bounds(self) -> np.ndarray: ...

    @property
    def mapper(self) -> _Anchored: ...

    @property  # last: below it, "property" would name this member
    def property(self) -> _WithLines: ...


def line_bias(actor: LinedActor, camera: Camera, height: float, kind: str = "silhouette",
              lines: Lines | None = None) -> float:
    """The depth pull of ``actor``'s lines of ``kind`` (``lines``: its Lines, by default
    those of its property).

    Creases lie on the mesh's own edges, so a few pixels do; view-dependent
    lines sit where the surface turns away and get the pull for the
    structure's radius (half its bounding diagonal).
    """
    radius = 0.0
    if kind != "crease":
        b = actor.bounds
        radius = 0.5 * float(np.linalg.norm(b[1] - b[0]))
    lines = actor.property.lines if lines is None else lines
    if lines is None:
        raise ValueError(f"{actor.name} has no lines: give the Lines to pull")
    return depth_bias(lines, camera, actor.mapper.anchor, height, radius)


def project(points: npt.ArrayLike, modelview: np.ndarray, projection: np.ndarray, bias: float,
            orthographic: bool, width: int, height: int,
            near: float) -> tuple[np.ndarray, np.ndarray]:
    """Float64 twin of ``lines.vert`` and the viewport: (x, y) with pixel centres at integers
    (top row 0; ``render.projection.to_pixels`` less half a pixel), and window depth."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    eye = (np.hstack([p, np.ones((len(p), 1))]) @ modelview.T)[:, :3]
    keep = near * 1.001
    if orthographic:
        eye[:, 2] = np.minimum(eye[:, 2] + bias, np.maximum(eye[:, 2], -keep))
    else:
        distance = np.linalg.norm(eye, axis=1)
        pulled = 1.0 - bias / np.maximum(distance, 1e-30)
        factor = np.minimum(np.maximum(pulled, keep / np.maximum(-eye[:, 2], 1e-30)), 1.0)
        eye *= factor[:, None]
    window = to_pixels(projection, eye, width, height)
    return window[:, :2] - 0.5, window[:, 2]
