"""The GL side of vector output: the attribute passes' pixels, and the paper beneath the dots.

``render.dot_passes`` plans the passes; here they are drawn tile by tile
into float targets (any image size in bounded memory) and read back, over
the rectangle the surfaces can cover only.  The underlay is the image with
every tone texture blank and no lines: paper, colour and shading.
``output.vector`` turns what the passes show into dots and line paths.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..dot_passes import DotPass, plan_dot_pass
from ..tiles import Tile, split
from .tiled import DEFAULT_TILE, TileTarget

if TYPE_CHECKING:
    from ..cube_size import CubeState
    from ..renderer import Renderer
    from .window import OffscreenWindow

Box = tuple[int, int, int, int]  # left, top, right, bottom (screen_box.covered_box)


@dataclass(frozen=True)
class PassPixels:
    """One dot pass over one tile, GL order (bottom row first), flat: ``first`` (position,
    intensity) and ``second`` (normal, id with the levels' dot decision) per pixel, and
    the window depth when it was asked for."""

    first: np.ndarray | None
    second: np.ndarray | None
    depth: np.ndarray | None


def box_tiles(box: Box, width: int, height: int,
              tile: int = DEFAULT_TILE) -> tuple[int, list[Tile]]:
    """(side, tiles) of passes over ``box`` (``render.screen_box.covered_box``)."""
    side = max(1, min(int(tile), max(box[2] - box[0], box[3] - box[1])))
    return side, [t for row in split(width, height, side, box=box) for t in row]


def attribute_target(window: OffscreenWindow, side: int) -> TileTarget:
    """The float framebuffer the dot passes draw into (free it with ``framebuffer.delete``)."""
    return TileTarget(window, side, ("rgba32f", "rgba32f"))


def draw_dot_pass(target: TileTarget, renderer: Renderer, dot_pass: DotPass, tile: Tile,
                  states: dict[int, CubeState],
                  pixels: bool = True, depth: bool = False) -> PassPixels:
    """Draw one dot pass over ``tile``; read its attributes (``pixels``) and depth.
    Without ``pixels`` the pass goes into depth alone."""
    target.draw_frame(plan_dot_pass(renderer, dot_pass, tile, states, colour=pixels),
                      renderer.overlap_lines)
    first = second = None
    if pixels:
        # GL order (bottom row first), flat: pixels are gathered, never flipped whole
        first = target.read(tile, 0, flip=False).reshape(-1, 4)
        second = target.read(tile, 1, flip=False).reshape(-1, 4)
    return PassPixels(first, second, target.read_depth(tile) if depth else None)


def render_underlay(window: OffscreenWindow, renderer: Renderer, width: int, height: int,
                    tile: int = DEFAULT_TILE, states: dict[int, CubeState] | None = None,
                    box: Box | None = None) -> tuple[tuple[int, int], np.ndarray] | None:
    """The image with every tone texture blank and no lines: paper, colour and shading.

    Returns ((left, top), pixels (h, w, 3) uint8) of the smallest rectangle
    outside which that image is the plain background, or None where it is
    all background (white stipple paper on white).  Only ``box`` (default:
    ``covered_box``) is drawn: no surface lies outside it.
    """
    from ..screen_box import covered_box

    if states is None:
        states = renderer.advance_levels(height, width)
    if box is None:
        box = covered_box(renderer, width, height)
    side, tiles = box_tiles(box, width, height, tile)
    if not tiles:
        return None
    left, top = box[0], box[1]
    image = np.empty((box[3] - top, box[2] - left, 3), dtype=np.uint8)
    differs = np.zeros(image.shape[:2], dtype=bool)
    # RGBA bytes read as one little-endian uint32 per pixel, alpha masked off
    rgb = np.array([*np.round(255.0 * np.asarray(renderer.background)), 0], dtype=np.uint8)
    background = rgb.view("<u4")[0]
    target = TileTarget(window, side)
    try:
        for t in tiles:
            target.draw(renderer, t, states, blank=True)
            rgba = target.read(t)
            rows = slice(t.top - top, t.top - top + t.height)
            cols = slice(t.left - left, t.left - left + t.width)
            image[rows, cols] = rgba[..., :3]
            differs[rows, cols] = (np.ascontiguousarray(rgba).view("<u4")[..., 0]
                                   & np.uint32(0x00FFFFFF)) != background
    finally:
        target.framebuffer.delete()
    ys, xs = np.flatnonzero(differs.any(axis=1)), np.flatnonzero(differs.any(axis=0))
    if not len(ys):
        return None
    return ((left + int(xs[0]), top + int(ys[0])), image[ys[0]:ys[-1] + 1, xs[0]:xs[-1] + 1])
