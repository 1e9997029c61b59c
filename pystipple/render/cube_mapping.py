"""Multi-cube mapping (paper section 4.1), the float64 NumPy twin of stipple.frag.

Every step mirrors the fragment shader line by line so tests can compare a
rendered image with this reference pixel by pixel.  The normal is the
surface's own on both sides (a back face is not flipped for the mapping, only
for its lighting), so the dots stay attached to the surface.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .styles import DEFAULT_HIT, HITS  # noqa: F401  (the hit rules side_coordinates knows)

# Texture axes (u, v) read on the cube side chosen by each major axis.
SIDE_AXES = np.array([[1, 2], [0, 2], [0, 1]])
# Below this |n_k| the ray is parallel to the side: hit = p_c (no division by ~0).
MIN_AXIS = 1e-6
# Ties between |n| components go to x, then y, within this margin, so float
# noise on a 45-degree surface cannot flip the side from pixel to pixel.
TIE_MARGIN = 1e-4
# A texel is black where its grey reaches the intensity less half a grey
# step: intensities at a tone step decide the same way in float32 and float64.
TONE_TOLERANCE = 0.5 / 255.0
# Intensities are clamped to this floor so texels that never turn black
# (grey 0) stay white even on fully dark surfaces.
MIN_INTENSITY = 1.0 / 255.0
# Round dots: a dark texel prints as a disc about its centre with the area of
# one texel (radius ~0.564 texel, so the ink of a square dot is kept).  It
# reaches past the texel's edges, into a neighbour only across the nearer
# edge in u and in v.  r**2 = 1306 / 4096 (1/pi within 0.2 %) is exact in
# float32, so a pixel at an offset of (9, 35) / 64 texel is a true tie.
DOT_RADIUS_SQUARED = 1306.0 / 4096.0


def cube_offset(shift: npt.ArrayLike, cube_size: float) -> np.ndarray:
    """mod(shift, cube_size) in float64: where the anchor sits in its cube (the shader's
    ``cube_offset`` uniform, for an anchor ``shift`` from the grid origin)."""
    a = np.asarray(shift, dtype=np.float64)
    return a - cube_size * np.floor(a / cube_size)


def reference_position(p: npt.ArrayLike, cube_size: float,
                       cube_offset: float | np.ndarray = 0.0) -> np.ndarray:
    """p_c = mod(p + offset, cube_size), GLSL's mod (result in [0, cube_size))."""
    q = np.asarray(p, dtype=np.float64) + cube_offset
    return q - cube_size * np.floor(q / cube_size)


def major_axis(n: npt.ArrayLike) -> np.ndarray:
    """Index of the largest |component|; ties (within TIE_MARGIN) go to x, then y."""
    a = np.abs(np.nan_to_num(np.asarray(n, dtype=np.float64), nan=0.0))
    m = TIE_MARGIN
    return np.where((a[..., 0] >= a[..., 1] - m) & (a[..., 0] >= a[..., 2] - m), 0,
                    np.where(a[..., 1] >= a[..., 2] - m, 1, 2))


def side_coordinates(p_c: np.ndarray, n: npt.ArrayLike, cube_size: float,
                     hit: str = DEFAULT_HIT) -> tuple[np.ndarray, np.ndarray]:
    """Hit of the line from p_c along n with the side picked by n's major axis.

    Returns (uv in [0, 1]^2, side index 0..2).  The side is chosen by the
    major axis even where another side would be hit first (Figure 2b).  A
    hit beyond the side is clamped into the reference cube (the paper's
    rule) or, with ``hit="wrap"``, wrapped into it: the tone texture tiles
    seamlessly, so wrapping avoids the bars a clamped run of hits draws on
    surfaces tilted towards 45 degrees.  ``hit="bisector"`` follows the
    bisector of n and the side's axis instead of n (the same plane, a
    fraction |n_k| / (1 + |n_k|) of the way) and wraps: that maps a tilted
    plane onto the side without stretch (texels keep their size at any tilt)
    and halves how far a bend of the normal moves the hit.
    """
    n = np.nan_to_num(np.asarray(n, dtype=np.float64), nan=0.0)
    k = major_axis(n)
    nk = np.take_along_axis(n, k[..., None], axis=-1)[..., 0]
    pk = np.take_along_axis(p_c, k[..., None], axis=-1)[..., 0]
    plane = np.where(nk > 0.0, cube_size, 0.0)
    safe = np.abs(nk) >= MIN_AXIS
    t = np.where(safe, (plane - pk) / np.where(safe, nk, 1.0), 0.0)
    if hit == "bisector":  # along n + e_k: the fold that lays a tilted plane flat
        ank = np.abs(nk)
        t = t * ank / (1.0 + ank)
    point = p_c + t[..., None] * n
    axes = SIDE_AXES[k]
    uv = np.take_along_axis(point, axes, axis=-1)
    if hit in ("wrap", "bisector"):
        return (uv - cube_size * np.floor(uv / cube_size)) / cube_size, k
    return np.clip(uv, 0.0, cube_size) / cube_size, k


def texel_index(uv: np.ndarray, texture_size: int) -> np.ndarray:
    """Integer texel (column, row) of uv in [0, 1]; uv = 1 maps to the last texel."""
    return np.minimum(np.floor(uv * texture_size), texture_size - 1).astype(np.int64)


def texel_grey(p: npt.ArrayLike, n: npt.ArrayLike, cube_size: float, grey: np.ndarray,
               cube_offset: float | np.ndarray = 0.0, hit: str = DEFAULT_HIT) -> np.ndarray:
    """Grey value in [0, 1] the fragment shader reads for position p and normal n."""
    p_c = reference_position(p, cube_size, cube_offset)
    uv, _ = side_coordinates(p_c, n, cube_size, hit)
    ij = texel_index(uv, grey.shape[0])
    # Texture column = u, row = v (OpenGL's t axis runs along image rows).
    return grey[ij[..., 1], ij[..., 0]].astype(np.float64) / 255.0


def texel_cell(uv: np.ndarray, texture_size: int) -> tuple[np.ndarray, np.ndarray]:
    """(texel (column, row) as integers, position inside it in [0, 1]^2) of uv."""
    cell = uv * texture_size
    texel = np.minimum(np.floor(cell), texture_size - 1)
    return texel.astype(np.int64), cell - texel


def texel_dark(p: npt.ArrayLike, n: npt.ArrayLike, cube_size: float, grey: np.ndarray,
               reach: npt.ArrayLike, cube_offset: float | np.ndarray = 0.0, hit: str = DEFAULT_HIT,
               round_dots: bool = False) -> np.ndarray:
    """Whether the texel (square dots) or a dot's disc (round dots) covers each fragment."""
    p_c = reference_position(p, cube_size, cube_offset)
    uv, _ = side_coordinates(p_c, n, cube_size, hit)
    size = grey.shape[0]
    ij, f = texel_cell(uv, size)

    # the texture tiles: a neighbour past its edge wraps
    def dark_at(col: np.ndarray, row: np.ndarray) -> np.ndarray:
        return grey[row % size, col % size].astype(np.float64) / 255.0 >= reach

    own = dark_at(ij[..., 0], ij[..., 1])
    if not round_dots:
        return own
    d = f - 0.5
    step = np.where(d >= 0.0, 1, -1)
    r2 = DOT_RADIUS_SQUARED
    dark = own & (np.sum(d * d, axis=-1) <= r2)
    # The disc of the neighbour across the nearer edge in u, then in v.
    near_u = (d[..., 0] - step[..., 0]) ** 2 + d[..., 1] ** 2 <= r2
    near_v = d[..., 0] ** 2 + (d[..., 1] - step[..., 1]) ** 2 <= r2
    dark |= near_u & dark_at(ij[..., 0] + step[..., 0], ij[..., 1])
    dark |= near_v & dark_at(ij[..., 0], ij[..., 1] + step[..., 1])
    return dark


def clamp_intensity(intensity: npt.ArrayLike) -> np.ndarray:
    return np.clip(np.asarray(intensity, dtype=np.float64), MIN_INTENSITY, 1.0)


def stipple_darkness(p: npt.ArrayLike, n: npt.ArrayLike, intensity: npt.ArrayLike,
                     cube_size: float, grey: npt.ArrayLike, cube_offset: float | np.ndarray = 0.0,
                     blend_cube_size: float | None = None, blend_offset: float | np.ndarray = 0.0,
                     blend_weight: float = 0.0, hit: str = DEFAULT_HIT,
                     round_dots: bool = False) -> np.ndarray:
    """1.0 where the fragment is a black dot, 0.0 where it is paper.

    With a blend level, the result is the weighted mix of the two cube sizes
    (values between 0 and 1), as the shader's LEVEL_BLEND path does.
    ``round_dots`` draws each dark texel as a disc (the shader's ROUND_DOTS).
    """
    reach = clamp_intensity(intensity) - TONE_TOLERANCE
    grey = np.asarray(grey)
    dark = texel_dark(p, n, cube_size, grey, reach, cube_offset, hit, round_dots
                      ).astype(np.float64)
    if blend_cube_size is not None and blend_weight > 0.0:
        other = texel_dark(p, n, blend_cube_size, grey, reach, blend_offset, hit, round_dots
                           ).astype(np.float64)
        dark = (1.0 - blend_weight) * dark + blend_weight * other
    return dark


def boundary_distance(p: npt.ArrayLike, n: npt.ArrayLike, intensity: npt.ArrayLike,
                      cube_size: float, grey: np.ndarray, cube_offset: float | np.ndarray = 0.0,
                      hit: str = DEFAULT_HIT, round_dots: bool = False) -> np.ndarray:
    """How close each fragment is to a decision boundary, in texel units.

    The minimum of: distance of uv to the nearest texel edge, the margin of
    the major-axis choice (|n_k| - second largest |n|), and the tone margin
    |g - I|; with ``round_dots`` also the distance to the nearest disc edge
    and the tone margins of the two neighbours whose discs reach in.  Small
    values mark pixels where float32 and float64 may disagree.
    """
    p_c = reference_position(p, cube_size, cube_offset)
    uv, _ = side_coordinates(p_c, n, cube_size, hit)
    size = grey.shape[0]
    f = uv * size
    texel_edge = np.min(np.abs(f - np.round(f)), axis=-1)
    # p_c near 0 or cube_size wraps to the neighbouring cube.
    wrap = np.min(np.minimum(p_c, cube_size - p_c), axis=-1) / cube_size * size
    a = np.sort(np.abs(np.nan_to_num(np.asarray(n, dtype=np.float64))), axis=-1)
    side_margin = np.abs(a[..., 2] - a[..., 1] - TIE_MARGIN) * size
    reach = clamp_intensity(intensity) - TONE_TOLERANCE
    tone = np.abs(texel_grey(p, n, cube_size, grey, cube_offset, hit) - reach)
    parts = [texel_edge, wrap, side_margin, tone * 255.0]
    if round_dots:
        ij, f = texel_cell(uv, size)
        d = f - 0.5
        step = np.where(d >= 0.0, 1, -1)
        radius = np.sqrt(DOT_RADIUS_SQUARED)
        for du, dv in ((0, 0), (1, 0), (0, 1)):
            centre = d - np.stack([du * step[..., 0], dv * step[..., 1]], axis=-1)
            reach_out = np.linalg.norm(centre, axis=-1)
            parts.append(np.abs(reach_out - radius))
            if du or dv:  # a neighbour's tone counts only inside its disc
                g = grey[(ij[..., 1] + dv * step[..., 1]) % size,
                         (ij[..., 0] + du * step[..., 0]) % size] / 255.0
                parts.append(np.where(reach_out <= radius, np.abs(g - reach) * 255.0, np.inf))
    return np.minimum.reduce(parts)
