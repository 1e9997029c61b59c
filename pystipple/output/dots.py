"""Stipple dots from the attribute pass: every dark texel seen becomes one dot.

The stipple shader decides per pixel whether the texel a pixel shows is
black; the vector pass makes the same decision (``DOT_DECISION`` in
stipple.frag, its float64 twin ``render.cube_mapping`` the reference).
Here the dark pixels are grouped by *which* texel they show (cube cell,
cube side, texel column and row, level): the pixels of one texel make one
dot.  A dot is written as a circle of the pixels' total area at their
centroid: printed stipples are round, a circle is one short element, and
equal area keeps the ink, so the tone, of the raster.
Round raster dots (``Property.dot_shape``, at 2 px per texel and more) are
this same circle: a disc of one texel's area about the texel's centre.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..render import cube_mapping as cm

# Dots of a level fading in (weight w) are drawn with opacity w; weights
# are rounded so that dots share a few opacity groups.
OPACITY_STEPS = 32


@dataclass(frozen=True)
class Level:
    """One cube level of an actor: edge, shader offset and weight in the mix."""

    cube_size: float
    offset: tuple
    weight: float


@dataclass
class StructureDots:
    """The dots of one structure: centres (x right, y down, pixels), areas (pixels), opacities."""

    name: str
    x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    y: np.ndarray = field(default_factory=lambda: np.zeros(0))
    area: np.ndarray = field(default_factory=lambda: np.zeros(0))
    opacity: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __len__(self):
        return len(self.x)

    @property
    def radius(self):
        return np.sqrt(self.area / np.pi)


@dataclass
class Stipples:
    """What a vector file holds: size, background, an optional raster underlay, the dots, and
    the visible silhouettes and feature lines."""

    width: int
    height: int
    background: tuple
    structures: list
    # (h, w, 3) uint8 paper, colour and shading of the rectangle outside which the image
    # is the plain background, its top left pixel at underlay_origin; None: background only
    underlay: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)
    physical_size_mm: tuple | None = None  # (width, height) on paper; None: 96 pixels per inch
    lines: list = field(default_factory=list)  # output.line_paths.StructureLines, drawn last
    underlay_origin: tuple = (0, 0)  # (left, top) pixel of the underlay in the image
    labels: object = None  # output.labels.PictureLabels, drawn over everything; None: none

    @property
    def dot_count(self):
        return sum(len(s) for s in self.structures)


def unbounded_texel(p_c, n, cube_size, texture_size):
    """Texel (column, row) of the side hit before any clamp or wrap (may lie outside)."""
    n = np.nan_to_num(n, nan=0.0)
    k = cm.major_axis(n)
    nk = np.take_along_axis(n, k[:, None], axis=-1)[:, 0]
    pk = np.take_along_axis(p_c, k[:, None], axis=-1)[:, 0]
    plane = np.where(nk > 0.0, cube_size, 0.0)
    safe = np.abs(nk) >= cm.MIN_AXIS
    t = np.where(safe, (plane - pk) / np.where(safe, nk, 1.0), 0.0)
    uv = np.take_along_axis(p_c + t[:, None] * n, cm.SIDE_AXES[k], axis=-1) / cube_size
    return np.floor(np.clip(uv * texture_size, -2.0 ** 62, 2.0 ** 62)).astype(np.int64)


def group_rows(key):
    """np.unique(key, axis=0, return_inverse=True, return_counts=True), by one sort.

    Where the columns' ranges allow, each row is packed into one int64 (mixed
    radix, first column most significant, so the order is np.unique's) and
    sorted as such; else one lexsort of the columns.
    """
    if len(key) == 0:
        return key, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    low = key.min(axis=0)
    span = key.max(axis=0).astype(np.float64) - low + 1.0
    if np.prod(span) < 2.0 ** 62:
        packed = np.zeros(len(key), dtype=np.int64)
        for column, base in enumerate(span.astype(np.int64)):
            packed = packed * base + (key[:, column] - low[column])
        order = np.argsort(packed)  # any order within a group: its rows are equal
        ordered = packed[order]
        starts = np.r_[True, ordered[1:] != ordered[:-1]]
    else:
        order = np.lexsort(key.T[::-1])
        ordered = key[order]
        starts = np.r_[True, np.any(ordered[1:] != ordered[:-1], axis=1)]
    group = np.cumsum(starts) - 1
    inverse = np.empty(len(key), dtype=np.int64)
    inverse[order] = group
    return key[order[starts]], inverse, np.bincount(group)


@dataclass(frozen=True)
class DotPixels:
    """One actor's covered pixels of one pass over one tile: image ``rows`` and ``cols``
    (N,), the surface ``position`` and ``normal`` seen there (N, 3) and its ``intensity``
    (N,).

    ``group`` names where the dots go (the structure), ``grey`` is its tone
    texture, ``levels`` its cube Levels.  ``part`` (an integer: which actor,
    which pass) keeps texels apart that share a cube cell but not a surface:
    one texel seen through a translucent front face and on its back face is
    two dots.  ``dark`` (N,) integers, bit k set where level k's texel is
    dark, is the GL pass's decision (``styles.DOT_DECISION_STYLE``); None
    decides with the float64 twin, the reference the GL decision is tested on.
    """

    group: str
    part: int
    grey: np.ndarray
    rows: np.ndarray
    cols: np.ndarray
    position: np.ndarray
    normal: np.ndarray
    intensity: np.ndarray
    levels: list
    dot_opacity: float
    hit: str
    dark: np.ndarray | None = None


class DotCollector:
    """Gathers dark pixels tile by tile, keyed by the texel they show; ``dots()`` merges them."""

    def __init__(self) -> None:
        self._keys: dict[Any, Any] = {}
        self._xy: dict[Any, Any] = {}

    def add_pixels(self, pixels: DotPixels, shown=None):
        """Add ``pixels``.  ``shown`` (N,) is how much of a dot shows through translucent
        paper drawn over it in the raster (None: all of it): it scales the dot's opacity,
        since the vector file has one underlay beneath every dot rather than paper between
        them."""
        rows, cols, dot_opacity, dark = pixels.rows, pixels.cols, pixels.dot_opacity, pixels.dark
        if len(rows) == 0 or dot_opacity <= 0.0:
            return
        p = np.asarray(pixels.position, dtype=np.float64)
        n = np.asarray(pixels.normal, dtype=np.float64)
        shown = np.ones(len(rows)) if shown is None else np.asarray(shown, dtype=np.float64)
        grey = np.asarray(pixels.grey)
        size = grey.shape[0]
        group, part = pixels.group, pixels.part
        for index, level in enumerate(pixels.levels):
            if level.weight <= 0.0:
                continue
            if dark is None:
                seen = self._twin_dark(p, n, pixels.intensity, level, grey, pixels.hit)
            else:
                seen = (np.asarray(dark) >> index) & 1 == 1
            if not seen.any():
                continue
            q = p[seen] + np.asarray(level.offset, dtype=np.float64)
            cell = np.floor(q / level.cube_size)
            p_c = q - level.cube_size * cell
            n_seen = n[seen]
            # Keyed by the texel the hit falls in before clamping or wrapping: a run of
            # hits clamped to one edge texel (the paper's bars) is a row of dots, not one.
            ij = unbounded_texel(p_c, n_seen, level.cube_size, size)
            count = len(ij)
            steps = np.rint(dot_opacity * level.weight * shown[seen] * OPACITY_STEPS)
            key = np.column_stack([steps.astype(np.int64), np.full(count, part),
                                   np.full(count, index), cell.astype(np.int64),
                                   cm.major_axis(n_seen), ij])
            self._keys.setdefault(group, []).append(key)
            self._xy.setdefault(group, []).append(
                np.column_stack([cols[seen] + 0.5, rows[seen] + 0.5]))

    @staticmethod
    def _twin_dark(p, n, intensity, level, grey, hit):
        """The stipple shader's square-texel decision for one level, in float64."""
        reach = cm.clamp_intensity(intensity) - cm.TONE_TOLERANCE
        q = p + np.asarray(level.offset, dtype=np.float64)
        p_c = q - level.cube_size * np.floor(q / level.cube_size)
        uv, _ = cm.side_coordinates(p_c, n, level.cube_size, hit)
        ij = cm.texel_index(uv, grey.shape[0])
        return grey[ij[:, 1], ij[:, 0]].astype(np.float64) / 255.0 >= reach

    def dots(self, names: Iterable[str]) -> Any:
        """One StructureDots per name in ``names`` (in that order)."""
        out = {name: StructureDots(name) for name in names}
        for group, keys in self._keys.items():
            key = np.concatenate(keys)
            xy = np.concatenate(self._xy[group])
            unique, inverse, count = group_rows(key)
            keep = unique[:, 0] > 0  # dots too faint to keep a step of opacity go
            opacity = unique[:, 0] / OPACITY_STEPS
            inverse = inverse.reshape(-1)
            sx = np.bincount(inverse, weights=xy[:, 0])
            sy = np.bincount(inverse, weights=xy[:, 1])
            d = out[group]
            d.x = np.concatenate([d.x, (sx / count)[keep]])
            d.y = np.concatenate([d.y, (sy / count)[keep]])
            d.area = np.concatenate([d.area, count[keep].astype(np.float64)])
            d.opacity = np.concatenate([d.opacity, opacity[keep]])
        return [out[name] for name in names]
