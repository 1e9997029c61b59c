"""Feature lines on a level of detail: the full mesh's lines drawn over the level, or the level's.

The head skin at marching-cubes step 1 with silhouettes, shaded, 512 x 512,
the head scene's view.  Line pixels are those the line pass darkens (the
picture with lines against the same picture without).  For the level at
``--lod 0.5``, the share of the full render's line pixels with a line pixel
within 1 px, and the reverse, once with the full mesh's lines (what
pystipple does) and once with lines worked out on the level; and the median
time of a frame with lines over five frames.

    python -m bench.lod_lines --out bench/results
"""

from __future__ import annotations

import time

import numpy as np


def _line_pixels(with_lines, without):
    a = with_lines[..., :3].astype(np.float64).mean(axis=-1)
    b = without[..., :3].astype(np.float64).mean(axis=-1)
    return (b - a) > 60.0


def _near(a, b):
    """Share of ``a``'s pixels with a pixel of ``b`` within 1 px (per axis)."""
    ndimage = __import__("scipy.ndimage", fromlist=["binary_dilation"])
    grown = ndimage.binary_dilation(b, structure=np.ones((3, 3), bool))
    return float((a & grown).sum() / max(a.sum(), 1))


def run(mesh, size=512, lod=0.5):
    import pystipple as ps
    from pystipple.render.lines import Lines

    from .lod import _renderer

    def frames(lod_value, level_lines):
        renderer = _renderer(mesh, "shade", lod_value)
        actor = renderer.actors[0]
        with ps.OffscreenWindow(size, size) as window:
            plain = window.render(renderer)
            actor.property = actor.property.replace(lines=Lines(silhouette=True))
            full_mapper = actor.mapper
            window.render(renderer)  # picks the level (and works out the full mesh's lines)
            if level_lines and actor.drawn_mapper is not full_mapper:
                # The line pass reads actor.mapper: give it the level for the lines' frames.
                actor.mapper = actor.drawn_mapper
            times = []
            for _ in range(5):
                start = time.perf_counter()
                image = window.render(renderer)
                times.append(time.perf_counter() - start)
            actor.mapper = full_mapper
        return _line_pixels(image, plain), float(np.median(times)), actor.last_lod

    full, full_s, _ = frames("off", False)
    out = {"faces": mesh.face_count, "size": size, "lod_px": lod,
           "full_frame_ms": round(1000 * full_s, 1), "full_line_pixels": int(full.sum())}
    for name, level_lines in (("full_mesh_lines", False), ("level_lines", True)):
        pixels, seconds, picked = frames(lod, level_lines)
        out[name] = {"faces": picked["faces"] if picked else mesh.face_count,
                     "full_lines_kept_within_1px": _near(full, pixels),
                     "lines_within_1px_of_full": _near(pixels, full),
                     "frame_ms": round(1000 * seconds, 1)}
        print(name, out[name], flush=True)
    return out


def main(argv=None):
    from .lod_simplifiers import head_skin_main

    head_skin_main(argv, __doc__.split("\n")[0], run, "lod_lines")


if __name__ == "__main__":
    main()
