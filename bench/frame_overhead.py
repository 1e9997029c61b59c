"""Per-frame Python time outside the draw: a frame with the triangle draw left out.

What remains is what pystipple itself costs per frame (cube levels, program
and uniform set-up, GL state, matrices), measured on the Kidney row's mesh.
The full frame is timed beside it.  ``glFinish`` ends every timed frame.

    python -m bench.frame_overhead --out bench/results
"""

import argparse
import json
import statistics
import time
from pathlib import Path


def build_parser(parser=None):
    p = parser or argparse.ArgumentParser(prog="bench.frame_overhead",
                                          description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="bench/results", help="output folder (default bench/results)")
    p.add_argument("--frames", type=int, default=400, help="timed frames per block (default 400)")
    p.add_argument("--blocks", type=int, default=5, help="interleaved blocks (default 5)")
    p.add_argument("--size", type=int, default=512, help="viewport edge (default 512)")
    p.add_argument("--synthetic", action="store_true", help="a stand-in mesh (quick runs)")
    return p


def _timed(window, renderer, frames):
    from OpenGL import GL

    times = []
    for _ in range(frames):
        renderer.camera.azimuth(1.0)
        start = time.perf_counter()
        window.render(renderer, read=False)
        GL.glFinish()
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1000.0


def run(args):
    from pystipple.render.gl import mapper as gl_mapper
    from pystipple.render.renderer import Renderer
    from pystipple.render.gl.window import OffscreenWindow

    from .meshes import TABLE1, SceneMeshes, scene_loader, synthetic_loader
    from .timing import cpu_model, llvmpipe_threads

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meshes = SceneMeshes(out / "meshes", synthetic_loader if args.synthetic else scene_loader)
    row = next(r for r in TABLE1 if r.model == "Kidney")
    mesh, info = meshes.row_mesh(row)
    draw = gl_mapper.MeshBuffers.draw
    results = {"full": [], "no_draw": []}
    with OffscreenWindow(args.size) as window:
        renderer = Renderer()
        renderer.add_actor(mesh, style="stipple")
        renderer.reset_camera()
        _timed(window, renderer, 20)  # warm-up: compiles, uploads
        for _ in range(args.blocks):
            results["full"].append(_timed(window, renderer, args.frames))
            gl_mapper.MeshBuffers.draw = lambda self, ranges=None, attribute=None: 0
            try:
                results["no_draw"].append(_timed(window, renderer, args.frames))
            finally:
                gl_mapper.MeshBuffers.draw = draw
        threads = llvmpipe_threads()
    report = {"mesh": info, "size": args.size, "frames_per_block": args.frames,
              "cpu": cpu_model(), "llvmpipe_threads": threads,
              "full_ms": min(results["full"]), "outside_draw_ms": min(results["no_draw"]),
              "blocks_ms": results}
    (out / "frame_overhead.json").write_text(json.dumps(report, indent=2) + "\n")
    print(f"Kidney ({info['faces']} faces): full frame {report['full_ms']:.3f} ms, outside the "
          f"draw {report['outside_draw_ms']:.3f} ms ({report['cpu']}, {threads} llvmpipe threads)")
    return report


if __name__ == "__main__":
    run(build_parser().parse_args())
