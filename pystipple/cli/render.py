"""``pystipple render``: one picture of a mesh, scene or segmentation."""

import argparse
import json
import shlex
import sys
from pathlib import Path

from ..files.formats import OUTPUT_FORMATS
from . import arguments
from .input_options import add_input_options, image_size, input_of, render_options

STILL = [f for f in OUTPUT_FORMATS if f.kind != "animation"]
SUFFIXES = ", ".join(s for f in STILL for s in f.suffixes)

DESCRIPTION = """\
Render INPUT (a mesh file: STL, PLY, OBJ, OFF, VTK, VTP; a scene file: .toml; or a
segmentation, drawn with the scene 'pystipple scene init' would write) to an image with
texture-based stippling, offscreen. The output's extension names its format: .png (drawn
in tiles and streamed: any size in bounded memory), .svg or .pdf (one vector dot per
visible texel, grouped per structure; visible silhouettes and feature lines as paths;
shading and coloured paper as an embedded raster underlay), .jpg, .tif, .webp (lossless) or
.bmp. The cube edge follows from --texture-screen-size by inverse mapping at the object's
bounding-box centre unless --cube-size fixes it. --print-size, --dpi and --dot-size size the
picture and its dots on paper."""


class DefaultSize(list):
    """--size's default, told apart from a --size the user gave."""


def register(sub):
    p = sub.add_parser("render", help="render a mesh, scene or segmentation to an image",
                       description=DESCRIPTION,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_input_options(p, default_size=512)
    add_print_options(p, default_size=512)
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help=f"file to write; its extension names the format ({SUFFIXES})")
    p.add_argument("--zoom", type=arguments.positive_float, default=1.0, metavar="F",
                   help="magnify by F after fitting the object in view")
    p.add_argument("--json", action="store_true", help="print one JSON object describing the render")
    arguments.add_yes(p)
    p.set_defaults(run=run)
    return p


def add_print_options(p, default_size):
    p.set_defaults(size=DefaultSize([default_size]))
    g = p.add_argument_group("print size (PNG, SVG, PDF)")
    g.add_argument("--print-size", metavar="WxH", help="size on paper, e.g. 180x120mm or 7x5in; "
                   "the pixels follow from --dpi (replaces --size)")
    g.add_argument("--dpi", type=arguments.positive_float, metavar="N",
                   help="pixels per inch on paper (default 300 with --print-size or --dot-size)")
    g.add_argument("--dot-size", metavar="LEN",
                   help="printed size of one stipple dot (one texel), e.g. 0.3mm: the texture "
                        "then covers texture size x dots-in-pixels on screen, and the cube edge "
                        "follows from that (replaces --texture-screen-size)")
    g.add_argument("--tile", type=arguments.positive_int, default=2048, metavar="PX",
                   help="draw in tiles of PX x PX and stream rows to the file (default 2048; "
                        "images of any size in bounded memory)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def command_line(args):
    """The command as typed, for the outputs' metadata."""
    return shlex.join(["pystipple", *getattr(args, "argv", [])])


def run(args):
    # start-up: the command line loads this only for its command
    from ..output import budget
    from ..output.metadata import describe
    from ..output.print_size import print_layout
    from ..output.write import check_render_output, render_report, render_to_file
    from ..scene.pipeline import build_renderer

    check_render_output(args.output)  # before any work: a format that can be written
    suffix = Path(args.output).suffix.lower()
    layout = print_layout(image_size(args.size), args.print_size, args.dpi, args.dot_size,
                          size_given=not isinstance(args.size, DefaultSize),
                          fixed_dots=bool(args.texture_screen_size or args.cube_size))
    options = render_options(args, size=(layout.width, layout.height))
    budget.check_size(args.output, layout.width, layout.height, page_mm=layout.physical_mm)
    if not args.yes:  # refuse a render far too big before reading its input
        budget.guard(budget.estimate(layout.width, layout.height, suffix, tile=args.tile),
                     args.output)
    renderer, stages = build_renderer(input_of(args), options)
    arguments.within_budget(args, budget.estimate(
        layout.width, layout.height, suffix, tile=args.tile,
        **budget.renderer_terms(renderer, layout.dot_px)), args.output)
    metadata = describe(renderer.title, command_line(args))
    done = render_to_file(renderer, args.output, layout, args.tile, options.progress, metadata,
                          args.platform, options.label_style, options.label_size)
    if "labels" in done and done["labels"]["widened_by"] and not args.json:
        print(f"the canvas is {done['labels']['widened_by']} px wider for the labels' margins",
              file=sys.stderr)
    seconds = done.pop("seconds")
    canvas = done.get("labels", {}).get("canvas", [layout.width, layout.height])
    if args.json:
        print(json.dumps(render_report(args.output, canvas[0], canvas[1], renderer,
                                       1000.0 * seconds, done.pop("gl_renderer"),
                                       print_size_mm=list(layout.physical_mm)
                                       if layout.physical_mm else None,
                                       dot_pixels=layout.dot_px, **done, metadata=metadata,
                                       stages=stages.as_dict())))
    else:
        extra = f", {done['dots']} dots" if "dots" in done else ""
        print(f"wrote {args.output} ({canvas[0]}x{canvas[1]}{extra}, {seconds:.1f} s)",
              file=sys.stderr)
    return 0
