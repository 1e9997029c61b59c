"""Does a larger tone texture hide its tile repeat better?  Textures of 16, 32, 64 texels.

For each texture: the texture goals (pystipple texture's metrics), and on a
rendered plane at 2 px per texel (the sequence default) how strongly the
image repeats at the tile's period: the normalised autocorrelation of the
dot image at the tile shift against its strongest value at shorter shifts
(the texture's own structure), and how many tiles a 512 px view holds.

    python bench/texture_repeat.py TEXTURE.png [TEXTURE.png ...] [--size 256]

Writes bench/results/texture_repeat.json.  Textures to compare are made with
``pystipple texture -o tone_32.png --size 32`` (and 64); the shipped 16 is
used when none is given.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pystipple.render.renderer import Renderer  # noqa: E402
from pystipple.render.gl.window import OffscreenWindow  # noqa: E402
from pystipple.render.lighting import Light, Material  # noqa: E402
from pystipple.texture import metrics as tone_metrics  # noqa: E402
from pystipple.texture.tone_texture import ToneTexture, default_texture, linear_ramp  # noqa: E402

RESULTS = ROOT / "bench" / "results"
TEXEL_PX = 2.0


def tilted_plane():
    sys.path.insert(0, str(ROOT / "bench"))
    from coherence import plane

    return plane(half=1.0)


def autocorrelation(dark, mask):
    """Normalised autocorrelation of the dot image over the covered pixels, by shift (dy, dx)."""
    h, w = dark.shape
    x = np.where(mask, dark - dark[mask].mean(), 0.0)
    m = mask.astype(np.float64)
    shape = (2 * h, 2 * w)
    fx, fm = np.fft.rfft2(x, shape), np.fft.rfft2(m, shape)
    num = np.fft.irfft2(fx * np.conj(fx), shape)
    count = np.fft.irfft2(fm * np.conj(fm), shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = np.where(count > 0.25 * mask.sum(), num / np.maximum(count, 1.0), np.nan)
    corr = np.fft.fftshift(corr) / corr[0, 0]
    dy, dx = np.meshgrid(np.arange(2 * h) - h, np.arange(2 * w) - w, indexing="ij")
    return corr, np.hypot(dy, dx)


def repeat_strength(texture, window, tone):
    """(autocorrelation at the tile period, strongest at shorter shifts, period px, dark share)."""
    r = Renderer(texture=texture)
    r.add_actor(tilted_plane(), style="stipple", texture_screen_size=TEXEL_PX * texture.size,
                material=Material(diffuse=1.0))
    r.light = Light((0.0, 0.0, 1.0))
    # The intensity that turns ``tone``'s texels black (the plane is lit nearly head-on).
    n = np.array([0.2, 0.1, 1.0]) / np.linalg.norm([0.2, 0.1, 1.0])
    intensity = (texture.tones - tone + 0.5) / texture.tones
    r.actors[0].property = r.actors[0].property.replace(
        material=Material(diffuse=intensity / n[2]))
    r.reset_camera()
    r.camera.zoom(1.3)
    image = window.render(r)
    att = window.render_attributes(r)
    mask = att["mask"]
    dark = (image[..., 0] < 128).astype(np.float64)
    corr, radius = autocorrelation(dark, mask)
    period = TEXEL_PX * texture.size * r.actors[0].last_state.ratio
    near_period = (radius > 0.85 * period) & (radius < 1.15 * period)
    shorter = (radius > 4.0 * TEXEL_PX) & (radius < 0.7 * period)
    return (float(np.nanmax(corr[near_period])), float(np.nanmax(corr[shorter])), float(period),
            float(dark[mask].mean()))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("textures", nargs="*", help="tone texture PNGs (default: the shipped one)")
    p.add_argument("--size", type=int, default=256, help="window size in pixels (default 256)")
    args = p.parse_args(argv)
    textures = [ToneTexture.load(t) for t in args.textures] or [default_texture()]
    rows = []
    with OffscreenWindow(args.size, args.size) as window:
        for texture in textures:
            metrics = tone_metrics.measure(texture, linear_ramp(texture.tones, 0.5))
            row = {"texture": Path(texture.name).name, "size": texture.size,
                   "goals_met": tone_metrics.goals_met(metrics),
                   "max_peak": max(t["peak"] for t in metrics["per_tone"]),
                   "min_rho": min(t["rho"] for t in metrics["per_tone"] if t["rho"] is not None),
                   "max_coverage_error_texels": max(abs(t["coverage_error_texels"])
                                                    for t in metrics["per_tone"]),
                   "tiles_in_512px_view": (512.0 / (TEXEL_PX * texture.size)) ** 2,
                   "tones": {}}
            for tone in (2, 4, 6):
                at_period, shorter, period, share = repeat_strength(texture, window, tone)
                row["tones"][tone] = {"autocorrelation_at_period": round(at_period, 3),
                                      "strongest_shorter_shift": round(shorter, 3),
                                      "period_px": round(period, 1), "dark_share": round(share, 3)}
                print(f"{row['texture']:>16} tone {tone}: autocorrelation at the {period:.0f} px "
                      f"period {at_period:.3f}, strongest at shorter shifts {shorter:.3f}")
            rows.append(row)
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "texture_repeat.json").write_text(json.dumps(rows, indent=1))
    print("wrote bench/results/texture_repeat.json")


if __name__ == "__main__":
    main()
