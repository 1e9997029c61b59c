"""Lines: which feature lines a structure gets (frozen), and the segments of one frame, GL-free.

Silhouettes are the interpolated contours of ``geometry.feature_lines``
(closed curves that move smoothly with the view), creases the edges
sharper than ``crease_angle``, suggestive contours the view-dependent
continuation of contours into folds.  ``render.gl.lines`` draws them with
depth testing, so only the visible parts show.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import numpy.typing as npt

from ..errors import InputError, warn_moved
from .color import check_color
from .projection import to_pixels

if TYPE_CHECKING:
    from ..geometry.feature_lines import FeatureGeometry
    from .camera import Camera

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
class LineField:
    """One field of ``Lines``: its name, the kind of value (``"bool"``, ``"number"`` or
    ``"color"``), its default and, for a number, its range (``low_open``: the low end is
    excluded; ``high_open`` likewise).  The scene loader, the saver, the HTML figure and
    ``Lines`` itself read their fields from these."""

    name: str
    value: str
    default: Any
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    optional: bool = False  # a number that may be None (off)
    unit: str = ""  # of a number, for messages

    def check(self, value: Any, source: str = "lines") -> Any:
        """``value`` validated (and made a float or an RGB tuple), or InputError."""
        if self.value == "bool":
            if not isinstance(value, bool):
                raise InputError(f"expected true or false, got {value!r}", source, self.name)
            return value
        if self.value == "color":
            return check_color(value, source, self.name)
        if value is None and self.optional:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(value) or (self.low is not None and (
                    value < self.low or (self.low_open and value == self.low))) or \
                (self.high is not None and (value > self.high or
                                            (self.high_open and value == self.high))):
            unit = f" {self.unit}" if self.unit else ""
            raise InputError(f"must lie in {self.range_text()}{unit}, got {value!r}", source,
                             self.name)
        return float(value)

    def range_text(self) -> str:
        low = "-inf" if self.low is None else f"{self.low:g}"
        high = "inf" if self.high is None else f"{self.high:g}"
        return (f"{'(' if self.low_open or self.low is None else '['}{low}, {high}"
                f"{')' if self.high_open or self.high is None else ']'}")


@dataclass(frozen=True)
class LineKind:
    """A kind of feature line, registered once (``register_line_kind``).

    ``field`` is the ``Lines`` field that turns it on: a bool, or a number that is None
    when off (``crease_angle``).  ``segments(features, lines, view, shortest, step)``
    computes one frame's (S, 2, 3) segments from the mapper's ``FeatureGeometry``, the
    ``frame_view`` (``eye`` or ``direction``), the shortest piece kept and the chord
    length (both in object units).  ``named`` is the field's value when the kind is
    named on the command line or in ``Lines.from_kinds``; ``view_dependent`` lines get
    the depth pull for the structure's radius; ``tensors``: it needs the curvature
    tensors among the surface's terms; ``joints(features, lines)``: the dots it draws at
    its joints (None: those of its chained segments).  Everything that lists line kinds
    (the command line, scene files, saving, the figure's data, the passes) reads them
    from here, so a new kind is its computation, this registration and its test.
    """

    name: str
    field: LineField
    segments: Callable[[Any, Lines, dict[str, np.ndarray], float, float], np.ndarray]
    doc: str
    named: Any = True
    view_dependent: bool = True
    tensors: bool = False
    joints: Callable[[Any, Lines], np.ndarray] | None = None

    def on(self, value: Any) -> bool:
        return value is not None and value is not False


_KINDS: dict[str, LineKind] = {}
# what every kind shares: how its lines look
SETTINGS = (
    LineField("width", "number", 1.5, 0.0, MAX_WIDTH, low_open=True, unit="pixels"),
    LineField("color", "color", (0.0, 0.0, 0.0)),
    LineField("min_length", "number", 12.0, 0.0, unit="pixels"),  # shorter pieces are noise
    LineField("through", "bool", False),  # shows through translucent structures in front
)


def register_line_kind(kind: LineKind) -> LineKind:
    """Add ``kind`` to the kinds every list is made from (a second of one name: error)."""
    taken = {k.field.name for k in _KINDS.values()} | {f.name for f in SETTINGS}
    if kind.name in _KINDS or kind.field.name in taken:
        raise ValueError(f"a line kind or field {kind.name!r} / {kind.field.name!r} exists")
    _KINDS[kind.name] = kind
    _sign_lines()
    return kind


def unregister_line_kind(name: str) -> None:
    """Take a kind out again (tests that register one of their own)."""
    del _KINDS[name]
    _sign_lines()


def line_kinds() -> tuple[LineKind, ...]:
    """The registered kinds, in the order they were registered (and are drawn)."""
    return tuple(_KINDS.values())


def line_kind(name: str) -> LineKind:
    return _KINDS[name]


def line_kind_names() -> tuple[str, ...]:
    return tuple(_KINDS)


def line_fields() -> tuple[LineField, ...]:
    """Every field of ``Lines``: each kind's switch, then the shared settings."""
    return tuple(k.field for k in _KINDS.values()) + SETTINGS


class Lines:
    """Which feature lines a structure gets, and how they look (frozen).

    Its fields are those of the registered line kinds (``line_kinds``) and the shared
    settings; the built-in kinds are silhouettes, creases and suggestive contours.  A kind
    registered later adds its field (a keyword of its name) to the parameters below.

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
    >>> ps.Lines(width=3.0).table()["width"]  # what a scene file holds
    3.0
    """

    # the built-in kinds' switches and the settings, for type checkers; set in __init__
    silhouette: bool
    crease_angle: float | None
    suggestive: bool
    width: float
    color: tuple[float, float, float]
    min_length: float
    through: bool

    def __init__(self, **values: Any) -> None:
        fields = {f.name: f for f in line_fields()}
        unknown = sorted(set(values) - set(fields))
        if unknown:
            raise InputError(f"unknown key {unknown[0]!r} (known keys: {', '.join(fields)})",
                             "lines", unknown[0])
        for name, field in fields.items():
            value = field.check(values[name], "lines") if name in values else field.default
            object.__setattr__(self, name, value)

    def __setattr__(self, name: str, value: Any) -> None:
        raise dataclasses.FrozenInstanceError(f"cannot assign to field {name!r}")

    def _values(self) -> tuple[tuple[str, Any], ...]:
        return tuple((f.name, self.value(f.name)) for f in line_fields())

    def value(self, name: str) -> Any:
        """The value of field ``name`` (a kind registered after this Lines was made: its
        default)."""
        if name in self.__dict__:
            return self.__dict__[name]
        field = next(f for f in line_fields() if f.name == name)
        return field.default

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Lines) and self._values() == other._values()

    def __hash__(self) -> int:
        return hash(self._values())

    def __repr__(self) -> str:
        return "Lines(" + ", ".join(f"{k}={v!r}" for k, v in self._values()) + ")"

    def __reduce__(self) -> tuple[Any, ...]:  # through a worker's pipe, fields by name
        return _lines_of, (dict(self._values()),)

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
            unknown = sorted(set(value) - {f.name for f in line_fields()})
            if unknown:
                raise InputError(f"unknown key {unknown[0]!r} (known keys: "
                                 f"{', '.join(f.name for f in line_fields())})",
                                 "property", "lines")
            return cls(**value)
        raise InputError(f"expected a Lines, a table or true/false, got {value!r}", "property",
                         "lines")

    @classmethod
    def from_kinds(cls, kinds: Iterable[str], crease_angle: float | None = None,
                   **fields: Any) -> Lines | None:
        """From names such as ``("silhouette", "crease")`` (the command line's --lines);
        the kinds not named are off."""
        kinds = tuple(kinds)
        for kind in kinds:
            if kind not in _KINDS:
                raise InputError(f"unknown line kind {kind!r}; use "
                                 f"{', '.join(line_kind_names())} or none", "--lines")
        if not kinds:
            return None
        switches = {k.field.name: (k.named if k.name in kinds else
                                   (None if k.field.optional else False))
                    for k in _KINDS.values()}
        if crease_angle and "crease" in kinds:
            switches["crease_angle"] = crease_angle
        return cls(**switches, **fields)

    @property
    def kinds(self) -> tuple[str, ...]:
        """The kinds this Lines turns on, in drawing order."""
        return tuple(k.name for k in _KINDS.values() if k.on(self.value(k.field.name)))

    @property
    def needs_tensors(self) -> bool:
        """Whether a kind it turns on needs the curvature tensors among the terms."""
        return any(_KINDS[k].tensors for k in self.kinds)

    def replace(self, **changes: Any) -> Lines:
        return type(self)(**{**dict(self._values()), **changes})

    def as_dict(self) -> dict[str, Any]:
        """Every field by name (a colour as a list), None for a kind that is off."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self._values()}

    def table(self) -> dict[str, Any]:
        """Its fields as a scene file's ``lines`` table holds them (None left out)."""
        return {k: v for k, v in self.as_dict().items() if v is not None}

    def describe(self) -> dict[str, Any]:
        numbers = {k.field.name: self.value(k.field.name) for k in _KINDS.values()
                   if k.field.value == "number"}
        return {"kinds": list(self.kinds), **numbers, "width": self.width,
                "color": list(self.color), "min_length": self.min_length,
                "through": self.through}


def _lines_of(values: dict[str, Any]) -> Lines:
    return Lines(**values)


def _sign_lines() -> None:
    """``Lines``' signature for help and editors: a keyword per field, as registered."""
    Lines.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
        [inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=f.default)
         for f in line_fields()])


# -- the built-in kinds ---------------------------------------------------------------
def _silhouettes(features: Any, lines: Lines, view: dict[str, np.ndarray], shortest: float,
                 step: float) -> np.ndarray:
    from ..geometry.feature_lines import chains  # start-up: on the path of every command

    segments: np.ndarray = chains(features.contours(**view), shortest, step).lines()
    return segments


def _creases(features: Any, lines: Lines, view: dict[str, np.ndarray], shortest: float,
             step: float) -> np.ndarray:
    segments: np.ndarray = features.creases(lines.crease_angle)
    return segments


def _crease_joints(features: Any, lines: Lines) -> np.ndarray:
    joints: np.ndarray = features.crease_joints(lines.crease_angle)  # each crease vertex once
    return joints


def _suggestive(features: Any, lines: Lines, view: dict[str, np.ndarray], shortest: float,
                step: float) -> np.ndarray:
    from ..geometry.feature_lines import chains  # start-up: on the path of every command

    segments: np.ndarray = chains(features.suggestive(view.get("eye"), view.get("direction")),
                                  shortest, step).lines()
    return segments


register_line_kind(LineKind("silhouette", LineField("silhouette", "bool", True), _silhouettes,
                            "interpolated contours"))
register_line_kind(LineKind("crease", LineField("crease_angle", "number", None, 0.0, 180.0,
                                                low_open=True, high_open=True, optional=True,
                                                unit="degrees"),
                            _creases, "edges sharper than --crease-angle",
                            named=DEFAULT_CREASE_ANGLE, view_dependent=False,
                            joints=_crease_joints))
register_line_kind(LineKind("suggestive", LineField("suggestive", "bool", False), _suggestive,
                            "suggestive contours", tensors=True))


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
        view: dict[str, Any] = dict(direction=np.array(camera.direction_of_projection,
                                                      dtype=np.float64))
    else:
        view = dict(eye=np.asarray(camera.position, float) - np.asarray(anchor, float))
    return view, per_pixel


def view_segments(features: FeatureGeometry, lines: Lines, view: dict[str, np.ndarray],
                  per_pixel: float) -> dict[str, np.ndarray]:
    """``frame_segments`` for a ``frame_view``: each kind the lines turn on, as registered."""
    shortest, step = lines.min_length * per_pixel, CHORD_PIXELS * per_pixel
    return {kind.name: kind.segments(features, lines, view, shortest, step)
            for kind in line_kinds() if kind.name in lines.kinds}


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
    if line_kind(kind).view_dependent:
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


def __getattr__(name: str) -> Any:
    # KINDS was a fixed tuple; the kinds are registered now (one release of the old name)
    if name == "KINDS":
        warn_moved("pystipple.render.lines.KINDS", "pystipple.render.lines.line_kind_names()")
        return line_kind_names()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
