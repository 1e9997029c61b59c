"""Sort-last compositing: images of parts of one scene merged by depth, GL-free.

The parts may come from contexts in threads, processes or other machines;
all this needs is each part's colour and window-space depth.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def composite_by_depth(colors: Sequence[np.ndarray],
                       depths: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel, the colour of the part nearest the eye.

    ``colors``: sequence of (H, W, C) arrays; ``depths``: (H, W) window-space
    depths in [0, 1] (1 where a part drew nothing).  A tie goes to the first
    part, as the depth test GL_LESS keeps the first of two equal depths
    when the parts are drawn in order.
    """
    if len(colors) != len(depths) or not colors:
        raise ValueError("need one depth image per colour image, and at least one")
    out = np.array(colors[0], copy=True)
    nearest = np.array(depths[0], dtype=np.float32, copy=True)
    for color, depth in zip(colors[1:], depths[1:]):
        closer = depth < nearest
        out[closer] = color[closer]
        np.minimum(nearest, depth, out=nearest)
    return out, nearest
