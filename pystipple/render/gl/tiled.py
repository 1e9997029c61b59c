"""Images larger than one framebuffer: drawn tile by tile through off-axis cuts of one projection.

The cube states are set once for the whole image (``Renderer.advance_levels``)
before the first tile, so tiles differ only in the cut of the projection.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING

import numpy as np

from ..tiles import split
from .drawer import draw_frame
from .window import check_gl_errors, gl_call_errors

if TYPE_CHECKING:
    from ..cube_size import CubeState
    from ..frame import DrawRecord, Frame
    from ..renderer import Renderer
    from ..tiles import Tile
    from .window import OffscreenWindow

DEFAULT_TILE = 2048


class TileTarget:
    """A framebuffer of at most ``side`` x ``side`` pixels in ``window``'s context."""

    def __init__(self, window: OffscreenWindow, side: int,
                 colors: Iterable[str] = ("rgba8",)) -> None:
        self.window, self.side, self.colors = window, int(side), tuple(colors)
        window.context.make_current()
        self.framebuffer = window.resources.framebuffer(self.side, self.side, self.colors)

    def draw(self, renderer: Renderer, tile: Tile, states: dict[int, CubeState],
             style: str | None = None, blank: bool = False) -> None:
        """Draw ``tile`` of ``renderer``'s frame (``blank``: paper, colour and shading alone);
        its records become ``renderer.last_frame``."""
        records = self.draw_frame(renderer.plan(tile.width, tile.height, style=style,
                                                states=states, tile=tile, blank=blank),
                                  renderer.overlap_lines)
        renderer.last_frame = [r.as_dict() for r in records]

    def draw_frame(self, frame: Frame, overlap_lines: bool = True) -> list[DrawRecord]:
        """Draw a planned frame (of at most ``side`` x ``side`` pixels) into the target."""
        self.window.context.make_current()
        self.framebuffer.bind()
        with gl_call_errors():
            records = draw_frame(frame, self.window.resources, overlap_lines,
                                 self.window.line_worker)
        check_gl_errors("tile")
        return records

    def read(self, tile: Tile, index: int = 0, flip: bool = True) -> np.ndarray:
        """The tile's pixels of colour attachment ``index``, top row first (``flip=False``:
        GL's order, bottom row first, contiguous)."""
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        floating = self.colors[index] == "rgba32f"
        out = np.empty((tile.height, tile.width, 4), dtype=np.float32 if floating else np.uint8)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.framebuffer.name)
        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0 + index)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        GL.glReadPixels(0, 0, tile.width, tile.height, GL.GL_RGBA,
                        GL.GL_FLOAT if floating else GL.GL_UNSIGNED_BYTE, out)
        return out[::-1] if flip else out

    def read_depth(self, tile: Tile) -> np.ndarray:
        """The tile's window depth in [0, 1], (H, W) float32, top row first."""
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        out = np.empty((tile.height, tile.width), dtype=np.float32)
        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.framebuffer.name)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        GL.glReadPixels(0, 0, tile.width, tile.height, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, out)
        return out[::-1]


def tiled_bands(window: OffscreenWindow, renderer: Renderer, width: int, height: int,
                tile: int = DEFAULT_TILE, progress: bool = False,
                states: dict[int, CubeState] | None = None) -> Iterator[np.ndarray]:
    """Yield the image's RGB rows in bands of one tile row, top first.

    ``states`` are the cube states of ``renderer.advance_levels(height)``;
    without them the frame advances here, once for the whole image.

    Memory: one framebuffer of ``tile`` x ``tile`` plus one band of
    ``width`` x ``tile`` RGB pixels, whatever the image size.
    """
    side = min(int(tile), max(width, height))
    rows = split(width, height, side)
    target = TileTarget(window, side)
    if states is None:
        states = renderer.advance_levels(height, width)  # once, for the whole image
    bar = None
    if progress:
        from ...files.progress import progress_bar

        bar = progress_bar(total=sum(len(r) for r in rows), desc="tiles", unit="tile")
    try:
        for row in rows:
            band = np.empty((row[0].height, width, 3), dtype=np.uint8)
            for t in row:
                target.draw(renderer, t, states)
                band[:, t.left:t.left + t.width] = target.read(t)[..., :3]
                if bar is not None:
                    bar.update()
            yield band
    finally:
        if bar is not None:
            bar.close()
        target.framebuffer.delete()


def render_tiled(window: OffscreenWindow, renderer: Renderer, width: int, height: int,
                 tile: int = DEFAULT_TILE) -> np.ndarray:
    """The whole tiled image as one (H, W, 3) array (tests; small images)."""
    return np.concatenate(list(tiled_bands(window, renderer, width, height, tile)), axis=0)
