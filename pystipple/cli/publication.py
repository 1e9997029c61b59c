"""Print-size, tiled and vector output for ``render`` (and vector frames for ``animate``).

``render`` hands an output here when its name ends in .svg, .pdf or .png:
PNGs are drawn in tiles and streamed to the file (any size, bounded
memory), SVG and PDF hold one vector dot per visible texel.
"""

import sys
import time
from pathlib import Path

from . import arguments

VECTOR_SUFFIXES = (".svg", ".pdf")
SUFFIXES = (".png",) + VECTOR_SUFFIXES


class DefaultSize(list):
    """--size's default, told apart from a --size the user gave."""


def add_print_options(p, default_size):
    p.set_defaults(size=DefaultSize([default_size]))
    g = p.add_argument_group("print size (PNG, SVG, PDF)")
    g.add_argument("--print-size", metavar="WxH", help="size on paper, e.g. 180x120mm or 7x5in; "
                   "the pixels follow from --dpi (replaces --size)")
    g.add_argument("--dpi", type=arguments.positive_float, metavar="N",
                   help=f"pixels per inch on paper (default 300 with --print-size or --dot-size)")
    g.add_argument("--dot-size", metavar="LEN",
                   help="printed size of one stipple dot (one texel), e.g. 0.3mm: the texture "
                        "then covers texture size x dots-in-pixels on screen, and the cube edge "
                        "follows from that (replaces --texture-screen-size)")
    g.add_argument("--tile", type=arguments.positive_int, default=2048, metavar="PX",
                   help="draw in tiles of PX x PX and stream rows to the file (default 2048; "
                        "images of any size in bounded memory)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def handles(args):
    """PNG, SVG, PDF, and any raster format when a print option is given."""
    return Path(args.output).suffix.lower() in SUFFIXES or \
        any((args.print_size, args.dpi, args.dot_size))


def print_layout(args):
    """(width, height, physical size in mm or None, texture screen size per texel or None)."""
    from ..errors import InputError
    from ..output.print_size import DEFAULT_DPI, dot_pixels, parse_length_mm, \
        parse_print_size_mm, pixels_for
    from .input_options import image_size

    dpi = args.dpi or DEFAULT_DPI
    physical = None
    if args.print_size:
        if not isinstance(args.size, DefaultSize):
            raise InputError("give --size (pixels) or --print-size (paper), not both", "--size")
        physical = parse_print_size_mm(args.print_size)
        width, height = (pixels_for(v, dpi) for v in physical)
    else:
        width, height = image_size(args.size)
        if args.dpi:
            physical = tuple(25.4 * v / args.dpi for v in (width, height))
    dot = None
    if args.dot_size:
        if args.texture_screen_size or args.cube_size:
            raise InputError("--dot-size sets the dots' size; leave out --texture-screen-size "
                             "and --cube-size", "--dot-size")
        dot = dot_pixels(parse_length_mm(args.dot_size), dpi)
    return width, height, physical, dot


def scene_title(path):
    path = Path(path)
    if path.suffix.lower() == ".toml":
        from ..scene import load_scene

        return load_scene(path).title or path.stem
    return path.stem


def command_line(args):
    import shlex

    return shlex.join(["pystipple", *getattr(args, "argv", [])])


def apply_dot_size(renderer, dot_px):
    """Each actor's texture screen size: its texture's texels, each ``dot_px`` pixels."""
    for actor in renderer.actors:
        texture = actor.property.texture or renderer.texture
        actor.property = actor.property.replace(texture_screen_size=texture.size * dot_px)


def run(args):
    import json

    from ..files.atomic import check_output_path
    from ..output.metadata import describe
    from ..output.png_stream import write_png_bands
    from ..render.gl.tiled import tiled_bands
    from ..render.gl.window import OffscreenWindow
    from .input_options import build_renderer

    width, height, physical, dot_px = print_layout(args)
    out = check_output_path(args.output)
    suffix = out.suffix.lower()
    if suffix not in SUFFIXES:
        from ..output.images import check_image_output

        check_image_output(out, also=VECTOR_SUFFIXES)  # before any work: must be writable
    metadata = describe(scene_title(args.input), command_line(args))
    renderer = build_renderer(args, zoom=args.zoom)
    if dot_px is not None:
        apply_dot_size(renderer, dot_px)
    progress = not args.no_progress
    start = time.perf_counter()
    result = {}
    with OffscreenWindow(1, 1, platform=args.platform) as window:  # tiles bring framebuffers
        if suffix not in SUFFIXES:  # other raster formats: Pillow, from one array
            from ..output.images import write_image
            from ..render.gl.tiled import render_tiled

            write_image(out, render_tiled(window, renderer, width, height, args.tile))
        elif suffix == ".png":
            text = dict(metadata)
            if physical:
                text["Print size"] = f"{physical[0]:.2f}x{physical[1]:.2f}mm"
            write_png_bands(out, width, height,
                            tiled_bands(window, renderer, width, height, args.tile, progress),
                            text)
        else:
            from ..output.pdf import write_pdf
            from ..output.svg import write_svg
            from ..render.gl.vector import render_stipples

            stipples = render_stipples(window, renderer, width, height, args.tile, progress,
                                       metadata, physical)
            (write_svg if suffix == ".svg" else write_pdf)(out, stipples)
            result = {"dots": stipples.dot_count, "underlay": stipples.underlay is not None,
                      "line_paths": sum(len(s) for s in stipples.lines),
                      "bytes_per_dot": round(out.stat().st_size / max(stipples.dot_count, 1), 2)}
        seconds = time.perf_counter() - start
        gl_renderer = window.context.renderer_name()
    if args.json:
        from .render import json_report

        print(json.dumps(json_report(out, width, height, renderer, 1000.0 * seconds, gl_renderer,
                                     print_size_mm=list(physical) if physical else None,
                                     dot_pixels=dot_px, **result, metadata=metadata)))
    else:
        extra = f", {result['dots']} dots" if result else ""
        print(f"wrote {out} ({width}x{height}{extra}, {seconds:.1f} s)", file=sys.stderr)
    return 0


def write_vector_frames(path, frames, suffix):
    """Write Stipples frames as frame_0000.svg (or .pdf) ... into a new folder; all or nothing."""
    from ..files.atomic import atomic_folder
    from ..output.pdf import write_pdf
    from ..output.svg import write_svg

    path = Path(path)
    write = write_svg if suffix == ".svg" else write_pdf
    with atomic_folder(path) as staging:
        for k, stipples in enumerate(frames):
            write(staging / f"frame_{k:04d}{suffix}", stipples)
    return path


