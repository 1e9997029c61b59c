"""Rasterise SVG (cairosvg) and PDF (pdftoppm) outputs and compare them with the PNG render."""

import io
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

# A pixel agrees when no channel differs by more than this (of 255): an
# antialiased one-pixel disc and a one-pixel square both read as a dot.
TOLERANCE = 64


def rasterise_svg(path, width, height):
    import cairosvg

    data = cairosvg.svg2png(url=str(path), output_width=width, output_height=height)
    image = Image.open(io.BytesIO(data)).convert("RGBA")
    paper = Image.new("RGBA", image.size, (255, 255, 255, 255))
    paper.alpha_composite(image)
    return np.asarray(paper.convert("RGB"))


def rasterise_pdf(path, width, height):
    with tempfile.TemporaryDirectory() as folder:
        stem = Path(folder) / "page"
        subprocess.run(["pdftoppm", "-png", "-singlefile", "-scale-to-x", str(width),
                        "-scale-to-y", str(height), str(path), str(stem)], check=True)
        return np.asarray(Image.open(f"{stem}.png").convert("RGB"))


def agreement(a, b, tolerance=TOLERANCE):
    """Fraction of pixels where the two RGB images agree within ``tolerance``."""
    d = np.abs(np.asarray(a, dtype=np.int16) - np.asarray(b, dtype=np.int16)).max(axis=-1)
    return float(np.mean(d <= tolerance))
