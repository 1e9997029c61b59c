"""A renderer's picture to a file in the format its name says: PNG drawn in tiles and
streamed (any size, bounded memory), SVG and PDF as vector dots and lines, and the other
raster formats through Pillow from one array drawn in tiles.

``render_to_file`` is what ``pystipple render`` does after building the
renderer; ``render_report`` is the object its ``--json`` prints.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..files.formats import FileFormat, output_format
from ..render.gl.tiled import DEFAULT_TILE, render_tiled, tiled_bands
from ..render.gl.window import OffscreenWindow
from .images import check_image_output, write_image
from .print_size import PrintLayout, apply_dot_size

if TYPE_CHECKING:
    from ..render.renderer import Renderer

STILL_KINDS = ("streamed image", "image", "vector")


def check_render_output(path: str | os.PathLike[str]) -> FileFormat:
    """The output format of ``path``, checked before any work: a writable place and a
    still-image or vector format this installation can write."""
    check_image_output(path)
    return output_format(path, STILL_KINDS)


def render_to_file(renderer: Renderer, path: str | os.PathLike[str], layout: PrintLayout,
                   tile: int = DEFAULT_TILE, progress: bool = False,
                   metadata: dict[str, str] | None = None,
                   platform: str | None = None) -> dict[str, Any]:
    """Draw ``renderer`` at ``layout`` and write ``path``; returns what happened (seconds,
    the GL renderer's name, and for vector files the dots, underlay and line paths)."""
    fmt = check_render_output(path)
    out = Path(path)
    if layout.dot_px is not None:
        apply_dot_size(renderer, layout.dot_px)
    width, height = layout.width, layout.height
    result: dict[str, Any] = {}
    start = time.perf_counter()
    with OffscreenWindow(1, 1, platform=platform) as window:  # tiles bring framebuffers
        if fmt.kind == "image":
            write_image(out, render_tiled(window, renderer, width, height, tile))
        elif fmt.kind == "streamed image":
            text = dict(metadata or {})
            if layout.physical_mm:
                text["Print size"] = f"{layout.physical_mm[0]:.2f}x{layout.physical_mm[1]:.2f}mm"
            fmt.load()(out, width, height,
                       tiled_bands(window, renderer, width, height, tile, progress), text)
        else:
            from .vector import render_stipples

            stipples = render_stipples(window, renderer, width, height, tile, progress,
                                       metadata, layout.physical_mm)
            fmt.load()(out, stipples)
            result = {"dots": stipples.dot_count, "underlay": stipples.underlay is not None,
                      "line_paths": sum(len(s) for s in stipples.lines),
                      "bytes_per_dot": round(out.stat().st_size / max(stipples.dot_count, 1),
                                             2)}
        seconds = time.perf_counter() - start
        gl_renderer = window.context.renderer_name()
    return {"seconds": seconds, "gl_renderer": gl_renderer, **result}


def render_report(path: str | os.PathLike[str], width: int, height: int, renderer: Renderer,
                  render_ms: float, gl_renderer: str, stages: dict[str, Any] | None = None,
                  **extra: Any) -> dict[str, Any]:
    """What ``--json`` prints for one render, whatever the output format; ``stages``: the
    build's (``BuildStages.as_dict``)."""
    from ..scene.pipeline import structure_settings

    frame = renderer.last_frame
    first = frame[0] if frame else {}
    return {"output": str(path), "width": width, "height": height,
            "faces": sum(f["faces"] for f in frame),
            "cube_size": first.get("cube_size"), "level": first.get("level"),
            "render_ms": round(render_ms, 3), "gl_renderer": gl_renderer, **extra,
            # seconds per stage: the build's (a scene's), then drawing (with writing, for PNG)
            "stages": {**(stages or {}), "draw": round(render_ms / 1000.0, 3)},
            "actors": frame, **structure_settings(renderer)}

