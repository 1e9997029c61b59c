"""``pystipple animate``: a rotation and/or zoom of a mesh or scene, as GIF, MP4 or PNG frames."""

import argparse
import json
import sys
import time

from . import arguments
from .input_options import add_input_options, build_renderer, image_size, structure_settings

DESCRIPTION = """\
Render a rotation (--rotate, degrees about the view-up axis) and/or a zoom (--zoom FROM TO,
geometric steps) of INPUT (a mesh file: STL, PLY, OBJ, OFF, VTK, VTP; or a scene file: .toml) with
texture-based stippling, offscreen. Each structure keeps its cube level from frame to frame,
so cubes split and merge during a zoom as in an interactive session. Defaults keep the dots
coherent: two screen pixels per texel (over 95 % of dots persist per degree of turn) and, in a
zoom, levels blended over the whole octave (steady dot density). OUT is a .gif, an
animated .webp (lossless) or .png (APNG), an .mp4 (needs ffmpeg) or a folder that receives
frame_0000.png, ..."""


def register(sub):
    p = sub.add_parser("animate", help="render a rotation or zoom sequence to a GIF, MP4 or frames",
                       description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p, default_size=256, sequence=True)
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="out.gif, out.webp, out.png (APNG), out.mp4 or a folder name for numbered "
                        "PNG frames")
    p.add_argument("--rotate", type=arguments.finite_float, metavar="DEG",
                   help="total azimuth over the sequence (default 360 without --zoom, else 0)")
    p.add_argument("--zoom", nargs=2, type=arguments.positive_float, metavar=("FROM", "TO"),
                   help="magnification at the first and the last frame (default 1 1)")
    p.add_argument("--frames", type=arguments.positive_int, default=36, metavar="N",
                   help="number of frames (default 36)")
    p.add_argument("--fps", type=arguments.positive_float, default=15.0, metavar="F",
                   help="frames per second of the GIF or MP4 (default 15)")
    p.add_argument("--format", choices=("png", "svg", "pdf"), default="png",
                   help="file format of the frames when OUT is a folder (default png); svg and "
                        "pdf hold one vector dot per visible texel")
    p.add_argument("--workers", type=arguments.positive_int, default=1, metavar="N",
                   help="split the frames over N local processes; the cube levels are "
                        "replayed first, so the frames equal a serial render (default 1)")
    p.add_argument("--split", choices=("auto", "on", "off"), default="auto",
                   help="draw each raster frame in two halves on two threads and merge them by "
                        "depth (the same image): auto does it for opaque scenes of 250,000 faces "
                        "or more when a second core is free (default auto)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: output, frames, and each frame's cube level")
    p.set_defaults(run=run)
    return p


def run(args):
    from ..analysis.animation import check_animation_output, render_sequence, write_animation

    width, height = image_size(args.size)
    out = check_animation_output(args.output)  # before any work: no partial output
    vector = args.format != "png"
    if vector and out.suffix:
        from ..errors import InputError

        raise InputError(f"--format {args.format} writes frames into a folder; give a folder "
                         f"name, not a {out.suffix} file", out)
    zoom = tuple(args.zoom) if args.zoom else (1.0, 1.0)
    rotate = args.rotate if args.rotate is not None else (0.0 if args.zoom else 360.0)
    if args.rotate is None and not args.zoom:
        # A full turn repeats the first frame at the end; stop one step short for a seamless loop.
        rotate = 360.0 * (args.frames - 1) / args.frames
    renderer = build_renderer(args)  # the sequence applies its zoom per frame
    start = time.perf_counter()
    images, levels = [], []
    if args.workers > 1 and not vector:
        images, levels = _render_on_workers(args, rotate, zoom)
    else:
        if args.workers > 1:
            print("pystipple animate: vector frames are drawn in this process (--workers "
                  "splits raster frames only)", file=sys.stderr)
        with _window(args, renderer, width, height, vector) as window:
            for image, record in render_sequence(renderer, window, args.frames, rotate, zoom,
                                                 progress=not args.no_progress):
                if vector:
                    from ..output.metadata import describe
                    from ..render.gl.vector import render_stipples
                    from .publication import command_line, scene_title

                    image = render_stipples(window, renderer, width, height, metadata=describe(
                        scene_title(args.input), command_line(args)))
                images.append(image)
                levels.append([None if s is None else s.level for s in record["states"]])
    seconds = time.perf_counter() - start
    if vector:
        from .publication import write_vector_frames

        write_vector_frames(out, images, "." + args.format)
    else:
        write_animation(out, images, fps=args.fps)
    if args.json:
        print(json.dumps({"output": str(out), "frames": len(images), "width": width,
                          "height": height, "rotate": rotate, "zoom": list(zoom),
                          "seconds": round(seconds, 3), "levels": levels,
                          **structure_settings(renderer)}))
    else:
        print(f"wrote {out} ({len(images)} frames, {width}x{height}, {seconds:.1f} s)",
              file=sys.stderr)
    return 0


def _window(args, renderer, width, height, vector):
    """A SplitWindow where ``--split`` asks for one (raster frames only), else an OffscreenWindow."""
    from ..render.gl.split_window import SplitWindow, split_pays
    from ..render.gl.window import OffscreenWindow

    if not vector and (args.split == "on" or (args.split == "auto" and split_pays(renderer))):
        return SplitWindow(width, height, parts=2, platform=args.platform)
    return OffscreenWindow(width, height, platform=args.platform)


def _render_on_workers(args, rotate, zoom):
    from pathlib import Path

    from ..batch.cases import DEFAULTS
    from ..batch.frames import render_animation
    from ..batch.local_pool import LocalPool

    options = {name: getattr(args, name) for name in DEFAULTS if name != "zoom"}
    options["zoom"] = 1.0  # the path zooms each frame
    with LocalPool(min(args.workers, args.frames)) as pool:
        return render_animation(str(Path(args.input).resolve()), options, args.frames, rotate,
                                zoom, pool, progress=not args.no_progress)
