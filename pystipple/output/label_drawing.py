"""Labels drawn into a raster picture (PNG, JPEG, TIFF, animations) with Pillow: the
leader as a thin line with a dot on the anchor, the text in the bundled font.  A band of
rows can be drawn alone (streamed PNG), so a picture of any size is labelled in parts."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..render.labels.font import LabelFont
from ..render.labels.placement import KeyLine, Label

INK = (20, 20, 20)


def leader_width(font: LabelFont) -> float:
    """A leader's stroke width in pixels: thin, growing with the text."""
    return max(1.0, font.pixels / 14.0)


def anchor_radius(font: LabelFont) -> float:
    """The radius of the dot on a leader's anchor, in pixels."""
    return max(1.5, 1.2 * leader_width(font))


def baseline(label_top: float, font: LabelFont) -> float:
    """The text's baseline for a box whose top is ``label_top`` (the box holds the ascent
    above it and the descent below)."""
    return label_top + font.ascent


def draw_labels(image: np.ndarray, labels: Sequence[Label], font: LabelFont,
                key: Sequence[KeyLine] = (), top: int = 0) -> np.ndarray:
    """``image`` ((h, w, 3 or 4) uint8, the canvas's rows from ``top`` on) with the labels
    drawn over it; a new array."""
    from PIL import Image, ImageDraw  # start-up: PIL only when used

    array = np.ascontiguousarray(image[..., :3], dtype=np.uint8)
    base = Image.fromarray(array).convert("RGBA")
    overlay = Image.new("RGBA", base.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(overlay)
    width = leader_width(font)
    radius = anchor_radius(font)
    for label in labels:
        alpha = int(round(255 * min(max(label.opacity, 0.0), 1.0)))
        if alpha == 0:
            continue
        ink = INK + (alpha,)
        (sx, sy), (ax, ay) = label.leader
        draw.line([(sx, sy - top), (ax, ay - top)], fill=ink, width=int(round(width)))
        draw.ellipse([ax - radius, ay - top - radius, ax + radius, ay - top + radius], fill=ink)
        left, y0 = label.box_px[0], label.box_px[1] - top
        draw.text((left, y0), label.text, font=font.font, fill=ink)
    for line in key:
        draw.text((line.box_px[0], line.box_px[1] - top), line.text, font=font.font,
                  fill=INK + (255,))
    out = np.asarray(Image.alpha_composite(base, overlay).convert("RGB"))
    if image.shape[-1] == 4:
        out = np.concatenate([out, image[..., 3:]], axis=-1)
    return out


def widen_image(image: np.ndarray, left: int, right: int,
                background: Sequence[float]) -> np.ndarray:
    """``image`` with ``left`` and ``right`` columns of the background added."""
    if not (left or right):
        return image
    h, w, c = image.shape
    colour = [int(round(255 * v)) for v in background] + [255] * (c - 3)
    sides = []
    for count in (left, right):
        fill = np.empty((h, count, c), dtype=np.uint8)
        fill[...] = colour
        sides.append(fill)
    return np.concatenate([sides[0], image, sides[1]], axis=1)
