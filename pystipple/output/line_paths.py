"""Silhouettes and feature lines as vector paths: only the runs the raster shows.

A structure's segments are joined into chains (``geometry.polylines``),
projected with the line pass's float64 twin (``render.lines.project``, the
same depth pull) and sampled every ``STEP`` pixels along the screen.  Each
sample is tested against the frame's depth, tile by tile, as the line
pass's depth test does (window depth interpolates linearly along a
projected line, so the samples' depth is exact).  Visible runs become
paths; a chain seen whole stays closed.  Lines beneath translucent paper
get the paper's transmittance as stroke opacity, since in the vector file
they lie above the one underlay (as the dots do).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..geometry.polylines import chain
from ..render.lines import project

STEP = 0.5  # pixels between visibility samples
# Depth slack of the test: a few steps of a 24-bit depth buffer.
DEPTH_TOLERANCE = 4.0 / (1 << 24)
OPACITY_LEVELS = 16
# Path points closer than this along the curve (pixels) are thinned to one: contour
# points lie on every mesh edge the curve crosses, often several per pixel.
SPACING = 1.0


@dataclass
class StructureLines:
    """One structure's visible lines: paths in image pixels (x right, y down, pixel edges at
    integers), whether each closes, its stroke opacity; colour (RGB) and width (pixels)."""

    name: str
    color: tuple
    width: float
    paths: list = field(default_factory=list)
    closed: list = field(default_factory=list)
    opacity: list = field(default_factory=list)

    def __len__(self):
        return len(self.paths)


class LineSamples:
    """Samples along one structure's chains of one kind; ``test`` marks them per depth tile."""

    def __init__(self, segments: Any, modelview: np.ndarray, projection: np.ndarray, bias: float,
                 orthographic: bool, width: int, height: int, near: float) -> None:
        self.width, self.height = int(width), int(height)
        chains = chain(segments)
        self.closed = [loop for _, loop in chains]
        # every chain's points end to end (a loop repeats its first), projected at once
        points = [np.vstack([p, p[:1]]) if loop else p for p, loop in chains]
        count = np.array([len(p) for p in points], dtype=np.int64)
        if len(points):
            xy, z = project(np.concatenate(points), modelview, projection, bias, orthographic,
                            width, height, near)
        else:
            xy, z = np.zeros((0, 2)), np.zeros(0)
        owner = np.repeat(np.arange(len(count)), count)
        first = np.flatnonzero(owner[1:] == owner[:-1])  # edge k joins points k and k + 1
        # Sample each edge where it crosses the image (a pixel of margin) only: an edge can
        # reach far off the image (zoomed in, near the eye).  Its start is a sample too, so a
        # curve leaving the image breaks its run there.
        ta, tb = clip_to_box(xy[first], xy[first + 1], (-1.0, -1.0),
                             (float(width), float(height)))
        step = np.linalg.norm(xy[first + 1] - xy[first], axis=1)
        inside = np.nan_to_num(step * np.maximum(tb - ta, 0.0), nan=0.0, posinf=0.0)
        n = np.where(tb >= ta, np.ceil(inside / STEP) + 1, 0).astype(np.int64)
        k = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
        span = np.repeat(np.maximum(n - 1, 1), n)
        between = np.repeat(ta, n) + np.repeat(tb - ta, n) * k / span
        strict = (between > 0.0) & (between < 1.0)  # the ends are the vertices' samples
        edge = np.concatenate([first, np.repeat(first, n)[strict], np.cumsum(count) - 2])
        t = np.concatenate([np.zeros(len(first)), between[strict],
                            np.ones(len(count))])  # and each chain's last point
        order = np.lexsort((t, edge))
        edge, t = edge[order], t[order]
        self.xy = xy[edge] + t[:, None] * (xy[edge + 1] - xy[edge])
        self.z = z[edge] + t * (z[edge + 1] - z[edge])
        self.vertex = (t == 0.0) | (t == 1.0)
        self.chain_of = owner[edge]
        self.col = np.floor(self.xy[:, 0] + 0.5).astype(np.int64)
        self.row = np.floor(self.xy[:, 1] + 0.5).astype(np.int64)
        self.level = np.zeros(len(self.z), dtype=np.int64)  # 0: hidden, else opacity steps

    def test(self, depth: np.ndarray, left: int = 0, top: int = 0, paper: Any = ()) -> None:
        """Mark the samples that fall in this tile and pass ``z <= depth`` (LEQUAL) visible.

        ``depth`` is the tile's window depth (H, W), top row first.
        ``paper`` lists translucent layers as (pixels, opacity, depth): where
        its pixels (H, W, bool) lie nearer than a sample (depth (H, W)) the
        layer tints it, as blending over the drawn line does in the raster
        (one behind fails the depth test there).
        """
        h, w = depth.shape
        r, c = self.row - top, self.col - left
        inside = (r >= 0) & (r < h) & (c >= 0) & (c < w) & (self.z >= 0.0) & (self.z <= 1.0)
        k = np.flatnonzero(inside)
        r, c = r[k], c[k]
        seen = self.z[k] <= depth[r, c].astype(np.float64) + DEPTH_TOLERANCE
        k, r, c = k[seen], r[seen], c[seen]
        shown = np.ones(len(k))
        for pixels, opacity, front in paper:
            shown *= 1.0 - np.where(pixels[r, c] & (front[r, c] < self.z[k]), opacity, 0.0)
        self.level[k] = np.rint(shown * OPACITY_LEVELS)

    def runs(self):
        """[(points (N, 2) in image pixels, closed, opacity)] of the visible runs."""
        level = self.level.copy()
        same_chain = self.chain_of[:-2] == self.chain_of[2:]
        # a one-sample gap (half a pixel) is depth noise the raster's width covers
        gap = np.flatnonzero((level[1:-1] == 0) & (level[:-2] == level[2:]) & (level[:-2] > 0)
                             & same_chain) + 1
        level[gap] = level[gap - 1]
        out = []
        bounds = np.r_[0, np.flatnonzero(np.diff(self.chain_of)) + 1, len(level)]
        for number, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
            lv = level[a:b]
            if not lv.any():
                continue
            xy, vertex = self.xy[a:b] + 0.5, self.vertex[a:b]
            if self.closed[number] and lv.min() == lv.max():
                out.append((thinned(xy[vertex])[:-1], True, lv[0] / OPACITY_LEVELS))
                continue
            cuts = np.flatnonzero(np.diff(lv)) + 1
            if self.closed[number] and lv[0] == lv[-1] and len(cuts):
                # the run through the loop's start continues across it: start at a change
                shift = cuts[0]
                lv = np.r_[lv[shift:-1], lv[:shift + 1]]
                xy = np.vstack([xy[shift:-1], xy[:shift + 1]])
                vertex = np.r_[vertex[shift:-1], vertex[:shift + 1]]
                cuts = np.flatnonzero(np.diff(lv)) + 1
            for s, e in zip(np.r_[0, cuts], np.r_[cuts, len(lv)]):
                if lv[s] == 0 or e - s < 2:
                    continue
                keep = vertex[s:e].copy()
                keep[0] = keep[-1] = True
                out.append((thinned(xy[s:e][keep]), False, lv[s] / OPACITY_LEVELS))
        return out


def clip_to_box(a, b, low, high):
    """Parameters [t0, t1] of the part of each segment a + t (b - a), t in [0, 1], inside
    the box low..high (Liang-Barsky); t0 > t1 where none is."""
    t0, t1 = np.zeros(len(a)), np.ones(len(a))
    d = b - a
    for axis in range(2):
        p, q = a[:, axis], d[:, axis]
        with np.errstate(divide="ignore", invalid="ignore"):
            enter = (low[axis] - p) / q
            leave = (high[axis] - p) / q
        parallel = q == 0.0
        inside = (p >= low[axis]) & (p <= high[axis])
        t0 = np.maximum(t0, np.where(parallel, np.where(inside, -np.inf, np.inf),
                                     np.minimum(enter, leave)))
        t1 = np.minimum(t1, np.where(parallel, np.where(inside, np.inf, -np.inf),
                                     np.maximum(enter, leave)))
    return t0, t1


def thinned(points):
    """``points`` less those within SPACING (along the curve) of the last one kept; the two
    ends stay.  On a smooth curve of radius R pixels a chord of L pixels strays L^2 / 8R."""
    if len(points) <= 2:
        return points
    along = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
    bin_of = np.floor(along / SPACING).astype(np.int64)
    keep = np.r_[True, bin_of[1:] != bin_of[:-1]]
    keep[-1] = True
    return points[keep]


def collect(name: str, lines: Any, samples: Iterable[Any]) -> Any:
    """StructureLines of ``name`` (its ``Lines``) from its LineSamples (one per kind)."""
    out = StructureLines(name, tuple(lines.color), float(lines.width))
    for sampled in samples:
        for points, closed, opacity in sampled.runs():
            out.paths.append(points)
            out.closed.append(closed)
            out.opacity.append(float(opacity))
    return out
