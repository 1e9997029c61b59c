"""The labels' font: Pillow's bundled FreeType default (Aileron Regular, CC0), the same on
every machine, at a size in pixels (or in points at a print resolution)."""

from __future__ import annotations

import struct
from functools import lru_cache
from typing import Any

from ...errors import InputError

POINTS_PER_INCH = 72.0
DEFAULT_PX = 12.0    # on screen, without a print size
DEFAULT_PT = 8.0     # on paper, with --print-size / --dpi


def parse_font_size(text: str) -> tuple[float, str]:
    """``12`` or ``12px`` -> (12, "px"); ``9pt`` -> (9, "pt")."""
    value = str(text).strip().lower()
    unit = "pt" if value.endswith("pt") else "px"
    number = value[:-2] if value.endswith(("pt", "px")) else value
    try:
        size = float(number)
    except ValueError:
        raise ValueError(f"expected a size like 12, 12px or 9pt, got {text!r}") from None
    if not 1.0 <= size <= 500.0:
        raise ValueError(f"expected a size in [1, 500], got {text!r}")
    return size, unit


def font_pixels(size: float | None, unit: str = "px", dpi: float | None = None) -> float:
    """The text height in pixels: ``size`` points at ``dpi`` pixels per inch, or pixels.
    None: the default (8 pt on paper, 12 px on screen)."""
    if size is None:
        size, unit = (DEFAULT_PT, "pt") if dpi else (DEFAULT_PX, "px")
    if unit == "pt":
        if not dpi:
            raise InputError("a size in points needs a print size or --dpi", "labels",
                             "label size")
        return size * dpi / POINTS_PER_INCH
    return float(size)


@lru_cache(maxsize=16)
def _pillow_font(pixels: int) -> Any:
    from PIL import ImageFont  # start-up: PIL only when used

    return ImageFont.load_default(pixels)


class LabelFont:
    """The bundled font at ``pixels`` (its em size, rounded to whole pixels): measures text
    and hands the TrueType bytes to the SVG and PDF writers."""

    def __init__(self, pixels: float = DEFAULT_PX) -> None:
        self.pixels = max(1, int(round(pixels)))
        self.font = _pillow_font(self.pixels)
        ascent, descent = self.font.getmetrics()
        self.ascent, self.descent = float(ascent), float(descent)
        self._widths: dict[str, float] = {}  # measured texts: each frame asks again

    @property
    def family(self) -> str:
        return str(self.font.getname()[0])

    @property
    def line_height(self) -> float:
        return self.ascent + self.descent

    def size(self, text: str) -> tuple[float, float]:
        """(width, height) of ``text``'s box: its advance and the font's line height."""
        if text not in self._widths:
            self._widths[text] = float(self.font.getlength(text))
        return self._widths[text], self.line_height

    def advance(self, char: str) -> float:
        """Advance of one character in thousandths of the em (PDF glyph widths), unhinted:
        measured at 1000 pixels to the em."""
        return float(_pillow_font(1000).getlength(char))

    def font_bytes(self) -> bytes:
        return bytes(self.font.font_bytes)

    def design_metrics(self) -> dict[str, Any]:
        """The font file's box, ascent, descent and cap height in thousandths of the em (a
        PDF font descriptor's numbers), read from its head, hhea and OS/2 tables."""
        data = self.font_bytes()
        tables = {}
        for k in range(struct.unpack(">H", data[4:6])[0]):
            tag, _, offset, _ = struct.unpack(">4sIII", data[12 + 16 * k:28 + 16 * k])
            tables[tag] = offset
        head, hhea, os2 = tables[b"head"], tables[b"hhea"], tables.get(b"OS/2")
        units = struct.unpack(">H", data[head + 18:head + 20])[0]
        box = struct.unpack(">4h", data[head + 36:head + 44])
        ascent, descent = struct.unpack(">2h", data[hhea + 4:hhea + 8])
        cap = struct.unpack(">h", data[os2 + 88:os2 + 90])[0] if os2 else ascent

        def em(v: float) -> int:
            return int(round(1000.0 * v / units))

        return {"box": [em(v) for v in box], "ascent": em(ascent), "descent": em(descent),
                "cap_height": em(cap)}
