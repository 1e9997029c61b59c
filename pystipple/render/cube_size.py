"""Cube edge by inverse mapping, and cube splitting/collapsing (paper section 4.2).

The edge ``T_o`` is the texture's screen size ``T_s`` (pixels) mapped back to
object space at the bounding-box centre.  It is then kept while the view
changes; only when the texture's screen extent passes ``split_ratio`` times
``T_s`` is the edge halved (cubes split), and when it falls to
``merge_ratio`` times ``T_s`` it is doubled (eight cubes merge).

Blending: inside a band next to each threshold the next level fades in, and
it is fully shown when the threshold is reached, so the switch itself
changes nothing on screen.  Because the band stays clear of the ratio a
level is entered at (0.75 after a split, 1.0 after a merge), the picture is
a continuous function of the zoom in both directions.

Opt-in ``blend="octave"``: the finer level fades in over the whole octave
below the split, with the weight chosen so that the ink-weighted number of
dots per pixel stays constant.  With a self-similar texture every coarse
dot contains one fine dot and the fine level has four times as many, so at
coarse ratio ``r`` in ``[s/2, s]`` (``s`` = split ratio) the weighted dot
count is ``(1 + 3 w) / r**2``; ``w = ((2 r / s)**2 - 1) / 3`` makes it
``4 / s**2`` for every zoom.  The picture is then a function of the zoom
alone (the hysteresis only decides which of the two levels is called
current).  Dots fade in as grey, so a count of black dots still swings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError

MAX_LEVEL = 1000  # cube edges stay within 2**-1000 .. 2**1000


@dataclass(frozen=True)
class CubeState:
    cube_size: float
    level: int
    ratio: float  # texture's screen extent / T_s at this level
    blend_cube_size: float  # the level fading in (equal to cube_size when none)
    blend_weight: float  # 0 = only cube_size, 1 = only blend_cube_size


def smoothstep(x: float) -> float:
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


class CubeLevels:
    """An actor's cube levels, which follow a sequence of frames (the paper's splitting and
    merging of cubes while zooming).

    Each frame, ``update(world_per_pixel)`` gives the cube edge that makes one texel cover
    ``texture_screen_size`` pixels at the object, split or merged by whole octaves with
    hysteresis, and the blend towards the next level.

    Parameters
    ----------
    texture_screen_size : float, optional
        Pixels one tone texture covers on screen (T_s); default 16.
    split_ratio : float, optional
        The ratio of on-screen size to T_s above which cubes split (halve); default 1.5.
    merge_ratio : float, optional
        The ratio below which cubes merge (double); default 0.5; ``2 * merge_ratio`` must
        be below ``split_ratio``.
    blend_band : float, optional
        How near a split or merge (as a ratio, in [1, split_ratio)) the next level starts
        to blend in.
    fixed_cube_size : float, optional
        A cube edge in world units that never changes; None: automatic.
    blend : bool or "octave", optional
        Blend near a split or merge (True), over the whole octave ("octave"), or not.
    start_cube_size : float, optional
        The first frame's edge in world units, instead of T_s mapped back; levels split
        and merge from it.

    Examples
    --------
    >>> import pystipple as ps
    >>> levels = ps.CubeLevels(texture_screen_size=16.0)
    >>> state = levels.update(0.25)  # world units per pixel at the object
    >>> state.cube_size, state.level
    (4.0, 0)
    """

    def __init__(self, texture_screen_size: float = 16.0, split_ratio: float = 1.5,
                 merge_ratio: float = 0.5, blend_band: float = 1.4,
                 fixed_cube_size: float | None = None, blend: bool | str = True,
                 start_cube_size: float | None = None) -> None:
        if not (math.isfinite(texture_screen_size) and texture_screen_size > 0):
            raise InputError(f"must be a positive number of pixels, got {texture_screen_size}",
                             "cube levels", "texture_screen_size")
        if not (0.0 < 2.0 * merge_ratio < split_ratio):
            raise InputError(f"need 0 < 2 * merge_ratio < split_ratio, got {merge_ratio}, {split_ratio}",
                             "cube levels", "merge_ratio")
        if not 1.0 <= blend_band < min(split_ratio, split_ratio / (2.0 * merge_ratio)):
            raise InputError(f"blend_band {blend_band} must lie in [1, "
                             f"{min(split_ratio, split_ratio / (2.0 * merge_ratio))})",
                             "cube levels", "blend_band")
        if fixed_cube_size is not None and not (math.isfinite(fixed_cube_size) and fixed_cube_size > 0):
            raise InputError(f"must be a positive number, got {fixed_cube_size}", "cube levels", "cube_size")
        if start_cube_size is not None and not (math.isfinite(start_cube_size)
                                                and start_cube_size > 0):
            raise InputError(f"must be a positive number, got {start_cube_size}", "cube levels",
                             "start_cube_size")
        self.texture_screen_size = float(texture_screen_size)
        self.split_ratio = float(split_ratio)
        self.merge_ratio = float(merge_ratio)
        if blend not in (True, False, "octave"):
            raise InputError(f"must be true, false or 'octave', got {blend!r}", "cube levels", "blend")
        self.octave_blend = blend == "octave"
        self.blend_band = float(blend_band) if blend else 1.0
        self.fixed_cube_size = fixed_cube_size
        # A given start edge replaces the inverse mapping of the first frame, so that a
        # saved view's cubes are the ones it showed (see view.engine).
        self.start_cube_size = None if start_cube_size is None else float(start_cube_size)
        self.base_size = self.start_cube_size
        self.level = 0

    def reset(self) -> None:
        self.base_size = self.start_cube_size
        self.level = 0

    @property
    def cube_size(self) -> float:
        if self.fixed_cube_size is not None:
            return float(self.fixed_cube_size)
        if self.base_size is None:  # sized by the first update's inverse mapping
            raise RuntimeError("the cube edge is not known before the first update()")
        return math.ldexp(self.base_size, -self.level)

    def update(self, world_per_pixel: float) -> CubeState:
        """Advance the state for a frame where one pixel spans ``world_per_pixel``."""
        wpp = float(world_per_pixel)
        usable = math.isfinite(wpp) and wpp > 0.0
        if self.fixed_cube_size is not None:
            ratio = self.fixed_cube_size / wpp / self.texture_screen_size if usable else 1.0
            return CubeState(self.cube_size, 0, ratio, self.cube_size, 0.0)
        if self.base_size is None:
            if not usable:
                raise InputError(f"cannot size cubes: one pixel spans {wpp} units",
                                 "cube levels", "world_per_pixel")
            self.base_size = self.texture_screen_size * wpp
        if not usable:  # keep the last state rather than let NaN/Inf reach a uniform
            return CubeState(self.cube_size, self.level, 1.0, self.cube_size, 0.0)
        # In log2 so that no extreme zoom under- or overflows the ratio.
        log_ratio = math.log2(self.base_size) - self.level - math.log2(wpp) \
            - math.log2(self.texture_screen_size)
        split, merge = math.log2(self.split_ratio), math.log2(self.merge_ratio)
        if log_ratio > split:  # fewest halvings that bring the ratio to split_ratio or below
            self.level += math.ceil(log_ratio - split)
        elif log_ratio <= merge:  # fewest doublings that lift it above merge_ratio
            self.level -= math.floor(merge - log_ratio) + 1
        # Keep the edge a normal float64 (|log2| < 1000) whatever the zoom.
        log_base = math.log2(self.base_size)
        self.level = int(min(max(self.level, log_base - MAX_LEVEL), log_base + MAX_LEVEL))
        ratio = 2.0 ** (math.log2(self.base_size) - self.level - math.log2(wpp)
                        - math.log2(self.texture_screen_size))
        return self._blended(ratio)

    def _blended(self, ratio: float) -> CubeState:
        size = self.cube_size
        if self.octave_blend:
            return self._octave_blended(ratio)
        band = self.blend_band
        if band > 1.0:
            fine_start = self.split_ratio / band
            coarse_start = self.merge_ratio * band
            if ratio > fine_start:
                w = smoothstep(math.log(ratio / fine_start) / math.log(band))
                return CubeState(size, self.level, ratio, 0.5 * size, w)
            if ratio < coarse_start:
                w = smoothstep(math.log(coarse_start / ratio) / math.log(band))
                return CubeState(size, self.level, ratio, 2.0 * size, w)
        return CubeState(size, self.level, ratio, size, 0.0)

    def _octave_blended(self, ratio: float) -> CubeState:
        size = self.cube_size
        low = 0.5 * self.split_ratio
        if ratio >= low:  # this level is the coarse one; the finer fades in
            w = ((ratio / low) ** 2 - 1.0) / 3.0
            return CubeState(size, self.level, ratio, 0.5 * size, min(max(w, 0.0), 1.0))
        # Reached by zooming out (ratio in (merge, split / 2)): the coarser level is
        # the coarse one, at ratio 2 * ratio, and this level is its fading-in finer one.
        w = ((2.0 * ratio / low) ** 2 - 1.0) / 3.0
        return CubeState(size, self.level, ratio, 2.0 * size, min(max(1.0 - w, 0.0), 1.0))

