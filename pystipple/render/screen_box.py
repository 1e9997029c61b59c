"""The pixel rectangle a frame's visible surfaces can cover, so that passes skip the rest.

A vector export reads every pixel of its passes back and scans them; where
the surfaces fill half the image, half of that work finds nothing.  The
rectangle is the projected vertices' bounds (a triangle lies within its
vertices' hull) with a margin for float32 vertex rounding in GL.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .projection import to_pixels

if TYPE_CHECKING:
    from .renderer import Renderer

MARGIN_PX = 2


def covered_box(renderer: Renderer, width: int, height: int) -> tuple[int, int, int, int]:
    """(left, top, right, bottom) in pixels, top row first, right and bottom exclusive:
    every pixel a visible actor can cover at ``width`` x ``height`` lies inside.

    The whole image where a vertex lies at or behind the eye (perspective:
    its projection is unbounded); an empty box where nothing is visible.
    """
    cam = renderer.camera
    clip_from_world = cam.projection_matrix(width / height) @ cam.view_matrix()
    low, high = np.full(2, np.inf), np.full(2, -np.inf)
    for actor in renderer.actors:
        if not actor.visible or not len(actor.mapper.vertex_data):
            continue
        m = clip_from_world @ actor.model_matrix()
        local = actor.mapper.vertex_data[:, :3].astype(np.float64)
        w = local @ m[3, :3] + m[3, 3]
        if not np.all(np.isfinite(w)) or w.min() <= 1e-9 * max(1.0, abs(w).max()):
            return 0, 0, width, height
        xy = to_pixels(m, local, width, height)[:, :2]
        if not np.all(np.isfinite(xy)):
            return 0, 0, width, height
        low = np.minimum(low, xy.min(axis=0))
        high = np.maximum(high, xy.max(axis=0))
    if not np.all(np.isfinite(low)):
        return 0, 0, 0, 0
    (left, top), (right, bottom) = low, high

    def clamp(value: float, limit: int) -> int:
        return int(min(max(value, 0), limit))

    box = (clamp(math.floor(left) - MARGIN_PX, width), clamp(math.floor(top) - MARGIN_PX, height),
           clamp(math.ceil(right) + MARGIN_PX, width), clamp(math.ceil(bottom) + MARGIN_PX, height))
    if box[0] >= box[2] or box[1] >= box[3]:
        return 0, 0, 0, 0
    return box
