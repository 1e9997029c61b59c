"""The library API: labels for a renderer's picture, the id pass drawn here.

``label_layout`` is what a user's own program (legacy GL, a VTK pipeline)
calls to label its pictures; ``plan_labels`` is the same with the whole
placement (canvas, what was left out, the key) and is what ``render`` and
``animate`` use.  The id pass is the renderer's attribute pass
(``OffscreenWindow.render_attributes``); placement is ``render.labels.placement``.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..render.labels.font import LabelFont
from ..render.labels.placement import (Label, LabelLayout, LabelRequest, Point, Spacing,
                                       place_labels)

if TYPE_CHECKING:
    from ..render.camera import Camera
    from ..render.renderer import Renderer

LABEL_STYLES = ("names", "numbers")
ID_PASS_SIDE = 1024  # the id pass of a bigger picture is drawn smaller and scaled up


@dataclass(frozen=True)
class IdPass:
    """What placement needs of one frame: actor index per pixel (-1: none) and the world
    position each pixel shows (NaN where none), top row first, at ``scale`` of the picture."""

    ids: np.ndarray
    world: np.ndarray
    scale: float = 1.0


def captions(renderer: Renderer) -> list[tuple[int, str, str]]:
    """(actor index, caption, name) of each visible actor that has a caption."""
    return [(k, a.caption, a.name) for k, a in enumerate(renderer.actors)
            if a.visible and a.caption]


def draw_id_pass(renderer: Renderer, size: tuple[int, int],
                 camera: Camera | None = None, platform: str | None = None) -> IdPass:
    """The actor-id pass of ``renderer`` seen by ``camera`` (default its own) at ``size``,
    drawn at most ``ID_PASS_SIDE`` pixels on a side."""
    from ..render.gl.window import OffscreenWindow

    width, height = (int(v) for v in size)
    scale = min(1.0, ID_PASS_SIDE / max(width, height))
    w, h = max(1, round(width * scale)), max(1, round(height * scale))
    kept = renderer.camera
    if camera is not None:
        renderer.camera = camera
    try:
        with OffscreenWindow(w, h, platform=platform) as window:
            passes = window.render_attributes(renderer)
    finally:
        renderer.camera = kept
    ids = passes["actor"]
    world = np.full(ids.shape + (3,), np.nan)
    for k, actor in enumerate(renderer.actors):
        mask = ids == k
        if mask.any():
            world[mask] = passes["position"][mask] + actor.mapper.anchor
    return IdPass(ids, world, scale)


def requests_for(renderer: Renderer, font: LabelFont, style: str = "names"
                 ) -> tuple[list[LabelRequest], list[str]]:
    """One request per captioned actor, and the key's lines (numbers style)."""
    if style not in LABEL_STYLES:
        raise InputError(f"expected one of {', '.join(LABEL_STYLES)}, got {style!r}", "labels",
                         "label style")
    requests, key = [], []
    for number, (k, text, name) in enumerate(captions(renderer), start=1):
        shown = str(number) if style == "numbers" else text
        requests.append(LabelRequest(k, shown, font.size(shown), name))
        if style == "numbers":
            key.append(f"{number}  {text}")
    return requests, key


def plan_labels(renderer: Renderer, size: tuple[int, int], font: LabelFont | None = None, *,
                style: str = "names", camera: Camera | None = None, widen: bool = True,
                ids: IdPass | None = None, hints: Mapping[int, Point] | None = None,
                sides: Mapping[int, str] | None = None,
                columns: tuple[float, float] | None = None,
                platform: str | None = None) -> LabelLayout:
    """The labels of ``renderer``'s picture at ``size`` (W, H pixels), placed once for the
    whole picture (a tiled or print-size render too): the id pass is drawn (or ``ids``
    used) and the labels placed in its margins, in pixels of the picture (scaled up
    when the id pass was drawn smaller).  ``hints``, ``sides`` and ``columns`` are
    ``place_labels``'s, in picture pixels."""
    font = font or LabelFont()
    if ids is None:
        ids = draw_id_pass(renderer, size, camera, platform)
    scale = ids.scale
    requests, key = requests_for(renderer, font, style)
    shrunk = [LabelRequest(r.actor, r.text, (r.size[0] * scale, r.size[1] * scale), r.name)
              for r in requests]
    key_sizes = [(line, (font.size(line)[0] * scale, font.size(line)[1] * scale)) for line in key]
    spacing = Spacing.for_text(font.line_height * scale)
    layout = place_labels(ids.ids, shrunk, spacing, widen=widen,
                          hints={k: (x * scale, y * scale) for k, (x, y) in (hints or {}).items()},
                          sides=sides,
                          columns=None if columns is None else
                          (columns[0] * scale, columns[1] * scale),
                          key=key_sizes)
    return scaled(layout, 1.0 / scale, (int(size[0]), int(size[1])))


def scaled(layout: LabelLayout, factor: float, size: tuple[int, int]) -> LabelLayout:
    """``layout``, placed on an id pass drawn smaller, in the picture's pixels: every
    coordinate times ``factor`` (the texts were measured at the smaller size), the
    widening rounded up to whole pixels."""
    if factor == 1.0:
        return layout
    from ..render.labels.placement import KeyLine

    offset = int(np.ceil(layout.offset * factor - 1e-6))
    dx = offset - layout.offset * factor

    def point(p: Point) -> Point:
        return (p[0] * factor + dx, p[1] * factor)

    def box(b: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
        return (b[0] * factor + dx, b[1] * factor, b[2] * factor + dx, b[3] * factor)

    labels = tuple(Label(a.text, point(a.anchor_px), box(a.box_px),
                         (point(a.leader[0]), point(a.leader[1])), a.side, a.actor, a.name,
                         a.opacity) for a in layout.labels)
    key = tuple(KeyLine(k.text, box(k.box_px)) for k in layout.key)
    return LabelLayout(labels, (size[0] + 2 * offset, size[1]), offset, layout.left_out, key)


def label_layout(renderer: Renderer, camera: Camera | None = None,
                 size: tuple[int, int] = (512, 512), *, font_px: float = 12.0,
                 style: str = "names") -> list[Label]:
    """Labels with leader lines for ``renderer``'s picture seen by ``camera`` at ``size``.

    Parameters
    ----------
    renderer
        The actors to label: every visible actor with a caption (``Actor.caption``,
        its name by default; ``None`` leaves it out).
    camera
        The view (default ``renderer.camera``); not changed.
    size
        The picture's (width, height) in pixels.
    font_px
        Text height in pixels (Pillow's bundled font, ``render.labels.font.LabelFont``).
    style
        ``names`` (the captions) or ``numbers`` (1, 2, ...; ``plan_labels`` gives the key).

    Returns
    -------
    list of Label
        Anchors, text boxes and leaders in pixels of the picture, y down.  Where a
        margin is too narrow the labels are placed for a canvas widened on both
        sides; ``plan_labels`` says by how much (``LabelLayout.offset``).

    Examples
    --------
    >>> from pystipple.geometry.mesh import Mesh
    >>> from pystipple.render import Renderer
    >>> import trimesh
    >>> renderer = Renderer()
    >>> ball = trimesh.creation.icosphere(2)
    >>> _ = renderer.add_actor(Mesh(ball.vertices, ball.faces, name="ball"))
    >>> _ = renderer.reset_camera()
    >>> [label.text for label in label_layout(renderer, size=(96, 96))]
    ['ball']
    """
    camera = copy.deepcopy(camera) if camera is not None else None
    return list(plan_labels(renderer, size, LabelFont(font_px), style=style,
                            camera=camera).labels)


# -- labels in the outputs ----------------------------------------------------------------
@dataclass(frozen=True)
class PictureLabels:
    """A picture's labels as its writers need them: the placement and the font."""

    layout: LabelLayout
    font: LabelFont

    @property
    def offset(self) -> int:
        return self.layout.offset

    def as_dict(self) -> dict[str, object]:
        return {**self.layout.as_dict(), "font": self.font.family,
                "font_px": self.font.pixels}


def label_font(size_text: str | None, dpi: float | None) -> LabelFont:
    """The font at ``--label-size`` (``12``, ``8pt``) for a picture at ``dpi`` (None: on
    screen)."""
    from ..render.labels.font import font_pixels, parse_font_size

    size, unit = parse_font_size(size_text) if size_text else (None, "px")
    return LabelFont(font_pixels(size, unit, dpi))


def picture_labels(renderer: Renderer, width: int, height: int, style: str = "names",
                   size_text: str | None = None,
                   physical_mm: tuple[float, float] | None = None,
                   platform: str | None = None) -> PictureLabels | None:
    """The labels of a still picture (None when the renderer's labels are off), placed once
    for the whole picture, whatever its tiles."""
    if not getattr(renderer, "labels", False):
        return None
    dpi = width / (physical_mm[0] / 25.4) if physical_mm else None
    font = label_font(size_text, dpi)
    return PictureLabels(plan_labels(renderer, (width, height), font, style=style,
                                     platform=platform), font)


def shifted_stipples(stipples, offset: int):
    """``stipples`` (``output.dots.Stipples``) on a canvas ``offset`` pixels wider each side."""
    import dataclasses

    if not offset:
        return stipples
    structures = [dataclasses.replace(s, x=s.x + offset) for s in stipples.structures]
    lines = [dataclasses.replace(s, paths=[np.asarray(p, dtype=np.float64) + (offset, 0.0)
                                           for p in s.paths]) for s in stipples.lines]
    physical = stipples.physical_size_mm
    if physical:
        physical = (physical[0] * (stipples.width + 2 * offset) / stipples.width, physical[1])
    left, top = stipples.underlay_origin
    return dataclasses.replace(stipples, width=stipples.width + 2 * offset,
                               structures=structures, lines=lines, physical_size_mm=physical,
                               underlay_origin=(left + offset, top))
