"""``pystipple.notebook``: the self-contained figure (``figure``) and the live widget (``view``).

``figure(x)`` is the page ``pystipple render x -o figure.html`` writes, shown in an
iframe's ``srcdoc``: the whole page (script, shaders, geometry, rest picture) sits in
the notebook's output, so a saved notebook turns in the browser without a kernel.

``view(scene_or_mesh)``: the viewer's engine as a Jupyter widget.

The widget is a ``jupyter_rfb.RemoteFrameBuffer`` (the ``notebook`` extra):
its frame feedback keeps at most two frames in flight, moving frames go as
JPEG and a lossless PNG follows once input stops.  Frames are drawn on the
engine's GL thread, never on the kernel's event loop.  The output also
carries a PNG snapshot of the newest still frame, which a notebook shows
when the kernel (and so the live widget) is gone.
"""

from __future__ import annotations

import asyncio
import base64
import html
import io
from dataclasses import replace
from pathlib import Path

from .extras import require

STILL_DELAY_S = 0.15
VIEW_KEYS = {"a": "anterior", "p": "posterior", "l": "left", "r": "right", "s": "superior",
             "i": "inferior"}


def _source(scene_or_mesh):
    """A ViewSource for a path (mesh, scene, segmentation), a Scene, or mesh data in
    memory: the viewer's road (``view.source.view_renderer``)."""
    from .geometry.mesh_files import mesh_from_data
    from .scene.model import Scene
    from .view.source import mesh_source, open_source, scene_source

    if isinstance(scene_or_mesh, (str, Path)):
        return open_source(scene_or_mesh, progress=False)
    if isinstance(scene_or_mesh, Scene):
        return scene_source(scene_or_mesh.path, "scene", scene_or_mesh)
    return mesh_source(mesh_from_data(scene_or_mesh))


# Room beside and below the picture for the figure's side panel (figure.css).
PANEL_WIDTH_PX = 470
MIN_FRAME_HEIGHT_PX = 480


def _renderer(x):
    """The Renderer ``pystipple render`` draws for a path, a Scene, a Renderer or a mesh."""
    from .geometry.mesh_files import as_mesh
    from .render.renderer import Renderer
    from .scene.model import Scene
    from .scene.options import RenderOptions
    from .scene.pipeline import build_renderer

    if isinstance(x, Renderer):
        return x
    source = x if isinstance(x, (str, Path, Scene)) else as_mesh(x)
    renderer, _ = build_renderer(source, RenderOptions(progress=False))
    return renderer


def figure_iframe(page: str, width: int, height: int) -> str:
    """``page`` (a whole HTML document) as an ``<iframe srcdoc>``: scripts run inside it,
    in a sandbox of its own (no access to the notebook), and nothing is fetched."""
    return (f'<div class="pystipple-figure"><iframe srcdoc="{html.escape(page, quote=True)}" '
            f'width="{int(width) + PANEL_WIDTH_PX}" '
            f'height="{max(int(height) + 40, MIN_FRAME_HEIGHT_PX)}" '
            f'sandbox="allow-scripts allow-downloads" style="border: 0" '
            f'title="pystipple figure"></iframe></div>')


def figure(x: object, size: int | tuple[int, int] = (512, 512),
           platform: str | None = None) -> object:
    """The interactive figure of ``x``, for a notebook to display.

    Parameters
    ----------
    x : str, Path, Scene, Renderer or mesh
        What ``pystipple render`` takes (a mesh, scene or segmentation file), a Scene,
        a Renderer as it is, or a mesh (pystipple, trimesh, VTK or pyvista).
    size : int or (int, int)
        The picture's width and height in pixels.
    platform : str, optional
        The GL platform that draws the rest picture (``osmesa`` or ``egl``).

    Returns
    -------
    IPython.display.HTML
        An iframe whose ``srcdoc`` is the whole self-contained page: in a saved notebook
        viewed without a kernel it still turns (where the viewer runs its outputs'
        scripts: Jupyter for a trusted notebook, nbviewer, a notebook exported to HTML).

    Examples
    --------
    >>> import trimesh
    >>> from pystipple.notebook import figure
    >>> figure(trimesh.creation.icosphere(), size=256)  # doctest: +SKIP
    """
    display = require("IPython", "pystipple.notebook.figure (IPython's display)")
    from .output.html import figure_text

    width, height = (size, size) if isinstance(size, int) else size
    page, _ = figure_text(_renderer(x), int(width), int(height), platform)
    return display.display.HTML(figure_iframe(page, width, height))


def view(scene_or_mesh, size=(512, 512), platform=None, fast_drag=True):
    """A widget showing ``scene_or_mesh`` (a mesh, a Scene, or a mesh, scene or segmentation
    file): drag turns, the wheel zooms, shift-drag pans, keys a p l r s i pick views.
    ``fast_drag``: moving frames without feature lines, as ``pystipple view`` draws them."""
    rfb = require("jupyter_rfb", "pystipple.notebook.view (the Jupyter widget)")
    from .view.engine import ViewEngine, initial_state

    width, height = (size, size) if isinstance(size, int) else size
    source = _source(scene_or_mesh)
    engine = ViewEngine(source, width, height, platform=platform, lines_moving=not fast_drag)
    engine.executor.submit(engine.open).result()
    state = initial_state(source)
    widget_class = _widget_class(rfb.RemoteFrameBuffer)
    return widget_class(engine, state)


def snapshot_html(rgb) -> str:
    """An <img> holding ``rgb`` as a lossless PNG (what a notebook shows without its kernel)."""
    from PIL import Image  # start-up: PIL only when used

    buffer = io.BytesIO()
    Image.fromarray(rgb).save(buffer, "PNG")
    height, width = rgb.shape[:2]
    data = base64.b64encode(buffer.getvalue()).decode()
    return (f"<img src='data:image/png;base64,{data}' width='{width}' height='{height}' "
            f"alt='pystipple view (static snapshot)' />")


def _widget_class(base):
    class StippleWidget(base):
        """The viewer in a notebook (see ``pystipple.notebook``)."""

        def __init__(self, engine, state):
            super().__init__(css_width=f"{engine.width}px", css_height=f"{engine.height}px",
                             resizable=False)
            self.engine, self.state = engine, state
            self._drag = None
            self._busy = False
            self._still_timer = None
            self._want_still = False
            # The first still frame now, so the output holds a snapshot from the start.
            self.still_image = engine.executor.submit(engine.draw, state, True).result()[0]
            self._rfb_last_frame = self.still_image

        def _repr_mimebundle_(self, **kwargs):
            bundle = super()._repr_mimebundle_(**kwargs)
            data = bundle[0] if isinstance(bundle, tuple) else bundle
            if isinstance(data, dict):
                data["text/html"] = snapshot_html(self.still_image)
            return bundle

        # -- input ---------------------------------------------------------------
        def handle_event(self, event):
            kind = event.get("event_type") or event.get("type")
            cam = self.state.camera
            if kind == "pointer_down":
                pan = event.get("button") == 2 or "Shift" in event.get("modifiers", ())
                self._drag = ("pan" if pan else "orbit", event["x"], event["y"])
                return
            if kind == "pointer_move" and self._drag is not None:
                mode, x, y = self._drag
                dx, dy = event["x"] - x, event["y"] - y
                self._drag = (mode, event["x"], event["y"])
                cam = cam.panned(dx, dy, self.engine.height) if mode == "pan" else \
                    cam.orbited(dx, dy)
                self._moved(cam)
            elif kind == "pointer_up":
                self._drag = None
                self._still_now()
            elif kind == "wheel":
                self._moved(cam.wheeled(event.get("dy", 0.0)))
            elif kind == "key_down" and str(event.get("key", "")).lower() in VIEW_KEYS:
                self.state = replace(self.state,
                                     camera=cam.viewed(VIEW_KEYS[event["key"].lower()]))
                self._still_now()

        def set_structure(self, name, **changes):
            """Change one structure as the page's panel does (visible, style, opacity,
            lines, tone)."""
            self.state = self.state.with_structure(name, **changes)
            self._still_now()

        def _moved(self, camera):
            self.state = replace(self.state, camera=camera)
            self._want_still = False
            if self._still_timer is not None:
                self._still_timer.cancel()
            try:
                loop = asyncio.get_running_loop()
            except RuntimeError:
                loop = None
            if loop is not None:
                self._still_timer = loop.call_later(STILL_DELAY_S, self._still_now)
            self.request_draw()

        def _still_now(self):
            self._want_still = True
            self.request_draw()

        # -- frames --------------------------------------------------------------
        def get_frame(self):
            """Start drawing the newest state on the GL thread; the frame is sent when done."""
            if self._busy:
                return None
            self._busy = True
            state, still = self.state, self._want_still
            loop = asyncio.get_running_loop()
            future = self.engine.executor.submit(self.engine.draw, state, still)
            future.add_done_callback(
                lambda f: loop.call_soon_threadsafe(self._drawn, f, state, still))
            return None

        def _drawn(self, future, state, still):
            self._busy = False
            rgb = future.result()[0]
            if still:
                self.still_image = rgb
                self.quality, quality = 100, self.quality  # lossless now, not 0.3 s later
                self.send_frame(rgb)
                self.quality = quality
            else:
                self.send_frame(rgb)
            if state != self.state or (self._want_still and not still):
                self.request_draw()

        def close(self, *args, **kwargs):
            super().close(*args, **kwargs)
            engine, self.engine = getattr(self, "engine", None), None
            if engine is not None:
                engine.shutdown()

    return StippleWidget
