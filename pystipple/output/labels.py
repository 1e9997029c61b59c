"""The library API: labels for a renderer's picture, the id pass drawn here.

``label_layout`` is what a user's own program (legacy GL, a VTK pipeline)
calls to label its pictures; ``plan_labels`` is the same with the whole
placement (canvas, what was left out, the key) and is what ``render`` and
``animate`` use.  The id pass is the renderer's attribute pass
(``OffscreenWindow.render_attributes``); placement is ``render.labels.placement``.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..render.labels.font import LabelFont
from ..render.labels.placement import (KeyLine, Label, LabelLayout, LabelRequest, Point,
                                       Spacing, arrange, choose_anchors, shifted,
                                       silhouette_columns)

if TYPE_CHECKING:
    from ..render.gl.window import OffscreenWindow
    from .dots import Stipples
    from ..render.camera import Camera
    from ..render.renderer import Renderer

LABEL_STYLES = ("names", "numbers")
ID_PASS_SIDE = 1024  # the id pass of a bigger picture is drawn smaller and scaled up


@dataclass(frozen=True)
class IdPass:
    """What placement needs of one frame, top row first, at ``scale`` of the picture:
    ``ids``, the actor index each pixel shows in front (-1: none), and ``world``, the
    world position there (NaN where none).  Where actors are see-through (opacity below
    1), ``behind`` and ``behind_world`` are the same with those actors hidden: what shows
    through them, where the other actors are visible too."""

    ids: np.ndarray
    world: np.ndarray
    scale: float = 1.0
    see_through: frozenset[int] = frozenset()
    behind: np.ndarray | None = None
    behind_world: np.ndarray | None = None

    def columns(self) -> tuple[float, float] | None:
        """The x range of every drawn pixel, in picture pixels (None: nothing drawn)."""
        found = silhouette_columns(self.ids)
        if found is None:
            return None
        return float(np.floor(found[0] / self.scale)), float(np.ceil(found[1] / self.scale))

    def anchors(self, actors: Sequence[int], hints: Mapping[int, Point] | None = None,
                keep: float = Spacing.keep) -> dict[int, Point]:
        """``choose_anchors`` in picture pixels (``hints`` too).  An actor is anchored where
        it is in front if it is anywhere, else where it shows through see-through ones;
        a see-through actor where nothing shows through it, if it can be."""
        hints = {k: (x * self.scale, y * self.scale) for k, (x, y) in (hints or {}).items()}
        opaque = [a for a in actors if a not in self.see_through]
        through = [a for a in actors if a in self.see_through]
        if self.behind is None:
            found = choose_anchors(self.ids, actors, hints, keep)
        else:
            found = choose_anchors(self.ids, opaque, hints, keep)
            found.update(choose_anchors(self.behind, [a for a in opaque if a not in found],
                                        hints, keep))
            alone = np.where(self.behind >= 0, -2, self.ids)
            found.update(choose_anchors(alone, through, hints, keep))
            found.update(choose_anchors(self.ids, [a for a in through if a not in found],
                                        hints, keep))
        return {k: (x / self.scale, y / self.scale) for k, (x, y) in found.items()}

    def _layers(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return [(self.ids, self.world)] + ([(self.behind, self.behind_world)]
                                           if self.behind is not None
                                           and self.behind_world is not None else [])

    def _pixel(self, point: Point) -> tuple[int, int]:
        return int(np.floor(point[1] * self.scale)), int(np.floor(point[0] * self.scale))

    def world_at(self, actor: int, point: Point) -> np.ndarray:
        """The world position ``actor`` shows at ``point`` (picture pixels)."""
        row, col = self._pixel(point)
        row, col = min(max(row, 0), self.ids.shape[0] - 1), min(max(col, 0),
                                                               self.ids.shape[1] - 1)
        for ids, world in self._layers():
            if ids[row, col] == actor:
                return world[row, col]
        return np.full(3, np.nan)

    def shows(self, actor: int, point: Point, front: bool = False) -> bool:
        """Whether ``actor`` is visible at ``point`` (picture pixels): in front, or (unless
        ``front``) through see-through actors."""
        row, col = self._pixel(point)
        if not (0 <= row < self.ids.shape[0] and 0 <= col < self.ids.shape[1]):
            return False
        layers = self._layers()[:1] if front else self._layers()
        return any(ids[row, col] == actor for ids, _ in layers)


def captions(renderer: Renderer) -> list[tuple[int, str, str]]:
    """(actor index, caption, name) of each visible actor that has a caption."""
    return [(k, a.caption, a.name) for k, a in enumerate(renderer.actors)
            if a.visible and a.caption]


def see_through(renderer: Renderer) -> frozenset[int]:
    """The visible actors drawn below full opacity: what lies behind them shows."""
    return frozenset(k for k, a in enumerate(renderer.actors)
                     if a.visible and a.property.opacity < 1.0)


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
            return read_id_pass(window, renderer, scale)
    finally:
        renderer.camera = kept


def read_id_pass(window: OffscreenWindow, renderer: Renderer, scale: float = 1.0) -> IdPass:
    """The ``IdPass`` of ``renderer`` drawn in ``window`` (attribute passes: one, and one
    more with the see-through actors hidden where there are any)."""
    through = see_through(renderer)
    first = _ids_and_world(window.render_attributes(renderer), renderer)
    if not through:
        return IdPass(*first, scale)
    for k in through:
        renderer.actors[k].visible = False
    try:
        second = _ids_and_world(window.render_attributes(renderer), renderer)
    finally:
        for k in through:
            renderer.actors[k].visible = True
    return IdPass(*first, scale, through, *second)


def _ids_and_world(passes: dict[str, np.ndarray], renderer: Renderer
                   ) -> tuple[np.ndarray, np.ndarray]:
    ids = passes["actor"]
    world = np.full(ids.shape + (3,), np.nan)
    for k, actor in enumerate(renderer.actors):
        mask = ids == k
        if mask.any():
            world[mask] = passes["position"][mask] + actor.mapper.anchor
    return ids, world


def requests_for(renderer: Renderer, font: LabelFont, style: str = "names"
                 ) -> tuple[list[LabelRequest], list[tuple[str, tuple[float, float]]]]:
    """One request per captioned actor, and the key's lines with their sizes (numbers
    style)."""
    if style not in LABEL_STYLES:
        raise InputError(f"expected one of {', '.join(LABEL_STYLES)}, got {style!r}", "labels",
                         "label style")
    requests, key = [], []
    for number, (k, text, name) in enumerate(captions(renderer), start=1):
        shown = str(number) if style == "numbers" else text
        requests.append(LabelRequest(k, shown, font.size(shown), name))
        if style == "numbers":
            line = f"{number}  {text}"
            key.append((line, font.size(line)))
    return requests, key


def plan_labels(renderer: Renderer, size: tuple[int, int], font: LabelFont | None = None, *,
                style: str = "names", camera: Camera | None = None, widen: bool = True,
                ids: IdPass | None = None, hints: Mapping[int, Point] | None = None,
                sides: Mapping[int, str] | None = None,
                columns: tuple[float, float] | None = None,
                platform: str | None = None) -> LabelLayout:
    """The labels of ``renderer``'s picture at ``size`` (W, H pixels), placed once for the
    whole picture (a tiled or print-size render too): the id pass is drawn (or ``ids``
    used), the anchors found on it, and the labels placed in the picture's margins, in
    its pixels.  ``hints``, ``sides`` and ``columns`` are ``place_labels``'s, in picture
    pixels."""
    font = font or LabelFont()
    if ids is None:
        ids = draw_id_pass(renderer, size, camera, platform)
    requests, key = requests_for(renderer, font, style)
    spacing = Spacing.for_text(font.line_height)
    anchors = ids.anchors([r.actor for r in requests], hints, spacing.keep)
    extent = columns if columns is not None else ids.columns()
    return arrange(anchors, requests, (int(size[0]), int(size[1])), extent, spacing,
                   widen=widen, sides=sides, key=key)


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
        Anchors, text boxes and leaders in pixels of the canvas, y down: the
        picture, widened where a margin is too narrow; ``plan_labels`` and
        ``label_data`` say by how much (``LabelLayout.offset`` on the left,
        ``LabelLayout.right``).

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
        Place for a canvas widened where a margin is too narrow
        (``widened_by`` says by how much); without, labels that do not fit are
        left out.

    Returns
    -------
    dict
        ``canvas`` [w, h], ``widened_by`` (pixels, both sides together),
        ``widened_left`` and ``widened_right``, ``placed``
        (per label: ``name``, ``text``, ``side``, ``anchor`` [x, y], ``box`` [left, top,
        right, bottom], ``leader`` [[x, y], [x, y]], ``opacity``, in pixels of the
        canvas, y down; and ``position``, the anchor's world point [x, y, z], for a page
        that turns the view and projects it itself), ``left_out`` (name -> reason), ``key``, ``font`` and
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
    ids = draw_id_pass(renderer, size, camera)
    layout = plan_labels(renderer, size, font, style=style, widen=widen, ids=ids)
    data = PictureLabels(layout, font).as_dict()
    placed: list[dict[str, object]] = data["placed"]  # type: ignore[assignment]
    for entry, label in zip(placed, layout.labels):
        world = ids.world_at(label.actor, (label.anchor_px[0] - layout.offset,
                                           label.anchor_px[1]))
        entry["position"] = [float(v) for v in world]
    return data


# -- labels in the outputs ----------------------------------------------------------------
@dataclass(frozen=True)
class PictureLabels:
    """A picture's labels as its writers need them: the placement and the font."""

    layout: LabelLayout
    font: LabelFont

    @property
    def offset(self) -> int:
        return self.layout.offset

    @property
    def right(self) -> int:
        return self.layout.right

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


def labelled_image(image: np.ndarray, renderer: Renderer, window: OffscreenWindow,
                   style: str = "names", size_text: str | None = None) -> np.ndarray:
    """``image``, just drawn of ``renderer`` in ``window`` at its size, with its labels
    (the id pass drawn in the same window), on a canvas widened where a margin is short."""
    from .label_drawing import draw_labels, widen_image

    font = label_font(size_text, None)
    height, width = image.shape[:2]
    layout = plan_labels(renderer, (width, height), font, style=style,
                         ids=read_id_pass(window, renderer))
    return draw_labels(widen_image(image, layout.offset, layout.right, renderer.background),
                       layout.labels, font, layout.key)


def shifted_stipples(stipples: Stipples, offset: int, right: int = 0) -> Stipples:
    """``stipples`` on a canvas ``offset`` pixels wider on the left, ``right`` on the
    right."""
    if not (offset or right):
        return stipples
    structures = [dataclasses.replace(s, x=s.x + offset) for s in stipples.structures]
    lines = [dataclasses.replace(s, paths=[np.asarray(p, dtype=np.float64) + (offset, 0.0)
                                           for p in s.paths]) for s in stipples.lines]
    physical = stipples.physical_size_mm
    if physical:
        physical = (physical[0] * (stipples.width + offset + right) / stipples.width,
                    physical[1])
    left, top = stipples.underlay_origin
    return dataclasses.replace(stipples, width=stipples.width + offset + right,
                               structures=structures, lines=lines, physical_size_mm=physical,
                               underlay_origin=(left + offset, top))


# -- labels in motion ---------------------------------------------------------------------
FADE_FRAMES = 3  # a label fades in over this many frames, and out over as many
SIDE_ROUNDS = 4  # choices of a sequence's sides, each fixing what the frames moved


class LabelTrack:
    """Labels over a sequence of frames.  An anchor is a point on its surface, followed
    (projected into the next frame) while it stays visible and well inside its
    structure, else moved to the nearest deep pixel; the label columns keep clear of
    ``columns``, one box for all frames.

    ``add`` finds one frame's anchors; ``layouts`` then places every frame on one
    canvas (the widest frame's): each label's side changes at most once over the
    sequence (``steady_sides``), and its opacity ramps over ``fade`` frames where its
    structure comes into or goes out of view (not at the sequence's ends).  ``live``
    places a frame of a sequence whose end is not known (the viewer): the side kept
    with hysteresis, the canvas not widened (what does not fit is left out), labels
    fading in only.
    """

    def __init__(self, renderer: Renderer, size: tuple[int, int], font: LabelFont,
                 style: str = "names", columns: tuple[float, float] | None = None,
                 fade: int = FADE_FRAMES) -> None:
        self.size, self.font, self.columns, self.fade = size, font, columns, fade
        self.requests, self.key = requests_for(renderer, font, style)
        self.spacing = Spacing.for_text(font.line_height)
        self.anchors: list[dict[int, Point]] = []  # per frame added, in picture pixels
        self._world: dict[int, np.ndarray] = {}  # actor -> its anchor's world point
        self._sides: dict[int, str] = {}
        self._shown_for: dict[int, int] = {}  # actor -> frames shown in a row (live)
        self._last: list[Label] = []  # the labels of the last live frame
        self._fading: list[Label] = []  # labels whose structures went out of view (live)

    def _track(self, ids: IdPass, camera: Camera) -> dict[int, Point]:
        """This frame's anchors (picture pixels), following last frame's surface points."""
        from ..render.projection import to_pixels

        width, height = self.size
        hints: dict[int, Point] = {}
        if self._world:
            actors = list(self._world)
            clip = camera.projection_matrix(width / height) @ camera.view_matrix()
            xy = to_pixels(clip, np.array([self._world[k] for k in actors]), width, height)
            hints = {k: (float(p[0]), float(p[1])) for k, p in zip(actors, xy)
                     if np.all(np.isfinite(p[:2]))}
        found = ids.anchors([r.actor for r in self.requests], hints, self.spacing.keep)
        world = {}
        for actor, point in found.items():
            hint = hints.get(actor)
            if hint is not None and np.allclose(hint, point, rtol=0.0, atol=1e-6):
                world[actor] = self._world[actor]  # the same point, no drift
            else:
                world[actor] = ids.world_at(actor, point)
        self._world = world
        return found

    def add(self, ids: IdPass, camera: Camera) -> None:
        """Find the anchors of the frame whose id pass is ``ids``, seen by ``camera``."""
        self.anchors.append(self._track(ids, camera))

    def live(self, ids: IdPass, camera: Camera) -> LabelLayout:
        """Place one frame of an open-ended sequence: new labels fade in; a label whose
        structure went out of view fades out where it was, while it is in nobody's way."""
        from ..render.labels.placement import boxes_overlap, segments_cross

        anchors = self._track(ids, camera)
        extent = self.columns if self.columns is not None else ids.columns()
        layout = arrange(anchors, self.requests, self.size, extent, self.spacing,
                         widen=False, sides=self._sides, key=self.key)
        self._sides = {a.actor: a.side for a in layout.labels}
        self._shown_for = {a.actor: self._shown_for.get(a.actor, 0) + 1 for a in layout.labels}
        labels = [replace(a, opacity=min(1.0, self._shown_for[a.actor] / (self.fade + 1)))
                  for a in layout.labels]
        gone = [a for a in self._last if a.actor not in self._shown_for]
        fading: list[Label] = []
        for ghost in self._fading + gone:
            opacity = ghost.opacity - 1.0 / (self.fade + 1)
            if ghost.actor in self._shown_for or opacity <= 1e-6:
                continue
            if not any(boxes_overlap(ghost.box_px, a.box_px)
                       or segments_cross(*ghost.leader, *a.leader) for a in labels + fading):
                fading.append(replace(ghost, opacity=opacity))
        self._last, self._fading = labels, fading
        return replace(layout, labels=tuple(labels + fading))

    def layouts(self) -> list[LabelLayout]:
        """Every added frame's labels on the common canvas, faded in and out."""
        from ..render.labels.placement import steady_sides

        if not self.anchors:
            return []
        extent = self.columns
        if extent is None:  # one box round every anchor: not the silhouettes', but steady
            xs = [x for frame in self.anchors for x, _ in frame.values()] or [0.0]
            extent = (min(xs), max(xs) + 1.0)
        kept = replace(self.spacing, hysteresis=np.inf)  # the sides chosen for the sequence
        forced: list[dict[int, str]] = [{} for _ in self.anchors]
        for _ in range(SIDE_ROUNDS):
            # where a frame had to move a label (its leader crossed, its side was full), the
            # sequence's sides are chosen again with that side fixed there
            sides = steady_sides(self.anchors, extent, forced=forced)
            frames = [arrange(anchors, self.requests, self.size, extent, kept, sides=chosen,
                              key=self.key) for anchors, chosen in zip(self.anchors, sides)]
            moved = False
            for frame, chosen, fixed in zip(frames, sides, forced):
                for a in frame.labels:
                    if chosen.get(a.actor) != a.side and a.actor not in fixed:
                        fixed[a.actor] = a.side
                        moved = True
            if not moved:
                break
        offset, right = max(f.offset for f in frames), max(f.right for f in frames)
        shown = [{a.actor for a in f.labels} for f in frames]
        n = len(frames)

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
        for k, frame in enumerate(frames):
            dx = offset - frame.offset
            labels = tuple(replace(shifted(a, dx), opacity=opacity(k, a.actor))
                           for a in frame.labels)
            out.append(LabelLayout(labels, (self.size[0] + offset + right, self.size[1]),
                                   offset, frame.left_out, (), right))
        keyed = max(range(n), key=lambda k: (frames[k].key[0].box_px[0]
                                             + offset - frames[k].offset)
                    if frames[k].key else -np.inf)
        if frames[keyed].key:  # one key, where it clears every frame's right column
            dx = offset - frames[keyed].offset
            key = tuple(KeyLine(k.text, (k.box_px[0] + dx, k.box_px[1], k.box_px[2] + dx,
                                         k.box_px[3])) for k in frames[keyed].key)
            out = [replace(f, key=key) for f in out]
        return out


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
                track.add(read_id_pass(window, renderer, scale), camera)
    finally:
        renderer.camera = kept
    return track.layouts()
