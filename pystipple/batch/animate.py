"""An animation of one input: a turn and/or a zoom, written as GIF, WebP, APNG, MP4, or a folder
of PNG, SVG or PDF frames.

Frames are drawn in this process (in a split window where that pays), or
spread over worker processes with their cube levels replayed first
(``batch.frames``), so they equal a serial render pixel for pixel.
"""

from __future__ import annotations

from typing import Any

import dataclasses
import os
import time
from pathlib import Path

from ..analysis.animation import (apply_sequence_defaults, check_animation_output, render_sequence,
                                  write_animation)
from ..errors import InputError, PystippleError
from ..scene.options import RenderOptions
from ..scene.pipeline import build_renderer, structure_settings
from .frames import chunks, level_schedule
from .tasks import render_frames

FRAME_FORMATS = ("png", "svg", "pdf")
SPLITS = ("auto", "on", "off")


def default_rotation(frames: int, zoom: tuple | None) -> float:
    """A full turn without a zoom, stopping one step short so the loop is seamless (a full
    turn would repeat the first frame at the end); none with one."""
    return 0.0 if zoom else 360.0 * (frames - 1) / frames


def animate(renderer, source: str | os.PathLike, options: RenderOptions,
            output: str | os.PathLike, frames: int = 36, rotate: float | None = None,
            zoom: tuple | None = None, fps: float = 15.0, frame_format: str = "png",
            workers: int = 1, split: str = "auto", progress: bool = True,
            metadata: dict | None = None, lod_chosen: bool = False) -> dict:
    """Render ``frames`` frames of ``renderer`` (built from ``source`` with ``options``;
    workers rebuild it from them) turning by ``rotate`` degrees and zooming from
    ``zoom[0]`` to ``zoom[1]``, and write ``output``.  Returns the ``--json`` report.
    ``lod_chosen``: the renderer's levels of detail are ``auto`` because the frames pay
    for them (``lod_where_it_pays``, a step before the renderer is made)."""
    width, height = options.size
    out = check_animation_output(output)  # before any work: no partial output
    if frame_format not in FRAME_FORMATS:
        raise InputError(f"expected one of {', '.join(FRAME_FORMATS)}, got {frame_format!r}",
                         "animation", "format")
    if split not in SPLITS:
        raise InputError(f"expected one of {', '.join(SPLITS)}, got {split!r}", "animation",
                         "split")
    vector = frame_format != "png"
    if vector and out.suffix:
        raise InputError(f"--format {frame_format} writes frames into a folder; give a folder "
                         f"name, not a {out.suffix} file", out)
    path_zoom = tuple(zoom) if zoom else (1.0, 1.0)
    turn = default_rotation(frames, zoom) if rotate is None else rotate
    if lod_chosen and workers > 1:
        options = options.replace(lod="auto")  # workers rebuild the renderer from options
    start = time.perf_counter()
    images, levels = [], []
    if workers > 1 and not vector:
        images, levels = _on_workers(renderer, source, options, frames, turn, path_zoom,
                                     workers, progress)
    else:
        with _window(renderer, width, height, vector, split, options.platform) as window:
            for image, record in render_sequence(renderer, window, frames, turn, path_zoom,
                                                 progress=progress):
                if vector:
                    from ..output.vector import render_stipples

                    image = render_stipples(window, renderer, width, height, metadata=metadata)
                images.append(image)
                levels.append([None if s is None else s.level for s in record["states"]])
    labels = None
    if renderer.labels:
        images, labels = _labelled(renderer, images, options, frames, turn, path_zoom, vector)
        width = labels["canvas"][0]
    seconds = time.perf_counter() - start
    if vector:
        from ..output.vector import write_vector_frames

        write_vector_frames(out, images, "." + frame_format)
    else:
        write_animation(out, images, fps=fps)
    return {"output": str(out), "frames": len(images), "width": width, "height": height,
            "rotate": turn, "zoom": list(path_zoom), "seconds": round(seconds, 3),
            "levels": levels, "lod_default": "auto" if lod_chosen else None,
            **({"labels": labels} if labels else {}), **structure_settings(renderer)}


def _labelled(renderer, images, options: RenderOptions, frames: int, turn: float,
              zoom: tuple, vector: bool) -> tuple[list, dict]:
    """The frames with their labels, tracked over the sequence on one widened canvas, and
    what ``--json`` says of them."""
    from ..analysis.animation import camera_path
    from ..output.label_drawing import draw_labels, widen_image
    from ..output.labels import PictureLabels, label_font, sequence_labels, shifted_stipples

    font = label_font(options.label_size, None)
    layouts = sequence_labels(renderer, camera_path(renderer.camera, frames, turn, zoom),
                              options.size, font, options.label_style, options.platform)
    out: list[Any] = []
    for image, layout in zip(images, layouts):
        if vector:
            out.append(dataclasses.replace(shifted_stipples(image, layout.offset, layout.right),
                                           labels=PictureLabels(layout, font)))
        else:
            out.append(draw_labels(widen_image(image, layout.offset, layout.right,
                                               renderer.background),
                                   layout.labels, font, layout.key))
    seen = {a.name for layout in layouts for a in layout.labels}
    never = sorted({name for layout in layouts for name in layout.left_out} - seen)
    return out, {"canvas": list(layouts[0].canvas),
                 "widened_by": layouts[0].offset + layouts[0].right,
                 "widened_left": layouts[0].offset,
                 "font": font.family, "font_px": font.pixels, "never_visible": never,
                 "frames": [[a.name for a in layout.labels] for layout in layouts]}


def lod_where_it_pays(scene, options: RenderOptions, frames: int):
    """``(scene, chosen)``: a built ``scene`` whose structures draw levels of detail at
    ``auto`` where the frames likely recover the levels' build (``render.lod.levels_pay``),
    when neither --lod nor a scene lod key says otherwise; else ``scene`` as it is (a
    short animation of a new mesh would spend more on the build than it saves).  A step
    between the build and the renderer (it needs the surfaces' face counts)."""
    from ..render.level_service import AUTO_MIN_FACES
    from ..render.lod import levels_pay

    drawn = [b for b in scene.built if b.visible and b.mesh is not None]
    if options.lod is not None or any(b.property.lod is not None for b in drawn):
        return scene, False
    big = [b.mesh.face_count for b in drawn if b.mesh.face_count >= AUTO_MIN_FACES]
    if not big or not any(levels_pay(faces, frames) for faces in big):
        return scene, False
    return scene.with_properties(lambda prop: prop.replace(lod="auto")), True


def _window(renderer, width, height, vector, split, platform):
    """A SplitWindow where ``split`` asks for one (raster frames only), else an OffscreenWindow."""
    from ..render.gl.split_window import SplitWindow, split_pays
    from ..render.gl.window import OffscreenWindow

    if not vector and (split == "on" or (split == "auto" and split_pays(renderer))):
        return SplitWindow(width, height, parts=2, platform=platform)
    return OffscreenWindow(width, height, platform=platform)


def _on_workers(renderer, source, options, frames, rotate, zoom, workers, progress):
    from .local_pool import LocalPool

    # the path zooms each frame; workers draw without bars (the client draws the one bar)
    worker_options = options.replace(zoom=1.0, progress=False)
    with LocalPool(min(workers, frames)) as pool:
        return render_animation(str(Path(source).resolve()), worker_options, frames, rotate,
                                zoom, pool, progress=progress, renderer=renderer)


def render_animation(input_path, options, count, rotate, zoom, pool, progress=False,
                     renderer=None):
    """The frames of one animation rendered on ``pool``, in order, and each frame's levels.

    ``options`` are the workers' RenderOptions; ``renderer`` (default: built
    here from ``input_path`` and ``options``) replays the cube levels.  The
    result equals ``analysis.animation.render_sequence`` on one window, pixel
    for pixel.
    """
    height = options.height
    if renderer is None:
        renderer, _ = build_renderer(input_path, options)
    saved = apply_sequence_defaults(renderer, tuple(zoom))  # as render_sequence draws the frames
    try:
        schedule = level_schedule(renderer, height, count, rotate, zoom)
    finally:
        for actor, prop in zip(renderer.actors, saved):
            actor.property = prop
    after = []  # each frame's level per actor (None for a hidden one), as animate --json says
    for saved in schedule[1:]:
        it = iter(saved)
        after.append([next(it)[1] if a.visible else None for a in renderer.actors])
    path = (count, rotate, tuple(zoom))
    pieces = chunks(count, 2 * getattr(pool, "workers", 2))  # two runs per worker balance the load
    tasks = [(input_path, options, path, idx, [schedule[k] for k in idx]) for idx in pieces]
    images = [None] * count
    bar = None
    if progress:
        from ..files.progress import progress_bar

        bar = progress_bar(total=count, desc="frames", unit="frame")
    try:
        for _, result in pool.run(render_frames, tasks):
            if result["status"] != "done":
                raise PystippleError(f"{input_path}: {result['message']}")
            for k, image in zip(result["frames"], result["images"]):
                images[k] = image
            if bar is not None:
                bar.update(len(result["frames"]))
    finally:
        if bar is not None:
            bar.close()
    return images, after
