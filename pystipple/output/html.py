"""The HTML figure: one self-contained page that turns in any browser (``pystipple.web``)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..files.atomic import atomic_output

if TYPE_CHECKING:
    from ..render.renderer import Renderer


def page_labels(renderer: Renderer, width: int, height: int, style: str = "names",
                platform: str | None = None) -> list[dict[str, Any]]:
    """The labels the page shows with ``renderer.labels`` on: each structure's text at the
    world point its still picture's label points to (``plan_labels``), so the page keeps
    it on that point as the view turns; [] with labels off."""
    if not getattr(renderer, "labels", False):
        return []
    from .labels import draw_id_pass, plan_labels

    ids = draw_id_pass(renderer, (width, height), platform=platform)
    layout = plan_labels(renderer, (width, height), style=style, widen=False, ids=ids)
    out = []
    for label in layout.labels:
        # the point of its own structure (behind a see-through one it is not the front's)
        point = ids.world_at(label.actor, label.anchor_px)
        if np.all(np.isfinite(point)):
            out.append({"text": label.text, "actor": label.actor,
                        "position": [float(v) for v in point]})
    return out


def write_figure(path: str | os.PathLike[str], renderer: Renderer, width: int, height: int,
                 platform: str | None = None, label_style: str = "names") -> dict[str, Any]:
    """Write ``renderer``'s figure page at ``width`` x ``height`` to ``path`` atomically.

    The native picture of the camera as it is becomes the page's rest picture (shown
    where WebGL is missing); nothing is left at ``path`` if anything fails.

    Returns
    -------
    dict
        ``faces``, ``bytes``, ``bytes_per_triangle``, ``payload_bytes`` and
        ``gl_renderer`` (the GL that drew the rest picture).

    Examples
    --------
    >>> from pystipple.scene.pipeline import build_renderer
    >>> renderer = build_renderer("scenes/kidney.toml")  # doctest: +SKIP
    >>> facts = write_figure("kidney.html", renderer, 512, 512)  # doctest: +SKIP
    >>> facts["faces"]  # doctest: +SKIP
    30000
    """
    page, facts = figure_text(renderer, width, height, platform, label_style)
    with atomic_output(Path(path)) as tmp:
        Path(tmp).write_bytes(page.encode("latin-1"))  # one byte a character (web.page)
    return facts


def figure_text(renderer: Renderer, width: int, height: int, platform: str | None = None,
                label_style: str = "names") -> tuple[str, dict[str, Any]]:
    """(page, facts) of ``write_figure``, in memory (``pystipple.notebook.figure``); the
    page's characters are all below 256 (``web.page.figure_html``).

    Examples
    --------
    >>> page, facts = figure_text(renderer, 64, 64)  # doctest: +SKIP
    >>> page.startswith("<!DOCTYPE html>"), facts["faces"]  # doctest: +SKIP
    (True, 12)
    """
    from ..render.gl.tiled import render_tiled
    from ..render.gl.window import OffscreenWindow
    from ..web.page import figure_page

    labels = page_labels(renderer, width, height, label_style, platform)
    with OffscreenWindow(1, 1, platform=platform) as window:
        rest = render_tiled(window, renderer, width, height, min(max(width, height), 2048))
        gl_renderer = window.context.renderer_name()
    page, facts = figure_page(renderer, width, height, rest, labels)
    return page, {**facts, "gl_renderer": gl_renderer}
