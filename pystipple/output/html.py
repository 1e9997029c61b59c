"""The HTML figure: one self-contained page that turns in any browser (``pystipple.web``)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..files.atomic import atomic_output

if TYPE_CHECKING:
    from ..render.renderer import Renderer


def write_figure(path: str | os.PathLike[str], renderer: Renderer, width: int, height: int,
                 platform: str | None = None) -> dict[str, Any]:
    """Write ``renderer``'s figure page at ``width`` x ``height`` to ``path`` atomically.

    The native picture of the camera as it is becomes the page's rest picture (shown
    where WebGL is missing); nothing is left at ``path`` if anything fails.

    Returns
    -------
    dict
        ``faces``, ``bytes``, ``bytes_per_triangle``, ``geometry_bytes`` and
        ``gl_renderer`` (the GL that drew the rest picture).

    Examples
    --------
    >>> import pystipple as ps, trimesh
    >>> from pystipple.geometry.mesh_files import from_trimesh
    >>> r = ps.Renderer(); r.add_actor(ps.Actor(from_trimesh(trimesh.creation.box())))
    >>> r.reset_camera()
    >>> write_figure("box.html", r, 128, 128)["faces"]  # doctest: +SKIP
    12
    """
    from ..render.gl.tiled import render_tiled
    from ..render.gl.window import OffscreenWindow
    from ..web.page import figure_page

    with OffscreenWindow(1, 1, platform=platform) as window:
        rest = render_tiled(window, renderer, width, height, min(max(width, height), 2048))
        gl_renderer = window.context.renderer_name()
    page, facts = figure_page(renderer, width, height, rest)
    with atomic_output(Path(path)) as tmp:
        Path(tmp).write_bytes(page.encode("latin-1"))  # one byte a character (web.page)
    return {**facts, "gl_renderer": gl_renderer}
