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
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from ..errors import InputError
from ..render.color import check_color
from ..render.lines import KINDS as LINE_KINDS
from ..render.platforms import PLATFORMS
from ..render.styles import DOT_SHAPES, HITS, STYLES
from ..render.tone import Tone

if TYPE_CHECKING:
    from ..render.property import Lod

SOURCE = "render options"


@dataclass(frozen=True)
class RenderOptions:
    """Everything that says how an input is drawn: the command line's render options (see
    ``pystipple render --help``), as one frozen, validated value.

    ``None`` leaves a setting to the input: a scene's own styles, lines and tone, a mesh's
    defaults.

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
    spacing : float or tuple of 3 float, optional
        Voxel size (mm) of a segmentation input whose file stores none (MRC); for a
        structure set without its CT, the in-plane grid spacing.
    series : str, optional
        SeriesInstanceUID of the RTSTRUCT, SEG or CT to draw from a DICOM study folder.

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
            bad = [k for k in kinds if k not in LINE_KINDS]
            if bad:
                raise InputError(f"unknown line kind {bad[0]!r}; use {', '.join(LINE_KINDS)}",
                                 SOURCE, "lines")
            object.__setattr__(self, "lines", kinds)
        if self.tone is not None and self.tone is not False and not isinstance(self.tone, Tone):
            raise InputError(f"expected a Tone, False or None, got {self.tone!r}", SOURCE, "tone")
        if self.lod is not None:
            from ..render.property import check_lod

            object.__setattr__(self, "lod", check_lod(self.lod, SOURCE, "lod"))
        if self.label_style not in ("names", "numbers"):
            raise InputError(f"expected names or numbers, got {self.label_style!r}", SOURCE,
                             "label_style")
        if self.label_size is not None:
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


OPTION_NAMES = tuple(f.name for f in dataclasses.fields(RenderOptions))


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
    from ..render.labels.font import parse_font_size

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
    bad = [n for n in names if n not in LINE_KINDS]
    if bad or not names:
        raise ValueError(f"expected a comma-separated list of {', '.join(LINE_KINDS)} "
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
