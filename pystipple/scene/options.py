"""Render options: how one input is drawn, as one frozen value (the command line's, a batch
case's, the viewer's), and the parsers that read each option from text.

``None`` leaves a setting to the input: a scene's own styles, lines and tone,
a mesh's defaults.  The parsers raise ``ValueError`` with the reason; the
command line shows it as an argument error, a manifest as ``FILE: row N: COLUMN``.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

from ..errors import InputError
from ..render.color import check_color
from ..render.lines import Lines, line_kind_names
from ..render.platforms import PLATFORMS
from ..render.styles import DOT_SHAPES, HITS, STYLES
from ..render.tone import Tone

if TYPE_CHECKING:
    from ..render.property import Lod, Property

SOURCE = "render options"


@dataclass(frozen=True)
class RenderOptions:
    """Everything that says how an input is drawn: the command line's render options (see
    ``pystipple render --help``), as one frozen, validated value.

    ``None`` leaves a setting to the input: a scene's own styles, lines and tone, a mesh's
    defaults.  The pipeline applies them in typed groups (``groups``: camera, texture,
    per-structure style, lines, tone, level of detail, output, input).

    Parameters
    ----------
    size : int or (int, int), optional
        Width and height in pixels; default (512, 512).
    style : str, optional
        ``"stipple"``, ``"color-stipple"`` or ``"shade"`` for every structure.
    color : tuple of 3 float, optional
        RGB in [0, 1] of a bare mesh.
    opacity : float, optional
        Opacity in [0, 1] of a bare mesh.
    texture : str, optional
        A tone texture image file.
    texture_screen_size : float, optional
        Pixels one texture covers on screen.
    cube_size : float, optional
        A fixed cube edge in world units.
    hit : str, optional
        ``"wrap"``, ``"clamp"`` or ``"bisector"``.
    dots : str, optional
        ``"round"`` or ``"square"``.
    lines : tuple of str, optional
        Line kinds (``"silhouette"``, ``"crease"``, ``"suggestive"``); ``()``: none.
    crease_angle : float, optional
        Degrees.
    line_width : float, optional
        Pixels.
    line_color : tuple of 3 float, optional
        RGB in [0, 1].
    tone : Tone or False, optional
        Tone from shape; False: none, even where a scene has it.
    lod : float, "auto" or "off", optional
        Levels of detail (pixels of error).
    azimuth, elevation : float, optional
        Turns of the fitted camera, in degrees.
    zoom : float, optional
        Magnification after fitting, > 0.
    ortho : bool, optional
        Parallel projection.
    platform : str, optional
        ``"osmesa"`` or ``"egl"``.
    progress : bool, optional
        Progress bars on a terminal.
    labels : bool, optional
        Name the structures in the picture; None: the scene's ``labels`` key.
    label_style : str, optional
        ``"names"``, or ``"numbers"`` with a key.
    label_size : str, optional
        Label text size: ``"12"`` / ``"12px"`` or ``"8pt"`` (needs a print size).
    spacing : tuple of 1 or 3 float, optional
        Voxel size in mm for a segmentation whose file stores none (MRC), or the in-plane
        grid spacing of an RT structure set read without its CT series.
    series : str, optional
        In a DICOM study folder, the SeriesInstanceUID of the RTSTRUCT or SEG to draw.

    Examples
    --------
    >>> import pystipple as ps
    >>> options = ps.RenderOptions(size=(320, 240), style="stipple", lines=("silhouette",))
    >>> options.width, options.height, options.lines
    (320, 240, ('silhouette',))
    >>> options.replace(zoom=2.0).zoom
    2.0
    """

    size: tuple[int, int] = (512, 512)
    style: str | None = None
    color: tuple[float, float, float] | None = None
    opacity: float | None = None
    texture: str | None = None  # a tone texture image file
    texture_screen_size: float | None = None
    cube_size: float | None = None
    hit: str | None = None
    dots: str | None = None
    lines: tuple[str, ...] | None = None
    crease_angle: float | None = None
    line_width: float | None = None
    line_color: tuple[float, float, float] | None = None
    tone: Tone | Literal[False] | None = None
    lod: Lod = None  # error in px, "off", "auto"; None: each structure's own
    # (a scene structure's lod key), else off
    azimuth: float = 0.0
    elevation: float = 0.0
    zoom: float = 1.0
    ortho: bool = False
    platform: str | None = None
    progress: bool = True
    labels: bool | None = None  # name the structures (None: the scene's labels key)
    label_style: str = "names"  # or "numbers", with a key
    label_size: str | None = None  # "12" / "12px" or "8pt" (needs a print size); None: default
    # how a segmentation input is read: its voxel size where the file stores none (mm; one
    # value or three), and which DICOM series of a study folder to draw (a UID)
    spacing: tuple[float, ...] | None = None
    series: str | None = None

    def __post_init__(self) -> None:
        size = tuple(self.size) if isinstance(self.size, (list, tuple)) else (self.size,)
        if len(size) == 1:
            size = size * 2
        if len(size) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1
                                     for v in size):
            raise InputError(f"expected one or two positive integers (W H), got {self.size!r}",
                             SOURCE, "size")
        object.__setattr__(self, "size", size)
        for name, choices in (("style", STYLES), ("hit", HITS), ("dots", DOT_SHAPES),
                              ("platform", PLATFORMS)):
            value = getattr(self, name)
            if value is not None and value not in choices:
                raise InputError(f"expected one of {', '.join(choices)}, got {value!r}", SOURCE,
                                 name)
        for name in ("color", "line_color"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_color(getattr(self, name), SOURCE, name))
        if self.opacity is not None:
            object.__setattr__(self, "opacity", _number(self.opacity, "opacity", 0.0, 1.0))
        for name in ("texture_screen_size", "cube_size", "crease_angle", "line_width"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _number(getattr(self, name), name, low_open=0.0))
        for name in ("azimuth", "elevation"):
            object.__setattr__(self, name, _number(getattr(self, name), name))
        object.__setattr__(self, "zoom", _number(self.zoom, "zoom", low_open=0.0))
        if self.lines is not None:
            kinds = tuple(self.lines)
            bad = [k for k in kinds if k not in line_kind_names()]
            if bad:
                raise InputError(f"unknown line kind {bad[0]!r}; use "
                                 f"{', '.join(line_kind_names())}",
                                 SOURCE, "lines")
            object.__setattr__(self, "lines", kinds)
        if self.tone is not None and self.tone is not False and not isinstance(self.tone, Tone):
            raise InputError(f"expected a Tone, False or None, got {self.tone!r}", SOURCE, "tone")
        if self.lod is not None:
            from ..render.property import check_lod  # start-up: on the path of every command

            object.__setattr__(self, "lod", check_lod(self.lod, SOURCE, "lod"))
        if self.label_style not in ("names", "numbers"):
            raise InputError(f"expected names or numbers, got {self.label_style!r}", SOURCE,
                             "label_style")
        if self.label_size is not None:
            # start-up: on the path of every command
            from ..render.labels.font import parse_font_size

            try:
                parse_font_size(self.label_size)
            except ValueError as exc:
                raise InputError(str(exc), SOURCE, "label_size") from None
        if self.labels is not None and not isinstance(self.labels, bool):
            raise InputError(f"expected true, false or None, got {self.labels!r}", SOURCE,
                             "labels")
        if self.spacing is not None:
            values = tuple(self.spacing) if isinstance(self.spacing, (list, tuple)) else (
                self.spacing,)
            if len(values) not in (1, 3):
                raise InputError(f"expected one or three spacings (mm), got {len(values)}",
                                 SOURCE, "spacing")
            values = tuple(_number(v, "spacing", low_open=0.0) for v in values)
            object.__setattr__(self, "spacing", values * 3 if len(values) == 1 else values)
        if self.series is not None and (not isinstance(self.series, str) or not self.series):
            raise InputError(f"expected a series UID, got {self.series!r}", SOURCE, "series")
        for name in ("ortho", "progress"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"expected true or false, got {getattr(self, name)!r}", SOURCE,
                                 name)

    def replace(self, **changes: Any) -> RenderOptions:
        return dataclasses.replace(self, **changes)

    @property
    def width(self) -> int:
        return self.size[0]

    @property
    def height(self) -> int:
        return self.size[1]


    @property
    def groups(self) -> OptionGroups:
        """These options as the typed groups the pipeline applies (``OptionGroups``)."""
        return OptionGroups(
            camera=CameraOptions(self.azimuth, self.elevation, self.zoom, self.ortho),
            texture=TextureOptions(self.texture, self.texture_screen_size, self.cube_size,
                                   self.hit, self.dots),
            style=StyleOverrides(self.style, self.color, self.opacity),
            lines=LineOptions(self.lines, self.crease_angle, self.line_width, self.line_color),
            tone=ToneOptions(self.tone), lod=LodOptions(self.lod),
            output=OutputOptions(self.size, self.platform, self.progress, self.labels),
            input=InputOptions(self.spacing, self.series))


OPTION_NAMES = tuple(f.name for f in dataclasses.fields(RenderOptions))


# -- the typed groups: what each option changes ------------------------------------------
# Each group is checked as RenderOptions checks the same values (one set of checks).
def _checked(**flat: Any) -> RenderOptions:
    return RenderOptions(**flat)


@dataclass(frozen=True)
class CameraOptions:
    """A turn of the camera after the input's own view is placed: degrees about the view
    up (``azimuth``) and the right axis (``elevation``), a magnification, and a switch to
    an orthographic projection.

    Examples
    --------
    >>> from pystipple.scene.options import CameraOptions
    >>> CameraOptions(azimuth=30).zoom
    1.0
    """

    azimuth: float = 0.0
    elevation: float = 0.0
    zoom: float = 1.0
    ortho: bool = False

    def __post_init__(self) -> None:
        done = _checked(azimuth=self.azimuth, elevation=self.elevation, zoom=self.zoom,
                        ortho=self.ortho)
        for name in ("azimuth", "elevation", "zoom"):
            object.__setattr__(self, name, getattr(done, name))

    def turn(self, camera: Any) -> None:
        """Switch ``camera`` to orthographic where asked, then turn and zoom it."""
        if self.ortho:
            camera.orthographic = True
        camera.azimuth(self.azimuth)
        camera.elevation(self.elevation)
        camera.zoom(self.zoom)


@dataclass(frozen=True)
class TextureOptions:
    """The tone texture (an image file; None: the input's, else the shipped one), its
    on-screen size in pixels, a fixed cube edge in object units, the hit rule and the
    dot shape; None leaves each structure's own."""

    image: str | None = None
    screen_size: float | None = None
    cube_size: float | None = None
    hit: str | None = None
    dots: str | None = None

    def __post_init__(self) -> None:
        done = _checked(texture=self.image, texture_screen_size=self.screen_size,
                        cube_size=self.cube_size, hit=self.hit, dots=self.dots)
        object.__setattr__(self, "screen_size", done.texture_screen_size)
        object.__setattr__(self, "cube_size", done.cube_size)

    def property_changes(self) -> dict[str, Any]:
        """The Property fields these options set on every structure."""
        changes: dict[str, Any] = {}
        if self.hit:
            changes["hit"] = self.hit
        if self.screen_size:
            changes["texture_screen_size"] = self.screen_size
        if self.cube_size:
            changes["cube_size"] = self.cube_size
        if self.dots:
            changes["dot_shape"] = self.dots
        return changes


@dataclass(frozen=True)
class StyleOverrides:
    """The style of every structure, and the colour (RGB in [0, 1]) and opacity of a bare
    mesh's one structure (a scene sets those per structure)."""

    style: str | None = None
    color: tuple[float, float, float] | None = None
    opacity: float | None = None

    def __post_init__(self) -> None:
        done = _checked(style=self.style, color=self.color, opacity=self.opacity)
        object.__setattr__(self, "color", done.color)
        object.__setattr__(self, "opacity", done.opacity)


@dataclass(frozen=True)
class LineOptions:
    """Line kinds for every structure (``()``: none; None: each structure's own), the
    crease angle in degrees, the width in pixels and the colour of the lines."""

    kinds: tuple[str, ...] | None = None
    crease_angle: float | None = None
    width: float | None = None
    color: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        done = _checked(lines=self.kinds, crease_angle=self.crease_angle,
                        line_width=self.width, line_color=self.color)
        object.__setattr__(self, "kinds", done.lines)
        object.__setattr__(self, "crease_angle", done.crease_angle)
        object.__setattr__(self, "width", done.line_width)
        object.__setattr__(self, "color", done.line_color)

    def apply(self, current: Lines | None) -> Lines | None:
        """The Lines a structure gets: ``kinds`` replace ``current``; the other options
        adjust whatever lines it has."""
        lines = current
        if self.kinds is not None:
            lines = Lines.from_kinds(self.kinds, crease_angle=self.crease_angle,
                                     through=current.through if current is not None else False)
        elif self.crease_angle is not None and lines is not None:
            lines = lines.replace(crease_angle=self.crease_angle)
        if lines is None:
            if self.kinds is None and (self.crease_angle or self.width or self.color):
                raise InputError("needs --lines (or a scene with lines)",
                                 "--crease-angle" if self.crease_angle else
                                 "--line-width" if self.width else "--line-color")
            return None
        changes: dict[str, Any] = {}
        if self.width is not None:
            changes["width"] = self.width
        if self.color is not None:
            changes["color"] = self.color
        return lines.replace(**changes) if changes else lines


@dataclass(frozen=True)
class ToneOptions:
    """Tone for every structure: a Tone, False (none), None (each structure's own)."""

    tone: Tone | Literal[False] | None = None

    def __post_init__(self) -> None:
        _checked(tone=self.tone)

    def apply(self, current: Tone | None) -> Tone | None:
        if self.tone is None:
            return current
        return self.tone or None


@dataclass(frozen=True)
class LodOptions:
    """Levels of detail for every structure: an error in pixels, ``off`` or ``auto``;
    None leaves each structure's own."""

    lod: Lod = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "lod", _checked(lod=self.lod).lod)


@dataclass(frozen=True)
class OutputOptions:
    """The picture's size in pixels (W, H), the GL platform, the progress bars, and
    whether the picture names its structures (None: the scene's ``labels`` key)."""

    size: tuple[int, int] = (512, 512)
    platform: str | None = None
    progress: bool = True
    labels: bool | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "size", _checked(size=self.size, platform=self.platform,
                                                  progress=self.progress,
                                                  labels=self.labels).size)


@dataclass(frozen=True)
class InputOptions:
    """How a segmentation is read: its voxel spacing in mm (three values) and which DICOM
    series of a study folder (a UID); a scene states them per volume."""

    spacing: tuple[float, ...] | None = None
    series: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "spacing", _checked(spacing=self.spacing,
                                                     series=self.series).spacing)

    @property
    def given(self) -> bool:
        return self.spacing is not None or self.series is not None


@dataclass(frozen=True)
class OptionGroups:
    """RenderOptions in groups, applied to a scene's structure specs before anything is
    built (``scene.pipeline``).

    Examples
    --------
    >>> from pystipple.scene.options import RenderOptions
    >>> groups = RenderOptions(lines=("silhouette",), azimuth=30).groups
    >>> groups.lines.kinds, groups.camera.azimuth
    (('silhouette',), 30.0)
    """

    camera: CameraOptions = field(default_factory=CameraOptions)
    texture: TextureOptions = field(default_factory=TextureOptions)
    style: StyleOverrides = field(default_factory=StyleOverrides)
    lines: LineOptions = field(default_factory=LineOptions)
    tone: ToneOptions = field(default_factory=ToneOptions)
    lod: LodOptions = field(default_factory=LodOptions)
    output: OutputOptions = field(default_factory=OutputOptions)
    input: InputOptions = field(default_factory=InputOptions)

    def restyle(self, prop: Property) -> Property:
        """One structure's Property with the per-structure overrides applied."""
        changes = self.texture.property_changes()
        if self.style.style:
            changes["style"] = self.style.style
        if self.lod.lod is not None:
            changes["lod"] = self.lod.lod
        changes["lines"] = self.lines.apply(prop.lines)
        changes["tone"] = self.tone.apply(prop.tone)
        return prop.replace(**changes)


def _number(value: Any, name: str, low: float | None = None, high: float | None = None,
            low_open: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"expected a finite number, got {value!r}", SOURCE, name)
    value = float(value)
    if (low is not None and value < low) or (high is not None and value > high) or (
            low_open is not None and value <= low_open):
        bound = f"in [{low:g}, {high:g}]" if low is not None else f"above {low_open:g}"
        raise InputError(f"must lie {bound}, got {value:g}", SOURCE, name)
    return value


# -- reading options from text (command line, manifests) -------------------------------
def parse_float(text: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise ValueError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"expected a finite number, got {text!r}")
    return value


def parse_positive(text: str) -> float:
    value = parse_float(text)
    if value <= 0:
        raise ValueError(f"expected a positive number, got {text!r}")
    return value


def parse_positive_int(text: str) -> int:
    try:
        value = int(text)
    except (TypeError, ValueError):
        raise ValueError(f"expected an integer, got {text!r}") from None
    if value <= 0:
        raise ValueError(f"expected a positive integer, got {text!r}")
    return value


def parse_unit(text: str) -> float:
    value = parse_float(text)
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"expected a value in [0, 1], got {text!r}")
    return value


def parse_label_size(text: str) -> str:
    """``12``, ``12px`` or ``8pt``, checked (``render.labels.font.parse_font_size``)."""
    from ..render.labels.font import parse_font_size  # start-up: on the path of every command

    size, unit = parse_font_size(text)
    return f"{size:g}{unit}"


def parse_rgb(text: str) -> tuple[float, float, float]:
    parts = str(text).split(",")
    if len(parts) != 3:
        raise ValueError(f"expected R,G,B with three values in [0, 1], got {text!r}")
    red, green, blue = (parse_unit(p.strip()) for p in parts)
    return red, green, blue


def parse_line_kinds(text: str) -> tuple[str, ...]:
    """``silhouette,crease`` -> ("silhouette", "crease"); ``none`` -> ()."""
    names = tuple(p.strip() for p in str(text).split(",") if p.strip())
    if names == ("none",):
        return ()
    bad = [n for n in names if n not in line_kind_names()]
    if bad or not names:
        raise ValueError(f"expected a comma-separated list of {', '.join(line_kind_names())} "
                         f"(or none), got {text!r}")
    return names


def parse_tone(text: str) -> Tone | Literal[False]:
    """``ao,curvature=0.3`` -> a Tone; ``none`` -> False (no tone, even where a scene has it)."""
    try:
        tone = Tone.parse(str(text))
    except InputError as exc:
        raise ValueError(exc.reason) from None
    return tone if tone is not None else False


def parse_size(value: Any) -> tuple[int, int]:
    """``PX``, ``WxH``, ``W H`` or a list of one or two integers -> (W, H)."""
    values: list[Any]
    if isinstance(value, int) and not isinstance(value, bool):
        values = [value]
    elif isinstance(value, (list, tuple)):
        values = list(value)
    else:
        values = str(value).lower().replace("x", " ").split()
    out = [parse_positive_int(str(v)) for v in values]
    if len(out) not in (1, 2):
        raise ValueError(f"expected PX or WxH, got {value!r}")
    return (out[0], out[-1])


def parse_bool(value: Any) -> bool:
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("1", "true", "yes", "y"):
        return True
    if text in ("", "0", "false", "no", "n"):
        return False
    raise ValueError(f"expected true or false, got {value!r}")


def parse_choice(choices: Sequence[str]) -> Callable[[str], str]:
    def parse(text: str) -> str:
        if text not in choices:
            raise ValueError(f"expected one of {', '.join(choices)}, got {text!r}")
        return text
    return parse


def parse_lod(text: str) -> float | Literal["off", "auto"]:
    """``off``, ``auto`` or a positive number of pixels."""
    word = str(text).strip().lower()
    if word == "off":
        return "off"
    if word == "auto":
        return "auto"
    try:
        return parse_positive(text)
    except ValueError:
        raise ValueError(f"expected a positive number of pixels, 'off' or 'auto', got {text!r}"
                         ) from None


def parse_spacing(text: str) -> tuple[float, ...]:
    """One voxel size or three (mm), separated by commas or spaces."""
    parts = [t for t in re.split(r"[,\s]+", str(text).strip()) if t]
    if len(parts) not in (1, 3):
        raise ValueError(f"expected one spacing or three (mm), got {text!r}")
    return tuple(parse_positive(t) for t in parts)


# How each option is read from text (a manifest's columns; the command line's types).
PARSERS: dict[str, Callable[[Any], Any]] = {
    "size": parse_size, "style": parse_choice(STYLES), "hit": parse_choice(HITS),
    "dots": parse_choice(DOT_SHAPES), "color": parse_rgb, "opacity": parse_unit,
    "texture": str, "texture_screen_size": parse_positive, "cube_size": parse_positive,
    "lines": parse_line_kinds, "crease_angle": parse_positive, "line_width": parse_positive,
    "line_color": parse_rgb, "tone": parse_tone, "azimuth": parse_float,
    "elevation": parse_float, "zoom": parse_positive, "ortho": parse_bool, "lod": parse_lod,
    "spacing": parse_spacing, "series": str,
}
