"""``pystipple animate``: a rotation and/or zoom of a mesh or scene, as GIF, MP4 or PNG frames."""

import argparse
import json
import sys
from pathlib import Path

from . import arguments
from .input_options import add_input_options, input_of, render_options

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
    arguments.add_yes(p)
    p.set_defaults(run=run)
    return p


def run(args):
    # start-up: the command line loads this only for its command
    from ..batch.animate import animate, lod_where_it_pays
    from ..output.metadata import describe
    from ..scene.pipeline import build, load_input, override, to_renderer
    from .render import command_line

    if args.workers > 1 and args.format != "png":
        print("pystipple animate: vector frames are drawn in this process (--workers "
              "splits raster frames only)", file=sys.stderr)
    options = render_options(args, zoom=1.0)  # the sequence applies its zoom per frame
    # start-up: the command line loads this only for its command
    from ..analysis.animation import check_animation_output

    check_animation_output(args.output)  # before any work: no partial output
    from ..output import budget  # start-up: the command line loads this only for its command

    width, height = options.size
    budget.check_size(args.output, width, height, ("animation",))
    if args.format == "pdf":
        budget.check_pdf_page(args.output, width, height)
    vector = "." + args.format if args.format != "png" else None
    suffix = Path(args.output).suffix
    if not args.yes:  # refuse a sequence far too big before reading its input
        budget.guard(budget.estimate_animation(width, height, args.frames, suffix,
                                               vector=vector), args.output)
    source = input_of(args)
    groups = options.groups  # the pipeline's steps, with the levels' choice before the renderer
    scene = build(override(load_input(source, groups), groups), groups)
    scene, lod_chosen = lod_where_it_pays(scene, options, args.frames)
    renderer, _ = to_renderer(scene, groups)
    arguments.within_budget(args, budget.estimate_animation(
        width, height, args.frames, suffix, vector=vector, **budget.renderer_terms(renderer)),
        args.output)
    report = animate(renderer, source, options, args.output, args.frames, args.rotate,
                     tuple(args.zoom) if args.zoom else None, args.fps, args.format,
                     args.workers, args.split, options.progress,
                     describe(renderer.title, command_line(args)), lod_chosen)
    if args.json:
        print(json.dumps(report))
    else:
        print(f"wrote {report['output']} ({report['frames']} frames, {report['width']}x"
              f"{report['height']}, {report['seconds']:.1f} s)", file=sys.stderr)
    return 0
