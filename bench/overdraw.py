"""Depth complexity of Table 1's meshes: fragments shaded per covered pixel, cluster order on/off.

An occlusion query (``GL_SAMPLES_PASSED``) counts the fragments that pass the
depth test, which are the ones the fragment stage shades; covered pixels are
those the frame leaves non-background.  The count does not depend on how busy
the machine is, so it says what a drawing order or a deferred path can save
where timings are noisy: a deferred path shades each covered pixel once, so
it can save at most ``1 - 1 / complexity`` of the stipple fragment work.

    python -m bench.overdraw --out bench/results
"""

import argparse
import json
import sys
from pathlib import Path


def build_parser(parser=None):
    p = parser or argparse.ArgumentParser(prog="bench.overdraw", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="bench/results", help="output folder (default bench/results)")
    p.add_argument("--cache", help="folder for the row meshes (default OUT/meshes)")
    p.add_argument("--size", type=int, default=512, help="viewport edge in pixels (default 512)")
    p.add_argument("--views", type=int, default=18, help="views over a full turn (default 18)")
    p.add_argument("--rows", nargs="*", help="models to run (default all)")
    p.add_argument("--polygons-scale", type=float, default=1.0,
                   help="multiply every row's polygon count (tests use tiny meshes)")
    p.add_argument("--synthetic", action="store_true", help="synthetic stand-in meshes")
    return p


class _CountingDraw:
    """Wraps MeshBuffers.draw so every draw is counted by one occlusion query."""

    def __init__(self):
        from OpenGL import GL

        from pystipple.render.gl import mapper as gl_mapper

        self.GL, self.module = GL, gl_mapper
        self.real = gl_mapper.MeshBuffers.draw
        self.query = None
        self.passed = 0

    def __enter__(self):
        import numpy as np

        GL, real = self.GL, self.real
        self.query = int(np.ravel(GL.glGenQueries(1))[0])

        def draw(buffers, *args, **kwargs):
            GL.glBeginQuery(GL.GL_SAMPLES_PASSED, self.query)
            drawn = real(buffers, *args, **kwargs)
            GL.glEndQuery(GL.GL_SAMPLES_PASSED)
            self.passed += int(GL.glGetQueryObjectuiv(self.query, GL.GL_QUERY_RESULT))
            return drawn
        self.module.MeshBuffers.draw = draw
        return self

    def __exit__(self, *exc):
        self.module.MeshBuffers.draw = self.real
        self.GL.glDeleteQueries(1, [self.query])


def depth_complexity(mesh, window, style="shade", views=18, front_to_back=True):
    """Fragments passing the depth test per covered pixel, and the covered fraction, over a turn."""
    import numpy as np

    from pystipple.render.renderer import Renderer

    renderer = Renderer()
    renderer.add_actor(mesh, style=style)
    renderer.reset_camera()
    renderer.front_to_back = front_to_back
    covered = 0
    window.context.make_current()
    with _CountingDraw() as counter:
        for _ in range(views):
            renderer.camera.azimuth(360.0 / views)
            image = window.render(renderer)
            covered += int(np.any(image[..., :3] != 255, axis=-1).sum())
    return {"fragments_per_covered_pixel": counter.passed / max(covered, 1),
            "covered_fraction": covered / (views * window.width * window.height)}


def run(args):
    from pystipple.render.gl.window import OffscreenWindow

    from .meshes import TABLE1, SceneMeshes, scene_loader, synthetic_loader
    from .timing import cpu_model

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meshes = SceneMeshes(args.cache or out / "meshes",
                         synthetic_loader if args.synthetic else scene_loader)
    rows = [r for r in TABLE1 if not args.rows or r.model in args.rows]
    results = []
    with OffscreenWindow(args.size) as window:
        for row in rows:
            mesh, info = meshes.row_mesh(row, max(8, round(row.polygons * args.polygons_scale)))
            entry = {"model": row.model, "polygons": mesh.face_count, "mesh": info}
            for key, order in (("stored_order", False), ("nearest_first", True)):
                entry[key] = depth_complexity(mesh, window, views=args.views, front_to_back=order)
            results.append(entry)
    report = {"command": "python -m bench.overdraw " + " ".join(sys.argv[1:]), "cpu": cpu_model(),
              "size": args.size, "views": args.views, "rows": results}
    (out / "overdraw.json").write_text(json.dumps(report, indent=2) + "\n")
    print(format_table(report))
    return report


def format_table(report):
    lines = ["| Model | Polygons | covered | fragments per covered pixel: stored order "
             "| nearest first | most a deferred pass could save |", "|---|---|---|---|---|---|"]
    for r in report["rows"]:
        stored = r["stored_order"]["fragments_per_covered_pixel"]
        near = r["nearest_first"]["fragments_per_covered_pixel"]
        lines.append(f"| {r['model']} | {r['polygons']:,} | {r['nearest_first']['covered_fraction']:.1%} "
                     f"| {stored:.3f} | {near:.3f} | {1.0 - 1.0 / near:.1%} |")
    return "\n".join(lines)


if __name__ == "__main__":
    run(build_parser().parse_args())
