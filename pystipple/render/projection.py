"""Where points land on the image: the one float64 twin of GL's transform to the window.

Every GL-free computation that needs pixels (the line pass's twin, the
screen box, tiles, coherence measurements) projects through ``to_pixels``,
so they share one pixel convention: x right and y down from the image's
top-left corner, pixel edges at integers (the pixel of row r and column c
covers [c, c + 1) x [r, r + 1), its centre at (c + 0.5, r + 0.5)).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt


def to_pixels(clip_from_object: npt.ArrayLike, points: npt.ArrayLike, width: int,
              height: int) -> np.ndarray:
    """(N, 3): x and y in pixels (see above) and the window depth in [0, 1] of ``points``
    under the 4x4 ``clip_from_object`` matrix, in a ``width`` x ``height`` viewport.
    Rows of points at or behind the eye (clip w <= 0) are NaN."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    clip = np.c_[p, np.ones(len(p))] @ np.asarray(clip_from_object, dtype=np.float64).T
    with np.errstate(divide="ignore", invalid="ignore"):
        ndc = clip[:, :3] / clip[:, 3:4]
    out = np.stack([(ndc[:, 0] + 1.0) * 0.5 * width,
                    height - (ndc[:, 1] + 1.0) * 0.5 * height,
                    0.5 * (ndc[:, 2] + 1.0)], axis=1)
    out[~(clip[:, 3] > 0.0)] = np.nan
    return out
