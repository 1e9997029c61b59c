"""Exports of the view at rest: PNG, SVG and PDF written by ``pystipple render``'s own code.

The picture is the saved scene's: a renderer with fresh cube levels that
start from the edges shown (``ViewEngine.rest_renderer``), drawn by
``output.write.render_to_file`` at the view's pixel size or at a print
size and resolution.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from ..errors import InputError
from ..output.print_size import PrintLayout, print_layout

FORMATS = ("png", "svg", "pdf")
MAX_SIDE = 16384


def export_layout(width, height, print_size=None, dpi=None) -> PrintLayout:
    """The layout ``render --size W H [--print-size P] [--dpi D]`` would use (dpi as text)."""
    if dpi is not None:
        try:
            dpi = float(dpi)
        except (TypeError, ValueError):
            raise InputError(f"expected a number, got {dpi!r}", "export", "dpi") from None
        if not 0 < dpi < 1e5:
            raise InputError(f"must lie in (0, 100000), got {dpi!r}", "export", "dpi")
    layout = print_layout((width, height), print_size or None, dpi)
    if not (1 <= layout.width <= MAX_SIDE and 1 <= layout.height <= MAX_SIDE):
        raise InputError(f"{layout.width} x {layout.height} pixels: each side must lie in "
                         f"[1, {MAX_SIDE}]", "export", "print_size")
    return layout


def export_view(renderer, fmt, layout, metadata, platform=None, label_style="names") -> bytes:
    """The file ``pystipple render`` writes for ``renderer`` at ``layout``, as bytes."""
    from ..output.write import render_to_file

    if fmt not in FORMATS:
        raise InputError(f"expected one of {', '.join(FORMATS)}, got {fmt!r}", "export", "format")
    with tempfile.TemporaryDirectory(prefix="pystipple-export-") as folder:
        out = Path(folder) / f"view.{fmt}"
        render_to_file(renderer, out, layout, metadata=metadata, platform=platform,
                       label_style=label_style)
        return out.read_bytes()
