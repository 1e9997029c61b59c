"""Render the docs pages' scene figures into docs/.  Run from the repository root:

    python docs/figures.py
"""

import sys
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pystipple.cli import main  # noqa: E402

DOCS = ROOT / "docs"
SCENES = ("liver", "neck", "head", "kidney")


def render(scene, out, size, *extra):
    code = main(["render", str(ROOT / "scenes" / f"{scene}.toml"), "-o", str(out),
                 "--size", str(size), *extra])
    if code:
        raise SystemExit(f"rendering {scene} failed")
    return np.asarray(Image.open(out))


def main_figures():
    render("liver", DOCS / "liver.png", 512)
    tiles = [render(s, DOCS / f".{s}.png", 384) for s in SCENES]
    tiles.append(render("liver", DOCS / ".liver-dots.png", 384, "--style", "stipple"))
    tiles.append(render("neck", DOCS / ".neck-dots.png", 384, "--style", "stipple"))
    grid = np.concatenate([np.concatenate(tiles[k:k + 3], axis=1) for k in (0, 3)], axis=0)
    Image.fromarray(grid).save(DOCS / "scenes.png", optimize=True)
    for path in DOCS.glob(".*.png"):
        path.unlink()


if __name__ == "__main__":
    main_figures()
