"""SVG and PDF against the PNG, vector export time against naive tracing, size against dots.

For each scene: the PNG render, the SVG (rasterised with cairosvg) and the
PDF (rasterised with pdftoppm) at the same size, their pixel agreement; the
time of the vector export (attribute passes, texel grouping, writing)
against a naive per-pixel tracing of the PNG (a Python scan that flood-fills
each dark pixel's 4-connected component into one dot); and file size
against dot count over a few image sizes.

    python -m bench.vector_output scenes/liver.toml scenes/neck.toml
"""

import json
import sys
import tempfile
import time
from collections import deque
from pathlib import Path

import numpy as np

from .raster_compare import agreement, rasterise_pdf, rasterise_svg
from .tiled_png import cpu_model

RESULTS = Path(__file__).parent / "results"


def naive_trace(image, threshold=128):
    """Dots from a PNG by scanning every pixel in Python: (x, y, area) per dark component."""
    dark = (image[..., :3].min(axis=-1) < threshold).tolist()
    h, w = len(dark), len(dark[0])
    seen = [[False] * w for _ in range(h)]
    dots = []
    for y in range(h):
        for x in range(w):
            if not dark[y][x] or seen[y][x]:
                continue
            queue, sx, sy, n = deque([(x, y)]), 0.0, 0.0, 0
            seen[y][x] = True
            while queue:
                cx, cy = queue.popleft()
                sx, sy, n = sx + cx + 0.5, sy + cy + 0.5, n + 1
                for nx, ny in ((cx + 1, cy), (cx - 1, cy), (cx, cy + 1), (cx, cy - 1)):
                    if 0 <= nx < w and 0 <= ny < h and dark[ny][nx] and not seen[ny][nx]:
                        seen[ny][nx] = True
                        queue.append((nx, ny))
            dots.append((sx / n, sy / n, n))
    return dots


def scene_row(scene, size, folder):
    from pystipple.cli.input_options import build_renderer
    from pystipple.output.metadata import describe
    from pystipple.output.pdf import write_pdf
    from pystipple.output.svg import write_svg
    from pystipple.render.gl.tiled import render_tiled
    from pystipple.render.gl.vector import render_stipples
    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.cli import build_parser

    args = build_parser().parse_args(["render", str(scene), "-o", "x.png"])
    renderer = build_renderer(args)
    with OffscreenWindow(1, 1) as window:
        render_stipples(window, renderer, 64, 64)  # warm: programs compiled, meshes uploaded
        for actor in renderer.actors:
            actor.reset_levels()  # and cubes sized afresh for the measured size
        start = time.perf_counter()
        png = render_tiled(window, renderer, size, size)
        png_seconds = time.perf_counter() - start
        start = time.perf_counter()
        stipples = render_stipples(window, renderer, size, size, metadata=describe(scene.stem))
        svg = write_svg(folder / f"{scene.stem}.svg", stipples)
        vector_seconds = time.perf_counter() - start
        pdf = write_pdf(folder / f"{scene.stem}.pdf", stipples)
    start = time.perf_counter()
    traced = naive_trace(png)
    naive_seconds = time.perf_counter() - start
    return {"scene": scene.stem, "size": size, "dots": stipples.dot_count,
            "naive_dots": len(traced), "underlay": stipples.underlay is not None,
            "svg_bytes": svg.stat().st_size, "pdf_bytes": pdf.stat().st_size,
            "svg_bytes_per_dot": round(svg.stat().st_size / stipples.dot_count, 1),
            "pdf_bytes_per_dot": round(pdf.stat().st_size / stipples.dot_count, 1),
            "svg_agreement": round(agreement(png, rasterise_svg(svg, size, size)), 4),
            "pdf_agreement": round(agreement(png, rasterise_pdf(pdf, size, size)), 4),
            "png_seconds": round(png_seconds, 3), "vector_seconds": round(vector_seconds, 3),
            "naive_trace_seconds": round(naive_seconds, 3),
            "speedup_vs_naive": round(naive_seconds / vector_seconds, 1)}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    sizes = [256, 512, 1024, 2048]
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for scene in map(Path, argv):
            for size in sizes:
                row = scene_row(scene, size, Path(folder))
                print(row, flush=True)
                rows.append(row)
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "vector_output.json").write_text(json.dumps(
        {"cpu": cpu_model(), "note": "2 shared cores, other jobs running: times are noisy",
         "rows": rows}, indent=1) + "\n")
    lines = ["| scene | px | dots | SVG B/dot | PDF B/dot | SVG agree | PDF agree | vector s | "
             "naive trace s | speed-up |", "|---|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['scene']} | {r['size']} | {r['dots']} | {r['svg_bytes_per_dot']} | "
              f"{r['pdf_bytes_per_dot']} | {r['svg_agreement']:.3f} | {r['pdf_agreement']:.3f} | "
              f"{r['vector_seconds']} | {r['naive_trace_seconds']} | {r['speedup_vs_naive']} |"
              for r in rows]
    (RESULTS / "vector_output.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
