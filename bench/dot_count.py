"""Frame rate against the number of black dots on screen (one mesh, stippling).

The paper claims the frame rate does not depend on how many dots are drawn.
The dot count is swept through the light: the diffuse coefficient scales the
reflected intensity, so a dim light turns most texels black and a bright one
leaves few.  All settings are timed interleaved in one process.
"""

import numpy as np

from .timing import interleaved, summary

DEFAULT_DIFFUSE = (0.15, 0.3, 0.5, 0.7, 0.85, 1.0)


def dark_pixels(image, background=255):
    """Black-dot pixels of a stippled frame (dots are black, paper white)."""
    return int(np.count_nonzero(image[..., 0] < 128))


def run(mesh, window, diffuse=DEFAULT_DIFFUSE, frames=30, warmup=5, degrees=2.0, progress=None):
    from OpenGL import GL

    from pystipple.render.lighting import Material
    from pystipple.render.renderer import Renderer

    renderers = {}
    for value in diffuse:
        r = Renderer()
        r.add_actor(mesh, style="stipple", material=Material(diffuse=value))
        r.reset_camera()
        renderers[value] = r
    last = {}

    def draw_with(value):
        r = renderers[value]

        def draw(index):
            r.camera.azimuth(degrees)
            last[value] = window.render(r)
            GL.glFinish()
        return draw

    samples = interleaved({v: draw_with(v) for v in diffuse}, frames, warmup, progress)
    covered = int(np.count_nonzero(window.render_attributes(renderers[diffuse[-1]])["mask"]))
    rows = []
    for value in diffuse:
        stats = summary(samples[value])
        rows.append({"diffuse": value, "dark_pixels": dark_pixels(last[value]),
                     "covered_pixels": covered, **stats})
    fps = np.array([row["fps"] for row in rows])
    spread = [(row["fps_iqr"][1] - row["fps_iqr"][0]) / row["fps"] for row in rows]
    dots = np.array([row["dark_pixels"] for row in rows], dtype=float)
    slope = float(np.polyfit(dots / max(dots.max(), 1.0), fps, 1)[0]) if len(rows) > 1 else 0.0
    return {"mesh": mesh.name, "faces": mesh.face_count, "rows": rows,
            "fps_range_relative": float((fps.max() - fps.min()) / np.median(fps)),
            "median_iqr_relative": float(np.median(spread)),
            "fps_change_over_dot_range": slope}
