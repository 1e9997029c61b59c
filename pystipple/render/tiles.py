"""Splitting one image into tiles, each drawn through an off-axis cut of the full projection.

A tile is a pixel rectangle of the full image.  Its projection maps the
tile's part of the full image's clip space onto the whole of the tile's
own viewport: a scale and a shift applied after the full projection, so
every surface point lands on the same pixel as in the single render.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import InputError


@dataclass(frozen=True)
class Tile:
    """Pixels ``[left, left + width)`` x ``[top, top + height)`` of an image, top row first."""

    left: int
    top: int
    width: int
    height: int
    image_width: int
    image_height: int

    @property
    def bottom_gl(self) -> int:
        """The tile's lowest row counted from the image's bottom (OpenGL's window y)."""
        return self.image_height - self.top - self.height

    def crop(self, projection: npt.ArrayLike) -> np.ndarray:
        """The full image's 4x4 ``projection`` cut down to this tile (float64)."""
        w, h = self.image_width, self.image_height
        x0, y0 = self.left, self.bottom_gl
        cut = np.eye(4)
        # NDC [2 x0 / w - 1, 2 (x0 + width) / w - 1] -> [-1, 1], and the same for y.
        cut[0, 0] = w / self.width
        cut[0, 3] = (w - 2.0 * x0 - self.width) / self.width
        cut[1, 1] = h / self.height
        cut[1, 3] = (h - 2.0 * y0 - self.height) / self.height
        return cut @ np.asarray(projection, dtype=np.float64)


def split(image_width: int, image_height: int, tile_width: int, tile_height: int | None = None,
          box: tuple[int, int, int, int] | None = None) -> list[list[Tile]]:
    """The tiles of an image in rows, top row first; the last column and row may be narrower.

    ``box`` (left, top, right, bottom; right and bottom exclusive) tiles only
    that part of the image (an empty box: no tiles).
    """
    tile_height = tile_width if tile_height is None else tile_height
    for name, value in (("image width", image_width), ("image height", image_height),
                        ("tile width", tile_width), ("tile height", tile_height)):
        if not (isinstance(value, (int, np.integer)) and value >= 1):
            raise InputError(f"must be a positive integer, got {value!r}", "tiles", name)
    left0, top0, right, bottom = (0, 0, image_width, image_height) if box is None else box
    if not (0 <= left0 <= right <= image_width and 0 <= top0 <= bottom <= image_height):
        raise InputError(f"box {box} does not lie in the {image_width} x {image_height} image",
                         "tiles", "box")
    rows = []
    for top in range(top0, bottom, tile_height):
        row = [Tile(left, top, min(tile_width, right - left), min(tile_height, bottom - top),
                    image_width, image_height) for left in range(left0, right, tile_width)]
        if row:
            rows.append(row)
    return rows
