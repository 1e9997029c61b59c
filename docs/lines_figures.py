"""Render the before/after figures of silhouettes and of tone from shape into docs/.  Run
from the repository root:

    python docs/lines_figures.py

Each lines figure is a scene without lines (left, ``--lines none``) and with the
lines its scene file asks for (right), both without tone from shape.  Each tone
figure (``tone_*.png``) is a scene without lines and tone, with its lines, and
with its lines and the tone from shape its scene file asks for.
"""

import numpy as np
from PIL import Image

from figures import DOCS, render  # the scene figures' renderer (this folder is on the path)

SCENES = ("neck", "liver", "kidney", "head")
TONE_SCENES = ("neck", "liver")


def line_figures(size=448):
    for scene in SCENES:
        before = render(scene, DOCS / f".{scene}-before.png", size, "--lines", "none",
                        "--tone", "none")
        after = render(scene, DOCS / f".{scene}-after.png", size, "--tone", "none")
        gap = np.full((size, 8, 3), 255, dtype=np.uint8)
        Image.fromarray(np.concatenate([before, gap, after], axis=1)).save(
            DOCS / f"lines_{scene}.png", optimize=True)
    for path in DOCS.glob(".*-before.png"):
        path.unlink()
    for path in DOCS.glob(".*-after.png"):
        path.unlink()


def tone_figures(size=448):
    for scene in TONE_SCENES:
        panels = [render(scene, DOCS / f".{scene}-{k}.png", size, *extra) for k, extra in
                  enumerate((("--lines", "none", "--tone", "none"), ("--tone", "none"), ()))]
        gap = np.full((size, 8, 3), 255, dtype=np.uint8)
        row = [panels[0], gap, panels[1], gap, panels[2]]
        Image.fromarray(np.concatenate(row, axis=1)).save(DOCS / f"tone_{scene}.png",
                                                          optimize=True)
        for k in range(3):
            (DOCS / f".{scene}-{k}.png").unlink()


if __name__ == "__main__":
    line_figures()
    tone_figures()
