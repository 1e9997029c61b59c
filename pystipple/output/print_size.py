"""Print sizes and dot sizes in physical units, and the pixels they make at a resolution.

One dot of the stipple is one texel of the tone texture.  A dot of ``d``
inches printed at ``dpi`` pixels per inch spans ``d * dpi`` pixels, so a
texture of ``N`` texels per side must cover ``T_s = N * d * dpi`` pixels on
screen: that is the texture screen size the cube edge is then mapped back
from (inverse mapping at the bounding-box centre).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import InputError

MM_PER_UNIT = {"mm": 1.0, "cm": 10.0, "in": 25.4}
DEFAULT_DPI = 300.0
_LENGTH = r"(\d+(?:\.\d*)?|\.\d+)"


def parse_length_mm(text, field="--dot-size"):
    """'0.3mm', '0.01in', '0.05cm' -> millimetres (positive)."""
    match = re.fullmatch(_LENGTH + r"\s*(mm|cm|in)", text.strip().lower())
    if not match or float(match.group(1)) <= 0.0:
        raise InputError(f"expected a positive length with a unit (mm, cm, in), e.g. 0.3mm, "
                         f"got {text!r}", field)
    return float(match.group(1)) * MM_PER_UNIT[match.group(2)]


def parse_print_size_mm(text, field="--print-size"):
    """'180x120mm', '7x5in' -> (width, height) in millimetres."""
    match = re.fullmatch(_LENGTH + r"\s*x\s*" + _LENGTH + r"\s*(mm|cm|in)", text.strip().lower())
    if not match or float(match.group(1)) <= 0.0 or float(match.group(2)) <= 0.0:
        raise InputError(f"expected WIDTHxHEIGHT with a unit (mm, cm, in), e.g. 180x120mm, "
                         f"got {text!r}", field)
    scale = MM_PER_UNIT[match.group(3)]
    return float(match.group(1)) * scale, float(match.group(2)) * scale


def pixels_for(size_mm, dpi):
    """Whole pixels covering ``size_mm`` at ``dpi`` (at least one)."""
    return max(1, int(round(size_mm / 25.4 * dpi)))


def dot_pixels(dot_mm, dpi):
    """How many pixels one dot (one texel) spans."""
    return dot_mm / 25.4 * dpi


def texture_screen_size(dot_mm, dpi, texture_size):
    """T_s in pixels for dots of ``dot_mm`` at ``dpi`` with a texture of ``texture_size`` texels."""
    return texture_size * dot_pixels(dot_mm, dpi)


@dataclass(frozen=True)
class PrintLayout:
    """An image's pixels, its size on paper (None: none stated) and the pixels of one dot
    (None: the texture's screen size decides)."""

    width: int
    height: int
    physical_mm: tuple | None = None
    dot_px: float | None = None


def print_layout(size, print_size=None, dpi=None, dot_size=None, size_given=False,
                 fixed_dots=False) -> PrintLayout:
    """The layout of ``size`` (W, H pixels) or of ``print_size`` (``180x120mm``) at ``dpi``,
    with dots of ``dot_size`` (``0.3mm``).  ``size_given``: the pixels were asked for (they
    conflict with a print size); ``fixed_dots``: a texture screen size or cube size is set
    (they conflict with a dot size)."""
    resolution = dpi or DEFAULT_DPI
    physical = None
    if print_size:
        if size_given:
            raise InputError("give --size (pixels) or --print-size (paper), not both", "--size")
        physical = parse_print_size_mm(print_size)
        width, height = (pixels_for(v, resolution) for v in physical)
    else:
        width, height = size
        if dpi:
            physical = tuple(25.4 * v / dpi for v in (width, height))
    dot = None
    if dot_size:
        if fixed_dots:
            raise InputError("--dot-size sets the dots' size; leave out --texture-screen-size "
                             "and --cube-size", "--dot-size")
        dot = dot_pixels(parse_length_mm(dot_size), resolution)
    return PrintLayout(int(width), int(height), physical, dot)


def apply_dot_size(renderer, dot_px: float) -> None:
    """Each actor's texture screen size: its texture's texels, each ``dot_px`` pixels."""
    for actor in renderer.actors:
        texture = actor.property.texture or renderer.texture
        actor.property = actor.property.replace(texture_screen_size=texture.size * dot_px)
