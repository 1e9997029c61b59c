"""Render the before/after figures of silhouettes into docs/.  Run from the repository root:

    python docs/lines_figures.py

Each figure is a scene without lines (left, ``--lines none``) and with the
lines its scene file asks for (right).
"""

import sys
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pystipple.cli import main  # noqa: E402

DOCS = ROOT / "docs"
SCENES = ("neck", "liver", "kidney", "head")


def render(scene, out, size, *extra):
    code = main(["render", str(ROOT / "scenes" / f"{scene}.toml"), "-o", str(out),
                 "--size", str(size), *extra])
    if code:
        raise SystemExit(f"rendering {scene} failed")
    return np.asarray(Image.open(out))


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
