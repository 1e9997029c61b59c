"""A renderer's picture to a file in the format its name says: PNG drawn in tiles and
streamed (any size, bounded memory), SVG and PDF as vector dots and lines, and the other
raster formats through Pillow from one array drawn in tiles.

``render_to_file`` is what ``pystipple render`` does after building the
renderer; ``render_report`` is the object its ``--json`` prints.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..files.formats import FileFormat, output_format
from ..render.gl.tiled import DEFAULT_TILE, render_tiled, tiled_bands
from ..render.gl.window import OffscreenWindow
from .images import check_image_output, write_image
from .label_drawing import draw_labels, widen_image
from .labels import PictureLabels, picture_labels, shifted_stipples
from .print_size import PrintLayout, apply_dot_size

if TYPE_CHECKING:
    from ..render.renderer import Renderer

STILL_KINDS = ("streamed image", "image", "vector", "page")


def check_render_output(path: str | os.PathLike[str]) -> FileFormat:
    """The output format of ``path``, checked before any work: a writable place and a
    still-image or vector format this installation can write."""
    fmt = output_format(path, STILL_KINDS)
    if fmt.kind == "page":
        from ..files.atomic import check_output_path

        check_output_path(path)
        return fmt
    check_image_output(path)
    return fmt


def render_to_file(renderer: Renderer, path: str | os.PathLike[str], layout: PrintLayout,
                   tile: int = DEFAULT_TILE, progress: bool = False,
                   metadata: dict[str, str] | None = None,
                   platform: str | None = None, label_style: str = "names",
                   label_size: str | None = None, keep_image: bool = False) -> dict[str, Any]:
    """Draw ``renderer`` at ``layout`` and write ``path``; returns what happened (seconds,
    the GL renderer's name, for vector files the dots, underlay and line paths, and with
    ``renderer.labels`` the labels: placed once for the whole picture, the canvas widened
    on the side where a margin is too narrow).  With ``keep_image`` it also returns the
    (H, W, 3) picture as ``image``: a raster file's pixels, or for a vector file or a page
    the raster of the same view, drawn after the file."""
    fmt = check_render_output(path)
    out = Path(path)
    if layout.dot_px is not None:
        apply_dot_size(renderer, layout.dot_px)
    width, height = layout.width, layout.height
    result: dict[str, Any] = {}
    start = time.perf_counter()
    if fmt.kind == "page":  # the page draws its own frames; its rest picture is drawn here
        facts = fmt.load()(out, renderer, width, height, platform=platform,
                           label_style=label_style)
        if keep_image:
            facts["image"] = render_image(renderer, layout, tile, platform)
        return {"seconds": time.perf_counter() - start, "gl_renderer": facts.pop("gl_renderer"),
                **facts}
    labels = picture_labels(renderer, width, height, label_style, label_size,
                            layout.physical_mm, platform)
    offset, right = (labels.offset, labels.right) if labels else (0, 0)
    physical = layout.physical_mm
    if physical and (offset or right):
        physical = (physical[0] * (width + offset + right) / width, physical[1])
    with OffscreenWindow(1, 1, platform=platform) as window:  # tiles bring framebuffers
        if fmt.kind == "image":
            image = render_tiled(window, renderer, width, height, tile)
            if labels:
                image = draw_labels(widen_image(image, offset, right, renderer.background),
                                    labels.layout.labels, labels.font, labels.layout.key)
            write_image(out, image)
        elif fmt.kind == "streamed image":
            text = dict(metadata or {})
            if physical:
                text["Print size"] = f"{physical[0]:.2f}x{physical[1]:.2f}mm"
            bands = tiled_bands(window, renderer, width, height, tile, progress)
            if labels:
                bands = labelled_bands(bands, labels, renderer.background)
            kept: list[np.ndarray] = []
            if keep_image:
                bands = _keeping(bands, kept)
            fmt.load()(out, width + offset + right, height, bands, text)
        else:
            from .vector import render_stipples

            stipples = render_stipples(window, renderer, width, height, tile, progress,
                                       metadata, layout.physical_mm)
            if labels:
                stipples = shifted_stipples(stipples, offset, right)
                stipples.labels = labels
            fmt.load()(out, stipples)
            result = {"dots": stipples.dot_count, "underlay": stipples.underlay is not None,
                      "line_paths": sum(len(s) for s in stipples.lines),
                      "bytes_per_dot": round(out.stat().st_size / max(stipples.dot_count, 1),
                                             2)}
        seconds = time.perf_counter() - start
        gl_renderer = window.context.renderer_name()
        if keep_image:
            if fmt.kind == "streamed image":
                image = np.concatenate(kept, axis=0)
            elif fmt.kind != "image":
                image = render_tiled(window, renderer, width, height, tile)
            result["image"] = image
    if labels:
        result["labels"] = labels.as_dict()
    return {"seconds": seconds, "gl_renderer": gl_renderer, **result}


def render_image(renderer: Renderer, layout: PrintLayout, tile: int = DEFAULT_TILE,
                 platform: str | None = None) -> np.ndarray:
    """The (H, W, 3) uint8 picture of ``renderer`` at ``layout``, drawn in tiles as
    ``render_to_file`` draws a raster file, kept in memory, with its labels where
    ``renderer.labels`` is on."""
    if layout.dot_px is not None:
        apply_dot_size(renderer, layout.dot_px)
    labels = picture_labels(renderer, layout.width, layout.height,
                            physical_mm=layout.physical_mm, platform=platform)
    with OffscreenWindow(1, 1, platform=platform) as window:
        image = render_tiled(window, renderer, layout.width, layout.height, tile)
    if labels:
        image = draw_labels(widen_image(image, labels.offset, labels.right,
                                        renderer.background),
                            labels.layout.labels, labels.font, labels.layout.key)
    return image


def _keeping(bands: Iterable[np.ndarray], kept: list[np.ndarray]) -> Iterator[np.ndarray]:
    for band in bands:
        kept.append(band.copy())  # a band buffer may be reused for the next band
        yield band


def labelled_bands(bands: Iterable[np.ndarray], labels: PictureLabels,
                   background: Sequence[float]) -> Iterator[np.ndarray]:
    """Bands of rows widened and labelled, each drawn alone (any size in bounded memory)."""
    top = 0
    for band in bands:
        yield draw_labels(widen_image(band, labels.offset, labels.right, background),
                          labels.layout.labels, labels.font, labels.layout.key, top=top)
        top += band.shape[0]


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

