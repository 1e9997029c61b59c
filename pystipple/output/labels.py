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
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..render.labels.font import LabelFont
from ..render.labels.placement import (KeyLine, Label, LabelLayout, LabelRequest, Point,
                                       Spacing, place_labels)

if TYPE_CHECKING:
    from .dots import Stipples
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


def id_pass_size(size: tuple[int, int]) -> tuple[float, tuple[int, int]]:
    """The scale and (w, h) an id pass of a ``size`` picture is drawn at: at most
    ``ID_PASS_SIDE`` pixels on a side."""
    width, height = (int(v) for v in size)
    scale = min(1.0, ID_PASS_SIDE / max(width, height))
    return scale, (max(1, round(width * scale)), max(1, round(height * scale)))


def draw_id_pass(renderer: Renderer, size: tuple[int, int],
                 camera: Camera | None = None, platform: str | None = None) -> IdPass:
    """The actor-id pass of ``renderer`` seen by ``camera`` (default its own) at ``size``,
    drawn at most ``ID_PASS_SIDE`` pixels on a side."""
    from ..render.gl.window import OffscreenWindow

    scale, (w, h) = id_pass_size(size)
    kept = renderer.camera
    if camera is not None:
        renderer.camera = camera
    try:
        with OffscreenWindow(w, h, platform=platform) as window:
            passes = window.render_attributes(renderer)
    finally:
        renderer.camera = kept
    return id_pass(passes, renderer, scale)


def id_pass(passes: dict[str, np.ndarray], renderer: Renderer, scale: float = 1.0) -> IdPass:
    """The ``IdPass`` of an attribute pass (``OffscreenWindow.render_attributes``)."""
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
    key_sizes = [(line, (font.size(line)[0] * scale, font.size(line)[1] * scale))
                 for line in key]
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


def label_data(renderer: Renderer, camera: Camera | None = None,
               size: tuple[int, int] = (512, 512), *, font_px: float = 12.0,
               style: str = "names", widen: bool = True) -> dict[str, object]:
    """The whole placement of ``renderer``'s labels as plain, JSON-serialisable data.

    What a page drawing its own picture (an HTML figure, a notebook) needs to
    draw the labels over it: the same placement ``render`` draws.

    Parameters
    ----------
    renderer
        The actors to label (see ``label_layout``).
    camera
        The view (default ``renderer.camera``); not changed.
    size
        The picture's (width, height) in pixels.
    font_px
        Text height in pixels.
    style
        ``names`` or ``numbers`` (then ``key`` holds the key's lines).
    widen
        Place for a canvas widened on both sides where a margin is too narrow
        (``widened_by`` says by how much); without, labels that do not fit are
        left out.

    Returns
    -------
    dict
        ``canvas`` [w, h], ``widened_by`` (pixels, both sides together), ``placed``
        (per label: ``name``, ``text``, ``side``, ``anchor`` [x, y], ``box`` [left, top,
        right, bottom], ``leader`` [[x, y], [x, y]], ``opacity``; pixels of the
        canvas, y down), ``left_out`` (name -> reason), ``key``, ``font`` and
        ``font_px``.

    Examples
    --------
    >>> import json, trimesh
    >>> from pystipple.render import Renderer
    >>> from pystipple.geometry.mesh import Mesh
    >>> renderer = Renderer()
    >>> ball = trimesh.creation.icosphere(2)
    >>> _ = renderer.add_actor(Mesh(ball.vertices, ball.faces, name="ball"))
    >>> _ = renderer.reset_camera()
    >>> data = label_data(renderer, size=(96, 96))
    >>> [label["text"] for label in json.loads(json.dumps(data))["placed"]]
    ['ball']
    """
    font = LabelFont(font_px)
    camera = copy.deepcopy(camera) if camera is not None else None
    layout = plan_labels(renderer, size, font, style=style, camera=camera, widen=widen)
    return PictureLabels(layout, font).as_dict()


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


def shifted_stipples(stipples: Stipples, offset: int) -> Stipples:
    """``stipples`` on a canvas ``offset`` pixels wider each side."""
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


# -- labels in motion ---------------------------------------------------------------------
FADE_FRAMES = 3  # a label fades in over this many frames, and out over as many


class LabelTrack:
    """Labels over a sequence of frames, each placed knowing the one before: an anchor is
    a point on its surface, followed (projected into the next frame) while it stays
    visible and well inside its structure; a label keeps its side (``Spacing.hysteresis``)
    and its column keeps clear of ``columns``, one box for all frames.

    ``add`` places one frame; ``layouts`` gives every frame on one canvas (the widest
    frame's), each label's opacity ramped over ``fade`` frames where its structure comes
    into or goes out of view (not at the sequence's ends).  ``live`` is ``add`` for a
    sequence whose end is not known (the viewer): frames are not kept, the canvas is not
    widened (what does not fit is left out), and labels fade in only.
    """

    def __init__(self, renderer: Renderer, size: tuple[int, int], font: LabelFont,
                 style: str = "names", columns: tuple[float, float] | None = None,
                 fade: int = FADE_FRAMES) -> None:
        self.renderer, self.size, self.font, self.style = renderer, size, font, style
        self.columns, self.fade = columns, fade
        self.frames: list[LabelLayout] = []
        self._world: dict[int, np.ndarray] = {}  # actor -> its anchor's world point
        self._sides: dict[int, str] = {}
        self._shown_for: dict[int, int] = {}  # actor -> frames shown in a row (live)

    def live(self, ids: IdPass, camera: Camera) -> LabelLayout:
        """Place one frame of an open-ended sequence, fading new labels in."""
        layout = self._place(ids, camera, widen=False)
        self._shown_for = {a.actor: self._shown_for.get(a.actor, 0) + 1 for a in layout.labels}
        return replace(layout, labels=tuple(
            replace(a, opacity=min(1.0, self._shown_for[a.actor] / (self.fade + 1)))
            for a in layout.labels))

    def add(self, ids: IdPass, camera: Camera) -> LabelLayout:
        """Place the frame whose id pass is ``ids``, seen by ``camera``."""
        layout = self._place(ids, camera)
        self.frames.append(layout)
        return layout

    def _place(self, ids: IdPass, camera: Camera, widen: bool = True) -> LabelLayout:
        from ..render.projection import to_pixels

        width, height = self.size
        hints: dict[int, Point] = {}
        if self._world:
            actors = list(self._world)
            clip = camera.projection_matrix(width / height) @ camera.view_matrix()
            xy = to_pixels(clip, np.array([self._world[k] for k in actors]), width, height)
            hints = {k: (float(p[0]), float(p[1])) for k, p in zip(actors, xy)
                     if np.all(np.isfinite(p[:2]))}
        layout = plan_labels(self.renderer, self.size, self.font, style=self.style, ids=ids,
                             hints=hints, sides=self._sides, columns=self.columns,
                             widen=widen)
        world, sides = {}, {}
        for label in layout.labels:
            x, y = label.anchor_px[0] - layout.offset, label.anchor_px[1]
            kept = hints.get(label.actor)
            if kept is not None and abs(kept[0] - x) < 1e-6 and abs(kept[1] - y) < 1e-6:
                world[label.actor] = self._world[label.actor]  # the same point, no drift
            else:
                row = min(int(y * ids.scale), ids.world.shape[0] - 1)
                col = min(int(x * ids.scale), ids.world.shape[1] - 1)
                world[label.actor] = ids.world[row, col]
            sides[label.actor] = label.side
        self._world, self._sides = world, sides
        return layout

    def layouts(self) -> list[LabelLayout]:
        """Every frame's labels on the common canvas, faded in and out."""
        if not self.frames:
            return []
        offset = max(f.offset for f in self.frames)
        shown = [{a.actor for a in f.labels} for f in self.frames]
        n = len(self.frames)

        def opacity(k: int, actor: int) -> float:
            """Ramped over the first and last ``fade`` frames of the run of frames showing
            ``actor`` that holds ``k``; a run that starts or ends the sequence does not fade
            there."""
            start = end = k
            while start > 0 and actor in shown[start - 1]:
                start -= 1
            while end < n - 1 and actor in shown[end + 1]:
                end += 1
            ramp = [(k - start + 1) if start > 0 else np.inf,
                    (end - k + 1) if end < n - 1 else np.inf]
            return float(min(1.0, min(ramp) / (self.fade + 1)))

        out = []
        for k, frame in enumerate(self.frames):
            dx = offset - frame.offset
            labels = tuple(replace(_moved(a, dx), opacity=opacity(k, a.actor))
                           for a in frame.labels)
            out.append(LabelLayout(labels, (self.size[0] + 2 * offset, self.size[1]), offset,
                                   frame.left_out, ()))
        keyed = max(range(n), key=lambda k: (self.frames[k].key[0].box_px[0]
                                             + offset - self.frames[k].offset)
                    if self.frames[k].key else -np.inf)
        if self.frames[keyed].key:  # one key, where it clears every frame's right column
            dx = offset - self.frames[keyed].offset
            key = tuple(KeyLine(k.text, (k.box_px[0] + dx, k.box_px[1], k.box_px[2] + dx,
                                         k.box_px[3])) for k in self.frames[keyed].key)
            out = [replace(f, key=key) for f in out]
        return out


def _moved(label: Label, dx: float) -> Label:
    (sx, sy), (ax, ay) = label.leader
    left, top, right, bottom = label.box_px
    return replace(label, anchor_px=(label.anchor_px[0] + dx, label.anchor_px[1]),
                   box_px=(left + dx, top, right + dx, bottom),
                   leader=((sx + dx, sy), (ax + dx, ay)))


def sequence_columns(renderer: Renderer, cameras: Sequence[Camera],
                     size: tuple[int, int]) -> tuple[float, float] | None:
    """The x range every frame's surfaces can cover (``render.screen_box``), in pixels: the
    box a sequence's label columns keep clear of."""
    from ..render.screen_box import covered_box

    kept, low, high = renderer.camera, np.inf, -np.inf
    try:
        for camera in cameras:
            renderer.camera = camera
            left, _, right, _ = covered_box(renderer, *size)
            if right > left:
                low, high = min(low, left), max(high, right)
    finally:
        renderer.camera = kept
    return (float(low), float(high)) if high > low else None


def sequence_labels(renderer: Renderer, cameras: Sequence[Camera], size: tuple[int, int],
                    font: LabelFont, style: str = "names",
                    platform: str | None = None) -> list[LabelLayout]:
    """The labels of each frame seen by ``cameras`` at ``size``, tracked from frame to frame
    (``LabelTrack``); the id passes are drawn here, at most ``ID_PASS_SIDE`` a side."""
    from ..render.gl.window import OffscreenWindow

    cameras = list(cameras)
    track = LabelTrack(renderer, size, font, style, sequence_columns(renderer, cameras, size))
    scale, (w, h) = id_pass_size(size)
    kept = renderer.camera
    try:
        with OffscreenWindow(w, h, platform=platform) as window:
            for camera in cameras:
                renderer.camera = camera
                track.add(id_pass(window.render_attributes(renderer), renderer, scale), camera)
    finally:
        renderer.camera = kept
    return track.layouts()
