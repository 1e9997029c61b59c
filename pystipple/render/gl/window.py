"""OffscreenWindow: an offscreen context and framebuffer; images come back as NumPy arrays."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Literal, overload

import numpy as np
import numpy.typing as npt

from ...errors import GLError, InputError
from ..frame import actor_index
from ..styles import MEASUREMENT_STYLE
from . import context as gl_context
from .drawer import draw_frame

if TYPE_CHECKING:
    from ..cube_size import CubeState
    from ..frame import DrawRecord
    from ..renderer import Renderer
    from ..workers import LineWorker
    from .framebuffer import Framebuffer
    from .resources import GLResources

MAX_SIZE = 16384


def check_gl_errors(where: str) -> None:
    """Raise GLError if OpenGL recorded an error since the last check."""
    from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

    codes = []
    for _ in range(16):
        code = GL.glGetError()
        if code == GL.GL_NO_ERROR:
            break
        codes.append(int(code))
    if codes:
        names = {0x500: "GL_INVALID_ENUM", 0x501: "GL_INVALID_VALUE", 0x502: "GL_INVALID_OPERATION",
                 0x505: "GL_OUT_OF_MEMORY", 0x506: "GL_INVALID_FRAMEBUFFER_OPERATION"}
        raise GLError(f"{where}: " + ", ".join(names.get(c, hex(c)) for c in codes))


@contextmanager
def gl_call_errors() -> Iterator[None]:
    """Turn PyOpenGL's per-call errors (debug mode) into GLError naming the call."""
    # OpenGL only after render.gl.binding chose the platform
    from OpenGL.error import GLError as PyOpenGLError

    try:
        yield
    except PyOpenGLError as exc:
        call = getattr(exc.baseOperation, "__name__", str(exc.baseOperation))
        raise GLError(f"{call} failed: {exc.description or hex(exc.err)}") from None


class OffscreenWindow:
    """An offscreen context and framebuffer: renders a ``Renderer`` to an image array.

    The window makes its own context (OSMesa, or EGL); everything GL it uses lives in that
    context's ``resources`` and goes when the window closes.  Use it as a context manager.

    Parameters
    ----------
    width : int, optional
        Pixels, in [1, 16384]; default 512.
    height : int, optional
        Pixels, in [1, 16384]; default ``width``.
    platform : str, optional
        ``"osmesa"`` or ``"egl"``; default ``$PYSTIPPLE_GL``, else OSMesa (fixed per
        process at the first context).

    Examples
    --------
    >>> import trimesh
    >>> import pystipple as ps
    >>> renderer = ps.Renderer()
    >>> actor = renderer.add_actor(ps.Actor(trimesh.creation.icosphere(subdivisions=2)))
    >>> camera = renderer.reset_camera()
    >>> with ps.OffscreenWindow(64, 48) as window:
    ...     image = window.render(renderer)  # RGBA, top row first
    >>> image.shape, image.dtype.name
    ((48, 64, 4), 'uint8')
    """

    def __init__(self, width: int = 512, height: int | None = None,
                 platform: str | None = None) -> None:
        height = width if height is None else height
        for name, value in (("width", width), ("height", height)):
            if not (isinstance(value, (int, np.integer)) and 1 <= value <= MAX_SIZE):
                raise InputError(f"must be an integer in [1, {MAX_SIZE}], got {value!r}", "window", name)
        self.width, self.height = int(width), int(height)
        with gl_context.foreign_egl_kept():  # VTK's EGL window may share this process
            self.context = gl_context.create_context(platform)
            self._pixels = np.empty((self.height, self.width, 4), dtype=np.uint8)
            self._framebuffer = self.resources.framebuffer(self.width, self.height, ("rgba8",))
        self._attribute_framebuffer: Framebuffer | None = None

    def resize(self, width: int, height: int) -> None:
        """Draw at ``width`` x ``height`` from now on, in the same context (a batch reuses it)."""
        if (width, height) == (self.width, self.height):
            return
        for name, value in (("width", width), ("height", height)):
            if not (isinstance(value, (int, np.integer)) and 1 <= value <= MAX_SIZE):
                raise InputError(f"must be an integer in [1, {MAX_SIZE}], got {value!r}", "window", name)
        self.context.make_current()
        self._framebuffer.delete()
        if self._attribute_framebuffer is not None:
            self._attribute_framebuffer.delete()
            self._attribute_framebuffer = None
        self.width, self.height = int(width), int(height)
        self._pixels = np.empty((self.height, self.width, 4), dtype=np.uint8)
        self._framebuffer = self.resources.framebuffer(self.width, self.height, ("rgba8",))

    @property
    def resources(self) -> GLResources:
        return self.context.resources

    @property
    def line_worker(self) -> LineWorker:
        """The context's thread for CPU work beside its drawing (``render.workers``)."""
        return self.context.line_worker

    @overload
    def render(self, renderer: Renderer, read: Literal[True] = True) -> np.ndarray: ...

    @overload
    def render(self, renderer: Renderer, read: bool) -> np.ndarray | None: ...

    def render(self, renderer: Renderer, read: bool = True) -> np.ndarray | None:
        """Draw a frame; return it as an (H, W, 4) uint8 array, top row first."""
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        with gl_context.foreign_egl_kept():  # VTK's EGL window may share this process
            self.context.make_current()
            self._framebuffer.bind()
            with gl_call_errors():
                self.draw(renderer)
            check_gl_errors("render")
            if not read:
                GL.glFinish()
                return None
            self._framebuffer.read_color(0, out=self._pixels)
        return self._pixels[::-1].copy()

    def draw(self, renderer: Renderer, style: str | None = None,
             part: tuple[int, int] | None = None,
             states: dict[int, CubeState] | None = None) -> list[DrawRecord]:
        """Plan and draw one frame of ``renderer`` into the bound framebuffer; returns its
        DrawRecords.  A whole frame (no ``part``) becomes ``renderer.last_frame``."""
        frame = renderer.plan(self.width, self.height, style=style, part=part, states=states)
        records = draw_frame(frame, self.resources, renderer.overlap_lines,
                             self.context.line_worker)
        if part is None:
            renderer.last_frame = [r.as_dict() for r in records]
        return records

    def render_part(self, renderer: Renderer, states: dict[int, CubeState],
                    part: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, list[DrawRecord]]:
        """Draw slice ``part = (k, n)`` with the frame's cube ``states``.

        Returns (colour, depth, frame records), top row first, for compositing.
        """
        self.context.make_current()
        self._framebuffer.bind()
        with gl_call_errors():
            records = self.draw(renderer, part=part, states=states)
        check_gl_errors("render part")
        return self.read_pixels(), self.read_depth(), records

    def read_pixels(self) -> np.ndarray:
        """The last frame again, (H, W, 4) uint8, top row first."""
        with gl_context.foreign_egl_kept():
            self.context.make_current()
            self._framebuffer.read_color(0, out=self._pixels)
        return self._pixels[::-1].copy()

    def read_depth(self) -> np.ndarray:
        """Window-space depth in [0, 1] of the last frame, (H, W) float32, top row first."""
        with gl_context.foreign_egl_kept():
            self.context.make_current()
            return self._framebuffer.read_depth()[::-1].copy()

    def render_attributes(self, renderer: Renderer) -> dict[str, np.ndarray]:
        """The stipple stage's inputs per pixel: position (anchor-relative), intensity, normal.

        Returns a dict of arrays, top row first: ``position``, ``intensity``,
        ``normal`` (float32), ``actor`` (index into ``renderer.actors``, -1
        where no surface covers the pixel) and ``mask`` (covered pixels).
        """
        with gl_context.foreign_egl_kept():
            self.context.make_current()
            if self._attribute_framebuffer is None:
                self._attribute_framebuffer = self.resources.framebuffer(
                    self.width, self.height, ("rgba32f", "rgba32f"))
            fbo = self._attribute_framebuffer
            fbo.bind()
            with gl_call_errors():
                self.draw(renderer, style=MEASUREMENT_STYLE)
            check_gl_errors("attributes pass")
            first, second = (fbo.read_color(index)[::-1].copy() for index in range(2))
        actor = actor_index(second[..., 3])
        return {"position": first[..., :3], "intensity": first[..., 3],
                "normal": second[..., :3], "actor": actor, "mask": actor >= 0}

    def write_png(self, path: str | os.PathLike[str],
                  image: npt.ArrayLike | None = None) -> Path:
        """Deprecated: write ``image`` (default: the last frame) as an RGB PNG.

        The window no longer writes files; this keeps programs written against the API
        before it working for one release, and warns.  Use
        ``pystipple.write_image(path, window.read_pixels())``.

        Parameters
        ----------
        path : str or path
            A ``.png`` file name (any other is refused rather than mislabelled).
        image : array of shape (H, W, 3 or 4), uint8, optional
            The picture, top row first; default the last frame.

        Returns
        -------
        pathlib.Path
            ``path``, written atomically.
        """
        from ...errors import warn_moved

        warn_moved("OffscreenWindow.write_png(path, image)",
                   "pystipple.write_image(path, window.read_pixels())")
        if Path(path).suffix.lower() != ".png":
            raise InputError("write_png writes PNG: name the file .png or use "
                             "pystipple.write_image", path)
        from PIL import Image  # only here: the window writes no file but through this shim

        from ...files.atomic import atomic_output

        pixels = np.asarray(self.read_pixels() if image is None else image)
        if pixels.dtype != np.uint8 or pixels.ndim != 3 or pixels.shape[2] not in (3, 4):
            raise ValueError(f"expected an (H, W, 3 or 4) uint8 image, got {pixels.dtype} "
                             f"{pixels.shape}")
        out = Path(path)
        with atomic_output(out) as tmp:
            Image.fromarray(np.ascontiguousarray(pixels[..., :3])).save(tmp, format="PNG")
        return out

    def close(self) -> None:
        self.context.close()

    def __enter__(self) -> OffscreenWindow:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
