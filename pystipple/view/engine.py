"""The viewer's engine: one thread that owns the GL context and draws, saves and exports.

Contexts are current per thread, so every GL call runs on ``executor``'s
single worker; the server awaits its jobs and never draws on the event loop.

Moving frames are drawn with the actors' running cube levels (as in
``animate``: 2 px per texel, octave blend, so dots split and merge with
the zoom) and sent as JPEG.  A still frame first *rebases*: each actor's
levels restart from the cube edge they have now (``start_cube_size``),
which moves no dot, and the frame is drawn as ``pystipple render`` draws a
PNG (``tiled_bands``).  The saved scene records those start edges, so
``pystipple render SAVED`` repeats the still frame pixel for pixel.

A page that draws with WebGL gets the data of ``pystipple.web`` once
(``browser_data``) and rebases its own levels at rest; it reports the edges
it shows (``adopt_rest``), so save and export draw its picture at rest.
"""

from __future__ import annotations

import io
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.animation import SEQUENCE_TEXEL_PX, ZOOM_BLEND
from ..render.lines import Lines
from ..render.tone import Tone
from .controls import OrbitCamera
from .state import StructureView, ViewState

if TYPE_CHECKING:
    from ..render.gl.window import OffscreenWindow

JPEG_QUALITY = 85


@dataclass(frozen=True)
class Frame:
    id: int
    still: bool
    mime: str
    data: bytes
    input_seq: int
    render_ms: float
    width: int
    height: int

    def header(self) -> dict:
        return {"frame": self.id, "mime": self.mime, "still": self.still,
                "input": self.input_seq, "render_ms": round(self.render_ms, 2),
                "width": self.width, "height": self.height}


def encode(rgb, still: bool):
    """(MIME type, bytes): PNG (lossless) for a still frame, JPEG while moving."""
    from PIL import Image  # start-up: PIL only when used

    buffer = io.BytesIO()
    image = Image.fromarray(np.ascontiguousarray(rgb))
    if still:
        image.save(buffer, "PNG", compress_level=1)
        return "image/png", buffer.getvalue()
    image.save(buffer, "JPEG", quality=JPEG_QUALITY)
    return "image/jpeg", buffer.getvalue()


def initial_state(source) -> ViewState:
    """The view of ``source`` at start: its scene's camera (or the mesh's), its panel."""
    renderer = source.renderer
    visible = [a for a in renderer.actors if a.visible]
    fit = renderer.bounds()
    if source.scene is not None:
        camera = OrbitCamera.from_settings(source.scene.camera, fit)
    else:
        cam = renderer.camera
        camera = OrbitCamera(direction=tuple(cam.direction_of_projection),
                             view_up=tuple(cam.view_up), fit=tuple(map(tuple, fit)),
                             view_angle=cam.view_angle, orthographic=cam.orthographic)
    sizes = {a.property.texture_screen_size for a in visible} or {None}
    given = sizes.pop() if len(sizes) == 1 else None
    ts = given if given is not None else SEQUENCE_TEXEL_PX * renderer.texture.size
    rows = [StructureView(a.name, visible=a.visible, style=a.property.style,
                          opacity=a.property.opacity, lines=a.property.lines is not None,
                          tone=a.property.tone is not None) for a in renderer.actors]
    return ViewState(camera=camera, structures=tuple(rows), texture_screen_size=ts)


class ViewEngine:
    """Draws ``source.renderer`` at ``width`` x ``height`` on its own thread."""

    def __init__(self, source, width: int, height: int, platform=None, lines_moving=True,
                 labels=None, label_style="names", label_size=None):
        self.source = source
        self.lines_moving = lines_moving  # False: moving frames skip the line pass
        self.renderer = source.renderer
        self.width, self.height = int(width), int(height)
        self.platform = platform
        self.base = {a.name: a.property for a in self.renderer.actors}
        self.starts: dict[str, float] = {}  # name -> cube edge the levels restart from (rebase)
        self._ts: float | None = None
        self.rest: ViewState | None = None  # the state of the newest still frame
        self.frames = 0
        self.window: OffscreenWindow | None = None
        self.executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="pystipple-gl")
        if labels is not None:  # --labels / --no-labels over the scene's key
            self.renderer.labels = labels
        self.label_style, self.label_size = label_style, label_size
        self.labels = None          # output.labels.LabelTrack while labels are on

    # -- on the GL thread ------------------------------------------------------------
    def open(self):
        from ..render.gl.window import OffscreenWindow

        self.window = OffscreenWindow(self.width, self.height, platform=self.platform)
        return self.window.context.renderer_name()

    def property_for(self, actor, row: StructureView, texture_screen_size: float,
                     still=True):
        """The Property ``row`` asks for: the input's own, restyled from the panel, with the
        frame-sequence cube settings and the edge its levels restart from (and without
        lines in a moving frame when ``lines_moving`` is off; the levels do not mind)."""
        base = self.base[actor.name]
        if row.lines and (still or self.lines_moving):
            lines = base.lines or Lines(through=self.source.roles.get(actor.name) == "focus")
        else:
            lines = None
        tone = self.tone_when_on(actor) if row.tone else None
        blend = base.blend if base.blend is not None or base.cube_size is not None else ZOOM_BLEND
        # The viewer's own LOD is for moving frames: a still frame is what render draws.
        lod = None if still and getattr(self.source, "moving_lod_only", False) else base.lod
        return base.replace(style=row.style, opacity=row.opacity, lines=lines, tone=tone,
                            texture_screen_size=texture_screen_size, blend=blend,
                            start_cube_size=self.starts.get(actor.name), lod=lod)

    def tone_when_on(self, actor):
        """The tone the panel's tone box gives ``actor``: its own, or every term's default."""
        return self.base[actor.name].tone or Tone.of(True)

    def apply(self, state: ViewState, still=True):
        """Set camera, visibility and properties from ``state`` (no surface is rebuilt)."""
        if state.texture_screen_size != self._ts:
            self.starts.clear()  # new dot size: cubes are sized afresh by inverse mapping
            self._ts = state.texture_screen_size
        self.renderer.camera = state.camera.camera()
        for actor in self.renderer.actors:
            row = state.structure(actor.name)
            actor.visible = row.visible
            prop = self.property_for(actor, row, state.texture_screen_size, still)
            if prop != actor.property:
                actor.property = prop

    def rebase(self):
        """Restart every drawn actor's levels from the cube edge it has now (no dot moves)."""
        size = self.renderer.texture.size
        for actor in self.renderer.actors:
            if actor.visible:
                levels = actor.levels(size)
                if levels.base_size is not None and levels.fixed_cube_size is None:
                    self.starts[actor.name] = levels.cube_size

    def adopt_rest(self, state: ViewState, cubes: dict):
        """Take ``state`` at rest with the cube edges a browser's levels restarted from
        (``cubes``: name -> edge), as ``rebase`` would have set them; nothing is drawn."""
        self.apply(state)  # a new dot size clears the edges first
        for actor in self.renderer.actors:
            edge = cubes.get(actor.name)
            if edge is not None and actor.visible and actor.property.cube_size is None:
                self.starts[actor.name] = float(edge)
        self.apply(state)
        self.rest = state

    def browser_data(self, state: ViewState):
        """(the page's data, its payload: geometry and shaders, deflated) of the renderer
        as ``state`` sets it at rest: every structure, the hidden ones too."""
        from ..web.scene_data import figure_data

        self.apply(state)
        tones = {a.name: self.tone_when_on(a) for a in self.renderer.actors}  # the box may
        labels = None
        if self.renderer.labels:  # the page keeps each text on its structure's point
            from ..output.html import page_labels

            labels = page_labels(self.renderer, self.width, self.height, self.label_style,
                                 self.platform)
        return figure_data(self.renderer, self.width, self.height, labels=labels,
                           tones=tones)  # turn it on

    def browser_settings(self, state: ViewState) -> dict:
        """Each structure's drawing settings for ``state`` (``web.scene_data``), and the
        program sources they name: what a page that draws needs after a panel change."""
        from ..web.scene_data import actor_settings

        self.apply(state)
        programs: dict[Any, Any] = {}
        actors = [actor_settings(self.renderer, a, programs) for a in self.renderer.actors]
        return {"actors": actors, "programs": programs}

    def draw(self, state: ViewState, still: bool):
        """(RGB image, milliseconds) of ``state``; a still frame rebases and draws as
        ``render`` draws a PNG."""
        start = time.perf_counter()
        self.apply(state, still)
        assert self.window is not None, "draw runs on the engine's GL thread, after start"
        if still:
            from ..render.gl.tiled import render_tiled

            self.rebase()
            self.apply(state)
            rgb = render_tiled(self.window, self.renderer, self.width, self.height)
            self.rest = state
        else:
            rgb = self.window.render(self.renderer)[..., :3]
        if self.renderer.labels:
            rgb = self.labelled(rgb)
        return rgb, 1000.0 * (time.perf_counter() - start)

    def labelled(self, rgb):
        """``rgb`` with its labels, tracked from the frame before (drawn into the frame, so
        any page shows them); the canvas is not widened: what does not fit is left out."""
        from ..output.label_drawing import draw_labels
        from ..output.labels import LabelTrack, label_font, read_id_pass

        if self.labels is None:
            self.labels = LabelTrack(self.renderer, (self.width, self.height),
                                     label_font(self.label_size, None), self.label_style)
        ids = read_id_pass(self.window, self.renderer)
        layout = self.labels.live(ids, self.renderer.camera)
        return draw_labels(rgb, layout.labels, self.labels.font, layout.key)

    def frame(self, state: ViewState, still: bool) -> Frame:
        rgb, ms = self.draw(state, still)
        mime, data = encode(rgb, still)
        self.frames += 1
        return Frame(self.frames, still, mime, data, state.input_seq, ms, self.width,
                     self.height)

    def rest_renderer(self, state: ViewState):
        """A Renderer of ``state`` at rest, with fresh cube levels, sharing the actors'
        meshes and uploads: what ``pystipple render SAVED`` builds (for exports)."""
        from ..render.actor import Actor
        from ..render.renderer import Renderer

        if self.rest != state:
            self.draw(state, still=True)
        renderer = Renderer(background=self.renderer.background, texture=self.renderer.texture)
        renderer.light = self.renderer.light
        renderer.camera = state.camera.camera()
        renderer.labels = self.renderer.labels
        for actor in self.renderer.actors:
            if actor.visible:
                copy = renderer.add_actor(Actor(actor.mapper, actor.property, actor.name))
                copy.caption, copy.role = actor.caption, actor.role
        return renderer

    def save(self, state: ViewState, path):
        """Write ``state`` at rest as a new scene file; returns (name written, the still
        frame drawn for it or None when it was on screen already)."""
        from .saving import save_view

        frame = None if self.rest == state else self.frame(state, still=True)
        return save_view(self.source, path, state, self.renderer), frame

    def export(self, state: ViewState, fmt: str, print_size=None, dpi=None, title=""):
        """(file bytes, download name) of ``state`` at rest as PNG, SVG or PDF."""
        from ..output.metadata import describe
        from .export import export_layout, export_view

        layout = export_layout(self.width, self.height, print_size, dpi)
        renderer = self.rest_renderer(state)
        metadata = describe(title, f"pystipple view {self.source.path.name}")
        data = export_view(renderer, fmt, layout, metadata, self.platform, self.label_style)
        return data, f"{self.source.path.name.split('.')[0] or 'view'}.{fmt}"

    def close(self):
        if self.window is not None:
            self.window.close()
            self.window = None

    # -- from the event loop ---------------------------------------------------------
    def shutdown(self):
        """Close the context on its own thread and stop the thread."""
        try:
            self.executor.submit(self.close).result(timeout=30)
        finally:
            self.executor.shutdown(wait=True)
