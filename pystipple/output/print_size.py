"""Print sizes and dot sizes in physical units, and the pixels they make at a resolution.

One dot of the stipple is one texel of the tone texture.  A dot of ``d``
inches printed at ``dpi`` pixels per inch spans ``d * dpi`` pixels, so a
texture of ``N`` texels per side must cover ``T_s = N * d * dpi`` pixels on
screen: that is the texture screen size the cube edge is then mapped back
from (inverse mapping at the bounding-box centre).
"""

import re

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
