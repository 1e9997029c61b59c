"""Frame-coherence measurements: do dots stick to the surface, keep size and density?

A frame is the stippled image plus the attribute pass (object-space
position, normal, intensity) and the camera that drew it.  Every variant
(object space with or without cube splitting, and the screen-space
baseline) is measured from its image alone, with the same definitions:

* A **dot** is a 4-connected group of pixels at least half dark, so
  diagonal neighbours stay apart and a blended (grey) pixel counts once it
  is more ink than paper.
* **Persistence**: a dot of frame ``a`` is found again in frame ``b`` when a
  dot of ``b`` has its centroid within ``radius`` pixels of where the
  surface point under the dot moved (the attribute pass gives that point,
  ``b``'s camera projects it).  Distances are Chebyshev (per axis), because
  each centroid is sampled at pixel centres and is off by up to half a
  pixel per axis: a dot fixed on the surface can legitimately move by up
  to one pixel per axis between frames, and one pixel per axis is the
  tightest tolerance that never rejects such a dot.
* Dots are split by whether the tone under them is unchanged between the
  frames (those must persist; a changed tone may add or remove them) and
  by whether the surface faces the viewer (|cos| between normal and view
  ray at least ``min_facing``).  At grazing angles a texel shrinks below a
  pixel, and a point-sampled texture then aliases (dots between pixel
  centres blink) whatever the mapping; the facing share is the number that
  says whether dots stick to the surface, the share over all dots is
  reported next to it.
* A **chance level** goes with each persistence: the share found had the
  dot slipped 3 pixels more than the surface moved.  Dense or regular dot
  patterns are "found" by chance; a persistence means little near it.
* **Density** is dots per covered pixel, **dot size** the mean dot area in
  pixels, both on a surface of constant tone.

What the object-space rendering loses, measured (bench/coherence.py): dots
of one-pixel texels blink (sub-pixel sampling); at darker tones neighbouring
dots touch and merge or split from frame to frame, which moves the
centroids; the bars where the mapping clamps the hit to the cube side and
the stretched texels near a change of side jitter the most.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..extras import require
from ..render.cube_mapping import TONE_TOLERANCE, clamp_intensity
from ..render.projection import to_pixels


@dataclass
class Frame:
    image: np.ndarray  # (H, W, 3|4) uint8
    attributes: dict  # from OffscreenWindow.render_attributes
    camera: object  # the Camera that drew it
    anchors: np.ndarray  # (actors, 3) anchor of each actor's positions
    states: list[Any] | None = None  # each actor's CubeState for this frame

    @classmethod
    def capture(cls, window, renderer):
        image = window.render(renderer)
        states = [a.last_state for a in renderer.actors]
        attributes = window.render_attributes(renderer)
        anchors = np.array([a.mapper.anchor for a in renderer.actors])
        return cls(image, attributes, copy.deepcopy(renderer.camera), anchors, states)

    @property
    def darkness(self):
        return darkness(self.image)

    @property
    def mask(self):
        return self.attributes["mask"]

    def world(self):
        """(H, W, 3) float64 surface points; NaN where no surface covers a pixel."""
        att = self.attributes
        out = np.full(att["position"].shape, np.nan)
        m = att["mask"]
        out[m] = self.anchors[att["actor"][m]] + att["position"][m].astype(np.float64)
        return out

    def facing(self):
        """(H, W) |cos| between the surface normal and the view ray (0 where uncovered)."""
        n = self.attributes["normal"].astype(np.float64)
        n = n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)
        if self.camera.orthographic:
            ray = np.broadcast_to(self.camera.direction_of_projection, n.shape)
        else:
            ray = self.world() - self.camera.position
            ray = ray / np.maximum(np.linalg.norm(ray, axis=-1, keepdims=True), 1e-30)
        cos = np.abs(np.einsum("...i,...i->...", n, ray))
        return np.where(self.mask, np.nan_to_num(cos), 0.0)

    def with_image(self, image):
        return Frame(image, self.attributes, self.camera, self.anchors, self.states)


@dataclass
class Dots:
    centroids: np.ndarray  # (k, 2) row, column
    areas: np.ndarray  # (k,) pixels


def darkness(image):
    """0 for white paper, 1 for a black dot (from the RGB mean)."""
    return 1.0 - image[..., :3].astype(np.float64).mean(axis=-1) / 255.0


def find_dots(dark, mask=None, threshold=0.5):
    ndimage = require("scipy.ndimage", "coherence metrics")

    black = dark >= threshold
    if mask is not None:
        black &= mask
    labels, count = ndimage.label(black)  # 4-connected: diagonal dots stay apart
    if count == 0:
        return Dots(np.zeros((0, 2)), np.zeros(0))
    index = np.arange(1, count + 1)
    centroids = np.array(ndimage.center_of_mass(black, labels, index)).reshape(-1, 2)
    areas = np.bincount(labels.ravel(), minlength=count + 1)[1:].astype(np.float64)
    return Dots(centroids, areas)


def project(camera, points, width, height):
    """Pixel (row, column) of world points, pixel centres at integers, row 0 at the top;
    NaN behind the camera."""
    window = to_pixels(camera.projection_matrix(width / height) @ camera.view_matrix(), points,
                       width, height)
    return window[:, 1::-1] - 0.5


def tone_index(intensity, tones):
    """Tone shown for an intensity, as the shader decides it (0 = white)."""
    i = clamp_intensity(intensity) - TONE_TOLERANCE
    return tones - 1 - np.clip(np.floor(i * tones), 0, tones - 1).astype(int)


def warp(a, b, points):
    """Where pixel positions ``points`` of frame ``a`` lie in ``b`` as the surface moves.

    Returns (positions in b, visible, pixel): each point is moved as the
    surface point under its nearest pixel centre moves; ``pixel`` is the
    (row, column) in ``b`` that surface point falls on.  A point is visible
    when that pixel is on screen and shows the same surface point (within
    three pixels), not something in front of it.
    """
    h, w = a.image.shape[:2]
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    pix = np.clip(np.rint(points).astype(int), 0, [h - 1, w - 1])
    world_a = a.world()[pix[:, 0], pix[:, 1]]
    moved = project(b.camera, world_a, w, h)
    q = points + moved - pix
    at = np.rint(np.nan_to_num(moved, nan=-1)).astype(int)
    inside = (at[:, 0] >= 0) & (at[:, 0] < h) & (at[:, 1] >= 0) & (at[:, 1] < w)
    inside &= a.mask[pix[:, 0], pix[:, 1]]
    at = np.clip(at, 0, [h - 1, w - 1])
    world_b = b.world()[at[:, 0], at[:, 1]]
    tolerance = np.array([3.0 * b.camera.world_per_pixel(x, h) if np.all(np.isfinite(x)) else 0.0
                          for x in world_a]) if len(world_a) else np.zeros(0)
    with np.errstate(invalid="ignore"):
        visible = inside & (np.linalg.norm(world_b - world_a, axis=1) < tolerance)
    return q, visible, at


def dot_persistence(a, b, tones, radius=1.0, min_facing=0.5, chance_offset=3.0):
    """Share of frame ``a``'s dots found again in ``b`` where the surface took them.

    Dots whose surface point is hidden or off screen in ``b`` are left out.
    Returns counts and shares (None where nothing was counted) for dots
    whose tone is unchanged (``unchanged``) or changed (``changed``), over
    all dots and over dots on surface facing the viewer (``facing_*``).
    """
    cKDTree = require("scipy.spatial", "coherence metrics").cKDTree

    dots_a = find_dots(a.darkness, a.mask)
    dots_b = find_dots(b.darkness, b.mask)
    h, w = a.image.shape[:2]
    q, visible, qi = warp(a, b, dots_a.centroids)
    pix = np.clip(np.rint(dots_a.centroids).astype(int), 0, [h - 1, w - 1])
    tone_a = tone_index(a.attributes["intensity"][pix[:, 0], pix[:, 1]], tones)
    tone_b = tone_index(b.attributes["intensity"][qi[:, 0], qi[:, 1]], tones)
    facing = a.facing()[pix[:, 0], pix[:, 1]] >= min_facing
    tree = cKDTree(dots_b.centroids) if len(dots_b.areas) else None

    def matched(points):
        if tree is None or not len(points):
            return np.zeros(len(points), bool)
        _, nearest = tree.query(np.nan_to_num(points, nan=-1e9), p=np.inf,
                                distance_upper_bound=radius + 1e-9)
        return nearest < len(dots_b.areas)

    found = matched(q)
    # Chance level: how often a dot would be "found" had it moved by chance_offset
    # pixels more than the surface did (a dot that does not stick).  Dense dots
    # are found by chance; read persistence against this.
    angle = np.random.default_rng(0).uniform(0.0, 2.0 * np.pi, len(q))
    lucky = matched(q + chance_offset * np.c_[np.sin(angle), np.cos(angle)])
    result = {"dots": len(dots_a.areas), "visible": int(visible.sum())}
    for prefix, sel in (("", visible), ("facing_", visible & facing)):
        for name, part in (("unchanged", sel & (tone_a == tone_b)), ("changed", sel & (tone_a != tone_b))):
            n = int(part.sum())
            result[prefix + name] = n
            result[prefix + name + "_found"] = int((found & part).sum())
            result[f"{prefix}persistence_{name}"] = (found & part).sum() / n if n else None
    # Per tone: dark tones pack dots closer, so neighbours merge and split more often.
    keep = visible & facing & (tone_a == tone_b)
    result["facing_unchanged_by_tone"] = {
        int(t): [int((keep & (tone_a == t)).sum()), int((keep & found & (tone_a == t)).sum()),
                 int((keep & lucky & (tone_a == t)).sum())]
        for t in np.unique(tone_a[keep])}
    result["facing_unchanged_chance"] = int((keep & lucky).sum())
    result["chance_unchanged"] = (keep & lucky).sum() / keep.sum() if keep.any() else None
    return result


def pool(results):
    """Sum the counts of several ``dot_persistence`` results and recompute the shares."""
    out = {}
    for r in results:
        for key, value in r.items():
            if key.endswith("_by_tone"):
                acc = out.setdefault(key, {})
                for t, counts in value.items():
                    a = acc.setdefault(int(t), [0] * len(counts))
                    for k, c in enumerate(counts):
                        a[k] += c
            elif isinstance(value, int):
                out[key] = out.get(key, 0) + value
    for prefix in ("", "facing_"):
        for name in ("unchanged", "changed"):
            n = out.get(prefix + name, 0)
            out[f"{prefix}persistence_{name}"] = out[prefix + name + "_found"] / n if n else None
    n = out.get("facing_unchanged", 0)
    out["chance_unchanged"] = out.get("facing_unchanged_chance", 0) / n if n else None
    return out


def tone_share(pooled, tones):
    """(persistence, chance level, dots) of facing, tone-unchanged dots of the given tones."""
    rows = [v for t, v in pooled["facing_unchanged_by_tone"].items() if int(t) in set(tones)]
    n = sum(r[0] for r in rows)
    if not n:
        return None, None, 0
    return sum(r[1] for r in rows) / n, sum(r[2] for r in rows) / n, n


def light_tones(texture, max_coverage=0.25):
    """Dark tones whose black coverage is at most ``max_coverage`` (dots mostly apart)."""
    cover = texture.coverage()
    return [t for t in range(1, texture.tones) if cover[t] <= max_coverage]


def density_and_size(dark, mask):
    """Dots per covered pixel and mean dot area in pixels; ink share; weighted density.

    ``weighted_density`` counts every group of inked pixels (any darkness)
    with the weight of its darkest pixel, so a dot fading in at half
    strength counts half: the number blending between cube levels acts on.
    """
    ndimage = require("scipy.ndimage", "coherence metrics")

    dots = find_dots(dark, mask)
    covered = int(mask.sum())
    inked = (dark > 0.02) & mask
    labels, count = ndimage.label(inked)
    peaks = ndimage.maximum(dark, labels, np.arange(1, count + 1)) if count else []
    return {"dots": len(dots.areas), "covered": covered,
            "density": len(dots.areas) / covered if covered else 0.0,
            "dot_area": float(dots.areas.mean()) if len(dots.areas) else 0.0,
            "ink": float(np.where(mask, dark, 0.0).sum() / covered) if covered else 0.0,
            "weighted_density": float(np.sum(peaks)) / covered if covered else 0.0}


def screen_space_darkness(attributes, grey, texture_screen_size):
    """The baseline that ignores the surface: the tone texture fixed in window coordinates."""
    h, w = attributes["mask"].shape
    n = grey.shape[0]
    texel = texture_screen_size / n
    rows = (np.arange(h) // texel).astype(int) % n
    cols = (np.arange(w) // texel).astype(int) % n
    g = grey[np.ix_(rows, cols)] / 255.0
    reach = clamp_intensity(attributes["intensity"]) - TONE_TOLERANCE
    dark = (g >= reach).astype(np.float64)
    return np.where(attributes["mask"], dark, 0.0)


def screen_space_frame(frame, grey, texture_screen_size):
    """A copy of ``frame`` whose image is the screen-space baseline."""
    dark = screen_space_darkness(frame.attributes, grey, texture_screen_size)
    image = np.repeat(((1.0 - dark) * 255).astype(np.uint8)[..., None], 3, axis=-1)
    return frame.with_image(image)


def spread(values):
    """Largest relative deviation from the mean, and max / min, of positive values."""
    v = np.asarray([x for x in values if x is not None], dtype=np.float64)
    if len(v) == 0 or v.min() <= 0:
        return {"mean": float(v.mean()) if len(v) else None, "deviation": None, "ratio": None}
    mean = float(v.mean())
    return {"mean": mean, "deviation": float(np.abs(v / mean - 1.0).max()),
            "ratio": float(v.max() / v.min())}


def capture_sequence(renderer, window, frames, rotate=0.0, zoom=(1.0, 1.0)):
    """Frames of a rotation and/or zoom (see animation.render_sequence), with attributes."""
    from .animation import render_sequence

    anchors = np.array([a.mapper.anchor for a in renderer.actors])
    return [Frame(image, rec["attributes"], rec["camera"], anchors, rec["states"])
            for image, rec in render_sequence(renderer, window, frames, rotate, zoom,
                                              attributes=True)]


def level_switches(frames, actor=0):
    """Indices t where the cube level of ``actor`` differs between frames t and t + 1."""
    levels = [f.states[actor].level for f in frames]
    return [t for t in range(len(levels) - 1) if levels[t] != levels[t + 1]]
