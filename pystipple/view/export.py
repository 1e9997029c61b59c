"""Exports of the view at rest: PNG, SVG and PDF through the code ``pystipple render`` uses.

The picture is the saved scene's: a renderer with fresh cube levels that
start from the edges shown (``ViewEngine.rest_renderer``), drawn at the
pixel size of ``--size`` or of a print size and resolution.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from ..errors import InputError
from ..output.print_size import DEFAULT_DPI, parse_print_size_mm, pixels_for

FORMATS = ("png", "svg", "pdf")
MAX_SIDE = 16384


def print_layout(width, height, print_size=None, dpi=None):
    """(width, height, physical size in mm or None) as ``render`` works them out."""
    if dpi is not None:
        try:
            dpi = float(dpi)
        except (TypeError, ValueError):
            raise InputError(f"expected a number, got {dpi!r}", "export", "dpi") from None
        if not (dpi > 0 and dpi < 1e5):
            raise InputError(f"must lie in (0, 100000), got {dpi!r}", "export", "dpi")
    physical = None
    if print_size:
        physical = parse_print_size_mm(print_size, "print_size")
        width, height = (pixels_for(v, dpi or DEFAULT_DPI) for v in physical)
    elif dpi:
        physical = tuple(25.4 * v / dpi for v in (width, height))
    if not (1 <= width <= MAX_SIDE and 1 <= height <= MAX_SIDE):
        raise InputError(f"{width} x {height} pixels: each side must lie in [1, {MAX_SIDE}]",
                         "export", "print_size")
    return int(width), int(height), physical


def export_view(window, renderer, fmt, width, height, physical, metadata) -> bytes:
    """The file ``pystipple render`` writes for ``renderer`` at ``width`` x ``height``."""
    from ..output.png_stream import write_png_bands
    from ..render.gl.tiled import tiled_bands

    if fmt not in FORMATS:
        raise InputError(f"expected one of {', '.join(FORMATS)}, got {fmt!r}", "export", "format")
    with tempfile.TemporaryDirectory(prefix="pystipple-export-") as folder:
        out = Path(folder) / f"view.{fmt}"
        if fmt == "png":
            text = dict(metadata)
            if physical:
                text["Print size"] = f"{physical[0]:.2f}x{physical[1]:.2f}mm"
            write_png_bands(out, width, height, tiled_bands(window, renderer, width, height),
                            text)
        else:
            from ..output.pdf import write_pdf
            from ..output.svg import write_svg
            from ..render.gl.vector import render_stipples

            stipples = render_stipples(window, renderer, width, height, metadata=metadata,
                                       physical_size_mm=physical)
            (write_svg if fmt == "svg" else write_pdf)(out, stipples)
        return out.read_bytes()
