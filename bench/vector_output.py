"""SVG and PDF against the PNG, vector export time against naive tracing, size against dots.

For each scene: the PNG render, the SVG (rasterised with cairosvg) and the
PDF (rasterised with pdftoppm) at the same size, their pixel agreement; the
time of the vector export (underlay, attribute and depth passes, texel
grouping, line visibility, writing the SVG) against a naive per-pixel
tracing of the PNG; the export's stages; and file size against dot count
over a few image sizes.

The naive trace is what a plain Python programmer would write to turn a
PNG into vector dots: threshold the image (NumPy), then visit every pixel
in Python and flood-fill each unvisited dark pixel's 4-connected component
(a deque, lists rather than array indexing in the loop) into one dot at its
centroid with its area; the dots are then written as SVG circles by the
same writer the export uses (``svg.circles``), so both end in a file.  It
is timed from the PNG in memory ("trace"), and with the PNG render before
it ("trace from scene"), since the export starts from the scene too.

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


def write_traced_svg(path, dots, width, height):
    """The traced dots as an SVG of circles (no underlay: the trace knows no shading)."""
    from pystipple.files.atomic import atomic_output
    from pystipple.output.svg import circles

    xya = np.array(dots, dtype=np.float64).reshape(-1, 3)
    with atomic_output(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        f.write(f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
                f'viewBox="0 0 {width} {height}">\n<g fill="#000">\n')
        f.write(circles(xya[:, 0], xya[:, 1], np.sqrt(xya[:, 2] / np.pi)))
        f.write("</g>\n</svg>\n")
    return path


def stage_seconds(window, renderer, size):
    """Seconds per stage of one export (GL finished inside each stage), by wrapping them."""
    from OpenGL import GL

    import pystipple.output.vector as vector
    import pystipple.render.gl.tiled as tiled
    from pystipple.output.svg import write_svg

    spent, inside = {}, []

    def timed(name, function):
        def run(*args, **kwargs):
            if inside:  # a stage within a stage (the underlay's reads) counts once
                return function(*args, **kwargs)
            inside.append(name)
            start = time.perf_counter()
            try:
                out = function(*args, **kwargs)
                GL.glFinish()
            finally:
                inside.pop()
            spent[name] = spent.get(name, 0.0) + time.perf_counter() - start
            return out
        return run

    saved = [(vector, "render_underlay"), (vector, "line_samples"), (tiled.TileTarget, "draw_frame"),
             (vector.DotCollector, "add_pixels"), (tiled.TileTarget, "read"),
             (tiled.TileTarget, "read_depth")]
    originals = [getattr(owner, name) for owner, name in saved]
    names = ["underlay (render, read)", "lines: segments, chains, samples", "passes: draw",
             "dots: twin and keys", "passes: read colour", "passes: read depth"]
    try:
        for (owner, name), original, label in zip(saved, originals, names):
            setattr(owner, name, timed(label, original))
        for actor in renderer.actors:
            actor.reset_levels()
        start = time.perf_counter()
        # stage by stage, in turn: the lines on the drawing thread
        stipples = vector.render_stipples(window, renderer, size, size, overlap_lines=False)
        total = time.perf_counter() - start
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            write_svg(Path(folder) / "x.svg", stipples)
            spent["write SVG"] = time.perf_counter() - start
    finally:
        for (owner, name), original in zip(saved, originals):
            setattr(owner, name, original)
    spent["rest of render_stipples (grouping, masks)"] = total - sum(
        v for k, v in spent.items() if k != "write SVG")
    return {k: round(v, 3) for k, v in spent.items()}


def scene_row(scene, size, folder, repeats=2):
    from pystipple.scene.options import RenderOptions
    from pystipple.scene.pipeline import build_renderer
    from pystipple.output.metadata import describe
    from pystipple.output.pdf import write_pdf
    from pystipple.output.svg import write_svg
    from pystipple.render.gl.tiled import render_tiled
    from pystipple.output.vector import render_stipples
    from pystipple.render.gl.window import OffscreenWindow

    renderer, _ = build_renderer(scene, RenderOptions(progress=False))
    with OffscreenWindow(1, 1) as window:
        render_stipples(window, renderer, 64, 64)  # warm: programs compiled, meshes uploaded
        png_runs = []
        for _ in range(repeats):
            for actor in renderer.actors:
                actor.reset_levels()  # and cubes sized afresh for the measured size
            start = time.perf_counter()
            png = render_tiled(window, renderer, size, size)
            png_runs.append(time.perf_counter() - start)
        png_seconds = min(png_runs)
        vector_seconds = []
        for _ in range(repeats):  # warm; the fastest run is the least disturbed by other jobs
            for actor in renderer.actors:
                actor.reset_levels()
            start, cpu = time.perf_counter(), time.process_time()
            stipples = render_stipples(window, renderer, size, size,
                                       metadata=describe(scene.stem))
            svg = write_svg(folder / f"{scene.stem}.svg", stipples)
            vector_seconds.append((time.perf_counter() - start, time.process_time() - cpu))
        start = time.perf_counter()
        pdf = write_pdf(folder / f"{scene.stem}.pdf", stipples)
        pdf_seconds = time.perf_counter() - start
        stages = stage_seconds(window, renderer, size) if size == 2048 else None
    naive_seconds = []
    for _ in range(repeats):
        start, cpu = time.perf_counter(), time.process_time()
        traced = naive_trace(png)
        write_traced_svg(folder / "traced.svg", traced, size, size)
        naive_seconds.append((time.perf_counter() - start, time.process_time() - cpu))
    vector_wall, vector_cpu = min(vector_seconds)
    naive_wall, naive_cpu = min(naive_seconds)
    return {"scene": scene.stem, "size": size, "dots": stipples.dot_count,
            "line_paths": sum(len(s) for s in stipples.lines),
            "naive_dots": len(traced), "underlay": stipples.underlay is not None,
            "svg_bytes": svg.stat().st_size, "pdf_bytes": pdf.stat().st_size,
            "svg_bytes_per_dot": round(svg.stat().st_size / stipples.dot_count, 1),
            "pdf_bytes_per_dot": round(pdf.stat().st_size / stipples.dot_count, 1),
            "svg_agreement": round(agreement(png, rasterise_svg(svg, size, size)), 4),
            "pdf_agreement": round(agreement(png, rasterise_pdf(pdf, size, size)), 4),
            "png_seconds": round(png_seconds, 3), "vector_seconds": round(vector_wall, 3),
            "vector_cpu_seconds": round(vector_cpu, 3), "pdf_write_seconds": round(pdf_seconds, 3),
            "naive_trace_seconds": round(naive_wall, 3),
            "naive_trace_cpu_seconds": round(naive_cpu, 3),
            "traced_svg_bytes": (folder / "traced.svg").stat().st_size,
            "speedup_vs_naive": round(naive_wall / vector_wall, 2),
            "speedup_vs_naive_from_scene": round((png_seconds + naive_wall) / vector_wall, 2),
            "stages_seconds": stages}


def table(rows):
    """The Markdown table of ``rows`` (and the stages of the 2048-pixel exports)."""
    lines = ["| scene | px | dots | paths | SVG MB | SVG B/dot | PDF B/dot | SVG agree | "
             "PDF agree | PNG s | vector s | vector CPU s | naive trace s | naive CPU s | "
             "speed-up (CPU) | from scene |", "|" + "---|" * 16]
    lines += [f"| {r['scene']} | {r['size']} | {r['dots']} | {r['line_paths']} | "
              f"{r['svg_bytes'] / 1e6:.2f} | {r['svg_bytes_per_dot']} | "
              f"{r['pdf_bytes_per_dot']} | {r['svg_agreement']:.3f} | {r['pdf_agreement']:.3f} | "
              f"{r['png_seconds']} | {r['vector_seconds']} | {r['vector_cpu_seconds']} | "
              f"{r['naive_trace_seconds']} | {r['naive_trace_cpu_seconds']} | "
              f"{r['naive_trace_cpu_seconds'] / r['vector_cpu_seconds']:.2f} | "
              f"{r['speedup_vs_naive_from_scene']} |" for r in rows]
    for r in rows:
        if r["stages_seconds"]:
            lines += ["", f"Stages of one {r['scene']} export at {r['size']} px (seconds):", ""]
            lines += [f"- {k}: {v}" for k, v in r["stages_seconds"].items()]
    return "\n".join(lines) + "\n"


SIZES = (256, 512, 1024, 2048)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    sizes = SIZES
    if "--sizes" in argv:  # e.g. --sizes 256,512 for a quick look
        at = argv.index("--sizes")
        sizes = [int(v) for v in argv[at + 1].split(",")]
        del argv[at:at + 2]
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for scene in map(Path, argv):
            for size in sizes:
                row = scene_row(scene, size, Path(folder))
                print(row, flush=True)
                rows.append(row)
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "vector_output.json").write_text(json.dumps(
        {"cpu": cpu_model(), "note": "2 cores, llvmpipe; the machine's speed drifts by up to "
         "1.5x within an hour: compare rows of one run", "rows": rows}, indent=1) + "\n")
    (RESULTS / "vector_output.md").write_text(table(rows))
    print(table(rows))


if __name__ == "__main__":
    main()
