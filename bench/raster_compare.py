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


def rasterise_svg_chromium(path, width, height, chromium="chromium"):
    """Screenshot of the SVG in headless Chromium (apt-get install chromium), as a browser shows it."""
    with tempfile.TemporaryDirectory() as folder:
        page, shot = Path(folder) / "page.html", Path(folder) / "shot.png"
        page.write_text(f'<html><body style="margin:0"><img src="{Path(path).resolve().as_uri()}" '
                        f'width="{width}" height="{height}" style="display:block"></body></html>')
        subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                        "--force-device-scale-factor=1", f"--window-size={width},{height}",
                        f"--screenshot={shot}", page.as_uri()], check=True, capture_output=True,
                       timeout=120)
        return np.asarray(Image.open(shot).convert("RGB"))
