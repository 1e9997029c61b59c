"""Render the before/after figures of silhouettes into docs/.  Run from the repository root:

    python docs/lines_figures.py

Each figure is a scene without lines (left, ``--lines none``) and with the
lines its scene file asks for (right).
"""

import numpy as np
from PIL import Image

from figures import DOCS, render  # the scene figures' renderer (this folder is on the path)

SCENES = ("neck", "liver", "kidney", "head")


def line_figures(size=448):
    for scene in SCENES:
        before = render(scene, DOCS / f".{scene}-before.png", size, "--lines", "none")
        after = render(scene, DOCS / f".{scene}-after.png", size)
        gap = np.full((size, 8, 3), 255, dtype=np.uint8)
        Image.fromarray(np.concatenate([before, gap, after], axis=1)).save(
            DOCS / f"lines_{scene}.png", optimize=True)
    for path in DOCS.glob(".*-before.png"):
        path.unlink()
    for path in DOCS.glob(".*-after.png"):
        path.unlink()


if __name__ == "__main__":
    line_figures()
